#!/usr/bin/env bash
# The shipped reference calibration (data/closure_reference.json): 40x40 grains, 5 + 20 strains,
# I = 0.02..0.5, C = 0, 2, 5, 10. The C = 0 and C = 10 cases of the paper comparison
# (validation/plans/paper.txt: the same command-line inputs) are reused as sweep cases when present,
# so they are not run twice; calibrate checks that their inputs match before skipping them.
# Usage: validation/reference_calibration.sh [granmix binary] [sweep dir]
set -euo pipefail
granmix=${1:-build/apps/granmix}
sweep=${2:-validation/runs/reference-sweep}
mkdir -p "$sweep/cases"
for C in 0 10; do
  for I in 0.02 0.05 0.1 0.2 0.5; do
    from=validation/runs/paper_C${C}_I${I}
    to=$sweep/cases/I${I}_C${C}
    if [[ -f $from/summary.json && ! -e $to ]]; then cp -r "$from" "$to"; fi
  done
done
"$granmix" calibrate --inertial-numbers 0.02,0.05,0.1,0.2,0.5 --cohesion-numbers 0,2,5,10 \
  --grains 40x40 --strain 20 --jobs 2 --out "$sweep"

# It carries the cell-size law of the finite-size study (data/cell_size_law.json, validation/finite_size.py).
# The shipped closure leaves out cases whose shear is not homogeneous (summary.json
# rheology.homogeneous false: local shear rates outside [0.5, 2] γ̇ across the cell), outside the
# homogeneous flow the law describes (the paper reports bands above C = 10). In the 2026-12-17 sweep
# these were I = 0.02 at C = 5 (0.43–1.91 γ̇) and C = 10 (0.14–2.15 γ̇). Refit without them.
homogeneous=${sweep}-homogeneous
rm -rf "$homogeneous"
/usr/bin/python3 - "$sweep" "$homogeneous" <<'PY'
import json, pathlib, sys
sys.path.insert(0, "validation")
from archived_sweep import write_sweep  # the same leaving-out (and left_out.txt) as the archived fits
sweep, homogeneous = (pathlib.Path(p) for p in sys.argv[1:])
inputs = json.loads((sweep / "sweep.json").read_text())
cases = sorted(c for c in (sweep / "cases").iterdir() if (c / "summary.json").exists())
for name in write_sweep(homogeneous, inputs["inertial_numbers"], inputs["cohesion_numbers"], inputs["grains"],
                        inputs["strain"], inputs["transient_strain"], inputs["seed"],
                        ((c.name, json.loads((c / "summary.json").read_text())) for c in cases)):
    print(f"reference_calibration: leaving out {name} (shear not homogeneous)")
PY
# the sweep's own inputs, as calibrate wrote them
cp "$sweep/sweep.json" "$homogeneous/"
# exit 1 = fitted, with the left-out case reported missing
"$granmix" calibrate --fit-only "$homogeneous" --cell-size-law data/cell_size_law.json || [[ $? -eq 1 ]]
mkdir -p data/closure_reference_figures
cp "$homogeneous/closure.json" data/closure_reference.json
cp "$homogeneous"/figures/*.png data/closure_reference_figures/
