"""granmix.heterogeneous and the variable-flow continuum through granmix.mix: the modulated cell's local-law
comparison on a tiny DEM run, checked against facts that hold whatever the DEM's noise."""

import json
import warnings

import numpy as np
import pytest

import granmix
import granmix.heterogeneous as het
from conftest import cli_error_message, size_factor_by_hand

# The propagator of a constant D (no packing gradient) spreads as exactly 2Dt; its fitted half-slope
# over the DEM's lags differs from D only by the time discretisation (rtol 1e-6 of the integrator) and
# the interpolation between records 0.05 strain apart: 1e-3 covers both with room.
CONSTANT_PROPAGATOR_RTOL = 1e-3


@pytest.fixture(scope="module")
def tiny_modulated(run_cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("het") / "shear"
    run_cli("shear", "--grains", "16x16", "-I", 0.1, "--modulation", 0.04, "--strain", 2, "--transient-strain", 1,
            "--preparation-time", 10, "--out", out, "--quiet", check=True)
    return out


def test_flow_from_stress_keeps_the_mean_inertial_number(reference_closure):
    closure = granmix.load_closure(reference_closure, law="free")
    assert closure.has_rheology  # the shipped reference closure carries mu(I, C), phi(I, C)
    y = (np.arange(512) + 0.5) / 512
    warnings.simplefilter("ignore", granmix.ClosureRangeWarning)  # A = 0.085 reaches I = 0.0199 at C = 0
    for cohesion, modulation in ((0.0, 0.085), (4.0, 0.04)):
        mu0, inertial, phi = het.flow_from_stress(closure, modulation, 0.1, cohesion, y)
        assert np.mean(inertial) == pytest.approx(0.1, rel=1e-9)
        # tau/P = mu0 + A cos: the friction of each I(y) is the imposed stress.
        np.testing.assert_allclose(closure.friction(inertial, cohesion), mu0 + modulation * np.cos(2 * np.pi * y),
                                   rtol=1e-12)
        np.testing.assert_allclose(phi, closure.packing_fraction(inertial, cohesion), rtol=1e-14)
        assert inertial[0] > 0.1 > inertial[256]  # fastest where tau is highest (y = 0), slowest at mid-height
    _, uniform, _ = het.flow_from_stress(closure, 0.0, 0.1, 0.0, y)
    np.testing.assert_allclose(uniform, 0.1, rtol=1e-9)
    with pytest.raises(ValueError, match="plug"):
        het.flow_from_stress(closure, 0.5, 0.05, 0.0, y)


def test_homogeneous_dem_law_reproduces_its_cases(reference_closure):
    doc = json.load(open(reference_closure))
    for case in doc["cases"]:
        d = het.homogeneous_dem_diffusivity(reference_closure, [case["I"]], case["C"])[0]
        assert d == pytest.approx(case["D_einstein"] * case["I"], rel=1e-12)  # gamma_dot d^2 -> d^2/t_i
    with pytest.raises(ValueError, match="outside"):
        het.homogeneous_dem_diffusivity(reference_closure, [0.1], 20.0)


def test_compare_on_a_tiny_modulated_run(tiny_modulated, reference_closure):
    result = het.compare(tiny_modulated, reference_closure, "free")
    bins = len(result["y"])
    assert set(result["laws"]) == set(het.LAWS)
    for law in result["laws"].values():
        assert len(law["diffusivity_propagator"]) == len(law["drift_end"]) == bins
        assert np.shape(law["variance"]) == (bins, len(result["lag_time"]))
        assert len(law["stripe_growth"]) == len(result["dem"]["stripe_centres"])
    constant = result["laws"]["constant"]
    d_cell = constant["diffusivity_law"][0]
    np.testing.assert_allclose(constant["diffusivity_propagator"], d_cell, rtol=CONSTANT_PROPAGATOR_RTOL)
    np.testing.assert_allclose(constant["drift_end"], 0.0, atol=1e-9)  # uniform D and phi: no drift
    # The stripe variance of a constant D grows by 2 D t over the colouring.
    t = result["dem"]["stripe_strain"] / result["inertial_number"]
    np.testing.assert_allclose(constant["stripe_growth"], 2 * d_cell * t, rtol=CONSTANT_PROPAGATOR_RTOL)


def test_the_closure_is_carried_to_the_runs_cell_by_its_own_size_law(tiny_modulated, reference_closure):
    """By default (size_law="closure", as granmix mix and granmix compare) every closure-derived law is
    scaled by the cell-size law the closure carries, at the local I (the law depends on I: each
    measured series has its own form, a power law, a converging 1 + r/N or a saturating
    1/(1 + (xi/N)^q), checked here from
    closure.json at two measured points); with size_law="none" the closure is used as calibrated. The constant law (the run's own D)
    is not scaled."""
    doc = json.load(open(reference_closure))
    calibration_grains = doc["calibration_cell"]["grains_y"]
    series = {(e["I"], e["C"]): e for e in doc["cell_size_law"]["series"]}
    closure = granmix.load_closure(reference_closure, "free")

    for inertial in (0.02, 0.1):
        assert closure.cell_size_factor(16, 0.0, inertial) == pytest.approx(
            size_factor_by_hand(series[(inertial, 0.0)], 16, calibration_grains), rel=1e-12)
    carried = het.compare(tiny_modulated, reference_closure, "free")
    plain = het.compare(tiny_modulated, reference_closure, "free", size_law="none")
    assert carried["size_law"] == "closure" and plain["size_law"] == "none" and plain["size_factor"] == 1.0
    assert carried["size_factor"] == pytest.approx(closure.cell_size_factor(16, 0.0, 0.1), rel=1e-12)
    local = np.array([closure.cell_size_factor(16, 0.0, i) for i in carried["dem"]["inertial_number"]])
    for name in ("closure", "homogeneous-dem", "bagnold"):
        np.testing.assert_allclose(np.array(carried["laws"][name]["diffusivity_law"]) /
                                   np.array(plain["laws"][name]["diffusivity_law"]), local, rtol=1e-12)
    assert carried["laws"]["constant"]["diffusivity_law"] == plain["laws"]["constant"]["diffusivity_law"]
    with pytest.raises(ValueError, match="size_law = 'sometimes' is invalid"):
        het.compare(tiny_modulated, reference_closure, "free", size_law="sometimes")


def test_mix_with_a_packing_profile_keeps_a_uniform_field_and_its_mass():
    """d(phi c)/dt = d/dy(phi D dc/dy): c = 1 everywhere (here: red in one band as wide as the cell) stays
    1 to round-off whatever phi(y) and D(y), and the phi-weighted mass is conserved."""
    ny, height = 64, 20.0
    y = (np.arange(ny) + 0.5) * height / ny
    phi = 0.78 + 0.03 * np.cos(2 * np.pi * y / height)
    d = 0.01 * (1 + 0.5 * np.sin(2 * np.pi * y / height))
    band = granmix.mix(diffusivity_profile=d, packing_fraction=phi, grid=(1, ny), height=height, width=height,
                       I=0.1, strain=2.0, record_every=1.0, initial="band", bands=[height / 2], band_width=4.0)
    assert band.mass_relative_drift < 1e-13
    np.testing.assert_array_equal(band.packing_fraction, phi)
    assert band.band_variance.shape == (3, 1) and band.band_variance[-1, 0] > band.band_variance[0, 0]
    with pytest.raises(ValueError, match="packing_fraction has shape"):
        granmix.mix(diffusivity_profile=d, packing_fraction=phi[:-1], grid=(1, ny), height=height)


def test_main_reports_bad_input_in_one_line(tmp_path, reference_closure, capsys):
    assert het.main([str(tmp_path / "missing"), "--closure", reference_closure, "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("granmix.heterogeneous: ")
    assert not (tmp_path / "out").exists()  # nothing written on failure


def test_predictive_path_needs_a_rheology(tiny_modulated, reference_closure, tmp_path, capsys):
    doc = json.load(open(reference_closure))
    doc.pop("rheology")
    bare = tmp_path / "closure.json"
    bare.write_text(json.dumps(doc))
    out = tmp_path / "out"
    assert het.main([str(tiny_modulated), "--closure", str(bare), "--law", "free", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "needs the rheology mu" in err[0] and not out.exists()
    result = het.compare(tiny_modulated, str(bare), "free", predictive=False)
    assert "closure-predictive" not in result["laws"] and "closure" in result["laws"]


def test_granmix_compare_runs_the_local_law_comparison(run_cli, tiny_modulated, reference_closure, tmp_path):
    """granmix compare on a modulated run is this module's comparison (the same numbers), and its bad
    input is one line, exit 2, with nothing written."""
    out = tmp_path / "cli"
    completed = run_cli("compare", "--dem", tiny_modulated, "--closure", reference_closure, "--closure-law", "free",
                        "--out", out, "--quiet")
    assert completed.returncode == 0, completed.stderr
    for name in ("heterogeneous.json", "heterogeneous.png", "report.html"):
        assert (out / name).stat().st_size > 0, name
    cli = json.load(open(out / "heterogeneous.json"))
    direct = het.compare(tiny_modulated, reference_closure, "free")
    for name, law in direct["laws"].items():
        assert cli["laws"][name]["diffusivity_propagator"] == law["diffusivity_propagator"], name
    doc = json.load(open(reference_closure))
    doc.pop("rheology")
    bare = tmp_path / "closure.json"
    bare.write_text(json.dumps(doc))
    refused = tmp_path / "refused"
    completed = run_cli("compare", "--dem", tiny_modulated, "--closure", bare, "--out", refused)
    assert "needs the rheology mu" in cli_error_message(completed, "compare")
    assert not refused.exists()
