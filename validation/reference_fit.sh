#!/usr/bin/env bash
# Refits the shipped 40x40 reference closure (data/closure_reference.json and its figures) from the case
# summaries of its sweep kept as data (data/studies/reference-40x40/, the cases of
# validation/reference_calibration.sh), without rerunning the DEM: for a new cell-size law or fit. The
# banded cases are left out as reference_calibration.sh does (validation/archived_fit.sh).
# Usage: validation/reference_fit.sh [granmix binary] [sweep dir]
set -euo pipefail
exec bash "$(dirname "$0")/archived_fit.sh" reference-40x40 closure_reference 0.02,0.05,0.1,0.2,0.5 0,2,5,10 \
  40x40 20 5 1 "${1:-build/apps/granmix}" "${2:-validation/runs/reference-fit}"
