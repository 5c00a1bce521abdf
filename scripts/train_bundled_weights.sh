#!/usr/bin/env bash
# Reproduces the bundled weights, data/weights/tristereo_real.pt, end to end as docs/training.md
# logs them, run after run as the campaign ran them (the RUNS list: recipe, seed and steps of
# each run), the first from scratch, each later one starting from the previous run's best
# weights. An interrupted run resumes from its checkpoint_last.pt when the script is started
# again. The best checkpoint by validation EPE of each run is exported in float16.
# (The earlier synthetic-only weights, tristereo_small_cpu.pt: `tristereo train --config
# configs/small_cpu.json`, then export runs/small_cpu/best.pt the same way.)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=./build/tristereo

# recipe:seed:steps of each run of the campaign (docs/training.md). Run 3 of the log is the first
# entry: 2,200 steps to its best validation (stopped and resumed twice; resuming is exact). Run 5
# (every triple of the training sets, tri-sgm proxy labels) the second: 1,800 steps to its best;
# run 6 (the same data at 9e-5, then 2.7e-5) the third: 1,100 steps to its best; run 7 (a quarter
# of the steps in pair mode, best by the mean of the trinocular and pair EPEs) the fourth: 1,200;
# run 8 (1.5e-4, the retuned tri-sgm's labels, 15 % pair steps) the fifth: 1,800 (its labels were
# made before tri-sgm's cubic interpolation; the script's are made with it); run 9 (the same with
# a moving average of the weights) the sixth: 600 (its labels were made before tri-sgm's gradient
# term; the script's are made with it); run 11 (crops of 256x512) the seventh: 450 (its labels
# were made with tri-sgm's 3x3 median; the script's with its weighted median); run 12 (a quarter
# of the steps in pair mode) the eighth: 600 (labels with the weighted median, as the script's).
RUNS=("bundled_real:11:2200" "bundled_real_proxy:12:1800" "bundled_real_finetune:13:1100"
      "bundled_real_pair:14:1200" "bundled_real_long:15:1800" "bundled_real_ema:16:600"
      "bundled_real_crop:18:450" "bundled_real_crop2:19:600")
init=()
out=""
for k in "${!RUNS[@]}"; do
  IFS=: read -r recipe seed steps <<<"${RUNS[$k]}"
  out=runs/bundled_real_$k
  args=(--config "configs/$recipe.json" --seed "$seed" --output "$out" --max-steps "$steps")
  if [ -f "$out/checkpoint_last.pt" ]; then
    args+=(--resume "$out/checkpoint_last.pt")
  else
    args+=("${init[@]}")
  fi
  $bin --threads 2 train "${args[@]}"
  $bin export --weights "$out/best.pt" --format checkpoint --fp16 --out "$out/best_fp16.pt"
  init=(--init "$out/best_fp16.pt")
done
cp "$out/best_fp16.pt" data/weights/tristereo_real.pt
