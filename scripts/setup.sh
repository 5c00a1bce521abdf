#!/usr/bin/env bash
# Installs every Debian package tristereo needs. Safe to run twice: apt skips what is present.
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config ccache
  libtorch-dev libgloo-dev  # LibTorch (CPU, oneDNN, c10d) and the Gloo headers c10d needs
  libopenblas0-openmp     # LibTorch's BLAS, in place of netlib's unoptimised reference BLAS
  gnuplot-nox             # training curves
  libopencv-dev           # colour maps, StereoSGBM, calibration
  libpng-dev libjpeg-dev  # the image codecs (data/image_codec)
  libcli11-dev nlohmann-json3-dev libspdlog-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  pybind11-dev python3-dev     # `import tristereo`
  python3-torch python3-numpy   # cross-checks in tests (Debian's /usr/bin/python3)
  python3-onnx python3-pil      # `export --format onnx` (onnx.checker) and its test
  python3-distributed           # python3 -m tristereo_cluster: Dask clusters
  chromium                      # eval --report rendered in a browser by its test
  ros-core-dev libcv-bridge-dev pluginlib-dev rosout  # ROS 1: tristereo_node, infer --bag
  python3-rospy python3-rosbag python3-sensor-msgs python3-stereo-msgs python3-diagnostic-msgs
  clang-format
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
command -v npm >/dev/null || missing+=(nodejs npm)
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all packages present"
else
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# ONNX Runtime, which the export test runs our ONNX files with: the onnxruntime-node package
# ships its CPU library, so no build scripts are needed (--ignore-scripts).
ort=third_party/onnxruntime-node
if [ ! -d "$(dirname "$0")/../$ort/node_modules/onnxruntime-node" ]; then
  echo "setup: installing onnxruntime-node into $ort"
  mkdir -p "$(dirname "$0")/../$ort"
  npm install --prefix "$(dirname "$0")/../$ort" --ignore-scripts --no-audit --no-fund \
    --loglevel error onnxruntime-node@1.31.1
fi
