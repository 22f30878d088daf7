#!/usr/bin/python3
"""Markdown table of bench/peers/lammps/results/*/analysis.json: one row per run and one per case
(seed mean; error = √(Σ err²)/n_seeds, the standard error of the mean of independent seeds).

Usage: /usr/bin/python3 summarise.py [RESULTS_DIR]
"""
import glob
import json
import math
import os
import re
import sys
from collections import defaultdict

KEYS = [("mu", "μ"), ("phi", "φ"), ("coordination", "Z"), ("sigma_yy_over_P", "σ_yy/P"),
        ("delta_v", "δv [γ̇d]"), ("psi", "Ψ [t_i]"), ("D_einstein", "D_E [γ̇d²]"),
        ("D_green_kubo", "D_GK [γ̇d²]")]


def fmt(v, e):
    if e is None or not math.isfinite(e) or e == 0:
        return f"{v:.4g}"
    digits = max(0, 1 - int(math.floor(math.log10(abs(e)))))
    return f"{v:.{digits}f} ± {e:.{digits}f}"


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "results")
    runs = []
    for path in sorted(glob.glob(os.path.join(root, "*", "analysis.json"))):
        name = os.path.basename(os.path.dirname(path))
        m = re.match(r"(.*)_seed(\d+)$", name)
        runs.append((m.group(1) if m else name, name, json.load(open(path))))
    head = "| run | strain | fit window | " + " | ".join(k[1] for k in KEYS) + " |"
    print(head)
    print("|" + "---|" * (3 + len(KEYS)))
    cases = defaultdict(list)
    for case, name, r in runs:
        cases[case].append(r)
        cells = [fmt(r[k], r.get(k + "_err")) for k, _ in KEYS]
        w = r["fit_window_strain"]
        print(f"| {name} | {r['measured_strain']:.1f} | {w[0]:.2f}–{w[1]:.2f} | " + " | ".join(cells) + " |")
    for case, rs in cases.items():
        if len(rs) < 2:
            continue
        cells = []
        for k, _ in KEYS:
            v = sum(r[k] for r in rs) / len(rs)
            errs = [r.get(k + "_err") for r in rs]
            e = math.sqrt(sum(x * x for x in errs)) / len(rs) if all(x is not None for x in errs) else None
            cells.append(fmt(v, e))
        print(f"| **{case} (mean of {len(rs)} seeds)** | | | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
