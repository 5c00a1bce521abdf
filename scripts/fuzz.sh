#!/usr/bin/env bash
# Fuzzes the hand-written parsers with libFuzzer (clang + ASan/UBSan) for a bounded time.
#   scripts/fuzz.sh [SECONDS per target, default 60] [TARGET...]   (default: every target)
# Targets: the PFM reader, the image decoders, list files, rig descriptions, calibrations, the
# request line of infer --stdin, veto models, the learned cost's network files, the torch.save pickle interpreter, the
# training-recipe parser. Crashes are written to
# build-fuzz/crash-*; turn each into a unit test beside the parser's own tests.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
wanted=" $* "  # the targets to run; all where none is named
if ! command -v clang++ >/dev/null || ! dpkg-query -W libclang-rt-14-dev >/dev/null 2>&1; then
  SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get install -y -qq --no-install-recommends clang libclang-rt-14-dev
fi
mkdir -p build-fuzz
flags=(-std=c++17 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
       -Isrc $(pkg-config --cflags opencv4))
extra_libs=()  # what a target links besides OpenCV and fmt
max_len=4096
# target, the sources it needs, the corpus folder under fuzz/corpus/
run_target() {
  local name=$1 corpus=$2
  shift 2
  [ "$wanted" = "  " ] || [[ "$wanted" == *" $name "* ]] || return 0
  clang++ "${flags[@]}" "fuzz/${name}_fuzzer.cpp" "$@" -o "build-fuzz/${name}_fuzzer" \
    $(pkg-config --libs opencv4) -lfmt "${extra_libs[@]}"
  rm -rf "build-fuzz/corpus-${corpus}"
  mkdir -p "build-fuzz/corpus-${corpus}"
  cp "fuzz/corpus/${corpus}/"* "build-fuzz/corpus-${corpus}/"
  # A small stack (1 MiB), so that unbounded recursion on deep nesting is found as a crash.
  (cd build-fuzz && ulimit -s 1024 && "./${name}_fuzzer" -max_total_time="$seconds" \
    -max_len="$max_len" -timeout=5 "corpus-${corpus}")
  echo "fuzz: ${name} parser ran ${seconds}s without a crash"
}
files=(src/core/file_util.cpp src/core/output_target.cpp)
run_target pfm pfm src/data/pfm.cpp "${files[@]}"
run_target list_file list src/data/list_file.cpp "${files[@]}"
run_target rig rig src/core/rig.cpp src/core/json_text.cpp src/core/image_limits.cpp "${files[@]}"
run_target frame_request request src/data/frame_requests.cpp src/core/json_text.cpp
# The calibration reader: our own YAML and JSON reading, then the checks of what makes sense.
run_target calibration calibration src/calib/calibration_file.cpp src/calib/calibration.cpp \
  src/core/rig.cpp src/core/json_text.cpp \
  src/core/image_limits.cpp \
  "${files[@]}"
# The veto model: its parser and perceptron, with the bundled data's lookup and the threads.
run_target veto_model veto_model src/infer/veto_model.cpp src/infer/json_matrix.cpp \
  src/infer/bundled_data.cpp src/core/json_text.cpp "${files[@]}" src/core/threads.cpp \
  -DTRISTEREO_SOURCE_DIR=\"$PWD\" -ldl
# The learned cost's network file, read by the same JSON model reader, instrumented; tri-sgm's
# names from the built classical layers (not instrumented).
[ -f build/src/libtristereo_classical.a ] || ./scripts/build.sh tristereo
extra_libs=(build/src/libtristereo_classical.a build/src/libtristereo_core.a -ldl)
run_target cost_network cost_network src/infer/cost_network_file.cpp src/infer/json_matrix.cpp \
  src/infer/bundled_data.cpp -DTRISTEREO_SOURCE_DIR=\"$PWD\"
extra_libs=(-lpng -ljpeg)
run_target image_codec image src/data/image_codec.cpp
extra_libs=()
# LibTorch itself is not instrumented: coverage and checks are those of our interpreter.
flags+=(-isystem /usr/include/torch/csrc/api/include)
extra_libs=(-ltorch -ltorch_cpu -lc10)
max_len=16384
run_target torch_file torch_pickle src/io/torch_file.cpp "${files[@]}"
# The recipe parser, instrumented, over the built layers it reads into (not instrumented).
[ -f build/src/libtristereo_data.a ] || ./scripts/build.sh tristereo
layers=(train infer methods io data classical loss metrics model core)
extra_libs=("${layers[@]/#/build/src/libtristereo_}")
extra_libs=("${extra_libs[@]/%/.a}" -ltorch -ltorch_cpu -lc10 $(pkg-config --libs opencv4) -lfmt
            -lpng -ljpeg -lz)
max_len=8192
run_target recipe recipe src/train/train_config.cpp
