#!/usr/bin/env bash
# Rebuilds every file of data/weights/ from the recipes and scripts that made it, in the order
# configs/bundled_weights.tsv lists them (its header says what each column means):
#
#   scripts/train_bundled_weights.sh [--smoke] [--install] OUT
#
# OUT/runs/NAME holds each run, OUT/weights/ the files it ships. A run that is done is skipped and
# an interrupted network run resumes from its checkpoint_last.pt, so the script can be stopped and
# started again. At the end each rebuilt file is compared with the shipped one (networks trained
# on another machine, or resumed in another precision, differ in their last bits; the scripts'
# models are byte for byte the same on the same candidates); --install then copies them over
# data/weights/, never without it.
#
# About 13 hours on 2 cores of an AMD EPYC with AVX-512 BF16: the in-line network's trunk
# (run03-run15) 7.1 h, run18 1.5 h (fp32), run19 and run21 0.6 h, run29 1.1 h, run00 1 h, the
# learned cost 10 min, the veto's candidates 15 min and each veto under a minute.
# --smoke runs every row for a few steps (network runs 2, scripts 100; candidates of one training
# and one validation set) into OUT: a check that every recipe, script and hand-over works, in
# about 10 minutes; its files are not weights to use (--install is refused with it).
set -euo pipefail
cd "$(dirname "$0")/.."
usage() { echo "usage: $0 [--smoke] [--install] OUT" >&2; exit 2; }
smoke=0 install=0 out=
for a in "$@"; do
  case $a in
    --smoke) smoke=1 ;;
    --install) install=1 ;;
    -h|--help) sed -n '2,20p' "$0"; exit 0 ;;
    -*) echo "$0: unknown option $a" >&2; usage ;;
    *) [ -z "$out" ] || usage; out=$a ;;
  esac
done
[ -n "$out" ] || usage
if [ "$smoke" = 1 ] && [ "$install" = 1 ]; then
  echo "$0: --install with --smoke would ship weights of two steps" >&2; exit 2
fi
mkdir -p "$out/runs" "$out/weights"
out=$(cd "$out" && pwd)
case $out/ in "$(pwd)/data/weights/"*) echo "$0: OUT is inside data/weights/" >&2; exit 2 ;; esac
bin=${TRISTEREO:-./build/tristereo}
py=/usr/bin/python3
manifest=configs/bundled_weights.tsv
validation="Art Dolls Baby3 Lampshade2"  # the fixed validation sets (docs/training.md)

declare -A weights  # name -> the exported weights of a network row
weights_of() {      # a row's weights, or an error naming it
  [ -n "${weights[$1]:-}" ] || { echo "$manifest: '$1' is not an earlier network row" >&2; exit 1; }
  echo "${weights[$1]}"
}
file_for() { [ "$2" = - ] && echo "$out/weights/$1.pt" || echo "$out/weights/$2"; }

network() {  # name source seed steps precision from take ships
  local name=$1 dir=$out/runs/$1 file
  file=$(file_for "$1" "$8")
  weights[$name]=$file
  [ -f "$dir/done" ] && return
  local args=(--config "configs/$2.json" --output "$dir" --no-progress)
  [ "$3" = - ] || args+=(--seed "$3")
  [ "$5" = - ] || args+=(--precision "$5")
  args+=(--max-steps "$([ "$smoke" = 1 ] && echo 2 || echo "$4")")
  if [ -f "$dir/checkpoint_last.pt" ]; then
    args+=(--resume "$dir/checkpoint_last.pt")
  elif [ "$6" != - ]; then
    args+=(--init "$(weights_of "$6")")
  fi
  echo "== $name: tristereo train ${args[*]}"
  $bin --threads 2 train "${args[@]}"
  local from=$dir/best.pt trained=()
  # A smoke run stops before its first validation: its last checkpoint stands for best.pt.
  if [ "$7" = trained ] || [ "$smoke" = 1 ]; then from=$dir/checkpoint_last.pt; fi
  [ "$7" = trained ] && trained=(--trained)
  $bin export --weights "$from" "${trained[@]}" --format checkpoint --fp16 --out "$file"
  touch "$dir/done"
}

script_env() {  # the env column as VAR=value words
  [ "$1" = - ] && return
  local IFS=';'
  for kv in $1; do echo "${kv//,/ }"; done
}

run_script() {  # name kind source seed steps precision from env ships
  local name=$1 kind=$2 dir=$out/runs/$1 file
  file=$(file_for "$1" "$9")
  [ -f "$dir/done" ] && return
  mkdir -p "$dir"
  local env=() args=()
  mapfile -t env < <(script_env "$8")
  env+=(TRISTEREO="$bin")
  [ "$4" = - ] || env+=(SEED="$4")
  [ "$6" = - ] || env+=(PRECISION="$6")
  if [ "$smoke" = 1 ]; then
    env+=(STEPS=100 SETS="middlebury2005/Books middlebury2005/Art")
  elif [ "$5" != - ]; then
    env+=(STEPS="$5")
  fi
  case $kind in
    cost) args=("$file" $validation) ;;
    candidates)
      env+=(WEIGHTS="$(weights_of "${7%,*}")" PAIR_WEIGHTS="$(weights_of "${7#*,}")")
      args=("$dir/cand") ;;
    veto)
      [ -f "$out/runs/$7/done" ] || { echo "$manifest: $name needs the candidates row $7" >&2; exit 1; }
      args=("$out/runs/$7/cand" "$file") ;;
  esac
  echo "== $name: ${env[*]} scripts/$3.py ${args[*]}"
  env "${env[@]}" $py "scripts/$3.py" "${args[@]}" | tee "$dir/log.txt"
  touch "$dir/done"
}

while read -r name kind source seed steps precision from take ships env; do
  case $name in ''|'#'*) continue ;; esac
  case $kind in
    network) network "$name" "$source" "$seed" "$steps" "$precision" "$from" "$take" "$ships" ;;
    cost|candidates|veto)
      run_script "$name" "$kind" "$source" "$seed" "$steps" "$precision" "$from" "$env" "$ships" ;;
    *) echo "$manifest: $name: unknown kind '$kind'" >&2; exit 1 ;;
  esac
done < "$manifest"

echo "== rebuilt files against data/weights/"
for f in data/weights/*; do
  b=$(basename "$f")
  if [ ! -f "$out/weights/$b" ]; then echo "$b: not rebuilt" >&2; exit 1; fi
  cmp -s "$f" "$out/weights/$b" && echo "$b: identical" || echo "$b: differs"
done
if [ "$install" = 1 ]; then
  for f in data/weights/*; do cp "$out/weights/$(basename "$f")" "$f"; done
  echo "installed into data/weights/"
fi
