#!/usr/bin/env bash
# Issue 11 part 2: the paper-scale reference calibration. The paper's cell (100x100 grains) and range
# (I = 0.01..0.5, C = 0, 2, 5, 10), 5 transient + 30 measured strains, seed 1, one case at a time
# (resumable: rerun the same command to continue; finished cases are skipped).
# Usage: validation/paper_scale_calibration.sh [granmix binary] [sweep dir] [extra calibrate args...]
set -euo pipefail
granmix=${1:-build/apps/granmix}
sweep=${2:-validation/runs/paper-scale-sweep}
shift $(( $# < 2 ? $# : 2 ))
"$granmix" calibrate --inertial-numbers 0.5,0.2,0.1,0.05,0.02,0.01 --cohesion-numbers 0,2,5,10 \
  --grains 100x100 --strain 30 --transient-strain 5 --seed 1 --jobs 1 --out "$sweep" "$@"
