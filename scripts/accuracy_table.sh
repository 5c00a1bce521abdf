#!/usr/bin/env bash
# The README's accuracy table: the network (WEIGHTS, default the bundled weights; PAIR_WEIGHTS for
# stereo pairs) beside the SGBM baseline's pairs and tri-sgm on the held-out sets, every row
# measured by `tristereo eval` on the same pixels. Prints a Markdown table; the eval JSON files
# stay in $OUT (default /tmp/accuracy).
# Needs ../shared/data (the Middlebury and KITTI sets).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=./build/tristereo
data=${TRISTEREO_SHARED_DATA:-../shared/data}
out=${OUT:-/tmp/accuracy}
weights=()
[ -n "${WEIGHTS:-}" ] && weights=(--weights "$WEIGHTS")
# Stereo pairs' weights (--pair-weights; by default the bundled pair weights without WEIGHTS).
[ -n "${PAIR_WEIGHTS:-}" ] && weights+=(--pair-weights "$PAIR_WEIGHTS")
mkdir -p "$out"
printf "middlebury2005/Art\nmiddlebury2005/Dolls\nmiddlebury2006/Baby3\nmiddlebury2006/Lampshade2\n" \
  >"$out/validation_sets.txt"
[ -d "$out/synthetic" ] || $bin synth --out "$out/synthetic" --count 20 --seed 9999 --height 160 \
  --width 320 --split 0 --family mixed --no-preview >/dev/null

ev() {  # name, eval arguments...
  local name=$1
  shift
  $bin eval "${weights[@]}" --method net sgbm tri-sgm --json "$out/$name.json" "$@" >"$out/$name.txt"
}
ev synthetic --dataset carla --root "$out/synthetic" --list "$out/synthetic/test.txt"
ev validation --dataset middlebury --root "$data" --list "$out/validation_sets.txt"
ev validation_pair --dataset middlebury --root "$data" --list "$out/validation_sets.txt" --pair-mode
ev tsukuba --dataset middlebury --root "$data/middlebury2001"
ev kitti --dataset kitti --root "$data/kitti2015/training" \
  --list data/samples/kitti2015/training/kitti_sample.txt

/usr/bin/python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
rows = [("synthetic", "20 held-out synthetic scenes, mixed families (320×160, seed 9999)"),
        ("validation", "Middlebury validation: Art, Dolls, Baby3, Lampshade2 (L/M/R = view1/3/5)"),
        ("validation_pair", "the same in pair mode (L/R = view1/5, R fed as M)"),
        ("tsukuba", "Tsukuba (L/M/R = col3/4/5)"),
        ("kitti", "KITTI 2015 000000, pair mode")]
print("| set | net EPE | net D1 % | SGBM wide EPE | SGBM wide D1 % | SGBM narrow EPE | SGBM narrow D1 % | tri-sgm EPE | tri-sgm D1 % |")
print("|---|---:|---:|---:|---:|---:|---:|---:|---:|")
for key, label in rows:
    j = json.load(open(f"{out}/{key}.json"))
    cell = lambda m: (f"{j[m]['mean/img']['epe']:.2f}", f"{j[m]['mean/img']['d1']:.2f}") if m in j else ("–", "–")
    print("| " + " | ".join([label, *cell("net"), *cell("sgbm_wide"), *cell("sgbm_narrow"), *cell("tri_sgm")]) + " |")
PY
