#!/usr/bin/env bash
# The validation sets seen by rigs of other baseline ratios: each 2005/2006 set's view1 with two
# views to its right (`eval --middlebury-views`, the ratio from their spacing), the network as
# users run it (WEIGHTS, default the bundled weights), without hints (NOHINTS=1), tri-sgm and
# SGBM's pairs at the network's range (RANGE, 128), holes filled alike. VIEWS: the triples
# (default every ratio the seven views give, and 1,3,5, the rig the weights were trained for);
# PAIRS: the stereo pairs (view1 and view R, `--pair-mode`; default R = 3 4 5 6, baselines of
# two to five view spacings).
# Prints a Markdown table (EPE, D1, bad-2, share of errors over 20 px); JSON stays in $OUT
# (default /tmp/other_rigs). Needs ../shared/data.
set -euo pipefail
cd "$(dirname "$0")/../.."
out=${OUT:-/tmp/other_rigs}
. scripts/eval_setup.sh
views=${VIEWS:-1,3,5 1,3,4 1,4,6 1,3,6 1,2,4 1,2,5 1,2,6}
for v in $views; do
  name=views_${v//,/}
  [ -f "$out/$name.json" ] || $bin eval "${weights[@]}" --dataset middlebury --root "$data" \
    --list "$out/validation_sets.txt" --middlebury-views "$v" --method net sgbm tri-sgm \
    --matcher-range "${RANGE:-128}" --json "$out/$name.json" >"$out/$name.txt"
  if [ -n "${NOHINTS:-}" ] && [ ! -f "$out/${name}_nohints.json" ]; then
    $bin eval "${weights[@]}" --dataset middlebury --root "$data" --list "$out/validation_sets.txt" \
      --middlebury-views "$v" --method net --hints none --json "$out/${name}_nohints.json" \
      >"$out/${name}_nohints.txt"
  fi
done
pairs=${PAIRS:-3 4 5 6}
for p in $pairs; do
  [ -f "$out/pair_1$p.json" ] || $bin eval "${weights[@]}" --dataset middlebury --root "$data" \
    --list "$out/validation_sets.txt" --middlebury-views "1,2,$p" --pair-mode --method net sgbm \
    tri-sgm --matcher-range "${RANGE:-128}" --json "$out/pair_1$p.json" >"$out/pair_1$p.txt"
done

/usr/bin/python3 - "$out" $views -- $pairs <<'PY'
import json, os, sys
out, args = sys.argv[1], sys.argv[2:]
views, pairs = args[:args.index("--")], args[args.index("--") + 1:]
print("| views (L,M,R or L,R) | ratio | method | EPE px | D1 % | bad-2 % | > 20 px % |")
print("|---|---:|---|---:|---:|---:|---:|")
rows = [("views_" + v.replace(",", ""), v, v.split(",")) for v in views]
rows += [(f"pair_1{p}", f"1,{p} (pair)", None) for p in pairs]
for name, label, lmr in rows:
    j = json.load(open(f"{out}/{name}.json"))
    path = f"{out}/{name}_nohints.json"
    n = json.load(open(path)) if os.path.exists(path) else {}
    sgbm = j.get("sgbm_best", "sgbm_wide")
    ratio = "1"
    if lmr:
        l, m, r = map(int, lmr)
        ratio = f"{(r - l) / (m - l):g}"
    for method, src, key in (("**tristereo** (default)", j, "net"), ("network without hints", n, "net"),
                             ("tri-sgm", j, "tri_sgm"), (f"SGBM ({sgbm[5:]} pair)", j, sgbm)):
        if key not in src:
            continue
        s = src[key]["mean/img"]
        print(f"| {label} | {ratio} | {method} | {s['epe']:.3f} | {s['d1']:.2f} | {s['bad2']:.2f} | "
              f"{s['gross']:.2f} |")
        label, ratio = "", ""
PY
