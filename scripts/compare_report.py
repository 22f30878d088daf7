#!/usr/bin/python3
"""Figures and a static HTML report for `granmix compare` / `predict` / `demo`.

Usage: compare_report.py --dem DEM_RUN --continuum MIX_RUN [--bagnold MIX_RUN] --out DIR
Reads DIR/summary.json (the comparison's numbers and inputs, which granmix writes before it runs this
script, from the runs it read with its one summary reader), DEM_RUN/run.h5 (granmix shear) and
MIX_RUN/fields.h5 (granmix mix) for the series and grains. Writes DIR/figures/*.png and DIR/report.html; with --local LOCAL (a local-law comparison: its
heterogeneous.json, heterogeneous.png, report.html) the report gets that second panel.
"""
import argparse
import html
import json
import math
import os

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.collections import EllipseCollection

parser = argparse.ArgumentParser()
parser.add_argument("--dem", required=True)
parser.add_argument("--continuum", required=True)
parser.add_argument("--bagnold")
parser.add_argument("--local", help="a local-law comparison of a modulated cell (granmix compare on a --modulation run), "
                                    "shown as a second panel")
parser.add_argument("--out", required=True)
args = parser.parse_args()
figures = os.path.join(args.out, "figures")
os.makedirs(figures, exist_ok=True)

with open(os.path.join(args.out, "summary.json")) as f:
    comparison = json.load(f)
I = comparison["inputs"]["inertial_number"]
C = comparison["inputs"]["cohesion_number"]
grains_x, grains_y = (int(n) for n in comparison["inputs"]["dem_grains"].split("x"))
grains = grains_x * grains_y

with h5py.File(os.path.join(args.dem, "run.h5"), "r") as f:
    dem = {k: f["mixing/" + k][:] for k in ("strain", "sigma2", "profiles", "mixing_index", "red")}
    diameter = f["final/diameter"][:]
    final_position = f["final/position"][:]
    length_x = f["final"].attrs["length_x"]
    length_y = f["final"].attrs["length_y"]
    final_strain = f["final"].attrs["strain"]
    snapshots = []
    if "mixing/snapshots" in f:
        for key in sorted(f["mixing/snapshots"].keys(), key=int):
            g = f["mixing/snapshots/" + key]
            snapshots.append((g.attrs["strain"], g["position"][:]))


def read_mix(path):
    with h5py.File(os.path.join(path, "fields.h5"), "r") as f:
        return {"strain": f["mixing/strain"][:], "sigma2": f["mixing/sigma2"][:], "profiles": f["mixing/profiles"][:],
                "law": f.attrs["law"], "D": f.attrs["diffusivity"]}


cont = read_mix(args.continuum)
bag = read_mix(args.bagnold) if args.bagnold else None


def at_strain(record, s):
    k = int(np.argmin(np.abs(record["strain"] - s)))
    return record["profiles"][k], record["strain"][k]


bins = dem["profiles"].shape[1]
y = (np.arange(bins) + 0.5) / bins
grains_per_bin = grains / bins
end = min(dem["strain"][-1], cont["strain"][-1])
strains = [s for s in (0.5, 0.25 * end, 0.5 * end, end) if s <= end]

# 1. Profiles: DEM points (binomial error bars) over the continuum lines.
fig, axes = plt.subplots(1, len(strains), figsize=(3.2 * len(strains), 3.4), sharey=True)
for ax, s in zip(np.atleast_1d(axes), strains):
    p_dem, s_dem = at_strain(dem, s)
    err = np.sqrt(np.clip(p_dem * (1 - p_dem), 0.02, None) / grains_per_bin)
    ax.errorbar(y, p_dem, err, fmt="o", ms=3, color="k", label="DEM")
    p_c, _ = at_strain(cont, s_dem)
    ax.plot((np.arange(len(p_c)) + 0.5) / len(p_c), p_c, "r-", label="continuum, closure")
    if bag:
        p_b, _ = at_strain(bag, s_dem)
        ax.plot((np.arange(len(p_b)) + 0.5) / len(p_b), p_b, "b--", label=f"continuum, Bagnold b = {comparison['bagnold_b']:g}")
    ax.set_title(f"strain {s_dem:.2f}")
    ax.set_xlabel("y / L_y")
axes = np.atleast_1d(axes)
axes[0].set_ylabel("red fraction c")
axes[0].legend(fontsize=7)
fig.suptitle(f"Red fraction profiles, I = {I}, C = {C}")
fig.tight_layout()
fig.savefig(os.path.join(figures, "profiles.png"), dpi=110)

# 2. σ²(t).
fig, ax = plt.subplots(figsize=(6, 4))
ax.plot(dem["strain"], dem["sigma2"], "k.", ms=2, label="DEM")
ax.plot(cont["strain"], cont["sigma2"], "r-", label=f"continuum, closure (D = {cont['D'] / I:.3f} γ̇d²)")
if bag:
    ax.plot(bag["strain"], bag["sigma2"], "b--", label=f"continuum, Bagnold (D = {bag['D'] / I:.3f} γ̇d²)")
w0, w1 = comparison["fit_window_strain"]
ax.axvspan(w0, w1, color="0.9", zorder=0, label="D_mix fit window")
ax.axvline(comparison["fickian_from_strain"], color="g", ls=":", label="Fickian onset (DEM MSD)")
if "bagnold_fitted_b" in comparison:
    b = comparison["bagnold_fitted_b"]
    ax.plot(cont["strain"], 2 * b * cont["strain"], "c-.", label=f"Bagnold, fitted b = {b:.3f}")
ax.set_xlabel("strain γ̇t since colouring")
ax.set_ylabel("σ² / d²")
ax.legend(fontsize=7)
ax.set_title(f"Mixing-zone growth, I = {I}, C = {C}")
fig.tight_layout()
fig.savefig(os.path.join(figures, "sigma2.png"), dpi=110)

# 3. The grains, red and blue, like the paper's Figure 1.
views = snapshots[:2] + [(dem["strain"][-1], final_position)]
fig, axes = plt.subplots(1, len(views), figsize=(4 * len(views), 4.2))
red = dem["red"].astype(bool)
for ax, (s, pos) in zip(np.atleast_1d(axes), views):
    colours = np.where(red, "#c0392b", "#2e6fb7")
    ec = EllipseCollection(diameter, diameter, np.zeros_like(diameter), units="xy", offsets=pos[:, :2],
                           offset_transform=ax.transData, facecolors=colours, edgecolors="none")
    ax.add_collection(ec)
    ax.set_xlim(0, length_x)
    ax.set_ylim(0, length_y)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
axes = np.atleast_1d(axes)
for ax, (s, _) in zip(axes, views):
    ax.set_title(f"strain {s:.1f} after colouring")
fig.suptitle(f"Red/blue grains, I = {I}, C = {C} (DEM, {grains} grains)")
fig.tight_layout()
fig.savefig(os.path.join(figures, "grains.png"), dpi=100)

# 4. Profile error over strain.
fig, ax = plt.subplots(figsize=(6, 3.5))
ax.plot(comparison["profile_l2_error"]["strain"], comparison["profile_l2_error"]["value"], "k-")
ax.axvline(comparison["fickian_from_strain"], color="g", ls=":", label="Fickian onset")
ax.set_xlabel("strain")
ax.set_ylabel("RMS(c_DEM − c_continuum)")
ax.legend(fontsize=7)
fig.tight_layout()
fig.savefig(os.path.join(figures, "profile_error.png"), dpi=110)

# Report.
def pct(x):
    return f"{100 * x:+.1f}%"
table = [
    ("Fickian mixing from strain", f"{comparison['fickian_from_strain']:.2f}"),
    ("D_mix fit window (strain)", "{:.2f} – {:.2f}".format(*comparison["fit_window_strain"])),
    ("D_mix DEM / (γ̇d²)", f"{comparison['D_mix_dem']:.4f} ± {comparison['D_mix_dem_err']:.4f}"),
    ("D_mix continuum (closure) / (γ̇d²)", f"{comparison['D_mix_continuum']:.4f}"),
    ("relative error, closure", pct(comparison["relative_error"])),
]
if "D_einstein_dem" in comparison:
    table += [("DEM Einstein D from the MSD of all grains / (γ̇d²)",
               f"{comparison['D_einstein_dem']:.4f} ± {comparison['D_einstein_dem_err']:.4f}"),
              ("relative error of the closure against it", pct(comparison["relative_error_vs_einstein"]))]
table += [
    (f"relative error, Bagnold b = {comparison['bagnold_b']:g}", pct(comparison["bagnold_relative_error"])),
]
if "bagnold_fitted_b" in comparison:
    table.append((f"relative error, Bagnold fitted b = {comparison['bagnold_fitted_b']:.3f}",
                  pct(comparison["bagnold_fitted_relative_error"])))
table += [
    ("profile RMS error before / after the Fickian onset",
     f"{comparison['profile_l2_error']['mean_before_fickian']:.3f} / {comparison['profile_l2_error']['mean_after_fickian']:.3f}"),
    ("ballistic delay of the DEM (strain)", f"{comparison['ballistic_start']['delay_strain']:.2f}"),
]
rows = "\n".join(f"<tr><td>{html.escape(a)}</td><td>{html.escape(b)}</td></tr>" for a, b in table)
images = [n for n in ("grains.png", "profiles.png", "sigma2.png", "profile_error.png") if os.path.exists(os.path.join(figures, n))]

# The second panel: the closure as a local law in a modulated cell.
local_section = ""
if args.local:
    with open(os.path.join(args.local, "heterogeneous.json")) as f:
        local = json.load(f)
    where = os.path.relpath(args.local, args.out)
    bins = len(local["y"])
    i_local = local["dem"]["inertial_number"]
    local_rows = "\n".join(
        f"<tr><td>{html.escape(name)}</td><td>{law['bins_within_agreement']} of {bins}</td>"
        f"<td>{100 * law['rms_deviation']:.0f}%</td><td>{100 * law['max_abs_deviation']:.0f}%</td></tr>"
        for name, law in local["laws"].items())
    local_section = f"""<h2>The closure as a local law: a modulated cell</h2>
<p>DEM {html.escape(local['grains'])} grains, mean I = {local['inertial_number']:g}, C = {local['cohesion_number']:g},
stress modulation A = {local['modulation']:g}, so that the local I(y) spans {min(i_local):.3f}–{max(i_local):.3f}. Each
law's continuum propagator from a thin band at y0 against the DEM's local D(y0), bin by bin
(<a href="{html.escape(where)}/report.html">full comparison</a>; docs/heterogeneous-flow.md for the study):</p>
<table><tr><td>law</td><td>bins within {100 * local['agreement_fraction']:.0f}%</td><td>rms deviation</td><td>max</td></tr>
{local_rows}</table>
<img src="{html.escape(where)}/heterogeneous.png">"""
page = f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>granmix: continuum vs DEM, I = {I}, C = {C}</title>
<style>body{{font-family:sans-serif;max-width:1100px;margin:2em auto}}td{{padding:2px 12px;border-bottom:1px solid #ddd}}img{{max-width:100%}}</style>
</head><body>
<h1>Continuum prediction against direct DEM</h1>
<p>Red/blue mixing in the sheared Lees–Edwards cell of the paper's Figure 1 at I = {I}, C = {C}:
DEM ({grains} grains) against the finite-volume model with the law <code>{html.escape(str(cont['law']))}</code>
{f"and Bagnold's <code>{html.escape(str(bag['law']))}</code>" if bag else ""}. Widths σ² come from the same periodic-erf
fit on both sides; D_mix = ½ dσ²/dt after the ballistic start.</p>
<table>{rows}</table>
{''.join(f'<h3>{n[:-4]}</h3><img src="figures/{n}">' for n in images)}
{local_section}
<p>Made by granmix ({html.escape(comparison['inputs']['version'])}); numbers in summary.json.</p>
</body></html>
"""
with open(os.path.join(args.out, "report.html.tmp"), "w") as f:
    f.write(page)
os.replace(os.path.join(args.out, "report.html.tmp"), os.path.join(args.out, "report.html"))
