"""A sweep directory as `granmix calibrate` writes it, rebuilt from case summaries kept as data
(validation/archive_cases.py), so that `granmix calibrate --fit-only DIR` can fit them: DIR/sweep.json
and one DIR/cases/<name>/summary.json per case whose shear is homogeneous (summary rheology.homogeneous;
a banded case is left out, as the reference calibrations do, with a DIR/cases/<name>/left_out.txt saying
why). Shared by validation/archived_fit.sh and
validation/sensitivity_fit.py.
"""
import json
import pathlib


def write_sweep(sweep, inertial_numbers, cohesion_numbers, grains, strain, transient_strain, seed, summaries):
    """Writes the sweep directory `sweep` (which must not hold cases yet) for `summaries`, an iterable of
    (case name, summary dict). Returns the names left out because their shear is not homogeneous."""
    sweep = pathlib.Path(sweep)
    (sweep / "cases").mkdir(parents=True, exist_ok=True)
    (sweep / "sweep.json").write_text(json.dumps({
        "inertial_numbers": inertial_numbers, "cohesion_numbers": cohesion_numbers, "grains": grains,
        "strain": strain, "transient_strain": transient_strain, "preparation_time": None, "seed": seed,
        "threads_per_case": 1}, indent=1))
    banded = []
    for name, summary in summaries:
        if not summary["rheology"]["homogeneous"]:
            banded.append(name)
            # The reason, for `granmix calibrate`'s list of missing cases (closure/sweep.hpp, left_out.txt).
            r = summary["rheology"]
            (sweep / "cases" / name).mkdir()
            (sweep / "cases" / name / "left_out.txt").write_text(
                f"shear not homogeneous (local shear rate {r['local_shear_rate_min']:.2g}-"
                f"{r['local_shear_rate_max']:.2g} x the mean)\n")
            continue
        (sweep / "cases" / name).mkdir()
        (sweep / "cases" / name / "summary.json").write_text(json.dumps(summary))
    return banded
