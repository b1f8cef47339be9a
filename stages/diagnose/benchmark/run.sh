#!/usr/bin/env bash
# The benchmark on concealed effects (the diagnosis issue's proof): each case
# of cases.csv (beside this script) drawn from the calibrated study model S01
# with its hidden effect and without it (the same seed), its paired size and
# concealment (`stance-diagnose size`), its diagnosis with S01 as the base
# (the front door, the case's candidate library), then the score of every
# case done (`stance-diagnose score`: the confusion matrix, the rates with
# their 95 % intervals, the targets).
#
#   stages/diagnose/benchmark/run.sh WORK [BUDGET_S] [EVALUATIONS]
#
# Resumable: a case with WORK/CASE/done is not run again, so the benchmark
# runs across sessions within BUDGET_S seconds each (default 3000: no case
# is started after it). EVALUATIONS (default 2000) per fold, 4 folds, the
# candidates' budgets at their defaults. Binaries from STANCE_BIN (default
# target/release: `cargo build --release` first). Minutes per case.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../../.." && pwd)"
bin="${STANCE_BIN:-$root/target/release}"
work="$1"; budget="${2:-3000}"; evaluations="${3:-2000}"
mkdir -p "$work"
work="$(cd "$work" && pwd)"
base="$root/data/calibrated/sidestep/S01_calibrated.toml"
if grep -q -e '^physics' -e '^step_s' "$base"; then
  echo "$base has a physics or step_s line: the cases add their own" >&2; exit 1
fi
markers="$root/data/markersets/lasem.toml"
start=$SECONDS
while IFS=, read -r case set kind expected law physics measurement generator step candidates seed trials; do
  case "$case" in ''|'#'*|case) continue ;; esac
  dir="$work/$case"
  if [ -f "$dir/done" ]; then continue; fi
  if (( SECONDS - start > budget )); then
    echo "== budget of ${budget} s spent: the other cases wait for the next run"; break
  fi
  echo "== $case ($set, $kind, expected $expected): ${physics:-no physics}${measurement:+, $measurement}${generator:+ $generator}${step:+ step $step s}"
  rm -rf "$dir"; mkdir -p "$dir"
  # The generator with the hidden effect.
  cp "$base" "$dir/generator_on.toml"
  # (`;` separates a case's fields in the CSV, `,` in the TOML table.)
  [ -n "$physics" ] && echo "physics = { ${physics//;/,} }" >> "$dir/generator_on.toml"
  [ -n "$step" ] && echo "step_s = $step" >> "$dir/generator_on.toml"
  opts=()
  [ -n "$generator" ] && read -r -a opts <<< "$generator"
  # The measurement errors the synthetic recordings can carry.
  if [ -n "$measurement" ]; then
    if [[ "$measurement" =~ ^sync_offset_ms\ *=\ *(-?[0-9.]+)$ ]]; then
      opts+=(--plate-delay-ms "${BASH_REMATCH[1]}")
    else
      echo "   measurement \`$measurement\`: expected sync_offset_ms = MS"; continue
    fi
  fi
  "$bin/stance-sim" synth --scenario sidestep --generator "$dir/generator_on.toml" --trials "$trials" --seed "$seed" --no-truth \
      ${opts[@]+"${opts[@]}"} --out "$dir/on" > "$dir/synth_on.log" 2>&1 || { echo "   synth failed: $dir/synth_on.log"; continue; }
  if [ "$kind" != control ]; then
    "$bin/stance-sim" synth --scenario sidestep --generator "$base" --trials "$trials" --seed "$seed" --no-truth --out "$dir/off" \
        > "$dir/synth_off.log" 2>&1 || { echo "   synth failed: $dir/synth_off.log"; continue; }
    "$bin/stance-diagnose" size --manifest "$dir/on/cohort.csv" --versus "$dir/off/cohort.csv" --subject S01 --marker-set "$markers" \
        --scenario sidestep --out "$dir/size" > "$dir/size.log" 2>&1 || true
    grep "^stance-diagnose size\|error" "$dir/size.log" || true
  fi
  "$bin/stance-diagnose" --manifest "$dir/on/cohort.csv" --subject S01 --marker-set "$markers" --base "$base" --scenario sidestep \
      --folds 4 --evaluations "$evaluations" --candidates "${candidates//;/,}" --seed 1 --out "$dir/diagnosis" > "$dir/diagnosis.log" 2>&1 || true
  grep -e "window(s) located" -e "candidate .*: held-out" -e "error" "$dir/diagnosis.log" || true
  [ -f "$dir/diagnosis/diagnosis.json" ] && touch "$dir/done"
done < "$here/cases.csv"
"$bin/stance-diagnose" score --cases "$here/cases.csv" --work "$work" --out "$work/score.json"
