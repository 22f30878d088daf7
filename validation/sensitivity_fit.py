#!/usr/bin/python3
"""Issue 11 part 3: how the contact-law choices the paper leaves open move the cohesion effect.

For each variant of validation/plans/sensitivity.txt (its TOML in validation/sensitivity/), rebuilds a
sweep directory as `granmix calibrate` writes it from the kept summaries (data/studies/sensitivity/
<variant>__<case>.json; C = 0 cases from the 40x40 reference, data/studies/reference-40x40, for variants
that leave C = 0 alone), leaves out cases whose shear is not homogeneous, fits it with
`granmix calibrate --fit-only`, and prints one markdown table: alpha0, alpha1, beta0, beta1 (paper eq 8,
fixed exponents) with standard errors, and the variant's mu and phi against the reference's at each
(I, C). The reference row is the same fit of the reference's own cases at the same (I, C).
Writes data/sensitivity.json (every fitted coefficient with its error, per variant).

Usage: validation/sensitivity_fit.py [granmix binary]
"""
import json
import os
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "build" / "python"))
import granmix  # noqa: E402  (the paper's coefficients)
from archived_sweep import write_sweep  # noqa: E402

INERTIAL = [0.05, 0.1, 0.2, 0.5]
COHESION = [0, 10]
# Variants whose option acts only through adhesion: their C = 0 cases are the reference's.
ADHESION_ONLY = {"range001", "range002", "range005", "range02"}
VARIANTS = {
    "reference": "the paper's law (40x40 reference cases)",
    "range001": "adhesion range r_a = 0.01 d",
    "range002": "adhesion range r_a = 0.02 d",
    "range005": "adhesion range r_a = 0.05 d",
    "range02": "adhesion range r_a = 0.2 d",
    "damped_cap": "Coulomb cap μ·abs(k_n δ + η δ̇) (LAMMPS)",
    "restitution01": "restitution e = 0.1 (paper 0.5)",
    "friction1": "contact friction μ = 1 (paper 0.5)",
    "wide_poly": "diameters uniform in [0.5, 1.5] d (paper [0.8, 1.2])",
}


def kept(variant, inertial, cohesion):
    name = f"I{inertial:g}_C{cohesion:g}"
    if variant == "reference" or (cohesion == 0 and variant in ADHESION_ONLY):
        path = ROOT / "data/studies/reference-40x40" / f"{name}.json"
    else:
        path = ROOT / "data/studies/sensitivity" / f"{variant}__{name}.json"
    return name, (json.loads(path.read_text())["summary"] if path.exists() else None)


def fit(variant, granmix_binary):
    sweep = ROOT / "validation/runs/sensitivity-fit" / variant
    subprocess.run(["rm", "-rf", str(sweep)], check=True)
    rheology, notes, summaries = {}, [], []
    for c in COHESION:
        for i in INERTIAL:
            name, summary = kept(variant, i, c)
            if summary is None:
                notes.append(f"{name} not run")
                continue
            r = summary["rheology"]
            rheology[name] = (r["mu"], r["mu_err"], r["phi"], r["phi_err"], r["homogeneous"])
            summaries.append((name, summary))
    banded = write_sweep(sweep, INERTIAL, COHESION, "40x40", 20.0, 5.0, 1, summaries)
    notes += [f"{name} bands (left out)" for name in banded]
    completed = subprocess.run([granmix_binary, "calibrate", "--fit-only", str(sweep), "--no-figures",
                                "--bootstrap", "500"], capture_output=True, text=True)
    closure_path = sweep / "closure.json"
    if completed.returncode not in (0, 1) or not closure_path.exists():
        last = (completed.stderr.strip().splitlines() or ["?"])[-1]
        return {"variant": variant, "fitted": False, "why": last, "notes": notes, "rheology": rheology}
    closure = json.loads(closure_path.read_text())
    a, b = closure["alpha"], closure["beta"]
    return {"variant": variant, "fitted": True, "cases": len(closure["cases"]), "notes": notes,
            "alpha0": a["a0"], "alpha0_err": a["a0_err"], "alpha1": a["a1"], "alpha1_err": a["a1_err"],
            "beta0": b["b0"], "beta0_err": b["b0_err"], "beta1": b["b1"], "beta1_err": b["b1_err"],
            "rheology": rheology}


def main():
    granmix_binary = sys.argv[1] if len(sys.argv) > 1 else str(ROOT / "build/apps/granmix")
    results = {v: fit(v, granmix_binary) for v in VARIANTS}
    paper = granmix.paper
    print(f"| variant | cases | α0 | α1 | β0 | β1 | α1/α1,paper | β1/β1,paper | notes |")
    print("|---|---|---|---|---|---|---|---|---|")
    for v, r in results.items():
        if not r["fitted"]:
            print(f"| {VARIANTS[v]} | — | not fitted: {r['why']} | | | | | | {'; '.join(r['notes'])} |")
            continue
        pm = lambda k, digits=3: f"{r[k]:.{digits}f} ± {r[k + '_err']:.{digits}f}"  # noqa: E731
        print(f"| {VARIANTS[v]} | {r['cases']} | {pm('alpha0')} | {pm('alpha1', 4)} | {pm('beta0')} | "
              f"{pm('beta1', 4)} | {r['alpha1'] / paper.alpha1:.2f} | {r['beta1'] / paper.beta1:.2f} | "
              f"{'; '.join(r['notes'])} |")
    print(f"\npaper: α0 {paper.alpha0}, α1 {paper.alpha1}, β0 {paper.beta0}, β1 {paper.beta1}")
    reference = results["reference"]["rheology"]
    print("\n| variant | " + " | ".join(f"μ, φ at I{i:g} C{c:g}" for c in COHESION for i in INERTIAL) + " |")
    print("|---|" + "---|" * (len(COHESION) * len(INERTIAL)))
    for v, r in results.items():
        cells = []
        for c in COHESION:
            for i in INERTIAL:
                name = f"I{i:g}_C{c:g}"
                if name not in r["rheology"]:
                    cells.append("—")
                    continue
                mu, mu_err, phi, phi_err, homogeneous = r["rheology"][name]
                if v == "reference" or name not in reference:
                    cells.append(f"{mu:.3f}, {phi:.4f}" + ("" if homogeneous else " (bands)"))
                else:
                    cells.append(f"{mu - reference[name][0]:+.3f}, {phi - reference[name][2]:+.4f}" +
                                 ("" if homogeneous else " (bands)"))
        print(f"| {VARIANTS[v]} | " + " | ".join(cells) + " |")
    print("\n(reference row: values; other rows: difference from the reference at the same (I, C))")
    out = ROOT / "data/sensitivity.json"
    tmp = out.with_suffix(".json.tmp")
    tmp.write_text(json.dumps({"variants": VARIANTS, "results": results,
                               "command": "validation/sensitivity_fit.py"}, indent=1))
    os.replace(tmp, out)
    print(f"\nwrote {out.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
