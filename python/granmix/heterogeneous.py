"""granmix.heterogeneous: is the calibrated D(I, C) a *local* law? (issue 10, docs/heterogeneous-flow.md)

The modulated shear cell of `granmix shear --modulation A` has τ(y)/P = μ0 + A cos(2πy/L_y) with a
uniform σ_yy = P, so the local inertial number I(y) varies across the cell. This module compares what
that DEM run measured with the continuum model of `granmix mix` fed by four diffusivity profiles:

  closure             D(I(y), C) of the calibrated closure at the DEM's measured I(y), with its φ(y)
  closure-predictive  the same law with I(y) from the imposed stress alone: μ(I(y), C) = μ0 + A cos,
                      μ0 fixed by the mean of I(y) being the imposed mean I, and φ(y) = φ(I(y), C), both
                      from the rheology the same calibration fitted (a closure without one skips it)
  homogeneous-dem     no fitted law at all: the calibration's own homogeneous DEM cases D_E(I, C),
                      interpolated (linearly in ln I and in C) at the DEM's I(y). It separates the
                      locality question from the fit error of the closure's form at that I
  bagnold             Bagnold's local D = b γ̇(y) d² with the b the same calibration fitted
  constant            one D, the whole cell's Einstein D of the DEM run

The continuum model solves ∂(φc)/∂t = ∂y(φ D ∂y c) (the x-averaged conservative tracer equation of
continuum/transport_problem.hpp). Compared, per bin of the starting height y0:
  * D(y0): the DEM's local D (half the slope of Var(Δy | y0) over the whole cell's Einstein window)
    against the law's D at the bin centre and against the continuum propagator's own D from a thin band
    at y0 over the same window (the propagator also carries the spreading across neighbouring bins);
  * the propagator's mean drift ⟨Δy | y0⟩ at the end of the window against the DEM's;
  * the stripes (4 bands of width L_y/8 coloured at the start of each colouring): growth of the
    variance over the colouring, DEM against continuum.

Units as in the CLI (d = ρ = P = 1: lengths in d, times in t_i, D in d²/t_i, shear rate = I).

    python3 -m granmix.heterogeneous RUN_DIR --closure data/closure_reference.json --out OUT
writes OUT/heterogeneous.json (every compared number with its error), OUT/heterogeneous.png and
OUT/report.html; `granmix compare --dem RUN_DIR --closure FILE --out OUT` runs the same (and `granmix predict
--modulation A` runs the DEM first).
"""

import argparse
import json
import math
import os
import sys
import warnings

import numpy as np

from . import _granmix
from .mixing import mix
from .runs import read_run

LAWS = ("closure", "closure-predictive", "homogeneous-dem", "bagnold", "constant")
# A law "predicts" a DEM number when it is within this fraction of it (the 10% test).
AGREEMENT_FRACTION = 0.10
# Continuum cells across the cell height: 0.1 d, so a thin band (two cells, 0.2 d) has a variance
# w²/12 = 0.003 d², far below the DEM's smallest compared variance (~0.06 d² at the first lag).
CELLS_PER_GRAIN = 10
# Continuum records every this strain; the DEM's lags are interpolated between records (linear, within
# 1e-4 relative for a variance that grows linearly between records 0.05 strain apart).
RECORD_EVERY_STRAIN = 0.05


def _periodic_interpolate(y_bins, values, y_cells, height):
    """Linear interpolation of bin values (at bin centres y_bins) onto y_cells, periodic in height."""
    yp = np.concatenate([y_bins - height, y_bins, y_bins + height])
    vp = np.concatenate([values, values, values])
    return np.interp(y_cells, yp, vp)


def imposed_friction_offset(closure, modulation, inertial_mean, cohesion):
    """μ0 of the modulated cell from its imposed stress alone: with μ(I(y), C) = μ0 + A cos(2πy/L_y), the
    μ0 at which the mean of I(y) over y is the imposed mean I (the Lees–Edwards jump fixes the mean shear
    rate and σ_yy = P everywhere). Raises ValueError when no μ0 keeps every I(y) finite (a plug)."""
    fine = np.cos(2 * math.pi * (np.arange(512) + 0.5) / 512)  # the mean over y, by midpoints

    def mean_inertial(mu0):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return float(np.mean(closure.inertial_number(mu0 + modulation * fine, cohesion)))

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", _granmix.ClosureRangeWarning)  # the yield and limit frictions
        low = float(closure.friction(1e-9, cohesion)) + modulation  # just above yield where τ is lowest
        high = float(closure.friction(1e3, cohesion)) - modulation
    if not low < high or not mean_inertial(low * (1 + 1e-12)) < inertial_mean:
        raise ValueError(f"modulation A = {modulation:g} at C = {cohesion:g}: the closure's rheology predicts a "
                         f"plug (no mu0 gives a mean I of {inertial_mean:g} with I(y) > 0 everywhere)")
    low *= 1 + 1e-12
    for _ in range(200):  # bisection: the mean of I(y) grows with μ0
        mid = 0.5 * (low + high)
        value = mean_inertial(mid)
        if not math.isfinite(value) or value > inertial_mean:
            high = mid
        else:
            low = mid
        if high - low < 1e-14:
            break
    return 0.5 * (low + high)


def flow_at_stress(closure, mu0, modulation, cohesion, y):
    """I(y) and φ(y) where τ/P = μ0 + A cos(2πy/L_y), y the fractions of the height."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", _granmix.ClosureRangeWarning)
        inertial = np.asarray(closure.inertial_number(mu0 + modulation * np.cos(2 * math.pi * np.asarray(y)), cohesion))
        return inertial, np.asarray(closure.packing_fraction(inertial, cohesion))


def flow_from_stress(closure, modulation, inertial_mean, cohesion, y):
    """μ0, I(y) and φ(y) of the modulated cell from its imposed stress alone (imposed_friction_offset,
    flow_at_stress)."""
    mu0 = imposed_friction_offset(closure, modulation, inertial_mean, cohesion)
    return (mu0, *flow_at_stress(closure, mu0, modulation, cohesion, y))


def homogeneous_dem_diffusivity(closure_path, inertial, cohesion):
    """D [d²/t_i] of the calibration's homogeneous DEM cases (closure.json "cases": I, C, D_einstein in
    γ̇d²) at each inertial number: linear in ln I between the sweep's I at each of its C (held at the end
    values outside), then linear in C between the two sweep C around `cohesion`. Raises ValueError when
    the file lists no cases or `cohesion` is outside their C."""
    with open(closure_path) as f:
        cases = json.load(f).get("cases") or []
    if not cases:
        raise ValueError(f"{closure_path}: no homogeneous cases to interpolate (a calibration's closure.json)")
    by_cohesion = {}
    for case in cases:
        by_cohesion.setdefault(float(case["C"]), []).append((float(case["I"]), float(case["D_einstein"])))
    levels = sorted(by_cohesion)
    if not levels[0] <= cohesion <= levels[-1]:
        raise ValueError(f"C = {cohesion:g} is outside the calibration cases' C in [{levels[0]:g}, {levels[-1]:g}]")
    inertial = np.asarray(inertial, dtype=float)

    def at(level):
        points = sorted(by_cohesion[level])
        i = np.array([p[0] for p in points])
        d = np.array([p[1] for p in points])
        return np.interp(np.log(inertial), np.log(i), d) * inertial  # γ̇d² → d²/t_i (γ̇ = I)

    upper = next(k for k, level in enumerate(levels) if level >= cohesion)
    if levels[upper] == cohesion or upper == 0:
        return at(levels[upper])
    low, high = levels[upper - 1], levels[upper]
    weight = (cohesion - low) / (high - low)
    return (1 - weight) * at(low) + weight * at(high)


class Flow:
    """One law's flow: I(y), φ(y), D(y) at the DEM bins and on the continuum cells."""

    def __init__(self, name, description, inertial_bins, phi_bins, diffusivity_bins, diffusivity_cells, phi_cells,
                 mu0=None):
        self.name, self.description, self.mu0 = name, description, mu0
        self.inertial_bins, self.phi_bins = inertial_bins, phi_bins
        self.diffusivity_bins = diffusivity_bins
        self.diffusivity_cells, self.phi_cells = diffusivity_cells, phi_cells


def size_factor(run, closure, size_exponent, size_law="closure", inertial=None):
    """The factor carrying a closure calibrated in a cell of N_y,cal grains across to the run's N_y, at
    the inertial numbers `inertial` (an array; the run's mean I when None, a float then):
    (N_y / N_y,cal)^p with p = size_exponent when given; else, with size_law "closure", the cell-size
    law the closure carries (closure/cell_size_law.hpp: it depends on I and C, docs/finite-size.md; 1
    when it carries none), as granmix mix applies it at the local I; with size_law "none", 1 (the
    closure as calibrated)."""
    params = run.summary["inputs"]["parameters"]
    grains = float(params["grains_y"])
    at = float(params["inertial_number"]) if inertial is None else np.asarray(inertial, float)
    if size_exponent is not None:
        factor = (grains / float(closure.cell.grains_y)) ** float(size_exponent)
    elif size_law == "none":
        factor = 1.0
    elif size_law != "closure":
        raise ValueError(f"size_law = '{size_law}' is invalid; valid values: closure, none")
    elif not closure.has_cell_size_law:
        factor = 1.0
    else:
        cohesion = float(params["cohesion_number"])
        return (float(closure.cell_size_factor(grains, cohesion, float(at))) if inertial is None else
                np.vectorize(lambda i: closure.cell_size_factor(grains, cohesion, float(i)))(at))
    return factor if inertial is None else np.full_like(at, factor)


def law_flows(run, closure_path, law=None, size_exponent=None, predictive=True, size_law="closure"):
    """The laws' flows for a DEM run directory (read_run) and a calibration's closure.json. With
    size_exponent p, every law calibrated in the closure's cell is multiplied by size_factor. The
    predictive law needs the closure's rheology: ValueError (the CLI's message) if it has none, unless
    predictive=False leaves that law out."""
    params = run.summary["inputs"]["parameters"]
    inertial_mean, cohesion = float(params["inertial_number"]), float(params["cohesion_number"])
    modulation = float(params.get("modulation", 0.0))
    height = float(run.attrs["final"]["length_y"])
    profiles = run.summary["profiles"]
    y_bins = np.asarray(profiles["y_over_height"]) * height
    inertial_dem = np.asarray(profiles["inertial_number"]["mean"])
    phi_dem = np.asarray(profiles["packing_fraction"]["mean"])
    ny = int(round(CELLS_PER_GRAIN * height / 2)) * 2
    y_cells = (np.arange(ny) + 0.5) * height / ny
    inertial_cells = _periodic_interpolate(y_bins, inertial_dem, y_cells, height)
    phi_cells = _periodic_interpolate(y_bins, phi_dem, y_cells, height)
    closure = _granmix.load_closure(closure_path, law)
    bagnold = _granmix.load_closure(closure_path, "bagnold")
    factor = size_factor(run, closure, size_exponent, size_law)  # at the mean I, for the record

    def carried(inertial, diffusivity):
        """D carried to the run's cell at the local inertial numbers."""
        return size_factor(run, closure, size_exponent, size_law, inertial) * np.asarray(diffusivity)

    if predictive and not closure.has_rheology:
        closure.friction(inertial_mean, cohesion)  # raises ValueError: "... needs the rheology mu(I, C) ..."
    flows = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", _granmix.ClosureRangeWarning)
        flows["closure"] = Flow("closure", f"{closure.name} at the DEM's I(y), phi(y)", inertial_dem, phi_dem,
                                carried(inertial_dem, closure.D(inertial_dem, cohesion)),
                                carried(inertial_cells, closure.D(inertial_cells, cohesion)), phi_cells)
        if predictive:
            mu0 = imposed_friction_offset(closure, modulation, inertial_mean, cohesion)
            inertial_bins, phi_bins = flow_at_stress(closure, mu0, modulation, cohesion, y_bins / height)
            inertial_c, phi_c = flow_at_stress(closure, mu0, modulation, cohesion, y_cells / height)
            flows["closure-predictive"] = Flow(
                "closure-predictive", f"{closure.name} at I(y), phi(y) from mu(I, C) = {mu0:.4f} + {modulation:g} cos",
                inertial_bins, phi_bins, carried(inertial_bins, closure.D(inertial_bins, cohesion)),
                carried(inertial_c, closure.D(inertial_c, cohesion)), phi_c, mu0=mu0)
        flows["homogeneous-dem"] = Flow(
            "homogeneous-dem", "the calibration's homogeneous DEM D_E(I, C), interpolated at the DEM's I(y)",
            inertial_dem, phi_dem, carried(inertial_dem, homogeneous_dem_diffusivity(closure_path, inertial_dem, cohesion)),
            carried(inertial_cells, homogeneous_dem_diffusivity(closure_path, inertial_cells, cohesion)), phi_cells)
        flows["bagnold"] = Flow("bagnold", f"{bagnold.name} at the DEM's shear rate", inertial_dem, phi_dem,
                                carried(inertial_dem, bagnold.D(inertial_dem, cohesion)),
                                carried(inertial_cells, bagnold.D(inertial_cells, cohesion)), phi_cells)
    d_cell = float(run.summary["diffusion"]["D_einstein"]) * inertial_mean  # γ̇d² → d²/t_i
    flows["constant"] = Flow("constant", f"D = {d_cell:.4g} d^2/t_i, the cell's Einstein D", inertial_dem, phi_dem,
                             np.full_like(y_bins, d_cell), np.full(ny, d_cell), np.ones(ny))
    return flows, y_bins, height, factor


def _continuum(run, flow, height, initial, centres, width, strain):
    """One x-averaged continuum run of the flow: (strain, band_drift, band_variance) arrays."""
    params = run.summary["inputs"]["parameters"]
    ny = len(flow.diffusivity_cells)
    result = mix(diffusivity_profile=flow.diffusivity_cells, packing_fraction=flow.phi_cells,
                 I=float(params["inertial_number"]), C=float(params["cohesion_number"]), strain=strain,
                 grid=(1, ny), height=height, width=float(run.attrs["final"]["length_x"]),
                 record_every=RECORD_EVERY_STRAIN, initial=initial, bands=list(centres), band_width=width)
    return result.strain, result.band_drift, result.band_variance


def _half_slope(times, values, errors, start, end):
    """Half the weighted least-squares slope of values(times) over [start, end] (as the DEM's D(y0))."""
    inside = (times >= start * (1 - 1e-9)) & (times <= end * (1 + 1e-9))
    t, v = times[inside], values[inside]
    w = 1.0 / np.maximum(errors[inside], 1e-300) ** 2 if errors is not None else np.ones_like(t)
    tm = np.sum(w * t) / np.sum(w)
    vm = np.sum(w * v) / np.sum(w)
    return 0.5 * np.sum(w * (t - tm) * (v - vm)) / np.sum(w * (t - tm) ** 2)


def compare(run_dir, closure_path, law=None, size_exponent=None, predictive=True, size_law="closure"):
    """Everything compared, as a JSON-able dict (see the module docstring). size_exponent, size_law:
    size_factor; predictive: law_flows."""
    run = read_run(run_dir)
    if run.kind != "shear" or "local_diffusion/variance" not in run.data:
        raise ValueError(f"{run_dir}: not a granmix shear run with local diffusion (run granmix shear)")
    params = run.summary["inputs"]["parameters"]
    inertial_mean = float(params["inertial_number"])
    flows, y_bins, height, factor = law_flows(run, closure_path, law, size_exponent, predictive, size_law)
    lags = np.asarray(run["local_diffusion/lag_time"])
    variance_dem = np.asarray(run["local_diffusion/variance"])
    variance_dem_err = np.asarray(run["local_diffusion/variance_err"])
    drift_dem = np.asarray(run["local_diffusion/drift"])
    drift_dem_err = np.asarray(run["local_diffusion/drift_err"])
    start = float(np.asarray(run["local_diffusion/fit_start"])[0])
    end = float(np.asarray(run["local_diffusion/fit_end"])[0])
    last = int(np.searchsorted(lags, end * (1 + 1e-9))) - 1  # the last lag inside the window
    d_dem = np.asarray(run["local_diffusion/diffusivity"])
    d_dem_err = np.asarray(run["local_diffusion/diffusivity_err"])
    stripe_strain = np.asarray(run["stripes/strain"])
    stripe_centres = np.asarray(run["stripes/centre"]) * height
    stripe_width = float(run.attrs["stripes"]["width"]) * height
    stripe_var = np.asarray(run["stripes/variance"])
    stripe_var_err = np.asarray(run["stripes/variance_err"])
    stripe_growth_dem = stripe_var[-1] - stripe_var[0]
    stripe_growth_dem_err = np.hypot(stripe_var_err[-1], stripe_var_err[0])
    out = {
        "dem_run": os.path.abspath(run_dir), "closure_file": os.path.abspath(closure_path),
        "inertial_number": inertial_mean, "cohesion_number": float(params["cohesion_number"]),
        "modulation": float(params.get("modulation", 0.0)),
        "grains": f"{params['grains_x']}x{params['grains_y']}", "length_y": height,
        "modulation_measured": run.summary["profiles"]["modulation_measured"],
        "modulation_measured_err": run.summary["profiles"]["modulation_measured_err"],
        "momentum_chi2_per_bin": run.summary["profiles"]["momentum_chi2_per_bin"],
        "agreement_fraction": AGREEMENT_FRACTION,
        "size_exponent": size_exponent, "size_law": "exponent" if size_exponent is not None else size_law,
        "size_factor": factor,
        "units": "y, drift in d; D in d^2/t_i; variance in d^2; lag in t_i",
        "y": y_bins.tolist(), "lag_time": lags.tolist(), "fit_window": [start, end],
        "dem": {"inertial_number": run.summary["profiles"]["inertial_number"]["mean"],
                "inertial_number_err": run.summary["profiles"]["inertial_number"]["err"],
                "packing_fraction": run.summary["profiles"]["packing_fraction"]["mean"],
                "diffusivity": d_dem.tolist(), "diffusivity_err": d_dem_err.tolist(),
                "drift_end": drift_dem[:, last].tolist(), "drift_end_err": drift_dem_err[:, last].tolist(),
                "variance": variance_dem.tolist(), "variance_err": variance_dem_err.tolist(),
                "stripe_centres": stripe_centres.tolist(), "stripe_width": stripe_width,
                "stripe_strain": float(stripe_strain[-1]),
                "stripe_growth": stripe_growth_dem.tolist(), "stripe_growth_err": stripe_growth_dem_err.tolist()},
        "laws": {},
    }
    propagator_strain = float(lags[-1]) * inertial_mean * (1 + 1e-9) + RECORD_EVERY_STRAIN  # every DEM lag
    for name, flow in flows.items():
        law_out = {"description": flow.description, "inertial_number": np.asarray(flow.inertial_bins).tolist(),
                   "packing_fraction": np.asarray(flow.phi_bins).tolist(),
                   "diffusivity_law": np.asarray(flow.diffusivity_bins).tolist()}
        if flow.mu0 is not None:
            law_out["mu0"] = flow.mu0
        # Propagator of a thin band at each bin centre, one run per bin (the moments of a band are only
        # meaningful while its spread is below the band spacing).
        d_prop, drift_end, variance = [], [], []
        for y0 in y_bins:
            strain, drift, var = _continuum(run, flow, height, "band", [y0], 0.0, propagator_strain)
            times = strain / inertial_mean
            v = np.interp(lags, times, var[:, 0] - var[0, 0])  # displacement variance: the band's own width removed
            variance.append(v.tolist())
            d_prop.append(_half_slope(lags, v, variance_dem_err[len(d_prop)], start, end))
            drift_end.append(float(np.interp(lags[last], times, drift[:, 0])))
        law_out["diffusivity_propagator"] = d_prop
        law_out["drift_end"] = drift_end
        law_out["variance"] = variance
        # Each stripe on its own, as the DEM follows each stripe's grains by identity: in one field of
        # four red stripes, the red of a neighbour would enter a stripe's window as it spreads.
        growth = []
        for centre in stripe_centres:
            _, _, var = _continuum(run, flow, height, "band", [centre], stripe_width, float(stripe_strain[-1]))
            growth.append(var[-1, 0] - var[0, 0])
        growth = np.asarray(growth)
        law_out["stripe_growth"] = growth.tolist()
        # Relative deviations from the DEM, with the DEM's relative error beside them.
        law_out["diffusivity_deviation"] = (np.asarray(d_prop) / d_dem - 1).tolist()
        law_out["law_deviation"] = (np.asarray(flow.diffusivity_bins) / d_dem - 1).tolist()
        law_out["stripe_deviation"] = (growth / stripe_growth_dem - 1).tolist()
        law_out["bins_within_agreement"] = int(np.sum(np.abs(law_out["diffusivity_deviation"]) <= AGREEMENT_FRACTION))
        law_out["max_abs_deviation"] = float(np.max(np.abs(law_out["diffusivity_deviation"])))
        law_out["rms_deviation"] = float(np.sqrt(np.mean(np.square(law_out["diffusivity_deviation"]))))
        out["laws"][name] = law_out
    out["dem"]["diffusivity_relative_err"] = (d_dem_err / d_dem).tolist()
    return out


def plot(result, path):
    """Figure: I(y) and φ(y), D(y) of DEM and laws, propagator variance at two bins, stripe growth."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    y = np.asarray(result["y"]) / result["length_y"]
    dem = result["dem"]
    colours = {"closure": "C0", "closure-predictive": "C1", "homogeneous-dem": "C4", "bagnold": "C2", "constant": "C3"}
    fig, axes = plt.subplots(1, 4, figsize=(18, 4.2))
    ax = axes[0]
    ax.errorbar(y, dem["inertial_number"], dem["inertial_number_err"], fmt="ko", ms=4, label="DEM I(y)")
    if "closure-predictive" in result["laws"]:
        ax.plot(y, result["laws"]["closure-predictive"]["inertial_number"], "C1-", label="predicted from stress")
    ax.set_xlabel("y / L_y")
    ax.set_ylabel("I(y)")
    ax.legend(fontsize=7)
    ax.set_title(f"{result['grains']}, I = {result['inertial_number']:g}, C = {result['cohesion_number']:g}, "
                 f"A = {result['modulation']:g}", fontsize=9)
    ax = axes[1]
    ax.errorbar(y, dem["diffusivity"], dem["diffusivity_err"], fmt="ko", ms=4, label="DEM D(y0)")
    for name, law in result["laws"].items():
        ax.plot(y, law["diffusivity_propagator"], "-", color=colours[name], label=f"{name} (propagator)")
        ax.plot(y, law["diffusivity_law"], ":", color=colours[name])
    ax.set_xlabel("y0 / L_y")
    ax.set_ylabel("D [d²/t_i]  (dotted: law at the bin)")
    ax.legend(fontsize=7)
    ax = axes[2]
    lags = np.asarray(result["lag_time"])
    variance = np.asarray(dem["variance"])
    variance_err = np.asarray(dem["variance_err"])
    slow = int(np.argmin(dem["inertial_number"]))
    fast = int(np.argmax(dem["inertial_number"]))
    for k, marker in ((slow, "s"), (fast, "o")):
        ax.errorbar(lags, variance[k], variance_err[k], fmt="k" + marker, ms=4, label=f"DEM y0/L_y = {y[k]:.2f}")
        for name, law in result["laws"].items():
            ax.plot(lags, law["variance"][k], "-", color=colours[name], lw=1)
    ax.axvspan(*result["fit_window"], color="0.9")
    ax.set_xlabel("lag [t_i]")
    ax.set_ylabel("Var(Δy | y0) [d²]")
    ax.legend(fontsize=7)
    ax = axes[3]
    centres = np.asarray(dem["stripe_centres"]) / result["length_y"]
    # One colouring (a short run) gives the stripes no error: drawn without bars.
    ax.errorbar(centres, dem["stripe_growth"], np.nan_to_num(np.asarray(dem["stripe_growth_err"], float), nan=0.0),
                fmt="ko", ms=5, label="DEM")
    for name, law in result["laws"].items():
        ax.plot(centres, law["stripe_growth"], "x", color=colours[name], ms=8, mew=2, label=name)
    ax.set_xlabel("stripe centre / L_y")
    ax.set_ylabel(f"stripe variance growth over {dem['stripe_strain']:.2g} strain [d²]")
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def report(result, directory, figure="heterogeneous.png"):
    """DIR/report.html: the flow, each law's agreement with the DEM's D(y0) and stripes, and the figure
    (written beside it by plot). Numbers to the digits their errors support."""
    import html

    def pct(x):
        return "n/a" if not math.isfinite(x) else f"{100 * x:+.0f}%"

    dem = result["dem"]
    bins = len(result["y"])
    rows = "\n".join(
        f"<tr><td>{html.escape(name)}</td><td>{law['bins_within_agreement']} of {bins}</td>"
        f"<td>{100 * law['rms_deviation']:.0f}%</td><td>{100 * law['max_abs_deviation']:.0f}%</td>"
        f"<td>{pct(law['diffusivity_deviation'][int(np.argmin(dem['inertial_number']))])}</td>"
        f"<td>{pct(law['diffusivity_deviation'][int(np.argmax(dem['inertial_number']))])}</td>"
        f"<td>{', '.join(pct(x) for x in law['stripe_deviation'])}</td>"
        f"<td>{html.escape(law['description'])}</td></tr>"
        for name, law in result["laws"].items())
    i_dem = dem["inertial_number"]
    page = f"""<!DOCTYPE html>
<html><head><meta charset="utf-8"><title>granmix: the closure as a local law, A = {result['modulation']:g}</title>
<style>body{{font-family:sans-serif;max-width:1300px;margin:2em auto}}td,th{{padding:2px 10px;border-bottom:1px solid #ddd;text-align:left}}img{{max-width:100%}}</style>
</head><body>
<h1>The closure as a local law: a modulated shear cell</h1>
<p>DEM {html.escape(result['grains'])} grains, mean I = {result['inertial_number']:g}, C = {result['cohesion_number']:g},
stress modulation A = {result['modulation']:g} (measured {result['modulation_measured']:.3f} ± {result['modulation_measured_err']:.3f};
momentum balance χ²/bin {result['momentum_chi2_per_bin']:.2f}); local I(y) = {min(i_dem):.3f}–{max(i_dem):.3f}.
Each law's continuum propagator from a thin band at y0 is fitted over the DEM's window and compared with the DEM's
local D(y0) (its relative error: median {100 * float(np.median(dem['diffusivity_relative_err'])):.0f}%); a law predicts a bin
when within {100 * result['agreement_fraction']:.0f}%.</p>
<table><tr><th>law</th><th>bins within {100 * result['agreement_fraction']:.0f}%</th><th>rms</th><th>max</th>
<th>slowest bin</th><th>fastest bin</th><th>stripes</th><th>D(y)</th></tr>
{rows}</table>
<img src="{html.escape(figure)}">
<p>Made by granmix.heterogeneous (docs/heterogeneous-flow.md); every number with its error in heterogeneous.json.</p>
</body></html>
"""
    _write_text_atomically(os.path.join(directory, "report.html"), page)


def _write_text_atomically(path, text):
    tmp = f"{path}.tmp.{os.getpid()}"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, path)


def _write_json_atomically(path, doc):
    tmp = f"{path}.tmp.{os.getpid()}"
    with open(tmp, "w") as f:
        json.dump(doc, f, indent=1)
    os.replace(tmp, path)


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python3 -m granmix.heterogeneous",
                                     description="The closure as a local law in a modulated DEM shear cell.")
    parser.add_argument("run", help="a granmix shear run directory (--modulation A)")
    parser.add_argument("--closure", required=True, help="a calibration's closure.json")
    parser.add_argument("--law", default=None, help="paper | free (default: the closure's default)")
    parser.add_argument("--out", required=True,
                        help="output directory (heterogeneous.json, heterogeneous.png, report.html)")
    parser.add_argument("--size-exponent", type=float, default=None,
                        help="p of D ∝ L^p: scale the closure's laws by (N_y/N_y,cal)^p (docs/finite-size.md)")
    parser.add_argument("--size-law", choices=("closure", "none"), default="closure",
                        help="without --size-exponent: carry the closure by the cell-size law it carries "
                             "(closure, as granmix mix does) or use it as calibrated (none)")
    parser.add_argument("--no-predictive", action="store_true",
                        help="leave out the stress-only prediction (for a closure without a rheology)")
    args = parser.parse_args(argv)
    try:
        result = compare(args.run, args.closure, args.law, args.size_exponent, not args.no_predictive, args.size_law)
    except (ValueError, OSError, KeyError) as error:
        print(f"granmix.heterogeneous: {error}", file=sys.stderr)
        return 2
    os.makedirs(args.out, exist_ok=True)
    _write_json_atomically(os.path.join(args.out, "heterogeneous.json"), result)
    plot(result, os.path.join(args.out, "heterogeneous.png"))
    report(result, args.out)
    dem = result["dem"]
    print(f"{result['grains']} I = {result['inertial_number']:g} C = {result['cohesion_number']:g} "
          f"A = {result['modulation']:g} (measured {result['modulation_measured']:.4f} ± "
          f"{result['modulation_measured_err']:.4f}, momentum chi2/bin {result['momentum_chi2_per_bin']:.2f})")
    print("y0/L_y  I_DEM   D_DEM [d^2/t_i]      " + "  ".join(f"{n:>18}" for n in result["laws"]))
    for k, y in enumerate(result["y"]):
        cells = "  ".join(f"{law['diffusivity_propagator'][k]:.4f} ({law['diffusivity_deviation'][k]:+.0%})".rjust(18)
                          for law in result["laws"].values())
        print(f"{y / result['length_y']:6.3f}  {dem['inertial_number'][k]:.4f}  {dem['diffusivity'][k]:.4f} ± "
              f"{dem['diffusivity_err'][k]:.4f}  {cells}")
    for name, law in result["laws"].items():
        stripes = ", ".join(f"{x:+.0%}" for x in law["stripe_deviation"])
        print(f"{name}: {law['bins_within_agreement']}/{len(result['y'])} bins within {AGREEMENT_FRACTION:.0%}, "
              f"rms {law['rms_deviation']:.1%}, max {law['max_abs_deviation']:.1%}; stripes {stripes}")
    print(f"wrote {os.path.join(args.out, 'heterogeneous.json')}, heterogeneous.png and report.html")
    return 0


if __name__ == "__main__":
    sys.exit(main())
