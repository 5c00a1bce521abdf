#!/usr/bin/env bash
# Cross-validation by scene over the 17 Middlebury 2005/2006 sets: four folds (the first is the
# four validation sets), each fold's learned matching cost trained on the other 13 (or 12) sets
# by scripts/train_matching_cost.py, then tri-sgm with census and with the learned cost scored on
# the fold's sets by `tristereo eval` (the same pixels, range 128, holes filled the same way), as
# triples (L/M/R = view1/3/5) and as pairs (view1/5). Prints the mean over the 17 held-out
# scenes and over folds, and each scene's row; the models, eval JSON and logs stay in $OUT
# (default runs/cross_validation; a fold's model already there is reused, so an interrupted run
# resumes). Extra arguments go to every eval (e.g. --tri-sgm-p1 20 to search a penalty), EXTRA
# to the learned rows alone.
# Environment: OUT, STEPS (the training's, 12000), FOLDS ("a b c d"), EXTRA.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${OUT:-runs/cross_validation}
. scripts/eval_setup.sh
declare -A fold=(
  [a]="middlebury2005/Art middlebury2005/Dolls middlebury2006/Baby3 middlebury2006/Lampshade2"
  [b]="middlebury2005/Books middlebury2005/Laundry middlebury2006/Bowling2 middlebury2006/Cloth2"
  [c]="middlebury2005/Moebius middlebury2005/Reindeer middlebury2006/Cloth3 middlebury2006/Midd2"
  [d]="middlebury2006/Baby2 middlebury2006/Cloth4 middlebury2006/Monopoly middlebury2006/Rocks2 middlebury2006/Wood2"
)
read -r -a extra <<<"${EXTRA:-}"
for f in ${FOLDS:-a b c d}; do
  list="$out/fold_$f.txt"
  printf "%s\n" ${fold[$f]} >"$list"
  model="$out/cost_fold_$f.json"
  if [ ! -f "$model" ]; then
    names=()
    for s in ${fold[$f]}; do names+=("${s#*/}"); done
    echo "fold $f: training the learned cost without ${names[*]} (log: $model.log)" >&2
    STEPS=${STEPS:-12000} nice scripts/train_matching_cost.py "$model.tmp" "${names[@]}" \
      >"$model.log" 2>&1
    mv "$model.tmp" "$model"
  fi
  for mode in triple pair; do
    pair=()
    [ "$mode" = pair ] && pair=(--pair-mode)
    common=(--method tri-sgm --matcher-range 128 --dataset middlebury --root "$data"
            --list "$list" "${pair[@]}" "$@")
    echo "fold $f, ${mode}s: census and learned" >&2
    $bin eval "${common[@]}" --json "$out/census_${mode}_$f.json" >/dev/null
    $bin eval "${common[@]}" --cost learned --cost-model "$model" "${extra[@]}" \
      --json "$out/learned_${mode}_$f.json" >/dev/null
  done
done
/usr/bin/python3 scripts/fold_table.py "$out" ${FOLDS:-a b c d}
