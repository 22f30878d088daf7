#!/usr/bin/env bash
# Issue 6 validation study: granmix predict at I = 0.03, 0.07, 0.3 and C = 0, 2, 7 (conditions the
# reference calibration did not contain) with the shipped closure, against independent DEM runs
# (seed 11; their DEM sides are run first by validation/plans/mixing.txt, and reused here).
# Usage: validation/run_mixing_study.sh [granmix binary]
set -uo pipefail
granmix=${1:-build/apps/granmix}
for I in 0.3 0.07 0.03; do
  for C in 0 2 7; do
    dir=validation/runs/mix_I${I}_C${C}
    [[ -f $dir/dem/summary.json ]] || { echo "skip I=$I C=$C: DEM not finished"; continue; }
    "$granmix" predict -I "$I" -C "$C" --seed 11 --grains 40x40 --strain 20 --transient-strain 5 \
      --closure data/closure_reference.json --out "$dir" --quiet >"$dir.predict.log" 2>&1
    echo "I=$I C=$C exit $?"
  done
done
