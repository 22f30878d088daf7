#!/usr/bin/env bash
# Fits a shipped closure from the case summaries kept as data (data/studies/STUDY/<case>.json, written by
# validation/archive_cases.py). Rebuilds a sweep directory as `granmix calibrate` writes it (sweep.json
# with the sweep's inputs, one cases/<case>/summary.json per kept case), leaves out the cases whose shear
# is not homogeneous (summary rheology.homogeneous false), runs `granmix calibrate --fit-only` on it with
# the cell-size law of the finite-size study (data/cell_size_law.json) and copies closure.json to
# data/NAME.json, the figures to data/NAME_figures/. Cases not (yet) run are listed in the closure's
# fit.missing_cases. Used by validation/paper_scale_fit.sh and validation/reference_fit.sh.
# Usage: validation/archived_fit.sh STUDY NAME I_LIST C_LIST GRAINS STRAIN TRANSIENT SEED [granmix] [sweep dir]
set -euo pipefail
study=${1:?study} name=${2:?closure name} inertial=${3:?I list} cohesion=${4:?C list} grains=${5:?grains}
strain=${6:?strain} transient=${7:?transient strain} seed=${8:?seed}
granmix=${9:-build/apps/granmix}
sweep=${10:-validation/runs/$name-fit}
rm -rf "$sweep" && mkdir -p "$sweep/cases"
/usr/bin/python3 - "$sweep" "$study" "$inertial" "$cohesion" "$grains" "$strain" "$transient" "$seed" "$name" <<'PY'
import json, pathlib, sys
sys.path.insert(0, "validation")
from archived_sweep import write_sweep
sweep, study, inertial, cohesion, grains, strain, transient, seed, name = sys.argv[1:]
kept = [json.loads(path.read_text()) for path in sorted(pathlib.Path("data/studies", study).glob("*.json"))]
if not kept:
    sys.exit(f"archived_fit: no case summaries in data/studies/{study}")
for left_out in write_sweep(sweep, [float(x) for x in inertial.split(",")], [float(x) for x in cohesion.split(",")],
                            grains, float(strain), float(transient), int(seed),
                            ((k["case"], k["summary"]) for k in kept)):
    print(f"{name}: leaving out {left_out} (shear not homogeneous)")
PY
# exit 1 = fitted, with the cases not (yet) run reported missing
"$granmix" calibrate --fit-only "$sweep" --cell-size-law data/cell_size_law.json || [[ $? -eq 1 ]]
mkdir -p "data/${name}_figures"
cp "$sweep/closure.json" "data/$name.json"
cp "$sweep"/figures/*.png "data/${name}_figures/"
