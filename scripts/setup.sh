#!/usr/bin/env bash
# Installs every Debian package tristereo needs. Safe to run twice: apt skips what is present.
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config ccache
  libtorch-dev libgloo-dev  # LibTorch (CPU, oneDNN, c10d) and the Gloo headers c10d needs
  libopenblas0-openmp     # LibTorch's BLAS, in place of netlib's unoptimised reference BLAS
  gnuplot-nox             # training curves
  libopencv-dev           # image codecs, colour maps, StereoSGBM
  libcli11-dev nlohmann-json3-dev libspdlog-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3-torch python3-numpy   # cross-checks in tests (Debian's /usr/bin/python3)
  clang-format
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all packages present"
  exit 0
fi
echo "setup: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
