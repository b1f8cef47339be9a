#!/usr/bin/env bash
# The floor for a no-op rerun: GNU make over the same 1261-task graph as the
# noop_rerun benchmark (mtime comparisons only: no content hashing, no
# parameter or executable tracking). Usage: bash tests/benches/noop_make.sh
# PROJECT_DIR (the folder the benchmark prints; it holds data/ and out/).
set -euo pipefail
dir="${1:?project folder from the noop_rerun benchmark}"
cd "$dir"
mk="$(mktemp)"
{
  echo "all: out/describe_cohort.parquet"
  subjects=$(grep -v '^#' data/cohort.csv | tail -n +2 | cut -d, -f1 | sort -u)
  all=""
  for s in $subjects; do
    deps=""
    for t in $(grep "^$s," data/cohort.csv | cut -d, -f2); do
      imp="out/import/${s}_${t}"
      echo "$imp/trial.parquet $imp/markers.parquet $imp/analogs.parquet $imp/forces.parquet $imp/events.parquet &: data/trials/${s}_${t}.c3d"
      printf '\t@echo would import $@\n'
      echo "out/emg/${s}_${t}_emg.parquet: $imp/analogs.parquet"
      printf '\t@echo would run emg $@\n'
      deps="$deps out/emg/${s}_${t}_emg.parquet"
      for kind in forces markers; do
        echo "out/filtered/${s}_${t}_${kind}.parquet: $imp/${kind}.parquet"
        printf '\t@echo would filter $@\n'
        deps="$deps out/filtered/${s}_${t}_${kind}.parquet"
      done
    done
    echo "out/describe/$s.parquet:$deps"
    printf '\t@echo would describe $@\n'
    all="$all$deps"
  done
  echo "out/describe_cohort.parquet:$all"
  printf '\t@echo would describe $@\n'
} > "$mk"
for i in 1 2 3 4 5; do
  /usr/bin/time -f "make no-op: %e s" make -r -R -s -f "$mk" all
done
rm -f "$mk"
