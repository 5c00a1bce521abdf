#!/usr/bin/env bash
# `eval --report` in a real browser: headless Chromium loads the page, which counts the images
# that decoded; every one must (none broken), their number that of the page's <img> tags, the
# summary's numbers as rendered those of `eval --json` for every method, and a screenshot must
# show more than a blank page. Exit 77 (skipped) where Chromium is absent.
#   report_in_browser.sh TRISTEREO SOURCE_DIR WORK_DIR
set -euo pipefail
tool=$1 source=$2 work=$3
browser=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$browser" ]; then
  echo "skipped: no chromium (scripts/setup.sh installs it)"
  exit 77
fi
rm -rf "$work" && mkdir -p "$work"
"$tool" --threads 2 eval --dataset middlebury --root "$source/data/samples/middlebury2001" \
  --method tri-sgm sgbm --maxdisp 64 --report "$work/report.html" --json "$work/eval.json" \
  >"$work/eval.log" 2>&1
flags=(--headless=new --no-sandbox --disable-gpu --no-first-run --user-data-dir="$work/profile")
"$browser" "${flags[@]}" --dump-dom "file://$work/report.html" >"$work/dom.html" 2>"$work/chromium.log"
"$browser" "${flags[@]}" --window-size=1280,1600 --screenshot="$work/report.png" \
  "file://$work/report.html" >>"$work/chromium.log" 2>&1
tags=$(grep -o '<img ' "$work/report.html" | wc -l)
loaded=$(grep -o 'data-loaded-images="[0-9]*"' "$work/dom.html" | grep -o '[0-9]*' || echo none)
broken=$(grep -o 'data-broken-images="[0-9]*"' "$work/dom.html" | grep -o '[0-9]*' || echo none)
echo "images: $tags in the page, $loaded decoded, $broken broken"
# Tsukuba's Left view and two maps for each of five methods (tri-sgm and its two pairs, SGBM's two).
[ "$tags" -eq 11 ] || { echo "FAIL: expected 11 images"; exit 1; }
[ "$loaded" = "$tags" ] && [ "$broken" = 0 ] || { echo "FAIL: images did not all decode"; exit 1; }
grep -q '<tr class="method"><td>tri_sgm</td>' "$work/dom.html" || { echo "FAIL: no tri_sgm row"; exit 1; }
# The summary as the browser rendered it against eval's JSON (mean over images), rounded as shown.
/usr/bin/python3 - "$work/dom.html" "$work/eval.json" <<'PY'
import json, re, sys
dom, scores = open(sys.argv[1]).read(), json.load(open(sys.argv[2]))
rows = dict(re.findall(r'<tr class="method"><td>([^<]+)</td>((?:<td>[^<]*</td>)+)</tr>', dom))
methods = [k for k, v in scores.items() if isinstance(v, dict) and 'mean/img' in v]
bad = []
for name in methods:
    m = scores[name]['mean/img']
    want = [f"{m['epe']:.3f}", f"{m['d1']:.2f}", f"{m['bad2']:.2f}", f"{m['px1']:.2f}",
            str(m['pixels'])]
    got = re.findall(r'<td>([^<]*)</td>', rows.get(name, ''))
    if got != want:
        bad.append(f'{name}: page {got}, eval --json {want}')
print(f'summary rows equal eval --json for {len(methods) - len(bad)} of {len(methods)} methods')
sys.exit('FAIL: ' + '; '.join(bad) if bad or not methods else 0)
PY
# The screenshot: a PNG with more than a blank page's colours.
/usr/bin/python3 - "$work/report.png" <<'PY'
import sys
from PIL import Image
im = Image.open(sys.argv[1]).convert('RGB')
colours = len(set(im.resize((320, 400)).getdata()))
print(f'screenshot {im.size[0]}x{im.size[1]}, {colours} colours')
sys.exit(0 if colours > 1000 else 'FAIL: the screenshot is nearly blank')
PY
