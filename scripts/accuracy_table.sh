#!/usr/bin/env bash
# The README's accuracy table: tri-sgm as users run it (the default: its cost auto, learned for
# triples and census for pairs), the network checked by tri-sgm (--method net; WEIGHTS, default the
# bundled weights; PAIR_WEIGHTS for stereo pairs), the network without hints, the SGBM baseline's
# pairs on the held-out sets, every row measured by `tristereo eval` on the same pixels, the classical
# matchers at the network's range (RANGE, default 128) with their holes filled. Prints a Markdown
# table (EPE, D1, bad-2, the share over 20 px, seconds per image); the eval JSON files stay in $OUT (default
# /tmp/accuracy).
# Needs ../shared/data (the Middlebury and KITTI sets).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${OUT:-/tmp/accuracy}
. scripts/eval_setup.sh
[ -d "$out/synthetic" ] || $bin synth --out "$out/synthetic" --count 20 --seed 9999 --height 160 \
  --width 320 --split 0 --family mixed --no-preview >/dev/null

range=${RANGE:-128}
ev() {  # name, eval arguments...
  local name=$1
  shift
  $bin eval "${weights[@]}" --method net sgbm tri-sgm --matcher-range "$range" \
    --json "$out/$name.json" "$@" >"$out/$name.txt"
  # NOHINTS=1: also the network without hints (where the default guides it).
  if [ -n "${NOHINTS:-}" ]; then
    $bin eval "${weights[@]}" --method net --hints none --json "$out/${name}_nohints.json" "$@" \
      >"$out/${name}_nohints.txt"
  fi
}
ev synthetic --dataset carla --root "$out/synthetic" --list "$out/synthetic/test.txt"
ev validation --dataset middlebury --root "$data" --list "$out/validation_sets.txt"
ev validation_pair --dataset middlebury --root "$data" --list "$out/validation_sets.txt" --pair-mode
ev tsukuba --dataset middlebury --root "$data/middlebury2001"
ev kitti --dataset kitti --root "$data/kitti2015/training" \
  --list data/samples/kitti2015/training/kitti_sample.txt

/usr/bin/python3 - "$out" <<'PY'
import json, os, sys
out = sys.argv[1]
rows = [("synthetic", "20 held-out synthetic scenes, mixed families (320×160, seed 9999)"),
        ("validation", "Middlebury validation: Art, Dolls, Baby3, Lampshade2 (L/M/R = view1/3/5)"),
        ("validation_pair", "the same in pair mode (L/R = view1/5, R fed as M)"),
        ("tsukuba", "Tsukuba (L/M/R = col3/4/5)"),
        ("kitti", "KITTI 2015 000000, pair mode")]
def cells(j, m):
    if m not in j:
        return ["–"] * 5
    r = j[m]["mean/img"]
    return [f"{r['epe']:.2f}", f"{r['d1']:.2f}", f"{r['bad2']:.2f}", f"{r['gross']:.2f}",
            f"{j[m]['seconds_per_image']:.2f}"]
print("| set | method | EPE px | D1 % | bad-2 % | > 20 px % | s / image |")
print("|---|---|---:|---:|---:|---:|---:|")
for key, label in rows:
    j = json.load(open(f"{out}/{key}.json"))
    nohints = f"{out}/{key}_nohints.json"
    n = json.load(open(nohints)) if os.path.exists(nohints) else {}
    sgbm = j.get("sgbm_best", "sgbm_wide")
    for name, src, m in (("**tri-sgm** (default)", j, "tri_sgm"),
                         ("network checked by tri-sgm (`--method net`)", j, "net"),
                         ("network without hints", n, "net"), (f"SGBM ({sgbm[5:]} pair)", j, sgbm)):
        if m not in src:
            continue
        print("| " + " | ".join([label, name, *cells(src, m)]) + " |")
        label = ""
PY
