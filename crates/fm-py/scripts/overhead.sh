#!/usr/bin/env bash
# The overhead of fmkit.match over `fm match` (docs/python.md): the same
# 5000-vertex FAUST_r pair and landmarks, both writing the output folder,
# single-threaded, release builds, interleaved A B A B ... so that the
# machine's load hits both alike. Prints user CPU seconds and peak RSS of
# each run and the ratio of the medians.
#
#   bash crates/fm-py/scripts/overhead.sh [ROUNDS]    # from the repository root
#
# Needs target/release/fm (cargo build --release -p fm-cli) and fmkit
# installed in the Python of $PYTHON (default python3) by
# `pip install ./crates/fm-py` (release profile, the default).
set -euo pipefail
cd "$(dirname "$0")/../../.."
rounds="${1:-3}"
python="${PYTHON:-python3}"
data=../shared/data/faust_r
read -r a b < "$data/pairs.txt"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
# Five landmarks from the template correspondences (rows 0, 1000, ... 4000).
paste -d' ' <(awk 'NR%1000==1 {print $1-1}' "$data/corres/$a.vts") \
  <(awk 'NR%1000==1 {print $1-1}' "$data/corres/$b.vts") > "$work/lmk.txt"
export RAYON_NUM_THREADS=1
cli=(target/release/fm match "$data/$a.off" "$data/$b.off" --landmarks "$work/lmk.txt" -o "$work/cli")
py=("$python" -c "
import sys, numpy as np, fmkit
lmk = np.loadtxt(sys.argv[3], dtype=np.int64)
fmkit.match(sys.argv[1], sys.argv[2], landmarks=lmk).write(sys.argv[4])
" "$data/$a.off" "$data/$b.off" "$work/lmk.txt" "$work/py")
measure() { # label command...
  local label=$1; shift
  /usr/bin/time -v "$@" 2> "$work/time.txt" > /dev/null
  local user rss
  user=$(awk -F': ' '/User time/ {print $2}' "$work/time.txt")
  rss=$(awk -F': ' '/Maximum resident/ {print $2}' "$work/time.txt")
  echo "$label user_s=$user peak_rss_kb=$rss"
  echo "$label $user" >> "$work/all.txt"
}
for _ in $(seq "$rounds"); do
  measure cli "${cli[@]}"
  measure python "${py[@]}"
done
cmp "$work/cli/src_to_tgt.txt" "$work/py/src_to_tgt.txt" && echo "maps: identical"
median() { grep "^$1 " "$work/all.txt" | awk '{print $2}' | sort -g | awk '{v[NR]=$1} END {print v[int((NR+1)/2)]}'; }
c=$(median cli); p=$(median python)
echo "median user seconds: cli $c, python $p, python/cli $(awk -v p="$p" -v c="$c" 'BEGIN {printf "%.3f", p/c}')"
