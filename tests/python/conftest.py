"""Shared fixtures of the granmix Python tests: the CLI built beside the package, the source tree, and
runners that return the CLI's exit code and output so tests can compare the package with the CLI."""

import os
import pathlib
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("GRANMIX_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
REFERENCE_CLOSURE = SOURCE_DIR / "data" / "closure_reference.json"


@pytest.fixture(scope="session")
def granmix_cli():
    """Path of the granmix executable (CTest sets GRANMIX_EXECUTABLE)."""
    path = os.environ.get("GRANMIX_EXECUTABLE", str(SOURCE_DIR / "build" / "apps" / "granmix"))
    assert os.access(path, os.X_OK), f"granmix executable not found at {path}"
    return path


@pytest.fixture(scope="session")
def run_cli(granmix_cli):
    """run_cli(*args) -> CompletedProcess of `granmix args...` (text output, never raises)."""

    def run(*args, check=False):
        completed = subprocess.run([granmix_cli, *map(str, args)], capture_output=True, text=True, timeout=600)
        if check:
            assert completed.returncode == 0, completed.stderr
        return completed

    return run


@pytest.fixture(scope="session")
def reference_closure():
    assert REFERENCE_CLOSURE.is_file()
    return str(REFERENCE_CLOSURE)


def cli_error_message(completed, command):
    """The one line `granmix <command>` prints for bad input, without its 'granmix <command>: ' prefix."""
    assert completed.returncode == 2, (completed.returncode, completed.stderr)
    lines = [line for line in completed.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, completed.stderr
    prefix = f"granmix {command}: "
    assert lines[0].startswith(prefix), lines[0]
    return lines[0][len(prefix):]


def cli_warnings(completed, command):
    """The warnings `granmix <command>` printed, without their 'granmix <command>: warning: ' prefix."""
    prefix = f"granmix {command}: warning: "
    return [line[len(prefix):] for line in completed.stderr.splitlines() if line.startswith(prefix)]


def size_factor_by_hand(entry, grains, calibration_grains):
    """D(N)/D(N_cal) of one cell_size_law series of a closure.json, in the form closure/cell_size_law.hpp
    states, written out here from the JSON so the tests compare the library against the formula."""
    if entry["law"] == "power":
        return (grains / calibration_grains) ** entry["shape"]
    if entry["law"] == "saturating":
        xi, q = entry["shape"], entry["exponent"]
        return (1 + (xi / calibration_grains) ** q) / (1 + (xi / grains) ** q)
    assert entry["law"] == "converging", entry["law"]
    return (1 + entry["shape"] / grains) / (1 + entry["shape"] / calibration_grains)
