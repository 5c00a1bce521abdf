#!/usr/bin/env bash
# Are two builds' outputs the same, bit for bit? Runs `tristereo infer` of OLD and NEW on the
# demo's synthetic triple (with its rig: depth and points), the real triples and pairs of the
# accuracy table's sets (Art, Tsukuba, KITTI 000000) and each method (the network on a triple and
# on a stereo pair, its pair weights), and compares every file they write. For refactorings that
# must not change a result.
#
#   scripts/compare_outputs.sh OLD_BINARY NEW_BINARY [WORK_DIR]
#
# OLD_ARGS (environment): extra options for OLD only, where a default changed on purpose between
# the two (e.g. OLD_ARGS="--matcher-trust 0.01"). THREADS (2). Exit status 1 on any difference.
set -euo pipefail
old=${1:?usage: compare_outputs.sh OLD_BINARY NEW_BINARY [WORK_DIR]}
new=${2:?usage: compare_outputs.sh OLD_BINARY NEW_BINARY [WORK_DIR]}
work=${3:-$(mktemp -d)}
mkdir -p "$work"
root=$(cd "$(dirname "$0")/.." && pwd)
threads=${THREADS:-2}
read -r -a old_args <<<"${OLD_ARGS:-}"
s=$root/data/samples
art=$s/middlebury2005/Art
tsukuba=$s/middlebury2001/tsukuba
kitti=$s/kitti2015/training
syn=$root/data/demo/synthetic

# name | the infer options after --out
cases=(
  "synthetic|--left $syn/left.png --middle $syn/middle.png --right $syn/right.png --rig $syn/rig.json"
  "art|--left $art/view1.png --middle $art/view3.png --right $art/view5.png"
  "art_pair|--left $art/view1.png --right $art/view5.png"
  "tsukuba|--left $tsukuba/scene1.row3.col3.png --middle $tsukuba/scene1.row3.col4.png --right $tsukuba/scene1.row3.col5.png"
  "kitti_pair|--left $kitti/image_2/000000_10.png --right $kitti/image_3/000000_10.png"
  "art_tri_sgm|--left $art/view1.png --middle $art/view3.png --right $art/view5.png --method tri-sgm --fill --maxdisp 128"
  "art_tri_sgm_settings|--left $art/view1.png --middle $art/view3.png --right $art/view5.png --method tri-sgm --views wide --no-fill --tri-sgm-p1 20 --pair-census-weight 0.5 --gradient-weight 1 --tri-sgm-median 5 --tri-sgm-median-sigma 0 --maxdisp 64"
  "art_sgbm|--left $art/view1.png --middle $art/view3.png --right $art/view5.png --method sgbm --maxdisp 128"
  "synthetic_net|--left $syn/left.png --middle $syn/middle.png --right $syn/right.png --rig $syn/rig.json --method net"
  "tsukuba_pair_net|--left $tsukuba/scene1.row3.col3.png --right $tsukuba/scene1.row3.col5.png --method net"
)

status=0
for c in "${cases[@]}"; do
  name=${c%%|*}
  read -r -a args <<<"${c#*|}"
  "$old" --threads "$threads" infer --out "$work/old/$name" "${args[@]}" "${old_args[@]}" \
    >"$work/$name.old.log" 2>&1
  "$new" --threads "$threads" infer --out "$work/new/$name" "${args[@]}" >"$work/$name.new.log" 2>&1
  files=$(cd "$work/old/$name" && ls)
  [ "$files" = "$(cd "$work/new/$name" && ls)" ] || { echo "$name: other files"; status=1; }
  for f in $files; do
    if cmp -s "$work/old/$name/$f" "$work/new/$name/$f"; then
      echo "$name/$f: same"
    else
      echo "$name/$f: DIFFERS"
      status=1
    fi
  done
done
[ "$status" = 0 ] && echo "all outputs the same ($work)" || echo "outputs differ ($work)"
exit "$status"
