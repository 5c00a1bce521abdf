#!/usr/bin/env bash
# Configures (Release, in build/) and builds tristereo: `./scripts/build.sh` builds everything,
# the tests included; `./scripts/build.sh tristereo` only the tool. TRISTEREO_JOBS sets the
# parallel jobs (2), TRISTEREO_CMAKE_ARGS extra configure options.
set -euo pipefail
cd "$(dirname "$0")/.."
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
if [ ! -f build/CMakeCache.txt ]; then
  # shellcheck disable=SC2086
  cmake -S . -B build "${generator[@]}" -DCMAKE_BUILD_TYPE=Release ${TRISTEREO_CMAKE_ARGS:-}
fi
targets=()
for t in "$@"; do targets+=(--target "$t"); done
cmake --build build -j "${TRISTEREO_JOBS:-2}" "${targets[@]}"
