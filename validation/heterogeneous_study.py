#!/usr/bin/python3
"""Issue 10 study: the closure as a local law, over every finished case of validation/plans/heterogeneous.txt.

For each case directory validation/runs/het/<case> with a summary.json, runs granmix.heterogeneous.compare
against the closure (seeds of the same L, C, A are compared one by one and then summarised together),
archives each case's comparison as data/studies/heterogeneous/<case>.json, and prints markdown tables:
  1. the DEM flow: measured modulation, momentum balance chi2/bin, I range, whole-cell D_E;
  2. per case and law: bins whose propagator D is within 10% of the DEM's D(y0), rms and max deviation,
     and the stripes' deviations;
  3. per (L, C, A), the seed-averaged deviation per law in the slowest and the fastest bin.
Figures: docs/figures/heterogeneous_<case>.png for the first seed of each (L, C, A) whose run directory is here.

Usage: validation/heterogeneous_study.py --closure FILE [--runs validation/runs/het] [--law free]
"""
import argparse
import glob
import json
import os
import re
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "build", "python"))
import granmix  # noqa: E402
import granmix.heterogeneous as het  # noqa: E402


def case_key(name):
    m = re.match(r"L(\d+)_C([\d.]+)_A([\d.]+)_s(\d+)", name)
    return (int(m[1]), float(m[2]), float(m[3]), int(m[4])) if m else None


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--closure", required=True)
    parser.add_argument("--law", default=None)
    parser.add_argument("--runs", default=os.path.join(ROOT, "validation/runs/het"))
    parser.add_argument("--size-exponent", type=float, default=None,
                        help="p of the finite-size law D ∝ L^p applied to the closure's laws (cells other than its own)")
    parser.add_argument("--archive", default=os.path.join(ROOT, "data/studies/heterogeneous"))
    parser.add_argument("--figures", default=os.path.join(ROOT, "docs/figures"))
    args = parser.parse_args()
    os.makedirs(args.archive, exist_ok=True)
    os.makedirs(args.figures, exist_ok=True)
    results = {}
    for path in sorted(glob.glob(os.path.join(args.runs, "*", "summary.json"))):
        name = os.path.basename(os.path.dirname(path))
        key = case_key(name)
        if key is None:
            continue
        # The study's two variants: the closure as calibrated, or carried by one exponent p (--size-exponent);
        # not the closure's own p(C) law (size_law="closure", the granmix compare default).
        result = het.compare(os.path.dirname(path), args.closure, args.law, args.size_exponent, size_law="none")
        results[key] = (name, result)
        het._write_json_atomically(os.path.join(args.archive, name + ".json"), result)
        if key[3] == 1:  # the figure of each (L, C, A) is its first seed's
            het.plot(result, os.path.join(args.figures, f"heterogeneous_{name}.png"))
    # A case whose run directory is gone (a past session's) enters through its archived comparison, if
    # that was made with the same closure file and size exponent (the archive folder is per law variant).
    archived = []
    for path in sorted(glob.glob(os.path.join(args.archive, "*.json"))):
        name = os.path.splitext(os.path.basename(path))[0]
        key = case_key(name)
        if key is None or key in results:
            continue
        with open(path) as f:
            result = json.load(f)
        same = (os.path.realpath(result["closure_file"]) == os.path.realpath(args.closure)
                and result.get("size_exponent") == args.size_exponent)
        if not same:
            sys.exit(f"heterogeneous_study.py: {path} was made with closure {result['closure_file']}, size exponent "
                     f"{result.get('size_exponent')}; its run directory {os.path.join(args.runs, name)} is needed to redo it")
        results[key] = (name, result)
        archived.append(name)
    if not results:
        sys.exit(f"heterogeneous_study.py: no finished cases under {args.runs}")
    laws = [law for law in het.LAWS if law in next(iter(results.values()))[1]["laws"]]

    if archived:
        print(f"{len(archived)} of {len(results)} cases from their archived comparison in "
              f"{os.path.relpath(args.archive, ROOT)} (run directory gone): {', '.join(archived)}\n")
    print(f"closure {os.path.relpath(args.closure, ROOT)}, law {args.law or 'default'}, size exponent "
          f"{args.size_exponent if args.size_exponent is not None else 'none'}\n")
    print("### The DEM flows\n")
    print("| case | A imposed | A measured | momentum χ²/bin | I(y) min–max | D_E cell [γ̇d²] |")
    print("|---|---|---|---|---|---|")
    for key, (name, r) in sorted(results.items()):
        i = r["dem"]["inertial_number"]
        if name in archived:  # the DEM summary kept as data (validation/archive_cases.py heterogeneous-dem)
            with open(os.path.join(ROOT, "data/studies/heterogeneous-dem", name + ".json")) as f:
                d = json.load(f)["summary"]["diffusion"]
        else:
            d = granmix.read_summary(os.path.join(args.runs, name), kind="shear")["diffusion"]
        print(f"| {name} | {r['modulation']:g} | {r['modulation_measured']:.4f} ± {r['modulation_measured_err']:.4f} | "
              f"{r['momentum_chi2_per_bin']:.2f} | {min(i):.3f}–{max(i):.3f} | "
              f"{d['D_einstein']:.4f} ± {d['D_einstein_err']:.4f} |")

    print(f"\n### Local D(y0): the continuum propagator of each law against the DEM (bins within "
          f"{het.AGREEMENT_FRACTION:.0%}; rms / max deviation)\n")
    print("| case | median DEM error of D(y0) | " + " | ".join(laws) + " |")
    print("|---|---|" + "---|" * len(laws))
    for key, (name, r) in sorted(results.items()):
        cells = []
        for law in laws:
            x = r["laws"][law]
            cells.append(f"{x['bins_within_agreement']}/{len(r['y'])}; {x['rms_deviation']:.0%} / {x['max_abs_deviation']:.0%}")
        err = np.median(r["dem"]["diffusivity_relative_err"])
        print(f"| {name} | {err:.0%} | " + " | ".join(cells) + " |")

    print("\n### Stripes: growth of the variance over one colouring, law against DEM (stripes at y/L_y = 0, "
          "0.25, 0.5, 0.75; DEM relative error in brackets)\n")
    print("| case | DEM growth [d²] | " + " | ".join(laws) + " |")
    print("|---|---|" + "---|" * len(laws))
    for key, (name, r) in sorted(results.items()):
        g = np.asarray(r["dem"]["stripe_growth"])
        e = np.asarray(r["dem"]["stripe_growth_err"])
        dem = ", ".join(f"{a:.2f} ({b / a:.0%})" for a, b in zip(g, e))
        cells = [", ".join(f"{x:+.0%}" for x in r["laws"][law]["stripe_deviation"]) for law in laws]
        print(f"| {name} | {dem} | " + " | ".join(cells) + " |")

    print("\n### Seed averages per (L, C, A): deviation of the propagator D from the DEM's in the slowest and "
          "the fastest bin (mean ± standard error over seeds, DEM error in brackets)\n")
    print("| L | C | A | seeds | slowest bin I | " + " | ".join(laws) + " |")
    print("|---|---|---|---|---|" + "---|" * len(laws))
    for group in sorted({k[:3] for k in results}):
        members = [r for k, (_, r) in sorted(results.items()) if k[:3] == group]
        cells = []
        slow_i = np.mean([min(r["dem"]["inertial_number"]) for r in members])
        for law in laws:
            parts = []
            for pick in (np.argmin, np.argmax):
                dev = [r["laws"][law]["diffusivity_deviation"][int(pick(r["dem"]["inertial_number"]))] for r in members]
                sd = np.std(dev, ddof=1) / np.sqrt(len(dev)) if len(dev) > 1 else float("nan")
                parts.append(f"{np.mean(dev):+.0%}" + (f" ± {sd:.0%}" if len(dev) > 1 else ""))
            cells.append(" / ".join(parts))
        print(f"| {group[0]} | {group[1]:g} | {group[2]:g} | {len(members)} | {slow_i:.3f} | " + " | ".join(cells) + " |")
    print(f"\narchived {len(results)} comparisons in {os.path.relpath(args.archive, ROOT)}; figures in "
          f"{os.path.relpath(args.figures, ROOT)}/heterogeneous_*.png")


if __name__ == "__main__":
    main()
