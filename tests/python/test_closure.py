"""granmix.Closure against `granmix closure eval`, the paper's equations and numpy broadcasting rules."""

import json
import os
import re
import warnings

import numpy as np
import pytest

import granmix
from conftest import cli_warnings

# `granmix closure eval` prints D, delta_v and Psi with {:.6g}: rounding to 6 significant digits moves a
# value by at most half a unit of the 6th digit, 5e-6 of it.
CLI_PRINT_RTOL = 5e-6
# Evaluations of the same formula in another order of operations, or with glibc's vector pow (within
# 1 ulp of the scalar pow), differ by a few ulp: 1e-14 is about 45 ulp and far below any real error
# (a wrong coefficient or a point paired with the wrong C changes D by percent).
ROUND_OFF_RTOL = 1e-14
# A point's D evaluated alone and inside an array can take different SIMD paths of libmvec's pow (a
# vector body or its epilogue): each is within 1 ulp, so they differ by at most 2 ulp (4.4e-16).
SIMD_PATH_RTOL = 1e-15

POINTS = [(0.02, 0.0), (0.05, 2.0), (0.1, 5.0), (0.5, 10.0), (0.005, 0.0), (0.7, 12.0)]  # last two outside


def cli_values(run_cli, closure_file, inertial, cohesion, law):
    completed = run_cli("closure", "eval", "--closure", closure_file, "-I", inertial, "-C", cohesion, "--closure-law", law,
                        check=True)
    values = {}
    for key, label in (("D", "D"), ("delta_v", "delta_v"), ("psi", "Psi")):
        match = re.search(rf"^\s+{label}\s+=\s+(\S+)", completed.stdout, re.MULTILINE)
        if match:
            values[key] = float(match.group(1))
    return values, completed


@pytest.mark.parametrize("law", ["best", "paper", "free", "bagnold"])
def test_values_match_the_cli(run_cli, reference_closure, law):
    closure = granmix.load_closure(reference_closure, law=law)
    for inertial, cohesion in POINTS:
        expected, _ = cli_values(run_cli, reference_closure, inertial, cohesion, law)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", granmix.ClosureRangeWarning)
            assert closure.D(inertial, cohesion) == pytest.approx(expected["D"], rel=CLI_PRINT_RTOL)
            if law != "bagnold":
                assert closure.delta_v(inertial, cohesion) == pytest.approx(expected["delta_v"], rel=CLI_PRINT_RTOL)
                assert closure.psi(inertial, cohesion) == pytest.approx(expected["psi"], rel=CLI_PRINT_RTOL)


@pytest.mark.parametrize("law", ["paper", "free"])
def test_cluster_law_obeys_equations_8_to_10(reference_closure, law):
    """delta_v = alpha I^(1-a), psi = beta I^-b (eq 8 with shear rate I), D = delta_v^2 psi (eq 10),
    l = delta_v / I (eq 9), with the coefficients of the file (read here with json, independently)."""
    closure = granmix.load_closure(reference_closure, law=law)
    with open(reference_closure) as f:
        doc = json.load(f)
    block = doc if law == "paper" else doc["exponents"]
    a = 0.5 if law == "paper" else doc["exponents"]["delta_v"]
    b = 0.75 if law == "paper" else doc["exponents"]["psi"]
    inertial = np.geomspace(0.02, 0.5, 7)
    cohesion = np.linspace(0.0, 10.0, 7)
    alpha = block["alpha"]["a0"] + block["alpha"]["a1"] * cohesion
    beta = block["beta"]["b0"] + block["beta"]["b1"] * cohesion
    np.testing.assert_allclose(closure.delta_v(inertial, cohesion), alpha * inertial ** (1 - a), rtol=ROUND_OFF_RTOL)
    np.testing.assert_allclose(closure.psi(inertial, cohesion), beta * inertial**-b, rtol=ROUND_OFF_RTOL)
    np.testing.assert_allclose(closure.D(inertial, cohesion),
                               closure.delta_v(inertial, cohesion) ** 2 * closure.psi(inertial, cohesion),
                               rtol=ROUND_OFF_RTOL)
    np.testing.assert_allclose(closure.cluster_size(inertial, cohesion),
                               closure.delta_v(inertial, cohesion) / inertial, rtol=ROUND_OFF_RTOL)
    k = closure.coefficients
    assert (k["alpha0"], k["alpha1"], k["beta0"], k["beta1"]) == (
        block["alpha"]["a0"], block["alpha"]["a1"], block["beta"]["b0"], block["beta"]["b1"])
    assert (k["delta_v_exponent"], k["psi_exponent"]) == (a, b)


def test_metadata_is_the_files(reference_closure):
    with open(reference_closure) as f:
        doc = json.load(f)
    closure = granmix.load_closure(reference_closure)  # law 'best': the one the file records, by chi2/dof
    laws = doc["law_selection"]["laws"]
    assert closure.law == min(laws, key=lambda name: laws[name]["reduced_chi2"]) == doc["law_selection"]["preferred"]
    assert closure.calibrated and closure.path == reference_closure
    r, cell = closure.range, closure.cell
    assert (r.I_min, r.I_max, r.C_min, r.C_max) == tuple(doc["range"][k] for k in ("I_min", "I_max", "C_min", "C_max"))
    assert (cell.grains_x, cell.grains_y, cell.Ly_min, cell.Ly_max) == tuple(
        doc["calibration_cell"][k] for k in ("grains_x", "grains_y", "Ly_min", "Ly_max"))
    bagnold = granmix.load_closure(reference_closure, law="bagnold")
    assert bagnold.law == "bagnold" and bagnold.calibrated
    assert bagnold.coefficients == {"b": doc["bagnold_b"]["b"]}
    assert bagnold.D(0.1, 3.0) == pytest.approx(doc["bagnold_b"]["b"] * 0.1, rel=ROUND_OFF_RTOL)  # D = b I
    assert granmix.load_closure(reference_closure, law="free").law == "free"


def test_broadcasting_follows_numpy(reference_closure):
    closure = granmix.load_closure(reference_closure)
    inertial_3 = np.array([0.03, 0.1, 0.3])
    cohesion_3 = np.array([0.0, 2.5, 7.0])
    inertial_23 = np.array([[0.02, 0.05, 0.1], [0.2, 0.3, 0.5]])

    def alone(i, c):  # each point on its own, as two Python floats
        return closure.D(float(i), float(c))

    scalar = closure.D(0.05, 2.0)
    assert isinstance(scalar, float)
    for inertial, cohesion, shape in [(inertial_3, 2.0, (3,)), (0.1, cohesion_3, (3,)), (inertial_3, cohesion_3, (3,)),
                                      (inertial_23, cohesion_3, (2, 3)), (inertial_23, 4.0, (2, 3)),
                                      (inertial_3[:, None], cohesion_3[None, :], (3, 3)),
                                      (inertial_23[:, ::2], cohesion_3[::2], (2, 2)),  # strided views
                                      (list(inertial_3), [1, 2, 3], (3,))]:           # lists and integers
        for method in (closure.D, closure.delta_v, closure.psi):
            result = method(inertial, cohesion)
            assert isinstance(result, np.ndarray) and result.shape == shape
        result = closure.D(inertial, cohesion)
        i_b, c_b = np.broadcast_arrays(np.asarray(inertial, dtype=float), np.asarray(cohesion, dtype=float))
        expected = np.vectorize(alone)(i_b, c_b)
        np.testing.assert_allclose(result, expected, rtol=SIMD_PATH_RTOL)
        assert closure.inside_range(inertial, cohesion).shape == shape
    # The scalar API and ufunc semantics agree with numpy's own broadcasting errors.
    with pytest.raises(ValueError, match="broadcast"):
        closure.D(inertial_3, [1.0, 2.0])
    empty = closure.D(np.array([]), 1.0)
    assert empty.shape == (0,)
    assert closure.D(np.float32(0.05), 2) == pytest.approx(scalar, rel=1e-7)  # float32 input is converted


def test_range_warning_matches_the_cli(run_cli, reference_closure):
    closure = granmix.load_closure(reference_closure)
    _, completed = cli_values(run_cli, reference_closure, 0.7, 12.0, "paper")
    [cli_text] = cli_warnings(completed, "closure eval")
    with pytest.warns(granmix.ClosureRangeWarning) as record:
        closure.D(0.7, 12.0)
    assert [str(w.message) for w in record] == [cli_text]
    with pytest.warns(granmix.ClosureRangeWarning) as record:
        closure.psi(0.7, 12.0)
    assert [str(w.message) for w in record] == [cli_text]
    # Arrays: one warning per call, naming the first point outside and how many were.
    with pytest.warns(granmix.ClosureRangeWarning) as record:
        closure.D([0.1, 0.7, 0.001, 0.2], [1.0, 12.0, 0.0, 2.0])
    assert [str(w.message) for w in record] == [cli_text + " (2 of 4 points outside)"]
    # Inside the range nothing is said, and hand-written laws never warn (as in the CLI).
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        closure.D(np.geomspace(0.02, 0.5, 50), np.linspace(0.0, 10.0, 50))
        granmix.load_closure(reference_closure, law="bagnold").D(0.7, 12.0)
    np.testing.assert_array_equal(closure.inside_range([0.1, 0.7, 0.001], [1.0, 1.0, 1.0]), [True, False, False])
    # Warnings filters apply: an error filter makes the extrapolation an exception.
    with warnings.catch_warnings():
        warnings.simplefilter("error", granmix.ClosureRangeWarning)
        with pytest.raises(granmix.ClosureRangeWarning):
            closure.D(0.7, 12.0)
    assert issubclass(granmix.ClosureRangeWarning, granmix.GranmixWarning)
    assert issubclass(granmix.GranmixWarning, UserWarning)


def test_hand_written_comparison_laws(run_cli, tmp_path):
    constant_file = tmp_path / "constant.json"
    constant_file.write_text('{"law": "constant", "D": 0.0125}')
    bagnold_file = tmp_path / "bagnold.json"
    bagnold_file.write_text('{"law": "bagnold", "b": 0.042}')
    constant = granmix.load_closure(constant_file)
    bagnold = granmix.load_closure(str(bagnold_file), law="free")  # the file's law wins, as in the CLI
    assert (constant.law, bagnold.law) == ("constant", "bagnold")
    assert not constant.calibrated and constant.range is None and constant.cell is None
    assert constant.coefficients == {"D": 0.0125} and bagnold.coefficients == {"b": 0.042}
    inertial = np.array([[0.01, 0.1], [0.3, 1.0]])
    np.testing.assert_array_equal(constant.D(inertial, 3.0), np.full((2, 2), 0.0125))
    np.testing.assert_allclose(bagnold.D(inertial), 0.042 * inertial, rtol=ROUND_OFF_RTOL)  # eq 1, shear rate I
    for law, path in ((constant, constant_file), (bagnold, bagnold_file)):
        expected, _ = cli_values(run_cli, path, 0.2, 1.0, "paper")
        assert law.D(0.2, 1.0) == pytest.approx(expected["D"], rel=CLI_PRINT_RTOL)
        with pytest.raises(ValueError, match="needs a calibrated cluster law"):
            law.delta_v(0.2)
    # The same laws built in Python.
    assert granmix.constant_law(0.0125).D(0.3, 2.0) == 0.0125
    assert granmix.bagnold_law().D(0.5) == pytest.approx(0.042 * 0.5, rel=ROUND_OFF_RTOL)
    assert granmix.bagnold_law().path is None


# A hand-set rheology block (the layout closure/closure_file.cpp writes): mu_s = 0.26 + 0.01 C,
# mu_2 = 0.9, I0 = 0.3 + 0.02 C, phi_0 = 0.81 - 0.004 C, phi_1 = 0.3.
RHEOLOGY = {
    "friction": {"mu_s": [0.26, 0.01], "mu_2": [0.9, 0.0], "I0": [0.3, 0.02]},
    "packing_fraction": {"phi_0": [0.81, -0.004], "phi_1": [0.3, 0.0]},
}


@pytest.fixture
def closure_with_rheology(reference_closure, tmp_path):
    doc = json.load(open(reference_closure))
    doc["rheology"] = {group: {key: {"c0": c0, "c0_err": 0.0, "c1": c1, "c1_err": 0.0} for key, (c0, c1) in block.items()}
                       for group, block in RHEOLOGY.items()}
    path = tmp_path / "closure.json"
    path.write_text(json.dumps(doc))
    return granmix.load_closure(str(path))


def test_rheology_follows_its_formulas_and_inverts(closure_with_rheology):
    """friction and packing_fraction are the closure/rheology.hpp forms of the file's coefficients (computed
    here independently), and inertial_number undoes friction; NaN where no I has that friction."""
    c = closure_with_rheology
    assert c.has_rheology
    inertial = np.array([0.02, 0.05, 0.1, 0.3])
    for cohesion in (0.0, 4.0):
        mu_s, mu_2, i0 = 0.26 + 0.01 * cohesion, 0.9, 0.3 + 0.02 * cohesion
        expected = mu_s + (mu_2 - mu_s) / (1 + i0 / inertial)
        np.testing.assert_allclose(c.friction(inertial, cohesion), expected, rtol=ROUND_OFF_RTOL)
        np.testing.assert_allclose(c.packing_fraction(inertial, cohesion), 0.81 - 0.004 * cohesion - 0.3 * inertial,
                                   rtol=ROUND_OFF_RTOL)
        np.testing.assert_allclose(c.inertial_number(c.friction(inertial, cohesion), cohesion), inertial,
                                   rtol=1e-12)  # the closed-form inverse loses a few digits near mu_s
        assert np.isnan(c.inertial_number(mu_s - 0.01, cohesion))  # below yield: a plug
        assert np.isnan(c.inertial_number(mu_2 + 0.01, cohesion))


def test_cell_size_law_present_or_absent(reference_closure, tmp_path):
    closure = granmix.load_closure(reference_closure)
    assert closure.has_cell_size_law
    assert closure.cell_size_factor(closure.cell.grains_y, 0.0, 0.1) == pytest.approx(1.0, rel=1e-12)
    doc = json.load(open(reference_closure))
    doc.pop("cell_size_law")
    path = tmp_path / "closure.json"
    path.write_text(json.dumps(doc))
    bare = granmix.load_closure(str(path))
    assert not bare.has_cell_size_law
    assert bare.cell_size_factor(100, 0.0, 0.1) is None


def test_cell_size_law_file_gives_the_closures_factors(reference_closure, tmp_path):
    law = granmix.load_cell_size_law(os.path.join(os.path.dirname(reference_closure), "cell_size_law.json"))
    closure = granmix.load_closure(reference_closure)
    for inertial in (0.02, 0.05, 0.1, 0.3):
        for cohesion in (0.0, 2.0, 5.0):
            assert law.factor(100, cohesion, inertial, closure.cell.grains_y) == closure.cell_size_factor(
                100, cohesion, inertial)
    assert law.covers(100, 2.0, 0.1) and not law.covers(1000, 2.0, 0.1)
    with pytest.raises(ValueError, match="does not exist"):
        granmix.load_cell_size_law(str(tmp_path / "none.json"))
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"cell_size_law": {"series": [], "source": "test"}}))
    with pytest.raises(ValueError, match="series"):
        granmix.load_cell_size_law(str(bad))


def test_rheology_absent_raises_the_cli_message(reference_closure, tmp_path):
    doc = json.load(open(reference_closure))
    doc.pop("rheology", None)
    path = tmp_path / "closure.json"
    path.write_text(json.dumps(doc))
    closure = granmix.load_closure(str(path))
    assert not closure.has_rheology
    for method in (closure.friction, closure.packing_fraction, closure.inertial_number):
        with pytest.raises(ValueError, match="needs the rheology mu"):
            method(0.1, 0.0)


def test_paper_law_obeys_the_green_kubo_identity_and_broadcasts():
    """granmix.paper is the paper's eq 8 and eq 10 (closure/paper_law.hpp): its D must equal delta_v^2 Psi
    in shear-rate units, D/(gd^2) = (delta_v/(gd))^2 * I * Psi/t_i (eqs 7, 10), and alpha(C), beta(C) the
    paper's lines; arrays broadcast like numpy ufuncs."""
    paper = granmix.paper
    inertial = np.array([[0.01], [0.1], [0.5]])
    cohesion = np.array([0.0, 10.0])
    d = paper.D(inertial, cohesion)
    assert d.shape == (3, 2)
    np.testing.assert_allclose(d, paper.delta_v(inertial, cohesion) ** 2 * inertial * paper.psi(inertial, cohesion),
                               rtol=ROUND_OFF_RTOL)
    # The paper's alpha ~ 0.3 + 0.04 C and beta ~ 0.22 + 0.019 C (section 4), and its exponents.
    assert paper.alpha(10.0) == pytest.approx(0.7, rel=ROUND_OFF_RTOL)
    assert paper.beta(10.0) == pytest.approx(0.41, rel=ROUND_OFF_RTOL)
    assert (paper.delta_v_exponent, paper.psi_exponent) == (0.5, 0.75)
    np.testing.assert_allclose(paper.psi(inertial, 0.0)[:, 0], 0.22 * inertial[:, 0] ** -0.75, rtol=ROUND_OFF_RTOL)


def test_calibrate_draws_its_figures_through_the_package(run_cli, tmp_path):
    """granmix calibrate's figure script evaluates both laws through this package: with a fast stand-in for
    granmix shear, the three figures are drawn and the script's log holds no error."""
    fake_shear = os.environ.get("FAKE_SHEAR_EXECUTABLE")
    assert fake_shear and os.access(fake_shear, os.X_OK), "CTest sets FAKE_SHEAR_EXECUTABLE"
    out = tmp_path / "sweep"
    completed = run_cli("calibrate", "--inertial-numbers", "0.02,0.05,0.1,0.2,0.5", "--cohesion-numbers", "0,5",
                        "--grains", "8x8", "--strain", 0.5, "--transient-strain", 0.2, "--bootstrap", 50,
                        "--shear-executable", fake_shear, "--out", out, "--quiet")
    assert completed.returncode == 0, completed.stderr
    for name in ("figure2_diffusivity.png", "figure3_fluctuations.png", "figure4_green_kubo.png"):
        assert (out / "figures" / name).stat().st_size > 10_000, name
    assert (out / "figures.log").read_text() == ""
