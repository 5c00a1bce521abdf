#!/usr/bin/env bash
# Reproduces data/weights/tristereo_small_cpu.pt: trains configs/small_cpu.json from scratch
# (synthetic scenes rendered on the fly) and stores the best checkpoint by validation EPE in
# float16. About an hour on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
./build/tristereo train --config configs/small_cpu.json "$@"
./build/tristereo export --weights runs/small_cpu/best.pt --checkpoint --fp16 \
  --out data/weights/tristereo_small_cpu.pt
