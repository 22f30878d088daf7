"""Bad input raises ValueError with the CLI's one-line message; PETSc errors become Python exceptions and
leave the process able to run again."""

import warnings

import numpy as np
import pytest

import granmix
from conftest import cli_error_message


@pytest.fixture(scope="module")
def bad_files(tmp_path_factory):
    folder = tmp_path_factory.mktemp("bad_closures")
    files = {
        "missing": folder / "missing.json",
        "directory": folder,
        "truncated": folder / "truncated.json",
        "negative_constant": folder / "negative_constant.json",
        "unknown_law": folder / "unknown_law.json",
        "no_range": folder / "no_range.json",
    }
    files["truncated"].write_text('{"law": "constant",')
    files["negative_constant"].write_text('{"law": "constant", "D": -1}')
    files["unknown_law"].write_text('{"law": "fick", "D": 1}')
    files["no_range"].write_text('{"alpha": {"a0": 0.3, "a0_err": 0, "a1": 0, "a1_err": 0}, '
                                 '"beta": {"b0": 0.2, "b0_err": 0, "b1": 0, "b1_err": 0}, "exponents": {}}')
    return files


@pytest.mark.parametrize("case", ["missing", "directory", "truncated", "negative_constant", "unknown_law", "no_range"])
def test_bad_closure_files(run_cli, bad_files, case):
    path = bad_files[case]
    cli = cli_error_message(run_cli("closure", "eval", "--closure", path, "-I", "0.1"), "closure")
    # The CLI names its flag (--closure: PATH: ...); Python's argument is the path itself.
    assert cli.startswith("--closure: ")
    with pytest.raises(ValueError) as error:
        granmix.load_closure(path)
    assert str(error.value) == cli.removeprefix("--closure: ")


def test_unknown_law_choice(run_cli, reference_closure):
    expected = cli_error_message(
        run_cli("closure", "eval", "--closure", reference_closure, "--law", "fick", "-I", "0.1"), "closure")
    with pytest.raises(ValueError) as error:
        granmix.load_closure(reference_closure, law="fick")
    assert str(error.value) == expected


@pytest.mark.parametrize("law", ["paper", "bagnold"])
@pytest.mark.parametrize("inertial, cohesion", [(-0.1, 0.0), (0.0, 1.0), (0.1, -1.0), (float("nan"), 0.0)])
def test_bad_points(run_cli, reference_closure, law, inertial, cohesion):
    expected = cli_error_message(run_cli("closure", "eval", "--closure", reference_closure, "--law", law,
                                         "-I", inertial, "-C", cohesion), "closure")
    closure = granmix.load_closure(reference_closure, law=law)
    with pytest.raises(ValueError) as error:
        closure.D(inertial, cohesion)
    assert str(error.value) == expected
    # Inside an array the first bad point is named, whatever surrounds it.
    with pytest.raises(ValueError) as error:
        closure.D(np.array([0.1, inertial, 0.2]), np.array([1.0, cohesion, -5.0]))
    assert str(error.value) == expected


def test_bad_points_of_every_quantity(reference_closure):
    closure = granmix.load_closure(reference_closure)
    for method in (closure.D, closure.delta_v, closure.psi, closure.cluster_size):
        with pytest.raises(ValueError, match=r"^-I = -0.5 is invalid; valid range: > 0$"):
            method([[0.1, -0.5]], 1.0)
    with pytest.raises(TypeError):
        closure.D("fast", 1.0)


# (mix keyword arguments, the same input on the `granmix mix` command line)
MIX_CASES = [
    (dict(diffusivity=0.1, I=2.0), ["--diffusivity", "0.1", "-I", "2"]),
    (dict(diffusivity=0.1, C=-1.0), ["--diffusivity", "0.1", "-C", "-1"]),
    (dict(diffusivity=-1.0), ["--diffusivity", "-1"]),
    (dict(bagnold=0.0), ["--bagnold", "0"]),
    (dict(diffusivity=0.1, grid=(1, 255)), ["--diffusivity", "0.1", "--grid", "1x255"]),
    (dict(diffusivity=0.1, grid="1x1"), ["--diffusivity", "0.1", "--grid", "1x1"]),
    (dict(diffusivity=0.1, grid="1by256"), ["--diffusivity", "0.1", "--grid", "1by256"]),
    (dict(diffusivity=0.1, strain=-1.0), ["--diffusivity", "0.1", "--strain", "-1"]),
    (dict(diffusivity=0.1, integrator="euler"), ["--diffusivity", "0.1", "--integrator", "euler"]),
    (dict(diffusivity=0.1, scheme="weno"), ["--diffusivity", "0.1", "--scheme", "weno"]),
    (dict(diffusivity=0.1, boundary="open"), ["--diffusivity", "0.1", "--boundary", "open"]),
    (dict(diffusivity=0.1, height=-3.0), ["--diffusivity", "0.1", "--height", "-3"]),
    (dict(diffusivity=0.1, integrator="cvode", fixed_step=0.01),
     ["--diffusivity", "0.1", "--integrator", "cvode", "--fixed-step", "0.01"]),
    (dict(diffusivity=0.1, fields_at=[30.0]), ["--diffusivity", "0.1", "--fields-at", "30"]),
    (dict(closure="MISSING"), ["--closure", "MISSING"]),
    (dict(closure="MISSING", I=2.0), ["--closure", "MISSING", "-I", "2"]),  # parameters are checked first
    (dict(closure="REFERENCE", closure_law="fick"), ["--closure", "REFERENCE", "--closure-law", "fick"]),
    (dict(like="NO_RUN", diffusivity=0.1), ["--like", "NO_RUN", "--diffusivity", "0.1"]),
    (dict(like="NO_RUN", height=30.0, diffusivity=0.1), ["--like", "NO_RUN", "--height", "30", "--diffusivity", "0.1"]),
]


@pytest.mark.parametrize("kwargs, cli_args", MIX_CASES)
def test_bad_mix_input(run_cli, reference_closure, tmp_path, kwargs, cli_args):
    names = {"MISSING": str(tmp_path / "missing.json"), "REFERENCE": reference_closure, "NO_RUN": str(tmp_path)}
    kwargs = {k: names.get(v, v) if isinstance(v, str) else v for k, v in kwargs.items()}
    cli_args = [names.get(a, a) for a in cli_args]
    out = tmp_path / "out"
    # A bad closure file: the CLI names its flag (--closure: PATH: ...), Python the path itself.
    expected = cli_error_message(run_cli("mix", *cli_args, "--out", out), "mix").removeprefix("--closure: ")
    assert not out.exists()  # the CLI writes nothing on bad input; the package writes nothing at all
    with pytest.raises(ValueError) as error:
        granmix.mix(**kwargs)
    assert str(error.value) == expected


def test_bad_mix_input_of_the_python_api():
    with pytest.raises(ValueError, match=r"give exactly one of closure, bagnold, diffusivity, diffusivity_profile \(2"):
        granmix.mix(diffusivity=0.1, bagnold=0.042)
    with pytest.raises(ValueError, match=r"\(0 given\)"):
        granmix.mix()
    with pytest.raises(ValueError, match=r"diffusivity_profile has shape \(10,\); valid: .* shape \(16,\)"):
        granmix.mix(diffusivity_profile=np.ones(10), grid=(1, 16))
    with pytest.raises(ValueError, match=r"diffusivity_yy value -1 is invalid; valid range: > 0"):
        granmix.mix(diffusivity_profile=-np.ones(16), grid=(1, 16), strain=0.1)
    with pytest.raises(ValueError, match="petsc_options must be a dict"):
        granmix.mix(diffusivity=0.1, petsc_options=["-ts_type", "bdf"])


def test_petsc_errors_become_exceptions_and_the_next_run_works():
    small = dict(diffusivity=0.1, strain=1.0, grid=(1, 16))
    with pytest.raises(RuntimeError, match=r"TSSetFromOptions.*Unknown TS type: nonsense"):
        granmix.mix(**small, petsc_options={"ts_type": "nonsense"})
    with pytest.raises(RuntimeError, match=r"PETSc"):
        granmix.mix(**small, petsc_options={"ts_max_snes_failures": "many"})
    # The options of a failed run do not leak into the next one, which succeeds.
    result = granmix.mix(**small)
    assert result.integrator.startswith("PETSc TS arkimex, ") and np.all(np.isfinite(result.sigma2))
    bdf = granmix.mix(**small, petsc_options={"-ts_type": "bdf"})
    assert bdf.integrator.startswith("PETSc TS bdf, ")
    # An option nothing reads is reported, not silently ignored.
    with pytest.warns(granmix.GranmixWarning, match=r"PETSc option -ts_tpye was not used"):
        granmix.mix(**small, petsc_options={"ts_tpye": "bdf"})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        granmix.mix(**small, petsc_options={"ts_type": "bdf"})


def test_an_exception_in_the_progress_callback_stops_the_run():
    def stop(strain):
        if strain > 0.4:
            raise KeyError(f"stopped at {strain}")

    with pytest.raises(KeyError, match="stopped at 0.5"):
        granmix.mix(diffusivity=0.1, strain=2.0, grid=(1, 16), record_every=0.5, progress=stop)
    seen = []
    granmix.mix(diffusivity=0.1, strain=2.0, grid=(1, 16), record_every=0.5, progress=seen.append)
    assert seen == [0.0, 0.5, 1.0, 1.5, 2.0]
