#!/usr/bin/python3
"""Table of the mixing validation study (validation/run_mixing_study.sh): continuum + closure vs DEM.
Usage: /usr/bin/python3 validation/summarise_mixing.py [runs_dir]"""
import glob
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "build", "python"))
import granmix  # noqa: E402  (the build tree's package: the one Python reader of granmix's outputs)

runs = sys.argv[1] if len(sys.argv) > 1 else "validation/runs"
rows = []
for path in glob.glob(os.path.join(runs, "mix_I*_C*", "summary.json")):
    s = granmix.read_summary(os.path.dirname(path), kind="compare")
    dem = granmix.read_summary(os.path.join(os.path.dirname(path), "dem"), kind="shear")
    rows.append((s["inputs"]["inertial_number"], s["inputs"]["cohesion_number"], s, dem))
print("| I | C | Fickian from strain | D_mix DEM /(γ̇d²) | D_mix continuum | error | (continuum − DEM)/σ_DEM | Bagnold 0.042 error | Bagnold fitted b error | DEM D_einstein | continuum vs D_einstein | profile RMS before / after onset | DEM homogeneous |")
print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
for I, C, s, dem in sorted(rows, key=lambda r: (r[0], r[1])):
    hom = dem["rheology"].get("homogeneous")
    print(f"| {I} | {C} | {s['fickian_from_strain']:.2f} | {s['D_mix_dem']:.3f} ± {s['D_mix_dem_err']:.3f} | {s['D_mix_continuum']:.3f} | "
          f"{100 * s['relative_error']:+.0f}% | {(s['D_mix_continuum'] - s['D_mix_dem']) / s['D_mix_dem_err']:+.1f} | {100 * s['bagnold_relative_error']:+.0f}% | "
          f"{100 * s.get('bagnold_fitted_relative_error', float('nan')):+.0f}% | "
          f"{s.get('D_einstein_dem', float('nan')):.3f} ± {s.get('D_einstein_dem_err', float('nan')):.3f} | "
          f"{100 * s.get('relative_error_vs_einstein', float('nan')):+.0f}% | "
          f"{s['profile_l2_error']['mean_before_fickian']:.3f} / {s['profile_l2_error']['mean_after_fickian']:.3f} | "
          f"{'n/a (older run)' if hom is None else ('yes' if hom else 'NO')} |")
errors = [abs(r[2]["relative_error"]) for r in rows]
if errors:
    within = sum(e <= 0.2 for e in errors)
    ein = [abs(r[2].get('relative_error_vs_einstein', float('nan'))) for r in rows]
    print(f"against the DEM's Einstein D: {sum(e <= 0.2 for e in ein)} of {len(ein)} within 20%, median {sorted(ein)[len(ein) // 2] * 100:.0f}%")
    sig = [abs((r[2]['D_mix_continuum'] - r[2]['D_mix_dem']) / r[2]['D_mix_dem_err']) for r in rows]
    bag = [abs(r[2]['bagnold_relative_error']) for r in rows]
    print(f"\n{within} of {len(errors)} cases within 20%; median |error| {sorted(errors)[len(errors) // 2] * 100:.0f}%; "
          f"{sum(x <= 2 for x in sig)} of {len(sig)} within 2 DEM standard errors; Bagnold 0.042 off by "
          f"{min(bag) * 100:.0f}–{max(bag) * 100:.0f}% (DEM D is {1 / (1 - min(bag)):.1f}–{1 / (1 - max(bag)):.1f}× larger)")
