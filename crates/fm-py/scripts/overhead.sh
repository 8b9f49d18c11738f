#!/usr/bin/env bash
# The overhead of fmkit.match over `fm match` (docs/python.md): the same
# 5000-vertex FAUST_r pair and landmarks, both writing the output folder,
# single-threaded, release builds, interleaved A B A B ... so that the
# machine's load hits both alike. Prints user CPU seconds and peak RSS of
# each run and the ratio of the medians, twice: for the whole processes,
# and for the match alone (the Python run's user CPU inside the process
# from the call of fmkit.match to the end of write(), by getrusage, that is
# without starting the interpreter and importing numpy and fmkit, which a
# Python session pays once, not per match).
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
import sys, resource, numpy as np, fmkit
lmk = np.loadtxt(sys.argv[3], dtype=np.int64)
start = resource.getrusage(resource.RUSAGE_SELF).ru_utime
fmkit.match(sys.argv[1], sys.argv[2], landmarks=lmk).write(sys.argv[4])
used = resource.getrusage(resource.RUSAGE_SELF).ru_utime - start
print(f'match_user_s={used:.3f}')
" "$data/$a.off" "$data/$b.off" "$work/lmk.txt" "$work/py")
measure() { # label command...
  local label=$1; shift
  /usr/bin/time -v "$@" 2> "$work/time.txt" > "$work/out.txt"
  local user rss inner
  user=$(awk -F': ' '/User time/ {print $2}' "$work/time.txt")
  rss=$(awk -F': ' '/Maximum resident/ {print $2}' "$work/time.txt")
  # The CLI's match is its whole process; Python's is what it printed.
  inner=$(awk -F= '/^match_user_s=/ {print $2}' "$work/out.txt")
  inner=${inner:-$user}
  echo "$label user_s=$user match_user_s=$inner peak_rss_kb=$rss"
  echo "$label $user" >> "$work/all.txt"
  echo "$label $inner" >> "$work/inner.txt"
}
for _ in $(seq "$rounds"); do
  measure cli "${cli[@]}"
  measure python "${py[@]}"
done
cmp "$work/cli/src_to_tgt.txt" "$work/py/src_to_tgt.txt" && echo "maps: identical"
median() { grep "^$1 " "$2" | awk '{print $2}' | sort -g | awk '{v[NR]=$1} END {print v[int((NR+1)/2)]}'; }
ratio() { awk -v p="$1" -v c="$2" 'BEGIN {printf "%.3f", p/c}'; }
c=$(median cli "$work/all.txt"); p=$(median python "$work/all.txt")
echo "median user seconds, whole processes: cli $c, python $p, python/cli $(ratio "$p" "$c")"
c=$(median cli "$work/inner.txt"); p=$(median python "$work/inner.txt")
echo "median user seconds, the match: cli $c, python $p, python/cli $(ratio "$p" "$c")"
