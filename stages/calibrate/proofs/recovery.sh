#!/usr/bin/env bash
# Recovery from a known muscle-driven generator (McLean et al. 2008's
# acceptance criteria, the calibration issue's proof).
#
#   stages/calibrate/proofs/recovery.sh SCENARIO WORK GENERATOR.toml...
#
# For each generator (a calibrated, muscle-driven parameter file; one
# subject each): draw 10 trials from it by McLean et al.'s perturbations
# (`stance-sim synth --generator`, its variability as the file has it),
# run the measured chain and a fresh calibration on them with another seed
# from the default start (every group at 0.2), and compare:
#   fit: the model's nine rotations within 1 SD_j, the GRF within 2 SD_j;
#   prediction of each trial over 0-100 ms within 2 SD_j;
#   the calibrated peak valgus moment and anterior shear (0-200 ms) within
#   15 % (or 10 N m / 100 N, whichever is larger) of the generator's own.
# Prints one line per subject and criterion and exits 1 if any misses.
# EVALUATIONS (default 20000) sets each calibration's budget; the binaries
# come from STANCE_BIN (default target/release: build with
# `cargo build --release` first).
set -euo pipefail
root="$(cd "$(dirname "$0")/../../.." && pwd)"
bin="${STANCE_BIN:-$root/target/release}"
scenario="$1"; work="$2"; shift 2
[ "$#" -ge 1 ] || { echo "usage: $0 SCENARIO WORK GENERATOR.toml..." >&2; exit 2; }
mkdir -p "$work"
work="$(cd "$work" && pwd)"
gens=()
for g in "$@"; do gens+=("$(cd "$(dirname "$g")" && pwd)/$(basename "$g")"); done

"$bin/stance-sim" synth --scenario "$scenario" --generator "${gens[@]}" --trials 10 --seed 2 --no-truth --out "$work/data"
# The study pipeline on the drawn trials: its paths, scenario, budget and a
# seed other than the generators'.
sed -e "s#\.\./studies/sidestep/out#out#; s#\.\./studies/sidestep/#data/#; s#\.\./data/markersets/#$root/data/markersets/#" \
    -e "s#scenario = \"sidestep\"#scenario = \"$scenario\"#" \
    -e "s#evaluations = 20000, chains = 2, seed = 1#evaluations = ${EVALUATIONS:-20000}, chains = 2, seed = 11#" \
    "$root/pipelines/sidestep-study.toml" > "$work/pipeline.toml"
"$bin/stance" --pipeline "$work/pipeline.toml" run

fail=0
csv() { "$bin/stance" export "$1" --format csv --out "$2" >/dev/null; }
# Column index of a name in a CSV header.
col() { head -1 "$1" | tr ',' '\n' | grep -nx "$2" | cut -d: -f1; }
value() { # a column of a one-row table's CSV
  local c; c="$(col "$1" "$2")"; awk -F, -v c="$c" 'NR == 2 { printf "%.3f", $c }' "$1"
}
i=0
for g in "${gens[@]}"; do
  i=$((i + 1)); s="$(printf 'S%02d' "$i")"
  out="$work/out/calibrate"
  csv "$out/${s}_fit.parquet" "$work/${s}_fit.csv"
  # Criteria on the fit table: kind, variable, rms_sd.
  k="$(col "$work/${s}_fit.csv" kind)"; v="$(col "$work/${s}_fit.csv" variable)"; r="$(col "$work/${s}_fit.csv" rms_sd)"
  if ! awk -F, -v k="$k" -v v="$v" -v r="$r" -v s="$s" '
      NR > 1 {
        limit = ($k == "fit") ? (($v ~ /^grf_/) ? 2 : 1) : 2
        if ($k == "fit") printf "%s fit %s %.2f SD (limit %d)%s\n", s, $v, $r, limit, ($r <= limit) ? "" : "  MISS"
        if ($r > limit) { miss = 1; if ($k == "prediction") pm[$v]++ }
      }
      END { for (x in pm) printf "%s prediction %s: %d trial(s) over 2 SD  MISS\n", s, x, pm[x]; exit miss }' "$work/${s}_fit.csv"; then
    fail=1
  fi
  "$bin/stance-sim" run --scenario "$scenario" --params "$g" --id "$s" --out "$work/${s}_generator_stance.parquet" \
    --out-peaks "$work/${s}_generator_peaks.parquet"
  csv "$work/${s}_generator_peaks.parquet" "$work/${s}_generator_peaks.csv"
  csv "$out/${s}_peaks.parquet" "$work/${s}_calibrated_peaks.csv"
  for m in "peak_valgus_moment_nm 10" "peak_anterior_drawer_n 100"; do
    set -- $m
    want="$(value "$work/${s}_generator_peaks.csv" "$1")"; got="$(value "$work/${s}_calibrated_peaks.csv" "$1")"
    if ! awk -v a="$got" -v b="$want" -v floor="$2" -v s="$s" -v n="$1" 'BEGIN {
        d = a - b; if (d < 0) d = -d; lim = 0.15 * (b < 0 ? -b : b); if (lim < floor) lim = floor
        printf "%s peak %s: calibrated %.1f, generator %.1f (|diff| %.1f, limit %.1f)%s\n", s, n, a, b, d, lim, (d <= lim) ? "" : "  MISS"
        exit d > lim }'; then
      fail=1
    fi
  done
done
exit "$fail"
