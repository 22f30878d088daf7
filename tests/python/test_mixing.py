"""granmix.mix: Fickian growth sigma^2 = 2 D t for a constant D, D profiles, and the closure warnings of
`granmix mix`."""

import json
import warnings

import numpy as np
import pytest

import granmix
from conftest import cli_warnings, size_factor_by_hand

# The 1D (nx = 1) Lees-Edwards cell of `granmix mix`: L_y = 39.897 d, two red/blue interfaces L_y/2 apart.
# With D = 0.05 d^2/t_i and I = 0.1, strain 20 is t = 200 t_i and sigma = 4.5 d, well short of the
# interface spacing; the fit starts at strain 2 (sigma = 1.4 d, 9 cells at ny = 256) so the sharp initial
# step is resolved.
DIFFUSIVITY = 0.05
INERTIAL_NUMBER = 0.1
FIT_FROM_STRAIN = 2.0
# The slope of sigma^2(t) differs from 2D only by the grid's O(dy^2) error. Sweep (this file's setup,
# slope/2D - 1 for ny = 64, 128, 256, 512): 8.1e-4, 1.9e-4, 4.7e-5, 1.2e-5, the same to 3 digits for petsc,
# cvode and arkode. So at ny = 256 the slope is 2D within 2e-4 (4x the measured error; a factor 2 in D or
# a D_xx/D_yy mix-up would be an error of order 1), and halving dy cuts the error by 4 (second order).
SLOPE_RTOL_NY256 = 2e-4
ERROR_RATIO_RANGE = (3.0, 5.0)  # 2^2 = 4 for a second-order scheme; the sweep gives 4.1 and 4.0
# c stays in [0, 1] up to the time integration's excursions (exact for backward Euler only): the bound of
# tests/continuum/test_conservation.cpp.
BOUND_TOLERANCE = 1e-10


def fitted_slope(result, from_strain=FIT_FROM_STRAIN):
    window = result.strain >= from_strain
    return np.polyfit(result.time[window], result.sigma2[window], 1)[0]


@pytest.mark.parametrize("integrator, petsc_options", [("petsc", None), ("petsc", {"ts_type": "bdf"}),
                                                       ("cvode", None), ("arkode", None)])
def test_sigma2_grows_as_2Dt_for_a_constant_D(integrator, petsc_options):
    errors = []
    for ny in (128, 256):
        result = granmix.mix(diffusivity=DIFFUSIVITY, I=INERTIAL_NUMBER, strain=20.0, grid=(1, ny),
                             integrator=integrator, petsc_options=petsc_options, boundary="lees-edwards")
        errors.append(fitted_slope(result) / (2.0 * DIFFUSIVITY) - 1.0)
        assert result.diffusivity == DIFFUSIVITY
        np.testing.assert_array_equal(result.diffusivity_yy, np.full(ny, DIFFUSIVITY))
        np.testing.assert_allclose(result.time, result.strain / INERTIAL_NUMBER)
        assert result.mass_relative_drift < 1e-12  # conservative finite volumes, exact linear solves
        assert -BOUND_TOLERANCE <= result.c_min and result.c_max <= 1.0 + BOUND_TOLERANCE
    assert abs(errors[1]) < SLOPE_RTOL_NY256, errors
    assert ERROR_RATIO_RANGE[0] < errors[0] / errors[1] < ERROR_RATIO_RANGE[1], errors
    if petsc_options:
        assert result.integrator.startswith("PETSc TS bdf, ")  # and the KSP + PC that ran


def test_result_arrays_are_consistent():
    result = granmix.mix(diffusivity=0.1, I=0.05, strain=3.0, grid=(4, 32), record_every=0.5, fields_at=[1.25])
    assert result.strain.tolist() == [0.0, 0.5, 1.0, 1.25, 1.5, 2.0, 2.5, 3.0]
    assert result.field_strain.tolist() == [0.0, 1.25, 3.0]
    assert result.fields.shape == (3, 32, 4) and result.c.shape == (32, 4)
    assert result.profiles.shape == (8, 32)
    width, height = granmix.dem_cell()  # the DEM's 40x40 cell at the typical phi = 0.80: square
    np.testing.assert_allclose(result.y, (np.arange(32) + 0.5) * height / 32)
    np.testing.assert_allclose(result.x, (np.arange(4) + 0.5) * width / 4)
    # Red below L_y/2 at strain 0; the profile at each field strain is the x-average of that field.
    np.testing.assert_array_equal(result.fields[0][:, 0], (np.arange(32) < 16).astype(float))
    for k, strain in enumerate(result.field_strain):
        record = result.strain.tolist().index(strain)
        np.testing.assert_allclose(result.profiles[record], result.fields[k].mean(axis=1), rtol=0, atol=1e-15)
    assert result.sigma2[0] == pytest.approx(0.0, abs=1e-6) and np.all(np.diff(result.sigma2) > 0)
    assert result.mixing_index[0] == pytest.approx(0.0, abs=1e-12) and np.all(np.diff(result.mixing_index) > 0)
    assert result.statistics["steps"] > 0 and result.wall_seconds > 0
    assert result.inputs["grid"] == {"nx": 4, "ny": 32, "width": width, "height": height, "length_unit": "d",
                                     "cell_size_from": "options/default"}


def test_a_uniform_profile_is_the_constant_law():
    common = dict(I=0.1, strain=5.0, grid=(1, 64))
    constant = granmix.mix(diffusivity=0.07, **common)
    profile = granmix.mix(diffusivity_profile=np.full(64, 0.07), **common)
    # The same problem through the two entry points: identical arithmetic.
    np.testing.assert_array_equal(profile.sigma2, constant.sigma2)
    np.testing.assert_array_equal(profile.fields, constant.fields)
    assert profile.diffusivity == pytest.approx(0.07, rel=1e-15)  # harmonic mean of 64 equal values
    assert "profile" in profile.law


def test_a_profile_is_applied_row_by_row():
    """D = D0 within L_y/8 of both interfaces (y = L_y/2 and y = 0 = L_y) and 4 D0 elsewhere. While the
    interfaces are narrow (sigma <= 1 d, their erf tails at the D change 5 sigma away weigh e^-12), sigma^2
    grows at 2 D0; with 4 D0 everywhere, at 8 D0."""
    ny, height = 256, granmix.dem_cell()[1]
    d0 = 0.1
    y = (np.arange(ny) + 0.5) * height / ny
    near_interface = (np.abs(y - height / 2) < height / 8) | (y < height / 8) | (y > 7 * height / 8)
    profile = np.where(near_interface, d0, 4 * d0)
    # sigma^2 = 2 D0 t reaches 1 d^2 at t = 5 t_i: strain 0.5 at I = 0.1; fit from sigma^2 = 0.2 d^2
    # (sigma = 0.45 d, 3 cells).
    local = granmix.mix(diffusivity_profile=profile, I=0.1, strain=0.5, grid=(1, ny), record_every=0.05)
    fast = granmix.mix(diffusivity_profile=np.full(ny, 4 * d0), I=0.1, strain=0.5, grid=(1, ny), record_every=0.05)
    np.testing.assert_array_equal(local.diffusivity_yy, profile)
    # Measured slope errors: 7.2e-5 (this profile, and the same for a uniform D0), 4.5e-6 (uniform 4 D0);
    # the profile applied upside down (4 D0 at the interfaces) gives +300%. 1e-3 leaves a margin of 14.
    profile_rtol = 1e-3
    assert fitted_slope(local, 0.1) == pytest.approx(2 * d0, rel=profile_rtol)
    assert fitted_slope(fast, 0.1) == pytest.approx(8 * d0, rel=profile_rtol)


def test_closure_runs_use_the_closure_and_warn_like_the_cli(run_cli, reference_closure, tmp_path):
    closure = granmix.load_closure(reference_closure, law="free")
    result = granmix.mix(closure, I=0.05, C=2.0, strain=1.0, grid=(1, 32))
    # mix evaluates the law once, with the scalar C++ law; Closure.D uses the vector pow (1 ulp).
    assert result.diffusivity == pytest.approx(closure.D(0.05, 2.0), rel=1e-15)
    assert result.inputs["closure_file"] == reference_closure and result.inputs["closure_law"] == "free"
    same = granmix.mix(reference_closure, closure_law="free", I=0.05, C=2.0, strain=1.0, grid=(1, 32))
    np.testing.assert_array_equal(same.sigma2, result.sigma2)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # inside the range and the cell: no warning
        granmix.mix(closure, I=0.05, C=2.0, strain=0.2, grid=(1, 16))
    # Outside the calibrated I range and in a cell twice the calibrated height: both of the CLI's warnings.
    args = dict(I=0.8, C=2.0, strain=0.2, grid=(1, 16), height=100.0)
    completed = run_cli("mix", "--closure", reference_closure, "-I", 0.8, "-C", 2, "--strain", 0.2, "--grid", "1x16",
                        "--height", 100, "--out", tmp_path / "cli", check=True)
    expected = cli_warnings(completed, "mix")
    assert len(expected) == 2
    with pytest.warns(granmix.ClosureRangeWarning) as record:
        result = granmix.mix(reference_closure, **args)
    assert [str(w.message) for w in record] == expected
    assert result.warnings == expected
    assert record[0].filename == __file__  # the warning points at the caller of granmix.mix


def test_cell_grains_carries_d_by_the_closures_size_law(reference_closure):
    """D in a cell of N grains across = D in the calibration cell x the factor of the closure's
    cell_size_law series at I = 0.1, C = 0 (read here with json, in that series' own form); a law that is
    not a calibrated closure is refused."""
    with open(reference_closure) as f:
        doc = json.load(f)
    level = next(e for e in doc["cell_size_law"]["series"] if (e["I"], e["C"]) == (0.1, 0.0))
    calibration_grains = doc["calibration_cell"]["grains_y"]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", granmix.ClosureRangeWarning)
        plain = granmix.mix(reference_closure, I=0.1, C=0.0, strain=1.0, grid=(1, 32))
        carried = granmix.mix(reference_closure, I=0.1, C=0.0, strain=1.0, grid=(1, 32), cell_grains=100)
    assert carried.diffusivity == pytest.approx(
        plain.diffusivity * size_factor_by_hand(level, 100, calibration_grains), rel=1e-12)
    with pytest.raises(ValueError, match="cell_grains applies to a calibrated closure"):
        granmix.mix(diffusivity=0.01, cell_grains=100, strain=1.0, grid=(1, 32))


def test_the_default_domain_is_the_dems_cell_at_the_closures_packing_fraction(run_cli, reference_closure, tmp_path):
    """1600 discs with d uniform on [0.8, 1.2] (mean area pi/4 (a^2 + ab + b^2)/3) fill phi of L_x L_y:
    at phi = 0.80 the cell is square, L = 40 sqrt(<A>/0.80) = 39.897 d; with a closure that carries
    phi(I, C), L_y = N <A> / (phi L_x), as `granmix mix` writes it."""
    mean_area = np.pi / 4 * (0.8**2 + 0.8 * 1.2 + 1.2**2) / 3
    side = 40 * np.sqrt(mean_area / 0.80)
    assert granmix.dem_cell() == pytest.approx((side, side), rel=1e-14)
    closure = granmix.load_closure(reference_closure)
    phi = closure.packing_fraction(0.1, 0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", granmix.ClosureRangeWarning)
        result = granmix.mix(closure, I=0.1, C=0.0, strain=0.5, grid=(1, 16))
    assert result.inputs["grid"]["width"] == pytest.approx(side, rel=1e-14)
    assert result.inputs["grid"]["height"] == pytest.approx(1600 * mean_area / (phi * side), rel=1e-14)
    out = tmp_path / "mix"
    run_cli("mix", "--closure", reference_closure, "-I", 0.1, "--strain", 0.5, "--grid", "1x16", "--out", out,
            check=True)
    with open(out / "inputs.json") as f:
        cli_grid = json.load(f)["grid"]
    assert (cli_grid["width"], cli_grid["height"]) == (result.inputs["grid"]["width"], result.inputs["grid"]["height"])

