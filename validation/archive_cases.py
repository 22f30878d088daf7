#!/usr/bin/python3
"""Keeps the small result of every finished DEM case of a study as data, so a long study loses nothing
when a session ends: for each case directory under RUNS that has a summary.json, writes
data/studies/STUDY/<case>.json holding that summary (time series thinned) plus the MSD and VACF curves of run.h5 (lags in
t_i; 'msd'/'vacf' transverse, '*_x' along the flow relative to the mean streaming motion).

Usage: validation/archive_cases.py STUDY RUNS [RUNS ...]
       e.g. validation/archive_cases.py finite-size validation/runs/fs
Cases already archived with the same summary are left alone. Prints what it added.
"""
import json
import pathlib
import sys

import h5py


# Time series in the summary (the mixing width every 0.02 strain) are thinned to about this many points.
max_series_points = 250


def thinned(summary):
    """The summary with its long lists (time series) thinned to max_series_points, saying by how much."""
    out = json.loads(json.dumps(summary))
    for block in out.values():
        if not isinstance(block, dict):
            continue
        for key, value in list(block.items()):
            if isinstance(value, list) and len(value) > max_series_points:
                every = -(-len(value) // max_series_points)
                block[key] = value[::every]
                block[f"{key}_thinned_every"] = every
    return out


def curves(run_h5):
    with h5py.File(run_h5, "r") as f:
        out = {}
        for group in ("msd", "vacf"):
            if group not in f:
                continue
            out[group] = {
                "lag": f[group]["lag"][()].tolist(),
                "value": f[group]["value"][()].tolist(),
                "value_x": f[group]["value_x"][()].tolist(),
            }
        return out


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    study = sys.argv[1]
    target = pathlib.Path(__file__).resolve().parent.parent / "data" / "studies" / study
    target.mkdir(parents=True, exist_ok=True)
    added = 0
    for runs in sys.argv[2:]:
        for summary in sorted(pathlib.Path(runs).glob("**/summary.json")):
            case_dir = summary.parent
            name = case_dir.name
            record_path = target / f"{name}.json"
            record = {"case": name, "summary": thinned(json.loads(summary.read_text()))}
            if (case_dir / "run.h5").exists():
                record["curves"] = curves(case_dir / "run.h5")
            if record_path.exists() and json.loads(record_path.read_text()).get("summary") == record["summary"]:
                continue
            tmp = record_path.with_suffix(".json.tmp")
            tmp.write_text(json.dumps(record, indent=1) + "\n")
            tmp.replace(record_path)
            added += 1
            print(f"archived {name} -> {record_path.relative_to(target.parent.parent.parent)}")
    print(f"{added} case(s) added or updated in data/studies/{study}")


if __name__ == "__main__":
    main()
