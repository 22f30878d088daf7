#!/usr/bin/env bash
# Issue 11 part 2: fits the paper-scale reference closure from the cases kept as data
# (data/studies/paper-scale/<case>.json, written by validation/archive_cases.py from the runs of
# validation/plans/paper_scale.txt or validation/paper_scale_calibration.sh). Rebuilds a sweep directory
# as `granmix calibrate` writes it (sweep.json with the inputs of paper_scale_calibration.sh, one
# cases/<case>/summary.json per kept case), leaves out the cases whose shear is not homogeneous (summary
# rheology.homogeneous false, as the 40x40 reference does), runs `granmix calibrate --fit-only` on it and
# copies closure.json to data/closure_paper_scale.json, the figures to data/closure_paper_scale_figures/.
# Cases not yet run are listed in the closure's fit.missing_cases: a partial sweep says so.
# Usage: validation/paper_scale_fit.sh [granmix binary] [sweep dir]
set -euo pipefail
granmix=${1:-build/apps/granmix}
sweep=${2:-validation/runs/paper-scale-fit}
rm -rf "$sweep" && mkdir -p "$sweep/cases"
/usr/bin/python3 - "$sweep" <<'PY'
import json, pathlib, sys
sys.path.insert(0, "validation")
from archived_sweep import write_sweep
kept = [json.loads(path.read_text()) for path in sorted(pathlib.Path("data/studies/paper-scale").glob("*.json"))]
for name in write_sweep(sys.argv[1], [0.5, 0.2, 0.1, 0.05, 0.02, 0.01], [0, 2, 5, 10], "100x100", 30.0, 5.0, 1,
                        ((k["case"], k["summary"]) for k in kept)):
    print(f"paper_scale_fit: leaving out {name} (shear not homogeneous)")
PY
# exit 1 = fitted, with the cases not (yet) run reported missing
"$granmix" calibrate --fit-only "$sweep" --cell-size-law data/cell_size_law.json || [[ $? -eq 1 ]]
mkdir -p data/closure_paper_scale_figures
cp "$sweep/closure.json" data/closure_paper_scale.json
cp "$sweep"/figures/*.png data/closure_paper_scale_figures/
