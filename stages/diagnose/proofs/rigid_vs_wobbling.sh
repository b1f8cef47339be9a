#!/usr/bin/env bash
# A concealed model difference located and named (the diagnosis issue's
# first two milestones): sidesteps drawn from a calibrated study model (S01)
# with and without wobbling masses; the rigid draws diagnosed with the
# study's base (which has them), the wobbling draws with the same base made
# rigid (the effect hidden from the base) and, as the control, with the
# study's base itself. The located windows and each candidate's verdict are
# printed.
#
#   stages/diagnose/proofs/rigid_vs_wobbling.sh WORK [TRIALS] [EVALUATIONS]
#
# TRIALS (default 12) trials, seed 2; stance-diagnose's front door (the C3D
# files, their manifest and the marker set: the measured chain into
# DIAGNOSIS/chain) with 4 folds and EVALUATIONS (default 2000) per fold, the
# candidates at their defaults. Binaries from STANCE_BIN (default
# target/release: build with `cargo build --release` first). Minutes.
set -euo pipefail
root="$(cd "$(dirname "$0")/../../.." && pwd)"
bin="${STANCE_BIN:-$root/target/release}"
work="$1"; trials="${2:-12}"; evaluations="${3:-2000}"
mkdir -p "$work"
work="$(cd "$work" && pwd)"
generator="$root/data/calibrated/sidestep/S01_calibrated.toml"
rigid_base="$work/S01_rigid.toml"
sed -e 's/^subject = { \(.*\) }$/subject = { \1, wobbling_masses = false }/' "$generator" > "$rigid_base"
# diagnose DIR OUT BASE [OPTION...]: stance-diagnose on DIR's recordings.
diagnose() {
  local dir="$1" out="$2" base="$3"; shift 3
  "$bin/stance-diagnose" --manifest "$dir/data/cohort.csv" --subject S01 --marker-set "$root/data/markersets/lasem.toml" \
      --base "$base" --scenario sidestep --folds 4 --evaluations "$evaluations" --seed 1 --out "$out" "$@" 2>&1 \
      | grep -v -e " % of " -e "^\[[0-9]*/[0-9]*\]" -e "up to date"
}
for case in rigid wobbling; do
  dir="$work/$case"
  mkdir -p "$dir"
  flag=()
  [ "$case" = rigid ] && flag=(--no-wobbling-masses)
  "$bin/stance-sim" synth --scenario sidestep --generator "$generator" --trials "$trials" --seed 2 --no-truth "${flag[@]}" --out "$dir/data" >/dev/null 2>&1
  echo "== recordings $case, base with wobbling masses"
  diagnose "$dir" "$dir/diagnosis" "$generator"
done
echo "== recordings with wobbling masses, base without (rigid)"
diagnose "$work/wobbling" "$work/wobbling/diagnosis-rigid-base" "$rigid_base"
# The same rigid case with cluster-mass inference (the same folds, seeds
# and calibrations, so the same residuals).
echo "== recordings rigid, base with wobbling masses, cluster-mass inference"
diagnose "$work/rigid" "$work/rigid/diagnosis-mass" "$generator" --inference mass --candidates none
