#!/usr/bin/env bash
# The Monte Carlo's step-size convergence study (the Monte Carlo issue):
# baseline samples of calibrated study models simulated at several steps
# against the smallest, the same draws at every step.
#
#   stages/mc/proofs/convergence.sh WORK [SAMPLES] [MODEL...]
#
# SAMPLES (default 2000) baseline samples per model; models default to S01
# and S02 of data/calibrated/sidestep (a man, a woman). Prints per step:
# the share of samples whose injury classification (valgus, anterior
# drawer; 125 N m, 2000 N) agrees with the reference, and the RMS
# difference of peak FD_A and M_Val over the reference's RMS, in %.
# STEPS (default "ros2:0.0000625 ros2:0.000125 ros2:0.00025 ros2:0.0005
# euler:0.0005": the reference, the Monte Carlo's 0.25 ms ROS2 and the
# calibration's 0.5 ms Euler among them) lists the steps in seconds, the
# reference first; a step written INTEGRATOR:STEP (e.g. ros2:0.001) is
# simulated by that integrator, a bare step by INTEGRATOR (default euler);
# ros2:STEP:TOLERANCE takes adaptive steps down to STEP.
# Binaries from STANCE_BIN (default target/release).
set -euo pipefail
root="$(cd "$(dirname "$0")/../../.." && pwd)"
bin="${STANCE_BIN:-$root/target/release}"
work="$1"; samples="${2:-2000}"; shift $(( $# >= 2 ? 2 : 1 ))
models=("$@"); [ "${#models[@]}" -gt 0 ] || models=(S01 S02)
read -r -a steps <<< "${STEPS:-ros2:0.0000625 ros2:0.000125 ros2:0.00025 ros2:0.0005 euler:0.0005}"
for i in "${!steps[@]}"; do
  case "${steps[$i]}" in *:*) ;; *) steps[$i]="${INTEGRATOR:-euler}:${steps[$i]}" ;; esac
done
reference="${steps[0]}"
mkdir -p "$work"
# INTEGRATOR:STEP[:TOLERANCE] as stance-mc's options.
spec_args() {
  IFS=: read -r integrator step tolerance <<< "$1"
  printf -- '--integrator %s --step-s %s' "$integrator" "$step"
  [ -z "$tolerance" ] || printf -- ' --tolerance %s' "$tolerance"
}
for m in "${models[@]}"; do
  for step in "${steps[@]}"; do
    out="$work/${m}_${step//:/_}.parquet"
    if [ ! -f "$out" ]; then
      began=$(date +%s.%N)
      "$bin/stance-mc" run --params "$root/data/calibrated/sidestep/${m}_calibrated.toml" --id "$m" --series baseline \
          --samples "$samples" --seed 1 $(spec_args "$step") --out "$out" 2>/dev/null
      awk -v a="$began" -v b="$(date +%s.%N)" -v m="$m" -v s="$step" 'BEGIN { printf "%s %s: %.1f s\n", m, s, b - a }'
    fi
    "$bin/stance" export "$out" --format csv --out "$work/${m}_${step//:/_}.csv" >/dev/null
  done
done
for step in "${steps[@]:1}"; do
  for m in "${models[@]}"; do
    paste -d, "$work/${m}_${reference//:/_}.csv" "$work/${m}_${step//:/_}.csv"
  done | awk -F, -v step="$step" -v reference="$reference" '
    NR == 1 { n = NF / 2; for (i = 1; i <= n; i++) c[$i] = i; next }
    $1 == "subject" { next }
    {
      fa = c["peak_anterior_drawer_n"]; fv = c["peak_valgus_moment_nm"]; ia = c["injury_anterior_drawer"]; iv = c["injury_valgus"]
      if ($fa == "" || $(fa + n) == "") { diverged++; next }
      rows++
      agree += ($ia == $(ia + n) && $iv == $(iv + n))
      da += ($(fa + n) - $fa)^2; ra += $fa^2
      dv += ($(fv + n) - $fv)^2; rv += $fv^2
    }
    END {
      printf "%s against %s: %d samples, classification agrees on %.2f %%, RMS difference FD_A %.2f %%, M_Val %.2f %% of the reference RMS (%d diverged at either step)\n",
        step, reference, rows, 100 * agree / rows, 100 * sqrt(da / ra), 100 * sqrt(dv / rv), diverged
    }'
done
