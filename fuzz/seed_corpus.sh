#!/usr/bin/env bash
# Writes the seed corpus of every fuzz target into fuzz/corpus/TARGET/:
# small cut-down meshes (the first faces of fixtures/ and ../shared/data
# meshes whose vertices are all among the first N) in OFF, OBJ, ASCII and
# binary PLY, landmark/vts/map lines, and the TOML examples of the docs.
# Needs bash, awk and perl. Usage: bash fuzz/seed_corpus.sh
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$here/.."
corpus="$here/corpus"
mkdir -p "$corpus"/{off,obj,ply_ascii,ply_binary,landmarks,map,config}

meshes=("$repo"/fixtures/pair/*.off)
for f in "$repo"/../shared/data/faust_r/tr_reg_000.off "$repo"/../shared/data/lion_cat/lion-00.off; do
  [ -f "$f" ] && meshes+=("$f")
done

# cut MESH N: "x y z" lines then "a b c" lines of a mesh on its first N vertices.
cut_mesh() {
  awk -v N="$2" '
    /^[[:space:]]*#/ || NF == 0 { next }
    stage == 0 { if ($1 == "OFF") next; nv = $1; nf = $2; stage = 1; next }
    stage == 1 { if (seen < N) print "v", $1, $2, $3; seen++; if (seen == nv) stage = 2; next }
    stage == 2 { if ($1 == 3 && $2 < N && $3 < N && $4 < N) print "f", $2, $3, $4 }
  ' "$1"
}

i=0
for m in "${meshes[@]}"; do
  for n in 12 40 120; do
    i=$((i + 1))
    data="$(cut_mesh "$m" "$n")"
    nv=$(grep -c '^v' <<<"$data" || true)
    nf=$(grep -c '^f' <<<"$data" || true)
    [ "$nf" -gt 0 ] || continue
    { echo "OFF"; echo "$nv $nf 0"; grep '^v' <<<"$data" | cut -c3-;
      grep '^f' <<<"$data" | awk '{print 3, $2, $3, $4}'; } > "$corpus/off/seed$i.off"
    { echo "# cut from $(basename "$m")"; grep '^v' <<<"$data";
      grep '^f' <<<"$data" | awk '{print "f", $2 + 1, $3 + 1, $4 + 1}'; } > "$corpus/obj/seed$i.obj"
    # ply_* targets add the first two header lines ("ply", "format ...") themselves.
    head="element vertex $nv
property float x
property float y
property float z
element face $nf
property list uchar int vertex_indices
end_header"
    { echo "$head"; grep '^v' <<<"$data" | cut -c3-;
      grep '^f' <<<"$data" | awk '{print 3, $2, $3, $4}'; } > "$corpus/ply_ascii/seed$i"
    { echo "$head"; grep -v '^$' <<<"$data" | perl -ne '
        @a = split; if ($a[0] eq "v") { print pack("f<3", @a[1..3]) }
        else { print pack("C l<3", 3, @a[1..3]) }'; } > "$corpus/ply_binary/seed$i"
  done
done

printf '# A vertex, B vertex\n2626 1006\n4 1677\n\n10 20 # comment\n' > "$corpus/landmarks/pairs"
head -n 20 "$repo/fixtures/pair/landmarks.txt" > "$corpus/landmarks/fixture"
[ -f "$repo/../shared/data/faust_r/corres/tr_reg_000.vts" ] &&
  head -n 50 "$repo/../shared/data/faust_r/corres/tr_reg_000.vts" > "$corpus/landmarks/vts"
head -n 64 "$repo/fixtures/pair/gt_a_to_b.txt" > "$corpus/map/fixture"
printf '0\n1\n2\n# c\n3.0\n\n4\n' > "$corpus/map/small"

printf "preset = \"dirichlet\"\nnit = 8\n[smooth]\nsmooth_weight = 1e-2\n" > "$corpus/config/docs"
printf "preset = 'zoomout'\nk_init = 10\nstep = 5\nnit = 6\n" > "$corpus/config/zoomout"
printf "preset = 'dirichlet'\nk_init = 10\nstep = 5\nnit = 2\nn_inner = 2\n" > "$corpus/config/fast"
echo "seed corpus in $corpus: $(find "$corpus" -type f | wc -l) files"
