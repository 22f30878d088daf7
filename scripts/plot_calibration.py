#!/usr/bin/python3
"""Figures 2-4 of Macaulay & Rognon from a `granmix calibrate` directory's closure.json.

usage: PYTHONPATH=build/python /usr/bin/python3 scripts/plot_calibration.py DIR   (writes DIR/figures/*.png)

Figure 2: D_einstein/(gamma_dot d^2) against I per cohesion level, with the calibrated law (eq 10,
          fixed exponents, solid), the paper's own fit (eq 10 with its alpha(C), beta(C), dashed) and
          Bagnold's fitted constant (eq 1).
Figure 3: delta_v/(gamma_dot d) and Psi/t_i against I with the -0.5 and -0.75 reference slopes; insets
          alpha(C) and beta(C) with their linear fits (eq 8) and the paper's lines (dashed).
The laws come from the granmix Python package (granmix calibrate puts it on PYTHONPATH): the calibrated
one as granmix.load_closure(closure.json, law="paper") evaluates it, the paper's from granmix.paper
(closure/paper_law.hpp), so eq 10 has one implementation, the C++ one.
Figure 4: D_einstein against the Green-Kubo product delta_v^2 Psi, both in gamma_dot d^2, with the
          unity line (eqs 6, 7).
"""
import json
import pathlib
import sys
import warnings

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import granmix  # noqa: E402

paper = granmix.paper


def by_cohesion(cases):
    levels = {}
    for case in cases:
        levels.setdefault(case["C"], []).append(case)
    return {c: sorted(v, key=lambda k: k["I"]) for c, v in sorted(levels.items())}


def law(closure, inertial, cohesion):
    """D/(gamma_dot d^2) of a granmix.Closure (D in d^2/t_i, shear rate = I), quietly outside its range:
    the lines run a little beyond the calibrated I."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", granmix.ClosureRangeWarning)
        return closure.D(inertial, cohesion) / inertial


def main(directory):
    directory = pathlib.Path(directory)
    closure = json.loads((directory / "closure.json").read_text())
    calibrated = granmix.load_closure(str(directory / "closure.json"), law="paper")  # eq 10, exponents 0.5, 0.75
    figures = directory / "figures"
    figures.mkdir(exist_ok=True)
    levels = by_cohesion(closure["cases"])
    colours = plt.cm.viridis(np.linspace(0.0, 0.9, max(len(levels), 1)))
    i_min, i_max = closure["range"]["I_min"], closure["range"]["I_max"]
    i_line = np.geomspace(i_min / 1.5, i_max * 1.5, 100)
    cell = closure["calibration_cell"]
    cell_text = f'{cell["grains_x"]}x{cell["grains_y"]} grains'

    # Figure 2
    fig, ax = plt.subplots(figsize=(5, 4))
    for colour, (c, cases) in zip(colours, levels.items()):
        i = np.array([k["I"] for k in cases])
        ax.errorbar(i, [k["D_einstein"] for k in cases], yerr=[k["D_einstein_err"] for k in cases], fmt="o",
                    color=colour, label=f"C = {c:g}", capsize=2)
        ax.plot(i_line, law(calibrated, i_line, c), "-", color=colour, lw=1)
        ax.plot(i_line, paper.D(i_line, c), "--", color=colour, lw=0.8)
    ax.plot([], [], "k--", lw=0.8, label="paper (eq 10)")
    bag = closure["bagnold_b"]
    ax.axhline(bag["b"], color="grey", ls=":", label=f'Bagnold b = {bag["b"]:.3g}')
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("inertial number I")
    ax.set_ylabel(r"$D/(\dot\gamma d^2)$")
    ax.set_title(f"Figure 2: diffusivity ({cell_text})\nlines: eq 10, this fit (solid), the paper's (dashed)",
                 fontsize=8)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(figures / "figure2_diffusivity.png", dpi=150)
    plt.close(fig)

    # Figure 3
    fig, axes = plt.subplots(1, 2, figsize=(9, 4))
    for panel, (key, exponent, name, coefficient) in enumerate(
        [("delta_v", paper.delta_v_exponent, r"$\delta v/(\dot\gamma d)$", "alpha"),
         ("psi", paper.psi_exponent, r"$\Psi/t_i$", "beta")]):
        ax = axes[panel]
        for colour, (c, cases) in zip(colours, levels.items()):
            ax.errorbar([k["I"] for k in cases], [k[key] for k in cases], yerr=[k[key + "_err"] for k in cases],
                        fmt="o", color=colour, label=f"C = {c:g}", capsize=2)
        all_values = [k[key] for k in closure["cases"]]
        anchor = np.exp(np.mean(np.log(all_values)))
        i_anchor = np.exp(np.mean(np.log([k["I"] for k in closure["cases"]])))
        ax.plot(i_line, anchor * (i_line / i_anchor) ** (-exponent), "k--", lw=1, label=f"slope -{exponent}")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("inertial number I")
        ax.set_ylabel(name)
        ax.legend(fontsize=7, loc="lower left")
        inset = ax.inset_axes([0.62, 0.62, 0.35, 0.33])
        c_values = [level["C"] for level in closure["per_cohesion"]]
        fit_key = "delta_v" if key == "delta_v" else "psi"
        prefactor = [level["fixed"][fit_key][coefficient] for level in closure["per_cohesion"]]
        prefactor_err = [level["fixed"][fit_key][coefficient + "_err"] for level in closure["per_cohesion"]]
        inset.errorbar(c_values, prefactor, yerr=prefactor_err, fmt="s", ms=3, color="k", capsize=2)
        line = closure[coefficient]
        p0, p1 = (line["a0"], line["a1"]) if coefficient == "alpha" else (line["b0"], line["b1"])
        c_line = np.linspace(min(c_values), max(c_values), 10)
        inset.plot(c_line, p0 + p1 * c_line, "-", color="C3", lw=1)
        inset.plot(c_line, paper.alpha(c_line) if coefficient == "alpha" else paper.beta(c_line), "--", color="grey",
                   lw=1)
        inset.set_xlabel("C", fontsize=7)
        inset.set_ylabel(r"$\alpha$" if coefficient == "alpha" else r"$\beta$", fontsize=7)
        inset.tick_params(labelsize=6)
    fig.suptitle(f"Figure 3: velocity fluctuations and their persistence ({cell_text})", fontsize=9)
    fig.tight_layout()
    fig.savefig(figures / "figure3_fluctuations.png", dpi=150)
    plt.close(fig)

    # Figure 4: delta_v^2 Psi in gamma_dot d^2 is (delta_v/(gamma_dot d))^2 * I * Psi/t_i.
    fig, ax = plt.subplots(figsize=(4.5, 4))
    extremes = []
    for colour, (c, cases) in zip(colours, levels.items()):
        green_kubo = np.array([k["delta_v"] ** 2 * k["I"] * k["psi"] for k in cases])
        einstein = np.array([k["D_einstein"] for k in cases])
        ax.errorbar(green_kubo, einstein, yerr=[k["D_einstein_err"] for k in cases], fmt="o", color=colour,
                    label=f"C = {c:g}", capsize=2)
        extremes += list(green_kubo) + list(einstein)
    span = np.array([min(extremes) / 1.5, max(extremes) * 1.5])
    ax.plot(span, span, "k-", lw=1, label="unity")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$\delta v^2\Psi/(\dot\gamma d^2)$")
    ax.set_ylabel(r"$D_{einstein}/(\dot\gamma d^2)$")
    ax.set_title("Figure 4: Einstein vs Green-Kubo", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(figures / "figure4_green_kubo.png", dpi=150)
    plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
