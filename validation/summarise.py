#!/usr/bin/python3
"""Tables and figures from the validation runs in validation/runs (granmix shear outputs).

Usage: /usr/bin/python3 validation/summarise.py [runs_dir] [figures_dir]
Prints markdown tables (rheology, time step, barostat, paper comparison) and writes PNG figures.
Only runs that finished (summary.json present) are used; missing ones are listed.
"""
import glob
import json
import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "build", "python"))
import granmix  # noqa: E402  (the package of the build tree: readers and the paper's law)

runs_dir = sys.argv[1] if len(sys.argv) > 1 else "validation/runs"
fig_dir = sys.argv[2] if len(sys.argv) > 2 else "docs/figures"
os.makedirs(fig_dir, exist_ok=True)


def load(name):
    path = os.path.join(runs_dir, name)
    if not os.path.exists(os.path.join(path, "summary.json")):
        return None
    return granmix.read_summary(path, kind="shear")


def pm(value, err, digits=3):
    return f"{value:.{digits}f} ± {err:.{digits}f}"


missing = []


def need(name):
    s = load(name)
    if s is None:
        missing.append(name)
    return s


# --- μ(I), φ(I) ------------------------------------------------------------------------------
rows = []
for I in (0.01, 0.03, 0.1, 0.3):
    s = need(f"muI_I{I}")
    if s:
        r = s["rheology"]
        rows.append((I, r["mu"], r["mu_err"], r["phi"], r["phi_err"], r["coordination"], r["sigma_yy_over_P"],
                     r["sigma_yy_over_P_err"], s["performance"]["particle_steps_per_second"]))
if rows:
    print("\n### μ(I) and φ(I), C = 0, 40x40\n")
    print("| I | μ | φ | Z | σ_yy/P | particle-steps/s |")
    print("|---|---|---|---|---|---|")
    for I, mu, mue, phi, phie, z, syy, syye, speed in rows:
        print(f"| {I} | {pm(mu, mue)} | {pm(phi, phie, 4)} | {z:.2f} | {pm(syy, syye, 4)} | {speed:.3g} |")
    if len(rows) >= 2:
        I = np.array([r[0] for r in rows])
        mu = np.array([r[1] for r in rows]); mue = np.array([r[2] for r in rows])
        phi = np.array([r[3] for r in rows]); phie = np.array([r[4] for r in rows])
        (b, mus), cov_mu = np.polyfit(I, mu, 1, w=1 / np.maximum(mue, 1e-6), cov="unscaled") if len(rows) > 2 else (np.polyfit(I, mu, 1), None)
        (a, phimax), cov_phi = np.polyfit(I, phi, 1, w=1 / np.maximum(phie, 1e-6), cov="unscaled") if len(rows) > 2 else (np.polyfit(I, phi, 1), None)
        print(f"\nLinear fits (weighted): μ = {mus:.3f} + {b:.3f} I ;  φ = {phimax:.4f} − {-a:.4f} I")
        fig, ax = plt.subplots(1, 2, figsize=(9, 3.5))
        x = np.linspace(0, max(I) * 1.05, 50)
        ax[0].errorbar(I, mu, mue, fmt="o", label="granmix 40x40")
        ax[0].plot(x, mus + b * x, "--", label=f"μ = {mus:.3f} + {b:.2f} I")
        ax[0].set_xlabel("I"); ax[0].set_ylabel("μ"); ax[0].legend()
        ax[1].errorbar(I, phi, phie, fmt="s", label="granmix 40x40")
        ax[1].plot(x, phimax + a * x, "--", label=f"φ = {phimax:.3f} − {-a:.3f} I")
        ax[1].set_xlabel("I"); ax[1].set_ylabel("φ"); ax[1].legend()
        fig.tight_layout(); fig.savefig(os.path.join(fig_dir, "rheology_muI_phiI.png"), dpi=120)

# --- time step and barostat ------------------------------------------------------------------
def study(title, cases):
    got = [(label, need(name)) for label, name in cases]
    got = [(l, s) for l, s in got if s]
    if not got:
        return
    print(f"\n### {title}\n")
    print("| case | μ | φ | Z | δv/(γ̇d) | Ψ/t_i | D_E/(γ̇d²) | D_GK/(γ̇d²) |")
    print("|---|---|---|---|---|---|---|---|")
    for label, s in got:
        r, d = s["rheology"], s.get("diffusion", {})
        print(f"| {label} | {pm(r['mu'], r['mu_err'])} | {pm(r['phi'], r['phi_err'], 4)} | {r['coordination']:.3f} ± {r['coordination_err']:.3f} | "
              f"{pm(d['delta_v'], d['delta_v_err'])} | {pm(d['psi'], d['psi_err'])} | {pm(d['D_einstein'], d['D_einstein_err'])} | "
              f"{pm(d['D_green_kubo'], d['D_green_kubo_err'])} |")


for I in ("0.1", "0.01"):
    base = "muI_I0.1" if I == "0.1" else "dt25_I0.01"
    study(f"Time step, I = {I} (dt = t_c/n)", [("n = 12", f"dt12_I{I}"), ("n = 25 (default)", base), ("n = 50", f"dt50_I{I}")])
    study(f"Barostat time, I = {I}", [("τ_p = 10 t_i (default)", base), ("τ_p = 100 t_i", f"baro100_I{I}")])

# --- paper comparison -----------------------------------------------------------------------
# The paper's eq 8 and eq 10 (closure/paper_law.hpp, through the Python package).
paper = granmix.paper

paper = {}
for C in (0, 10):
    for I in (0.02, 0.05, 0.1, 0.2, 0.5):
        s = need(f"paper_C{C}_I{I}")
        if s:
            paper[(C, I)] = s
if paper:
    print("\n### Against the paper's fits (40x40, 20 strains after 5)\n")
    print("| C | I | δv/(γ̇d) | paper αI^-0.5 | Ψ/t_i | paper βI^-0.75 | D_E/(γ̇d²) | D_GK/(γ̇d²) | paper α²β I^-0.75 | D_GK/D_E |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for (C, I), s in sorted(paper.items()):
        d = s["diffusion"]
        dv_p, psi_p = paper.delta_v(I, C), paper.psi(I, C)
        print(f"| {C} | {I} | {pm(d['delta_v'], d['delta_v_err'])} | {dv_p:.3f} | {pm(d['psi'], d['psi_err'])} | {psi_p:.3f} | "
              f"{pm(d['D_einstein'], d['D_einstein_err'])} | {pm(d['D_green_kubo'], d['D_green_kubo_err'])} | "
              f"{paper.D(I, C):.3f} | "
              f"{d['D_green_kubo'] / d['D_einstein']:.2f} |")
    fig, ax = plt.subplots(1, 3, figsize=(13, 3.8))
    x = np.logspace(np.log10(0.015), np.log10(0.6), 50)
    for C, marker in ((0, "o"), (10, "s")):
        pts = sorted((I, s["diffusion"]) for (c, I), s in paper.items() if c == C)
        if not pts:
            continue
        I = np.array([p[0] for p in pts])
        get = lambda k: np.array([p[1][k] for p in pts])
        line = ax[0].errorbar(I, get("delta_v"), get("delta_v_err"), fmt=marker, label=f"granmix C={C}")
        ax[0].plot(x, paper.delta_v(x, C), "--", color=line[0].get_color(), label=f"paper ({paper.alpha(C):.2f} I^-0.5)")
        ax[1].errorbar(I, get("psi"), get("psi_err"), fmt=marker, color=line[0].get_color(), label=f"granmix C={C}")
        ax[1].plot(x, paper.psi(x, C), "--", color=line[0].get_color(), label=f"paper ({paper.beta(C):.2f} I^-0.75)")
        ax[2].errorbar(I, get("D_einstein"), get("D_einstein_err"), fmt=marker, color=line[0].get_color(), label=f"Einstein C={C}")
        ax[2].errorbar(I, get("D_green_kubo"), get("D_green_kubo_err"), fmt=marker, mfc="none", color=line[0].get_color(), label=f"δv²Ψ C={C}")
        ax[2].plot(x, paper.D(x, C), "--", color=line[0].get_color(), label="paper eq 10")
    # LAMMPS, same model (total-force friction cap), C = 0: seed means of bench/peers/lammps/results.
    lmp_root = "bench/peers/lammps/results"
    for I in (0.02, 0.1):
        vals = [json.load(open(p)) for p in glob.glob(os.path.join(lmp_root, f"C0_I{I}_40x40_seed*", "analysis.json"))]
        if not vals:
            continue
        mean = lambda k: sum(v[k] for v in vals) / len(vals)
        label = "LAMMPS C=0" if I == 0.02 else None
        ax[0].plot(I, mean("delta_v"), "kx", ms=9, mew=2, label=label)
        ax[1].plot(I, mean("psi"), "kx", ms=9, mew=2, label=label)
        ax[2].plot(I, mean("D_einstein"), "kx", ms=9, mew=2, label=label)
    for a, lab in zip(ax, ("δv/(γ̇d)", "Ψ/t_i", "D/(γ̇d²)")):
        a.set_xscale("log"); a.set_yscale("log"); a.set_xlabel("I"); a.set_ylabel(lab); a.legend(fontsize=7)
    fig.tight_layout(); fig.savefig(os.path.join(fig_dir, "paper_comparison.png"), dpi=120)

    # MSD and VACF curves
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.8))
    for (C, I), s in sorted(paper.items()):
        if C != 0:
            continue
        with h5py.File(os.path.join(runs_dir, f"paper_C{C}_I{I}", "run.h5"), "r") as f:
            lag, msd = f["msd/lag"][:], f["msd/value"][:]
            vl, vv = f["vacf/lag"][:], f["vacf/value"][:]
        g = I
        ok = lag > 0
        ax[0].loglog(lag[ok] * g, msd[ok], label=f"I={I}")
        ax[1].semilogx(vl[vl > 0] * g, vv[vl > 0], label=f"I={I}")
    ax[0].loglog([1e-3, 1e-2], [1e-4, 1e-2], "k:", label="∝ τ²")
    ax[0].loglog([1, 10], [1, 10], "k--", label="∝ τ")
    ax[0].set_xlabel("γ̇τ (strain)"); ax[0].set_ylabel("⟨Δy²⟩ / d²"); ax[0].legend(fontsize=7)
    ax[1].axhline(0, color="k", lw=0.5)
    ax[1].set_xlabel("γ̇τ (strain)"); ax[1].set_ylabel("C(τ) of v_y"); ax[1].legend(fontsize=7)
    fig.tight_layout(); fig.savefig(os.path.join(fig_dir, "msd_vacf_C0.png"), dpi=120)

if missing:
    print("\nnot (yet) available:", ", ".join(missing))
