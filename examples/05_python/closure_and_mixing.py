#!/usr/bin/python3
"""05 — the granmix Python package: a closure's D(I) for a few C, a continuum mixing run with it, and a
DEM run's sigma^2(t) overlaid, saved as one PNG.

    PYTHONPATH=build/python /usr/bin/python3 examples/05_python/closure_and_mixing.py [--dem RUN_DIR]
        [--closure data/closure_reference.json] [-I 0.1] [-C 0] [--out closure_and_mixing.png]

Without --dem it first runs a small DEM shear cell with the granmix CLI (--granmix, default: the one on
PATH, else build/apps/granmix). Units: d = rho = P = 1, so t_i = 1 and the shear rate is I.
"""

import argparse
import os
import shutil
import subprocess
import tempfile
import warnings

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt
import numpy as np

import granmix

REPOSITORY = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))


def small_dem_run(granmix_cli, inertial, cohesion, out):
    """A 16x16-grain shear cell, 1 strain of transient then 6 measured (a few seconds on one core)."""
    subprocess.run([granmix_cli, "shear", "-I", str(inertial), "-C", str(cohesion), "--grains", "16x16",
                    "--strain", "6", "--transient-strain", "1", "--preparation-time", "10", "--quiet",
                    "--out", out], check=True, stdout=subprocess.DEVNULL)
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--closure", default=os.path.join(REPOSITORY, "data", "closure_reference.json"))
    parser.add_argument("--dem", help="a granmix shear run directory (default: run a small one)")
    parser.add_argument("--granmix", default=shutil.which("granmix") or os.path.join(REPOSITORY, "build", "apps",
                                                                                    "granmix"))
    parser.add_argument("-I", type=float, default=0.1, help="inertial number of the runs (default 0.1)")
    parser.add_argument("-C", type=float, default=0.0, help="cohesion number of the runs (default 0)")
    parser.add_argument("--out", default="closure_and_mixing.png")
    args = parser.parse_args()

    closure = granmix.load_closure(args.closure, law="free")
    print(f"closure {args.closure}: {closure.name}")
    print(f"  calibrated over {closure.range} in a {closure.cell.describe()} cell")

    # D/(shear rate d^2) = D/I against I for a few C; dashed where the closure extrapolates.
    figure, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2))
    inertial = np.geomspace(0.005, 0.5, 200)
    for cohesion in (0.0, 2.0, 5.0, 10.0):
        with warnings.catch_warnings():  # the extrapolated part is drawn on purpose
            warnings.simplefilter("ignore", granmix.ClosureRangeWarning)
            d = closure.D(inertial, cohesion)
        inside = closure.inside_range(inertial, cohesion)
        line, = left.loglog(inertial[inside], d[inside] / inertial[inside], label=f"C = {cohesion:g}")
        left.loglog(inertial[~inside], d[~inside] / inertial[~inside], "--", color=line.get_color())
    left.set(xlabel="inertial number I", ylabel=r"$D/(\dot\gamma d^2)$",
             title=f"closure, law '{closure.law}' (dashed: extrapolated)")
    left.legend()

    # DEM run (given, or a small one), and the continuum model in a cell of the same size.
    with tempfile.TemporaryDirectory() as scratch:
        dem_dir = args.dem or small_dem_run(args.granmix, args.I, args.C, os.path.join(scratch, "dem"))
        dem = granmix.read_run(dem_dir)
        strain = float(dem.strain[-1])
        inputs = dem.summary["inputs"]["parameters"]
        inertial_number, cohesion_number = inputs["inertial_number"], inputs["cohesion_number"]
        with warnings.catch_warnings(record=True) as said:
            warnings.simplefilter("always", granmix.ClosureRangeWarning)
            continuum = granmix.mix(closure, I=inertial_number, C=cohesion_number, strain=strain, like=dem_dir,
                                    record_every=0.1)
        for w in said:
            print(f"  warning: {w.message}")
        right.plot(dem.strain, dem.sigma2, "o", ms=3, label=f"DEM {dem_dir_label(dem)}")
        right.plot(continuum.strain, continuum.sigma2, "-", label=f"continuum, D = {continuum.diffusivity:.3g}")
        right.plot(continuum.strain, 2 * continuum.diffusivity * continuum.time, ":", color="gray",
                   label=r"$2Dt$")
        right.set(xlabel=r"strain $\dot\gamma t$ since the colouring", ylabel=r"$\sigma^2$ [$d^2$]",
                  title=f"mixing width at I = {inertial_number:g}, C = {cohesion_number:g}")
        right.legend()
        # Fickian growth rates after the DEM's ballistic start (strain 1 here): D_mix = slope / 2.
        late = dem.strain >= 1.0
        d_dem = np.polyfit(dem.time[late], dem.sigma2[late], 1)[0] / 2
        print(f"  I = {inertial_number:g}, C = {cohesion_number:g}, {strain:g} strains: D_mix from sigma^2(t) after "
              f"strain 1: DEM {d_dem:.4g}, continuum {continuum.diffusivity:.4g} d^2/t_i "
              f"(DEM Einstein D {dem.summary['diffusion']['D_einstein'] * inertial_number:.4g})")
    figure.tight_layout()
    figure.savefig(args.out, dpi=120)
    print(f"  figure: {args.out}")


def dem_dir_label(run):
    p = run.summary["inputs"]["parameters"]
    return f"{p['grains_x']}x{p['grains_y']}"


if __name__ == "__main__":
    main()
