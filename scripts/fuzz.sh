#!/usr/bin/env bash
# Fuzzes the hand-written parsers with libFuzzer (clang + ASan/UBSan) for a bounded time.
#   scripts/fuzz.sh [SECONDS per target, default 60]
# Crashes are written to build-fuzz/crash-*; turn each into a unit test in tests/data/.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
if ! command -v clang++ >/dev/null || ! dpkg-query -W libclang-rt-14-dev >/dev/null 2>&1; then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get install -y -qq --no-install-recommends clang libclang-rt-14-dev
fi
mkdir -p build-fuzz
flags=(-std=c++17 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
       -Isrc $(pkg-config --cflags opencv4))
clang++ "${flags[@]}" fuzz/pfm_fuzzer.cpp src/data/pfm.cpp src/core/file_util.cpp \
  -o build-fuzz/pfm_fuzzer $(pkg-config --libs opencv4)
mkdir -p build-fuzz/corpus-pfm
cp fuzz/corpus/pfm/* build-fuzz/corpus-pfm/
(cd build-fuzz && ./pfm_fuzzer -max_total_time="$seconds" -max_len=4096 -timeout=5 corpus-pfm)
echo "fuzz: pfm parser ran ${seconds}s without a crash"
