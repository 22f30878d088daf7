#!/usr/bin/python3
"""Issue 11 part 1: the finite-size study. Reads the archived cases of data/studies/finite-size (and the
L = 100, seed 1 cases of data/studies/paper-scale, the same runs), averages the seeds of each (I, C, L),
fits the candidate laws D(L) = D_inf + a/L, D(L) = a + b ln L, D(L) = D_40 (L/40)^p and
D(L) = D_inf/(1 + (xi/L)^q) with their errors and chi2, chooses per series the form the cell-size law
carries (choose_form), and draws D, Psi, delta_v, mu, phi against L and the VACF tails. Prints markdown tables; writes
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
sys.path.insert(0, os.path.join(ROOT, "build", "python"))
import granmix  # noqa: E402  (the law is written, and evaluated, by the library's own definitions)

# A cell side [grains] so large that r/N and (xi/N)^q of the fitted series are below 1e-9: the law's
# factor to it is D_inf/D(N_cal).
UNBOUNDED_CELL = 1e12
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


def seed_average(values, widen=1.0):
    """Weighted mean of (value, err) over seeds; the error is the larger of the propagated error (each
    run's error times `widen`) and the seeds' standard error (so scatter beyond the stated errors is not
    hidden)."""
    v = np.array([x for x, _ in values])
    e = np.array([s for _, s in values])
    w = 1.0 / e**2
    mean = float(np.sum(w * v) / np.sum(w))
    err = widen * float(1.0 / math.sqrt(np.sum(w)))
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


def limit_table(law_path, entries, fits):
    """Prints the L -> infinity closure where a series converges, D_inf/D(N_cal), from granmix's own
    evaluation of the written law (its factor to UNBOUNDED_CELL, with its error)."""
    print("\nWhere D converges (the chosen form is 'converging' or 'saturating'): D_inf/D(N) for the 40x40 and "
          "100x100 calibration cells; where it does not, the last two sizes:\n")
    print("| I | C | form | D_∞/(γ̇d²) | D_∞/D(40) | D_∞/D(100) | D(L_max)/D(L_prev) |")
    print("|---|---|---|---|---|---|---|")
    written = granmix.load_cell_size_law(law_path)
    for entry in entries:
        v = fits[f"I{entry['I']:g}_C{entry['C']:g}"]
        sizes, values, errors = v["L"], v["D_E/(γ̇d²)"]["values"], v["D_E/(γ̇d²)"]["errors"]
        last = values[-1] / values[-2]
        last_err = last * math.hypot(errors[-1] / values[-1], errors[-2] / values[-2])
        step = f"{last:.3f} ± {last_err:.3f} ({sizes[-2]} → {sizes[-1]})"
        if entry["law"] == "power":
            print(f"| {entry['I']:g} | {entry['C']:g} | power, p = {entry['shape']:.3f} | — (no limit in the form) | — | — "
                  f"| {step} |")
            continue
        to = [f"{written.factor(UNBOUNDED_CELL, entry['C'], entry['I'], n):.3f} ± "
              f"{written.factor_err(UNBOUNDED_CELL, entry['C'], entry['I'], n):.3f}" for n in (40, 100)]
        if entry["law"] == "converging":
            form, limit = "converging", v["D_E/(γ̇d²)"]["inverse_L"]
        else:
            form = f"saturating, ξ = {entry['shape']:.3g}, q = {entry['exponent']:.3g}"
            limit = v["D_E/(γ̇d²)"]["saturating_L"]
        print(f"| {entry['I']:g} | {entry['C']:g} | {form} | {limit['D_inf']:.4g} ± {limit['D_inf_err']:.2g} | "
              f"{to[0]} | {to[1]} | {step} |")


def sweep_check(law_path):
    """The law against two sweeps it was not fitted to as a whole: every (I, C) where both the 40x40
    reference sweep and the 100x100 paper-scale sweep shear homogeneously, the measured
    D_E(100)/D_E(40) against the law's factor (granmix's own evaluation of the written law). Returns the
    rows (I, C, measured, error, law, law error)."""
    law = granmix.load_cell_size_law(law_path)
    small = {r["case"]: r["summary"] for r in map(lambda p: json.load(open(p)),
                                                  glob.glob(os.path.join(ROOT, "data/studies/reference-40x40/*.json")))}
    large = {r["case"]: r["summary"] for r in map(lambda p: json.load(open(p)),
                                                  glob.glob(os.path.join(ROOT, "data/studies/paper-scale/*.json")))}
    rows = []
    for name in sorted(set(small) & set(large), key=lambda n: tuple(float(x) for x in re.findall(r"[\d.]+", n))):
        a, b = small[name], large[name]
        if not (a["rheology"]["homogeneous"] and b["rheology"]["homogeneous"]):
            continue
        inertial = a["inputs"]["parameters"]["inertial_number"]
        cohesion = a["inputs"]["parameters"]["cohesion_number"]
        (d40, e40), (d100, e100) = value({"summary": a}, ("diffusion", "D_einstein")), value({"summary": b}, ("diffusion", "D_einstein"))
        ratio = d100 / d40
        err = ratio * math.hypot(e40 / d40, e100 / d100)
        small_grains, large_grains = (s["inputs"]["parameters"]["grains_y"] for s in (a, b))
        rows.append((inertial, cohesion, ratio, err, law.factor(large_grains, cohesion, inertial, small_grains)))
    print("\nThe law against the two sweeps (D_E of the 100x100 paper-scale case over the 40x40 reference case,"
          " seed 1 each; both homogeneous):\n")
    print("| I | C | measured D_E(100)/D_E(40) | law | (law − measured)/σ |")
    print("|---|---|---|---|---|")
    for inertial, cohesion, ratio, err, factor in rows:
        print(f"| {inertial:g} | {cohesion:g} | {ratio:.3f} ± {err:.3f} | {factor:.3f} | {(factor - ratio) / err:+.1f} |")
    return rows


def saturating(L, coef):
    """D(L) = D_inf / (1 + (xi/L)^q): a power law L^q in cells well below xi grains, converged above."""
    d_inf, xi, q = coef
    return d_inf / (1.0 + (xi / L) ** q)


def saturating_fit(x, y, e):
    """Weighted least squares of the saturating form (Levenberg-Marquardt, numerical Jacobian, started from
    a grid over xi and q with D_inf solved linearly); errors from the covariance, scaled by sqrt(chi2/nu)
    when it exceeds 1. Returns (coef, err, chi2, nu, cov) or None when the fit does not settle."""
    def residual(c):
        return (saturating(x, c) - y) / e

    best = None
    for xi in np.geomspace(2.0, 2000.0, 40):
        for q in np.linspace(0.2, 4.0, 39):
            shape = 1.0 / (1.0 + (xi / x) ** q)
            d_inf = float(np.sum(shape * y / e**2) / np.sum(shape**2 / e**2))
            chi2 = float(np.sum(residual((d_inf, xi, q)) ** 2))
            if best is None or chi2 < best[0]:
                best = (chi2, np.array([d_inf, xi, q]))
    coef, damping = best[1], 1e-3
    for _ in range(200):
        r = residual(coef)
        jac = np.column_stack([(residual(coef + h) - r) / h[k] for k, h in
                               enumerate(np.diag(np.maximum(np.abs(coef), 1e-6) * 1e-6))])
        step = np.linalg.solve(jac.T @ jac + damping * np.diag(np.diag(jac.T @ jac)), -jac.T @ r)
        trial = coef + step
        if trial[1] > 0 and trial[2] > 0 and np.sum(residual(trial) ** 2) < np.sum(r**2):
            coef, damping = trial, damping / 3
            if np.max(np.abs(step / coef)) < 1e-10:
                break
        else:
            damping *= 5
    r = residual(coef)
    jac = np.column_stack([(residual(coef + h) - r) / h[k] for k, h in
                           enumerate(np.diag(np.maximum(np.abs(coef), 1e-6) * 1e-6))])
    chi2, nu = float(np.sum(r**2)), len(x) - 3
    try:
        cov = np.linalg.inv(jac.T @ jac)
    except np.linalg.LinAlgError:
        return None
    if nu > 0 and chi2 / nu > 1:
        cov *= chi2 / nu
    return coef, np.sqrt(np.diag(cov)), chi2, nu, cov


def seed_scatter(data):
    """How far seeds of one (I, C, L) scatter beyond their stated errors: chi2/nu of their D_E about the
    weighted mean, per group with two or more seeds, and the pooled value (1 when the errors are right)."""
    pooled_chi2, pooled_nu, rows = 0.0, 0, []
    for group in sorted({(i, c, L) for i, c, L, _ in data}):
        runs = [value(r, ("diffusion", "D_einstein")) for (i, c, L, _), r in data.items() if (i, c, L) == group]
        if len(runs) < 2:
            continue
        v = np.array([x for x, _ in runs])
        e = np.array([x for _, x in runs])
        mean = np.sum(v / e**2) / np.sum(1 / e**2)
        chi2 = float(np.sum(((v - mean) / e) ** 2))
        pooled_chi2 += chi2
        pooled_nu += len(v) - 1
        rows.append(f"I = {group[0]:g}, C = {group[1]:g}, L = {group[2]}: {chi2:.1f}/{len(v) - 1}")
    if not pooled_nu:
        return 1.0
    print(f"\nSeed scatter of D_E beyond the stated errors (chi2/nu about the weighted mean): pooled "
          f"{pooled_chi2:.1f}/{pooled_nu} = {pooled_chi2 / pooled_nu:.2f}, so one run's error understates "
          f"the run-to-run scatter by a factor {math.sqrt(max(1.0, pooled_chi2 / pooled_nu)):.2f}; " + "; ".join(rows))
    return max(1.0, pooled_chi2 / pooled_nu)


def chi2_survival(chi2, dof):
    """P(χ²_ν > chi2) for an integer ν >= 1 (closed forms of the regularised upper gamma function)."""
    if dof < 1 or dof != int(dof):
        raise ValueError(f"chi2_survival: dof = {dof} is invalid; valid: an integer >= 1")
    half = chi2 / 2.0
    if dof % 2 == 0:
        return math.exp(-half) * sum(half**j / math.factorial(j) for j in range(dof // 2))
    term, total = math.sqrt(chi2) * math.exp(-half) * math.sqrt(2.0 / math.pi), 0.0
    for j in range(1, (dof - 1) // 2 + 1):
        total += term
        term *= chi2 / (2 * j + 1)
    return math.erfc(math.sqrt(half)) + total


# The forms a cell-size law may take (closure/cell_size_law.hpp), with their number of coefficients in D(L).
FORM_COEFFICIENTS = {"power": 2, "converging": 2, "saturating": 3}
ACCEPT_P_VALUE = 0.05  # a form is rejected when its chi2 (with seed-scatter errors) has p below this


def choose_form(candidates):
    """The form a series carries: the simplest one (fewest coefficients, then the lowest chi2/nu) that the
    data do not reject (p >= ACCEPT_P_VALUE, the fits' errors already widened by the seed scatter); when
    every form is rejected, the lowest chi2/nu. candidates: {law: (chi2, dof)}."""
    def accepted(law):
        chi2, dof = candidates[law]
        return dof > 0 and chi2_survival(chi2, dof) >= ACCEPT_P_VALUE
    pool = [law for law in candidates if accepted(law)] or list(candidates)
    return min(pool, key=lambda law: (FORM_COEFFICIENTS[law] if accepted(law) else 0,
                                      candidates[law][0] / max(candidates[law][1], 1)))


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out-json", default=os.path.join(ROOT, "data/studies/finite_size_fits.json"))
    parser.add_argument("--figures", default=os.path.join(ROOT, "docs/figures"))
    parser.add_argument("--out-law", default=os.path.join(ROOT, "data/cell_size_law.json"),
                        help="the cell-size law a closure carries (granmix calibrate --cell-size-law FILE)")
    args = parser.parse_args()
    data = cases()
    if not data:
        sys.exit("finite_size.py: no archived cases (validation/archive_cases.py finite-size validation/runs/fs)")
    # Cases whose shear is not homogeneous (summary rheology.homogeneous: local shear rates outside
    # [0.5, 2] of the mean) are not the homogeneous flow the law is about: listed, left out of the series.
    banded = {k: r for k, r in data.items() if not r["summary"]["rheology"]["homogeneous"]}
    if banded:
        print("Left out, shear not homogeneous:")
        for (i, c, L, seed), r in sorted(banded.items()):
            rh = r["summary"]["rheology"]
            print(f"  I = {i:g}, C = {c:g}, L = {L}, seed {seed}: local shear rate "
                  f"{rh['local_shear_rate_min']:.2f}-{rh['local_shear_rate_max']:.2f} x the mean")
        data = {k: r for k, r in data.items() if k not in banded}
    # A series needs at least two cell sizes to say anything about L (the paper-scale sweep's cases
    # at other (I, C) are archived beside them with one size each).
    groups = sorted(g for g in {(i, c) for i, c, _, _ in data}
                    if len({L for i, c, L, _ in data if (i, c) == g}) >= 2)
    scatter = seed_scatter(data)
    fits = {}
    os.makedirs(args.figures, exist_ok=True)
    quantities_fig, axes = plt.subplots(2, 3, figsize=(14, 8))
    colours = {}
    for (inertial, cohesion) in groups:
        sizes = sorted({L for i, c, L, _ in data if (i, c) == (inertial, cohesion)})
        print(f"\n### I = {inertial}, C = {cohesion}\n")
        print("| L | seeds | strains | " + " | ".join(label for _, label in QUANTITIES) + " |")
        print("|---|---|---|" + "---|" * len(QUANTITIES))
        table = {}
        # The fits weigh each cell by its error with every run's error widened by the pooled seed scatter
        # (the larger of that and the seeds' standard error), so that their chi2 judge the forms against
        # the run-to-run scatter the data show, not against errors known to be small.
        fit_errors = {}
        for L in sizes:
            runs = [r for (i, c, l, s), r in sorted(data.items()) if (i, c, l) == (inertial, cohesion, L)]
            row = {}
            for path, label in QUANTITIES:
                row[label] = seed_average([value(r, path) for r in runs])
            table[L] = row
            fit_errors[L] = {label: seed_average([value(r, path) for r in runs], math.sqrt(scatter))[1]
                             for path, label in QUANTITIES[:2]}  # D_E and D_GK
            strain = runs[0]["summary"]["inputs"]["parameters"]["measure_strain"]
            cells = " | ".join(f"{m:.4g} ± {e:.2g}" for m, e in row.values())
            print(f"| {L} | {len(runs)} | {strain:g} | {cells} |")
        key = f"I{inertial:g}_C{cohesion:g}"
        fits[key] = {"I": inertial, "C": cohesion, "L": sizes}
        for _, name in QUANTITIES[:2]:  # D_E and D_GK
            x = np.array(sizes, float)
            y = np.array([table[L][name][0] for L in sizes])
            e = np.array([fit_errors[L][name] for L in sizes])
            fits[key][name] = {"values": y.tolist(), "errors": [table[L][name][1] for L in sizes],
                               "fit_errors": e.tolist()}
            if len(x) < 3:
                continue
            inv, inv_err, inv_chi2, inv_nu, inv_cov = weighted_fit(x, y, e, [lambda t: np.ones_like(t), lambda t: 1 / t])
            log, log_err, log_chi2, log_nu, _ = weighted_fit(x, y, e, [lambda t: np.ones_like(t), np.log])
            # The converging law's shape r = a/D_inf [grains] (D = D_inf (1 + r/L)), its error from the covariance.
            r = inv[1] / inv[0]
            r_err = abs(r) * math.sqrt(max(0.0, inv_cov[1, 1] / inv[1] ** 2 + inv_cov[0, 0] / inv[0] ** 2
                                           - 2 * inv_cov[0, 1] / (inv[0] * inv[1])))
            fits[key][name]["inverse_L"] = {"D_inf": inv[0], "D_inf_err": inv_err[0], "a": inv[1], "a_err": inv_err[1],
                                           "r": r, "r_err": r_err, "chi2": inv_chi2, "dof": inv_nu}
            fits[key][name]["log_L"] = {"a": log[0], "a_err": log_err[0], "b": log[1], "b_err": log_err[1],
                                       "chi2": log_chi2, "dof": log_nu}
            # Power law, fitted as a line in ln D against ln(L/40) (relative errors e/D).
            power, power_err, power_chi2, power_nu, _ = weighted_fit(
                np.log(x / 40.0), np.log(y), e / y, [lambda t: np.ones_like(t), lambda t: t])
            fits[key][name]["power_L"] = {"D_40": math.exp(power[0]), "D_40_err": math.exp(power[0]) * power_err[0],
                                         "p": power[1], "p_err": power_err[1], "chi2": power_chi2, "dof": power_nu}
            sat = saturating_fit(x, y, e) if len(x) >= 4 else None
            if sat is not None:
                coef, err, chi2, nu, cov = sat
                # Determined: xi and q each known to better than 100% and q in the law's range (0, 4].
                fits[key][name]["saturating_L"] = {
                    "D_inf": coef[0], "D_inf_err": err[0], "xi": coef[1], "xi_err": err[1], "q": coef[2],
                    "q_err": err[2], "xi_q_correlation": float(cov[1, 2] / (err[1] * err[2])), "chi2": chi2,
                    "dof": nu, "determined": bool(err[1] < coef[1] and err[2] < coef[2] and coef[2] <= 4.0 and nu > 0)}
                print(f"\n{name}: D_inf/(1 + (xi/L)^q): D_inf = {coef[0]:.4g} ± {err[0]:.2g}, xi = {coef[1]:.4g} ± "
                      f"{err[1]:.2g}, q = {coef[2]:.3g} ± {err[2]:.2g}, chi2/nu = {chi2:.2f}/{nu}", end="")
            print(f"\n{name}: D_40 (L/40)^p: D_40 = {math.exp(power[0]):.4g} ± {math.exp(power[0]) * power_err[0]:.2g}, "
                  f"p = {power[1]:.3f} ± {power_err[1]:.2g}, chi2/nu = {power_chi2:.2f}/{power_nu}")
            print(f"{name}: D_inf + a/L: D_inf = {inv[0]:.4g} ± {inv_err[0]:.2g}, a = {inv[1]:.4g} ± {inv_err[1]:.2g}, "
                  f"chi2/nu = {inv_chi2:.2f}/{inv_nu};  a + b ln L: a = {log[0]:.4g} ± {log_err[0]:.2g}, "
                  f"b = {log[1]:.4g} ± {log_err[1]:.2g}, chi2/nu = {log_chi2:.2f}/{log_nu}")
        for ax, (path, label) in zip(axes.flat, QUANTITIES):
            x = np.array(sizes, float)
            y = np.array([table[L][label][0] for L in sizes])
            e = np.array([table[L][label][1] for L in sizes])
            drawn = ax.errorbar(x, y, e, marker="o", capsize=3, label=f"I = {inertial:g}, C = {cohesion:g}")
            colours[(inertial, cohesion)] = drawn[0].get_color()
            ax.set_xscale("log")
            ax.set_xlabel("L (grains across)")
            ax.set_ylabel(label)
    quantities_axes = axes

    # VACF tails against L.
    columns = min(4, len(groups))
    rows = -(-len(groups) // columns)
    fig, axes = plt.subplots(rows, columns, figsize=(4.5 * columns, 3.8 * rows), squeeze=False)
    for ax in axes.flat[len(groups):]:
        ax.set_visible(False)
    for ax, (inertial, cohesion) in zip(axes.flat, groups):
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
    # The cell-size law: one entry per (I, C) series with at least 3 sizes, in the form its own D_E data
    # chose (choose_form: the power law and the converging D_inf + a/L have two coefficients, the
    # saturating D_inf/(1 + (xi/L)^q) three, and is a candidate only where its fit determines xi and q),
    # sorted by I then C (closure/cell_size_law.hpp).
    entries = []
    print(f"\nThe cell-size law (per series, the simplest form of D_E not rejected at p >= {ACCEPT_P_VALUE}, each run's "
          f"error widened by the seed scatter ×{math.sqrt(scatter):.2f}; else the lowest chi2/nu):")
    for v in sorted(fits.values(), key=lambda v: (v["I"], v["C"])):
        fit = v["D_E/(γ̇d²)"]
        if "power_L" not in fit:
            continue
        power, inverse, sat = fit["power_L"], fit["inverse_L"], fit.get("saturating_L")
        candidates = {"power": (power["chi2"], power["dof"]), "converging": (inverse["chi2"], inverse["dof"])}
        if sat is not None and sat["determined"]:
            candidates["saturating"] = (sat["chi2"], sat["dof"])
        law = choose_form(candidates)
        if law == "power":
            entry = {"law": "power", "shape": power["p"], "shape_err": power["p_err"]}
        elif law == "converging":
            entry = {"law": "converging", "shape": inverse["r"], "shape_err": inverse["r_err"]}
        else:
            entry = {"law": "saturating", "shape": sat["xi"], "shape_err": sat["xi_err"], "exponent": sat["q"],
                     "exponent_err": sat["q_err"], "correlation": sat["xi_q_correlation"]}
        entry["chi2_per_dof"] = candidates[law][0] / candidates[law][1]
        others = ", ".join(f"{other} chi2 {chi2:.2f}/{dof} (p {chi2_survival(chi2, dof):.2g})"
                           for other, (chi2, dof) in candidates.items() if other != law)
        entries.append({"I": v["I"], "C": v["C"], **entry, "grains": [min(v["L"]), max(v["L"])]})
        shape = {"power": "p", "converging": "r", "saturating": "xi"}[law]
        extra = (f", q = {entry['exponent']:.3f} ± {entry['exponent_err']:.3f} (correlation {entry['correlation']:+.2f})"
                 if law == "saturating" else "")
        chi2, dof = candidates[law]
        print(f"  I = {v['I']:g}, C = {v['C']:g}, L = {v['L']}: {law}, {shape} = {entry['shape']:.3f} ± "
              f"{entry['shape_err']:.3f}{extra}, chi2/nu = {chi2:.2f}/{dof} (p {chi2_survival(chi2, dof):.2g}); "
              f"{others}")
    # The D_E panel carries each series' chosen form (dashed), fitted to that series, over its cells.
    for entry in entries:
        fit = fits[f"I{entry['I']:g}_C{entry['C']:g}"]["D_E/(γ̇d²)"]
        grid = np.geomspace(entry["grains"][0], entry["grains"][1], 100)
        if entry["law"] == "power":
            curve = fit["power_L"]["D_40"] * (grid / 40.0) ** entry["shape"]
        elif entry["law"] == "converging":
            curve = fit["inverse_L"]["D_inf"] + fit["inverse_L"]["a"] / grid
        else:
            sat = fit["saturating_L"]
            curve = saturating(grid, (sat["D_inf"], sat["xi"], sat["q"]))
        quantities_axes.flat[0].plot(grid, curve, "--", lw=1, color=colours[(entry["I"], entry["C"])])
    quantities_axes.flat[0].set_title("D_E with each series' law (dashed)", fontsize=9)
    for ax in quantities_axes.flat:
        ax.legend(fontsize=7)
    quantities_fig.tight_layout()
    quantities_fig.savefig(os.path.join(args.figures, "finite_size_quantities.png"), dpi=110)
    law = {"cell_size_law": {
        "form": granmix.cell_size_law_form,
        "series": entries,
        "source": "validation/finite_size.py, fits of D_einstein against the cell side (docs/finite-size.md)"}}
    tmp = args.out_law + ".tmp"
    with open(tmp, "w") as f:
        json.dump(law, f, indent=1)
    os.replace(tmp, args.out_law)
    limit_table(args.out_law, entries, fits)
    sweep_check(args.out_law)
    print(f"\nfits in {os.path.relpath(args.out_json, ROOT)}; figures finite_size_quantities.png, finite_size_vacf.png")


if __name__ == "__main__":
    main()
