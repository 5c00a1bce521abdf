#!/usr/bin/env bash
# Reproduces the bundled weights, data/weights/tristereo_real.pt and tristereo_real_pair.pt (stereo
# pairs), end to end as docs/training.md logs them, run after run as the campaign ran them (the RUNS
# list: recipe, seed and steps of each run), the first from scratch, each later one starting from
# the previous run's best weights; the last two both start from the eighth's. An interrupted run
# resumes from its checkpoint_last.pt when the script is started again. The best checkpoint by
# validation EPE of each run is exported in float16.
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
# Then, both from run 12's best: run 14 (rounds of real steps and trinocular synthetic mixed
# scenes; best by the trinocular EPE) 300 steps for the bundled weights, and run 15 (every step a
# pair; best by the pair EPE) 600 for the bundled pair weights.
RUNS=("bundled_real:11:2200" "bundled_real_proxy:12:1800" "bundled_real_finetune:13:1100"
      "bundled_real_pair:14:1200" "bundled_real_long:15:1800" "bundled_real_ema:16:600"
      "bundled_real_crop:18:450" "bundled_real_crop2:19:600")
TRINOCULAR_RUN="bundled_real_mixed_tri:20:300"
PAIR_RUN="bundled_real_pair_only:22:600"
run() {  # index, recipe:seed:steps, then the --init arguments of a fresh start; sets $out
  local k=$1 recipe seed steps
  IFS=: read -r recipe seed steps <<<"$2"
  shift 2
  out=runs/bundled_real_$k
  local args=(--config "configs/$recipe.json" --seed "$seed" --output "$out" --max-steps "$steps")
  if [ -f "$out/checkpoint_last.pt" ]; then
    args+=(--resume "$out/checkpoint_last.pt")
  else
    args+=("$@")
  fi
  $bin --threads 2 train "${args[@]}"
  $bin export --weights "$out/best.pt" --format checkpoint --fp16 --out "$out/best_fp16.pt"
}
init=()
for k in "${!RUNS[@]}"; do
  run "$k" "${RUNS[$k]}" "${init[@]}"
  init=(--init "$out/best_fp16.pt")
done
# From the eighth's best: run 14 (real rounds with trinocular synthetic scenes) gives the bundled
# weights, run 15 (every step a pair, best by the pair EPE) the bundled pair weights.
run 8 "$TRINOCULAR_RUN" "${init[@]}"
cp "$out/best_fp16.pt" data/weights/tristereo_real.pt
run 9 "$PAIR_RUN" "${init[@]}"
cp "$out/best_fp16.pt" data/weights/tristereo_real_pair.pt
