#!/usr/bin/env bash
# McLean et al. 2008's Monte Carlo on the 20 committed calibrated study
# models (data/calibrated/sidestep: 10 men, 10 women), and the series
# compared with the models as blocks.
#
#   stages/mc/proofs/study.sh WORK [SAMPLES]
#
# SAMPLES (default 5000, the study's) per series and model, seed 1. Prints
# per sex and series the mean (SD over models) of each model's mean FD_A
# and M_Val and of its valgus injury percentage, the Friedman tests (mean
# valgus moment; valgus injuries where any model has one) and the
# simulations per second. Binaries from STANCE_BIN (default target/release).
set -euo pipefail
root="$(cd "$(dirname "$0")/../../.." && pwd)"
bin="${STANCE_BIN:-$root/target/release}"
work="$1"; samples="${2:-5000}"
mkdir -p "$work"
began=$(date +%s)
for f in "$root"/data/calibrated/sidestep/S*_calibrated.toml; do
  s="$(basename "$f" _calibrated.toml)"
  [ -f "$work/${s}_summary.parquet" ] || "$bin/stance-mc" run --params "$f" --id "$s" --samples "$samples" --seed 1 \
      --out "$work/${s}_simulations.parquet" --out-summary "$work/${s}_summary.parquet" 2>&1 | grep "simulations in"
done
echo "wall: $(( $(date +%s) - began )) s for 20 models x 7 series x $samples"
rm -f "$work/all.csv"
for f in "$root"/data/calibrated/sidestep/S*_calibrated.toml; do
  s="$(basename "$f" _calibrated.toml)"
  sex="$(grep -o 'sex = "[MF]"' "$f" | tr -dc 'MF')"
  "$bin/stance" export "$work/${s}_summary.parquet" --format csv --out "$work/${s}_summary.csv" >/dev/null
  awk -F, -v sex="$sex" 'NR == 1 { for (i = 1; i <= NF; i++) c[$i] = i; next }
    { print sex "," $c["series"] "," $c["anterior_drawer_mean_n"] "," $c["valgus_mean_nm"] "," $c["injury_valgus_percent"] "," $c["injury_anterior_drawer_percent"] }' \
    "$work/${s}_summary.csv" >> "$work/all.csv"
done
echo "sex series: FD_A mean (SD over models) N | M_Val mean (SD) N m | valgus injuries mean (SD) % | anterior-drawer injuries %"
awk -F, '{ k = $1 " " $2; n[k]++; for (j = 3; j <= 6; j++) { s[k, j] += $j; q[k, j] += $j * $j } }
  END { for (k in n) { printf "%s:", k; for (j = 3; j <= 6; j++) { m = s[k, j] / n[k]; v = (n[k] > 1) ? (q[k, j] - n[k] * m * m) / (n[k] - 1) : 0; if (v < 0) v = 0; printf " %.1f (%.1f)", m, sqrt(v) } printf "\n" } }' \
  "$work/all.csv" | sort
"$bin/stance-stats" friedman "$work"/S*_summary.parquet --block subject --condition series --value valgus_mean_nm \
    --out "$work/friedman_valgus.parquet" --out-pairwise "$work/pairwise_valgus.parquet"
"$bin/stance" export "$work/friedman_valgus.parquet" --format csv --out "$work/friedman_valgus.csv" >/dev/null
echo "Friedman on each model's mean M_Val:"; cat "$work/friedman_valgus.csv"
"$bin/stance" export "$work/pairwise_valgus.parquet" --format csv --out "$work/pairwise_valgus.csv" >/dev/null
echo "pairwise (Wilcoxon, Holm) against baseline:"; grep baseline "$work/pairwise_valgus.csv" || true
if "$bin/stance-stats" friedman "$work"/S*_summary.parquet --block subject --condition series --value injuries_valgus \
    --out "$work/friedman_injuries.parquet" 2>"$work/friedman_injuries.err"; then
  "$bin/stance" export "$work/friedman_injuries.parquet" --format csv --out "$work/friedman_injuries.csv" >/dev/null
  echo "Friedman on valgus injuries:"; cat "$work/friedman_injuries.csv"
else
  echo "Friedman on valgus injuries: $(cat "$work/friedman_injuries.err")"
fi
