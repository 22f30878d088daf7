#!/usr/bin/python3
"""granmix against LAMMPS, same model (friction capped by the total normal force), 40x40, C = 0.

Usage: /usr/bin/python3 validation/compare_lammps.py [runs_dir] [lammps_results_dir] [figure]
Per I: the mean over two seeds of each code (error: sqrt(Σ err²)/2, independent seeds), the
difference and the combined standard error, and the number of combined sigmas.
"""
import json
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "build", "python"))
import granmix  # noqa: E402  (the build tree's package: the one Python reader of granmix's outputs)

runs = sys.argv[1] if len(sys.argv) > 1 else "validation/runs"
lmp = sys.argv[2] if len(sys.argv) > 2 else "bench/peers/lammps/results"
figure = sys.argv[3] if len(sys.argv) > 3 else "docs/figures/lammps_comparison.png"
keys = [("mu", "μ"), ("phi", "φ"), ("delta_v", "δv/(γ̇d)"), ("psi", "Ψ/t_i"), ("D_einstein", "D_E/(γ̇d²)"),
        ("D_green_kubo", "D_GK/(γ̇d²)")]


def granmix_values(directory):
    s = granmix.read_summary(directory, kind="shear")
    out = {}
    for k, _ in keys:
        block = s["rheology"] if k in ("mu", "phi") else s["diffusion"]
        out[k] = (block[k], block[k + "_err"])
    return out


def lammps_values(path):
    s = json.load(open(path))
    return {k: (s[k], s[k + "_err"]) for k, _ in keys}


def mean_of_seeds(values):
    out = {}
    for k, _ in keys:
        v = [x[k][0] for x in values]
        e = [x[k][1] for x in values]
        out[k] = (sum(v) / len(v), math.sqrt(sum(x * x for x in e)) / len(e))
    return out


rows = []
for I in ("0.1", "0.02"):
    g = [granmix_values(os.path.join(runs, f"lmp_I{I}_s{s}")) for s in (1, 2)
         if os.path.exists(os.path.join(runs, f"lmp_I{I}_s{s}", "summary.json"))]
    l = [lammps_values(os.path.join(lmp, f"C0_I{I}_40x40_seed{s}", "analysis.json")) for s in (1, 2)
         if os.path.exists(os.path.join(lmp, f"C0_I{I}_40x40_seed{s}", "analysis.json"))]
    if not g or not l:
        print(f"I = {I}: missing runs ({len(g)} granmix, {len(l)} LAMMPS)")
        continue
    gm, lm = mean_of_seeds(g), mean_of_seeds(l)
    print(f"\n### I = {I} (granmix {len(g)} seeds, LAMMPS {len(l)} seeds)\n")
    print("| quantity | granmix | LAMMPS | difference | combined σ | difference/σ |")
    print("|---|---|---|---|---|---|")
    for k, label in keys:
        (a, ea), (b, eb) = gm[k], lm[k]
        sigma = math.hypot(ea, eb)
        print(f"| {label} | {a:.4f} ± {ea:.4f} | {b:.4f} ± {eb:.4f} | {a - b:+.4f} | {sigma:.4f} | {(a - b) / sigma:+.1f} |")
        rows.append((I, label, a, ea, b, eb))

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    if rows:
        fig, axes = plt.subplots(1, len(keys), figsize=(3 * len(keys), 3))
        for ax, (_, label) in zip(axes, keys):
            sel = [r for r in rows if r[1] == label]
            x = range(len(sel))
            ax.errorbar([i - 0.1 for i in x], [r[2] for r in sel], [r[3] for r in sel], fmt="o", label="granmix")
            ax.errorbar([i + 0.1 for i in x], [r[4] for r in sel], [r[5] for r in sel], fmt="s", label="LAMMPS")
            ax.set_xticks(list(x))
            ax.set_xticklabels([f"I={r[0]}" for r in sel])
            ax.set_title(label)
        axes[0].legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(figure, dpi=110)
except ImportError:
    pass
