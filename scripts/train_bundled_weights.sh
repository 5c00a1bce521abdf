#!/usr/bin/env bash
# Reproduces the bundled weights end to end, as docs/training.md logs them:
#   1. data/weights/tristereo_small_cpu.pt: configs/small_cpu.json from scratch on synthetic street
#      scenes (about an hour on 2 cores);
#   2. data/weights/tristereo_real.pt: configs/bundled_real.json, run after run as the campaign
#      ran them (the RUNS list: seed and steps of each run), each run starting from the previous
#      run's best weights (the first from tristereo_small_cpu.pt, the recipe's "init").
# An interrupted run resumes from its checkpoint_last.pt when the script is started again. The best
# checkpoint by validation EPE of each run is exported in float16.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=./build/tristereo

if [ ! -f runs/small_cpu/final.pt ]; then
  resume=()
  [ -f runs/small_cpu/checkpoint_last.pt ] && resume=(--resume runs/small_cpu/checkpoint_last.pt)
  $bin train --config configs/small_cpu.json "${resume[@]}"
fi
$bin export --weights runs/small_cpu/best.pt --checkpoint --fp16 \
  --out data/weights/tristereo_small_cpu.pt

# seed:steps of each run of the campaign (docs/training.md).
RUNS=("11:3000")
init=()
for k in "${!RUNS[@]}"; do
  seed=${RUNS[$k]%%:*} steps=${RUNS[$k]##*:} out=runs/bundled_real_$k
  args=(--config configs/bundled_real.json --seed "$seed" --output "$out" --max-steps "$steps")
  if [ -f "$out/checkpoint_last.pt" ]; then
    args+=(--resume "$out/checkpoint_last.pt")
  else
    args+=("${init[@]}")
  fi
  $bin train "${args[@]}"
  $bin export --weights "$out/best.pt" --checkpoint --fp16 --out "$out/best_fp16.pt"
  init=(--init "$out/best_fp16.pt")
done
cp "$out/best_fp16.pt" data/weights/tristereo_real.pt
