"""granmix.read_run on directories the CLI wrote: a tiny `granmix shear`, a `granmix mix` beside it (which
must equal the same run made in-process) and a `granmix compare` of the two."""

import json
import shutil

import numpy as np
import pytest

import granmix

# Numbers the CLI writes to summary.json are the HDF5 values printed with round-trip precision, and
# summaries of series are plain means of them (block averaging changes only the error bars): equal to a
# few ulp of the summation.
SUMMATION_RTOL = 1e-12


@pytest.fixture(scope="module")
def tiny_shear(run_cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("runs") / "shear"
    run_cli("shear", "--grains", "12x12", "--strain", 0.5, "--transient-strain", 0.2, "--preparation-time", 5,
            "--out", out, "--quiet", check=True)
    return out


def test_reads_a_tiny_shear_run(tiny_shear):
    run = granmix.read_run(tiny_shear)
    assert run.kind == "shear" and run.path == str(tiny_shear)
    with open(tiny_shear / "summary.json") as f:
        assert run.summary == json.load(f)
    with open(tiny_shear / "inputs.json") as f:
        assert run.inputs == json.load(f)
    grains = 12 * 12
    # The datasets of docs/dem-output.md, with their shapes.
    series = len(run["timeseries/time"])
    for name in ("time", "strain", "phase", "sigma_xx", "sigma_xy", "sigma_yx", "sigma_yy", "packing_fraction",
                 "length_y", "coordination", "kinetic_energy", "rotational_energy", "elastic_energy"):
        assert run["timeseries/" + name].shape == (series,), name
    for name, shape in (("id", (grains,)), ("diameter", (grains,)), ("omega", (grains,)), ("position", (grains, 3)),
                        ("velocity", (grains, 3)), ("x_unwrapped", (grains,)), ("y_unwrapped", (grains,))):
        assert run["final/" + name].shape == shape, name
    assert sorted(run["final/id"]) == list(range(grains))
    assert np.all((run["final/diameter"] >= 0.8) & (run["final/diameter"] <= 1.2))
    for group in ("msd", "vacf"):
        lags = len(run[group + "/lag"])
        assert run[group + "/value"].shape == run[group + "/value_x"].shape == (lags,)
    records = len(run.strain)
    assert run.profiles.shape == (records, run.summary["mixing"]["bins"])
    for name in ("sigma2", "sigma2_err", "mixing_index", "mixing_index_err"):
        assert run["mixing/" + name].shape == (records,)
    # summary.json and run.h5 tell the same story.
    np.testing.assert_array_equal(run.sigma2, run.summary["mixing"]["sigma2"])
    np.testing.assert_array_equal(run.strain, run.summary["mixing"]["strain"])
    np.testing.assert_array_equal(run.mixing_index, run.summary["mixing"]["mixing_index"])
    measuring = run["timeseries/phase"] == 2
    assert run.summary["rheology"]["samples"] == np.count_nonzero(measuring)
    assert run.summary["rheology"]["phi"] == pytest.approx(run["timeseries/packing_fraction"][measuring].mean(),
                                                           rel=SUMMATION_RTOL)
    assert run.attrs["vacf"]["psi"] == run.summary["diffusion"]["psi"]
    assert run.attrs["final"]["length_x"] == run.summary["inputs"]["box"]["Lx"]
    # Red grains are those below L_y/2 at the colouring (snapshot 0), and the mixing starts unmixed.
    at_colouring = run["mixing/snapshots/0/position"][:, 1]
    red_by_height = at_colouring < run.attrs["mixing/snapshots/0"]["length_y"] / 2
    np.testing.assert_array_equal(run["mixing/red"] == 1, red_by_height)  # both indexed by grain id
    assert run.mixing_index[0] == pytest.approx(0.0, abs=1e-12) and run.strain[0] == 0.0
    np.testing.assert_allclose(run.time, run.strain / run.summary["inputs"]["derived"]["shear_rate"])
    with pytest.raises(KeyError, match="only a mix run has fields"):
        run.fields


def test_reads_a_mix_run_that_equals_the_same_run_in_process(run_cli, tiny_shear, tmp_path):
    out = tmp_path / "mix"
    run_cli("mix", "--diffusivity", 0.1, "-I", 0.1, "--strain", 0.5, "--like", tiny_shear, "--grid", "2x32",
            "--record-every", 0.05, "--fields-at", 0.25, "--integrator", "cvode", "--out", out, check=True)
    run = granmix.read_run(out)
    assert run.kind == "mix"
    assert run.inputs["grid"]["height"] == granmix.read_run(tiny_shear).summary["inputs"]["box"]["Ly"]
    in_process = granmix.mix(diffusivity=0.1, I=0.1, strain=0.5, like=tiny_shear, grid=(2, 32), record_every=0.05,
                             fields_at=[0.25], integrator="cvode")
    # The same library code on the same input: the same numbers, bit for bit.
    np.testing.assert_array_equal(run.sigma2, in_process.sigma2)
    np.testing.assert_array_equal(run.strain, in_process.strain)
    np.testing.assert_array_equal(run.profiles, in_process.profiles)
    np.testing.assert_array_equal(run["fields/strain"], in_process.field_strain)
    np.testing.assert_array_equal(run.fields, in_process.fields)
    np.testing.assert_array_equal(run["grid/y_centers"], in_process.y)
    np.testing.assert_allclose(run.time, in_process.time, rtol=SUMMATION_RTOL)
    assert run.fields.shape == (3, 32, 2)
    assert run.attrs["/"]["law"] == in_process.law and run.attrs["/"]["nx"] == 2
    assert run.summary["mixing"]["sigma2"] == in_process.sigma2.tolist()
    for key in ("inertial_number", "cohesion_number", "strain", "end_time", "grid", "scheme", "boundary_y"):
        assert in_process.inputs[key] == run.inputs[key], key


def test_reads_a_compare_run(run_cli, tmp_path):
    # compare needs Fickian growth inside the common record: a longer tiny run than the one above.
    dem, mix, cmp = tmp_path / "dem", tmp_path / "mix", tmp_path / "cmp"
    run_cli("shear", "--grains", "12x12", "--strain", 4, "--transient-strain", 0.2, "--preparation-time", 5,
            "--out", dem, "--quiet", check=True)
    run_cli("mix", "--diffusivity", 0.1, "-I", 0.1, "--strain", 4, "--like", dem, "--grid", "1x32",
            "--record-every", 0.1, "--out", mix, check=True)
    run_cli("compare", "--dem", dem, "--continuum", mix, "--out", cmp, "--no-figures", "--quiet", check=True)
    run = granmix.read_run(cmp)
    assert run.kind == "compare" and run.data == {}
    assert set(run.runs) == {"dem", "continuum"}
    assert run.runs["dem"].kind == "shear" and run.runs["continuum"].kind == "mix"
    assert run.runs["dem"].summary == granmix.read_run(dem).summary
    assert run.summary["D_law"] == pytest.approx(0.1 / 0.1, rel=SUMMATION_RTOL)  # D/(shear rate d^2) = D/I
    # Moved away from the runs it names, a comparison still reads (without them).
    moved = tmp_path / "moved"
    shutil.copytree(cmp, moved)
    shutil.rmtree(dem)
    assert set(granmix.read_run(moved).runs) == {"continuum"}


def test_bad_run_directories(tiny_shear, tmp_path):
    with pytest.raises(ValueError, match="run directory does not exist"):
        granmix.read_run(tmp_path / "nothing")
    with pytest.raises(ValueError, match=r"no summary\.json \(not a finished granmix shear, mix or compare run\)"):
        granmix.read_run(tmp_path)
    broken = tmp_path / "broken"
    shutil.copytree(tiny_shear, broken)
    (broken / "run.h5").write_bytes(b"not an HDF5 file" * 64)
    with pytest.raises(ValueError, match=r"run\.h5: not a readable HDF5 file"):
        granmix.read_run(broken)
    (broken / "summary.json").write_text('{"diffusion": ')
    with pytest.raises(ValueError, match=r"summary\.json: not valid JSON"):
        granmix.read_run(broken)
    (broken / "summary.json").write_text('{"law": "constant"}')
    with pytest.raises(ValueError, match="not the summary of a granmix shear, mix or compare run"):
        granmix.read_run(broken)
    # The process is healthy after h5py's error: the continuum model still runs.
    assert granmix.mix(diffusivity=0.1, strain=0.1, grid=(1, 8)).sigma2[-1] > 0


def test_read_summary_is_read_run_without_the_hdf5(tiny_shear, tmp_path):
    assert granmix.read_summary(tiny_shear) == granmix.read_run(tiny_shear).summary
    assert granmix.read_summary(tiny_shear, kind="shear")["inputs"]["parameters"]["grains_x"] == 12
    with pytest.raises(ValueError, match="a granmix shear run, not a mix run"):
        granmix.read_summary(tiny_shear, kind="mix")
    with pytest.raises(ValueError, match="no summary.json"):
        granmix.read_summary(tmp_path)


def test_string_attributes_are_text(tiny_shear):
    """granmix writes HDF5 string attributes as variable-length UTF-8, which h5py returns as str (a
    fixed-length string would come back as bytes and show as b'...' in reports)."""
    import h5py

    with h5py.File(tiny_shear / "run.h5", "r") as f:
        strings = {}
        f.visititems(lambda name, obj: strings.update(
            {f"{name}@{key}": value for key, value in obj.attrs.items() if isinstance(value, (str, bytes))}))
    assert strings, "run.h5 has string attributes (units)"
    assert all(isinstance(value, str) for value in strings.values()), [k for k, v in strings.items() if isinstance(v, bytes)]


def xdmf_references(directory, name):
    """(dataset path, its HDF5 shape, the Dimensions the XDMF file states) for every HDF DataItem of
    DIR/NAME, read with xml.etree and h5py (an independent reader of what ParaView would open)."""
    import xml.etree.ElementTree as ElementTree

    import h5py

    root = ElementTree.parse(directory / name).getroot()
    assert root.tag == "Xdmf" and root.get("Version") == "3.0"
    out = []
    for item in root.iter("DataItem"):
        if item.get("Format") != "HDF":
            continue
        file_name, dataset = item.text.strip().split(":", 1)
        with h5py.File(directory / file_name, "r") as f:
            assert dataset in f, f"{name} names {dataset}, which {file_name} does not hold"
            out.append((dataset, f[dataset].shape, tuple(int(d) for d in item.get("Dimensions").split())))
    return out


def test_xdmf_sidecars_name_datasets_that_exist_with_their_shapes(run_cli, tiny_shear, tmp_path):
    grains = xdmf_references(tiny_shear, "run.xmf")
    assert {d for d, _, _ in grains} == {"/final/position", "/final/diameter", "/final/velocity", "/final/omega"}
    for dataset, shape, stated in grains:
        assert shape == stated, dataset
    out = tmp_path / "mix2d"
    run_cli("mix", "--diffusivity", 0.1, "-I", 0.1, "--strain", 0.5, "--grid", "3x8", "--fields-at", 0.25,
            "--out", out, check=True)
    fields = xdmf_references(out, "fields.xmf")
    assert [d for d, _, _ in fields] == ["/fields/c_0", "/fields/c_1", "/fields/c_2"]  # strains 0, 0.25, 0.5
    for dataset, shape, stated in fields:
        assert shape == stated == (8, 3), dataset
