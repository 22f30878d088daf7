#!/usr/bin/python3
"""Issue 11 part 1: the finite-size study. Reads the archived cases of data/studies/finite-size (and the
L = 100, seed 1 cases of data/studies/paper-scale, the same runs), averages the seeds of each (I, C, L),
fits the candidate laws D(L) = D_inf + a/L, D(L) = a + b ln L and D(L) = D_40 (L/40)^p with their errors
and chi2, and
draws D, Psi, delta_v, mu, phi against L and the VACF tails. Prints markdown tables; writes
docs/figures/finite_size_*.png and data/studies/finite_size_fits.json (the law a closure carries).

Usage: validation/finite_size.py [--out-json data/studies/finite_size_fits.json] [--figures docs/figures]
"""
import argparse
import glob
import json
import math
import os
import re
import sys

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
QUANTITIES = [  # summary path, label, unit
    (("diffusion", "D_einstein"), "D_E/(γ̇d²)"),
    (("diffusion", "D_green_kubo"), "D_GK/(γ̇d²)"),
    (("diffusion", "psi"), "Ψ/t_i"),
    (("diffusion", "delta_v"), "δv/(γ̇d)"),
    (("rheology", "mu"), "μ"),
    (("rheology", "phi"), "φ"),
]


def cases():
    """(I, C, L, seed) -> record, from both studies (the paper-scale sweep's 100x100 seed-1 cases)."""
    out = {}
    for path in glob.glob(os.path.join(ROOT, "data/studies/finite-size/*.json")):
        r = json.load(open(path))
        m = re.match(r"I([\d.]+)_C([\d.]+)_L(\d+)_s(\d+)", r["case"])
        out[(float(m[1]), float(m[2]), int(m[3]), int(m[4]))] = r
    for path in glob.glob(os.path.join(ROOT, "data/studies/paper-scale/*.json")):
        r = json.load(open(path))
        p = r["summary"]["inputs"]["parameters"]
        if p["grains_x"] != 100 or p["measure_strain"] != 30 or p["transient_strain"] != 5:
            continue
        out[(p["inertial_number"], p["cohesion_number"], 100, p["seed"])] = r
    return out


def value(record, path):
    block = record["summary"]
    for key in path[:-1]:
        block = block[key]
    return block[path[-1]], block[path[-1] + "_err"]


def seed_average(values):
    """Weighted mean of (value, err) over seeds; the error is the larger of the propagated error and the
    seeds' standard error (so scatter beyond the stated errors is not hidden)."""
    v = np.array([x for x, _ in values])
    e = np.array([s for _, s in values])
    w = 1.0 / e**2
    mean = float(np.sum(w * v) / np.sum(w))
    err = float(1.0 / math.sqrt(np.sum(w)))
    if len(v) > 1:
        err = max(err, float(np.std(v, ddof=1) / math.sqrt(len(v))))
    return mean, err


def weighted_fit(x, y, e, basis):
    """Weighted linear least squares y = Σ c_k basis_k(x); errors scaled by sqrt(chi2/nu) when > 1."""
    A = np.column_stack([b(x) for b in basis]) / e[:, None]
    coef, *_ = np.linalg.lstsq(A, y / e, rcond=None)
    chi2 = float(np.sum((A @ coef - y / e) ** 2))
    nu = len(x) - len(basis)
    cov = np.linalg.inv(A.T @ A)
    if nu > 0 and chi2 / nu > 1:
        cov *= chi2 / nu
    return coef, np.sqrt(np.diag(cov)), chi2, nu, cov


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out-json", default=os.path.join(ROOT, "data/studies/finite_size_fits.json"))
    parser.add_argument("--figures", default=os.path.join(ROOT, "docs/figures"))
    parser.add_argument("--out-law", default=os.path.join(ROOT, "data/cell_size_law.json"),
                        help="the cell-size law a closure carries (granmix calibrate --cell-size-law FILE)")
    parser.add_argument("--law-inertial-number", type=float, default=0.1,
                        help="the I whose series make the law (one level per C; other I are printed beside it)")
    args = parser.parse_args()
    data = cases()
    if not data:
        sys.exit("finite_size.py: no archived cases (validation/archive_cases.py finite-size validation/runs/fs)")
    # A series needs at least two cell sizes to say anything about L (the paper-scale sweep's cases
    # at other (I, C) are archived beside them with one size each).
    groups = sorted(g for g in {(i, c) for i, c, _, _ in data}
                    if len({L for i, c, L, _ in data if (i, c) == g}) >= 2)
    fits = {}
    os.makedirs(args.figures, exist_ok=True)
    fig, axes = plt.subplots(2, 3, figsize=(14, 8))
    for (inertial, cohesion) in groups:
        sizes = sorted({L for i, c, L, _ in data if (i, c) == (inertial, cohesion)})
        print(f"\n### I = {inertial}, C = {cohesion}\n")
        print("| L | seeds | strains | " + " | ".join(label for _, label in QUANTITIES) + " |")
        print("|---|---|---|" + "---|" * len(QUANTITIES))
        table = {}
        for L in sizes:
            runs = [r for (i, c, l, s), r in sorted(data.items()) if (i, c, l) == (inertial, cohesion, L)]
            row = {}
            for path, label in QUANTITIES:
                row[label] = seed_average([value(r, path) for r in runs])
            table[L] = row
            strain = runs[0]["summary"]["inputs"]["parameters"]["measure_strain"]
            cells = " | ".join(f"{m:.4g} ± {e:.2g}" for m, e in row.values())
            print(f"| {L} | {len(runs)} | {strain:g} | {cells} |")
        key = f"I{inertial:g}_C{cohesion:g}"
        fits[key] = {"I": inertial, "C": cohesion, "L": sizes}
        for name in ("D_E/(γ̇d²)", "D_GK/(γ̇d²)"):
            x = np.array(sizes, float)
            y = np.array([table[L][name][0] for L in sizes])
            e = np.array([table[L][name][1] for L in sizes])
            fits[key][name] = {"values": y.tolist(), "errors": e.tolist()}
            if len(x) < 3:
                continue
            inv, inv_err, inv_chi2, inv_nu, _ = weighted_fit(x, y, e, [lambda t: np.ones_like(t), lambda t: 1 / t])
            log, log_err, log_chi2, log_nu, _ = weighted_fit(x, y, e, [lambda t: np.ones_like(t), np.log])
            fits[key][name]["inverse_L"] = {"D_inf": inv[0], "D_inf_err": inv_err[0], "a": inv[1], "a_err": inv_err[1],
                                           "chi2": inv_chi2, "dof": inv_nu}
            fits[key][name]["log_L"] = {"a": log[0], "a_err": log_err[0], "b": log[1], "b_err": log_err[1],
                                       "chi2": log_chi2, "dof": log_nu}
            # Power law, fitted as a line in ln D against ln(L/40) (relative errors e/D).
            power, power_err, power_chi2, power_nu, _ = weighted_fit(
                np.log(x / 40.0), np.log(y), e / y, [lambda t: np.ones_like(t), lambda t: t])
            fits[key][name]["power_L"] = {"D_40": math.exp(power[0]), "D_40_err": math.exp(power[0]) * power_err[0],
                                         "p": power[1], "p_err": power_err[1], "chi2": power_chi2, "dof": power_nu}
            print(f"\n{name}: D_40 (L/40)^p: D_40 = {math.exp(power[0]):.4g} ± {math.exp(power[0]) * power_err[0]:.2g}, "
                  f"p = {power[1]:.3f} ± {power_err[1]:.2g}, chi2/nu = {power_chi2:.2f}/{power_nu}")
            print(f"{name}: D_inf + a/L: D_inf = {inv[0]:.4g} ± {inv_err[0]:.2g}, a = {inv[1]:.4g} ± {inv_err[1]:.2g}, "
                  f"chi2/nu = {inv_chi2:.2f}/{inv_nu};  a + b ln L: a = {log[0]:.4g} ± {log_err[0]:.2g}, "
                  f"b = {log[1]:.4g} ± {log_err[1]:.2g}, chi2/nu = {log_chi2:.2f}/{log_nu}")
        for ax, (path, label) in zip(axes.flat, QUANTITIES):
            x = np.array(sizes, float)
            y = np.array([table[L][label][0] for L in sizes])
            e = np.array([table[L][label][1] for L in sizes])
            ax.errorbar(x, y, e, marker="o", capsize=3, label=f"I = {inertial:g}, C = {cohesion:g}")
            ax.set_xscale("log")
            ax.set_xlabel("L (grains across)")
            ax.set_ylabel(label)
    for ax in axes.flat:
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(args.figures, "finite_size_quantities.png"), dpi=110)

    # VACF tails against L.
    fig, axes = plt.subplots(1, len(groups), figsize=(4.5 * len(groups), 3.8), squeeze=False)
    for ax, (inertial, cohesion) in zip(axes[0], groups):
        for (i, c, L, s), r in sorted(data.items()):
            if (i, c) != (inertial, cohesion) or s != min(ss for ii, cc, ll, ss in data if (ii, cc, ll) == (i, c, L)):
                continue
            v = r.get("curves", {}).get("vacf")
            if not v:
                continue
            lag = np.array(v["lag"]) * inertial  # strain
            ax.plot(lag, np.array(v["value"]), label=f"L = {L}")
        ax.axhline(0, color="k", lw=0.5)
        ax.set_xscale("log")
        ax.set_ylim(-0.1, 0.3)
        ax.set_xlabel("lag (strain)")
        ax.set_ylabel("VACF of v_y (normalised)")
        ax.set_title(f"I = {inertial:g}, C = {cohesion:g}")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(args.figures, "finite_size_vacf.png"), dpi=110)
    tmp = args.out_json + ".tmp"
    with open(tmp, "w") as f:
        json.dump(fits, f, indent=1)
    os.replace(tmp, args.out_json)
    # The cell-size law: p of D_E ∝ L^p per (I, C) series with at least 3 sizes at the law's I, sorted
    # by C (one level per C); series at other I show how far p depends on I.
    measured = [v for v in fits.values() if "power_L" in v["D_E/(γ̇d²)"]]
    series = [v for v in measured if abs(v["I"] - args.law_inertial_number) < 1e-12]
    others = [v for v in measured if v not in series]
    if others:
        print(f"\nExponent p of D_E ∝ L^p at other I than the law's {args.law_inertial_number:g} (not in the law):")
        for v in others:
            same_c = [w for w in series if w["C"] == v["C"]]
            beside = (f"; at I = {args.law_inertial_number:g}: p = {same_c[0]['D_E/(γ̇d²)']['power_L']['p']:.3f} ± "
                      f"{same_c[0]['D_E/(γ̇d²)']['power_L']['p_err']:.3f}") if same_c else ""
            fit = v["D_E/(γ̇d²)"]["power_L"]
            print(f"  I = {v['I']:g}, C = {v['C']:g}, L = {v['L']}: p = {fit['p']:.3f} ± {fit['p_err']:.3f}{beside}")
    levels = sorted(({"C": v["C"], "I": v["I"], "p": v["D_E/(γ̇d²)"]["power_L"]["p"],
                      "p_err": v["D_E/(γ̇d²)"]["power_L"]["p_err"]} for v in series), key=lambda e: e["C"])
    law = {"cell_size_law": {
        "form": "D(N) = D(N_cal) (N/N_cal)^p(C), N grains across a square cell; p linear in C between levels",
        "exponents": levels,
        "grains": [min(min(v["L"]) for v in series), max(max(v["L"]) for v in series)],
        "source": "validation/finite_size.py, power-law fits of D_einstein (docs/finite-size.md)"}}
    tmp = args.out_law + ".tmp"
    with open(tmp, "w") as f:
        json.dump(law, f, indent=1)
    os.replace(tmp, args.out_law)
    print(f"\nfits in {os.path.relpath(args.out_json, ROOT)}; figures finite_size_quantities.png, finite_size_vacf.png")


if __name__ == "__main__":
    main()
