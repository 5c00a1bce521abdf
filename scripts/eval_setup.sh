# Sourced by the evaluation scripts (accuracy_table.sh, other_rigs.sh) once `out` is set: the
# tool, the shared data, WEIGHTS and PAIR_WEIGHTS as eval arguments, and the four validation
# sets' list in $out.
bin=./build/tristereo
data=${TRISTEREO_SHARED_DATA:-../shared/data}
weights=()
[ -n "${WEIGHTS:-}" ] && weights=(--weights "$WEIGHTS")
# Stereo pairs' weights (--pair-weights; by default the bundled pair weights without WEIGHTS).
[ -n "${PAIR_WEIGHTS:-}" ] && weights+=(--pair-weights "$PAIR_WEIGHTS")
mkdir -p "$out"
printf "middlebury2005/Art\nmiddlebury2005/Dolls\nmiddlebury2006/Baby3\nmiddlebury2006/Lampshade2\n" \
  >"$out/validation_sets.txt"
