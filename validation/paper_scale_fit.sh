#!/usr/bin/env bash
# Issue 11 part 2: fits the paper-scale reference closure (data/closure_paper_scale.json and its figures)
# from the cases kept as data (data/studies/paper-scale/<case>.json, written by
# validation/archive_cases.py from the runs of validation/plans/paper_scale.txt or
# validation/paper_scale_calibration.sh), with the inputs of paper_scale_calibration.sh, leaving out the
# cases whose shear is not homogeneous (validation/archived_fit.sh). Cases not yet run are listed in the
# closure's fit.missing_cases: a partial sweep says so.
# Usage: validation/paper_scale_fit.sh [granmix binary] [sweep dir]
set -euo pipefail
exec bash "$(dirname "$0")/archived_fit.sh" paper-scale closure_paper_scale 0.5,0.2,0.1,0.05,0.02,0.01 0,2,5,10 \
  100x100 30 5 1 "${1:-build/apps/granmix}" "${2:-validation/runs/paper-scale-fit}"
