#!/usr/bin/env bash
# The classical front end (src/app/hand_over.h) against the full tool: it loads no LibTorch, parses
# infer's command line as the full tool does, writes the same files for the classical methods,
# hands everything else over, and names a missing full tool.
#   tests/app/front_end_check.sh BUILD/tristereo SOURCE_DIR WORK_DIR
set -euo pipefail
front=$1 src=$2 work=$3
full="$(dirname "$front")/tristereo-full"
rm -rf "$work" && mkdir -p "$work"
fail() { echo "FAIL: $*" >&2; exit 1; }

if ldd "$front" | grep -E 'libtorch|libc10' >/dev/null; then
  fail "$front loads LibTorch: $(ldd "$front" | grep -E 'libtorch|libc10' | tr '\n' ' ')"
fi

# Nor OpenCV's codecs, which load GDAL and 140 libraries (data/image_codec.h).
if ldd "$front" | grep -E 'libopencv_imgcodecs|libgdal' >/dev/null; then
  fail "$front loads OpenCV's codecs: $(ldd "$front" | grep -E 'imgcodecs|gdal' | tr '\n' ' ')"
fi

# The same options, the same help (the usage line names the program that runs).
diff <("$front" infer --help | grep -v '^Usage:') <("$full" infer --help | grep -v '^Usage:') >/dev/null ||
  fail "infer --help differs between $front and $full"

# What the front end does not run is handed over: --version and the other commands.
"$front" --version | grep -q LibTorch || fail "--version was not handed over"
"$front" train --help | grep -q -- --config || fail "train --help was not handed over"

art="$src/data/samples/middlebury2005/Art"
views=(--left "$art/view1.png" --middle "$art/view3.png" --right "$art/view5.png")
for method in sgbm tri-sgm; do
  "$front" --threads 2 infer --method "$method" "${views[@]}" --maxdisp 64 --out "$work/front_$method" >/dev/null
  "$full" --threads 2 infer --method "$method" "${views[@]}" --maxdisp 64 --out "$work/full_$method" >/dev/null
  for f in "$work/full_$method"/*; do
    cmp -s "$f" "$work/front_$method/$(basename "$f")" || fail "$method: $(basename "$f") differs"
  done
done

# A command line the front end cannot run, with the full tool gone: an error that names it.
mkdir -p "$work/alone" && cp "$front" "$work/alone/tristereo"
set +e
out=$("$work/alone/tristereo" infer --method net "${views[@]}" --out "$work/alone/out" 2>&1)
status=$?
set -e
[ "$status" -ne 0 ] || fail "a missing full tool did not fail"
grep -q "tristereo-full cannot be run" <<<"$out" || fail "a missing full tool was not named: $out"
echo "front end: no LibTorch nor OpenCV codecs, the same infer options and files, the rest handed over"
