"""granmix.read_run: what `granmix shear`, `granmix mix` and `granmix compare` (or predict/demo) wrote.

Layouts: docs/dem-output.md (shear: summary.json, inputs.json, run.h5), docs/continuum-output.md
(mix: summary.json, inputs.json, fields.h5) and apps/cmd_compare.cpp (compare: summary.json, with the
DEM and continuum run directories it compared named in summary["inputs"]). Units as in those files:
lengths in d, times in t_i, D in shear rate * d^2 (shear rate = I).
"""

import json
import os
from dataclasses import dataclass, field

import numpy as np


@dataclass
class Run:
    """One finished granmix run directory.

    kind      "shear" | "mix" | "compare"
    path      the directory
    summary   summary.json as a dict (the headline numbers)
    inputs    inputs.json as a dict (summary["inputs"] where there is no inputs.json)
    data      every HDF5 dataset of run.h5 (shear) or fields.h5 (mix) as a numpy array, keyed by its
              path without the leading '/', e.g. "mixing/sigma2", "msd/value", "fields/c_0"
    attrs     HDF5 attributes by object path ("/" for the root, "final", "msd", "fields/c_0", ...)
    runs      compare: the runs it compared, {"dem": Run, "continuum": Run, "continuum-bagnold": Run}
              for those whose directories exist (subfolders of a predict/demo directory, else the
              paths in summary["inputs"])

    run["mixing/sigma2"] is run.data["mixing/sigma2"]. strain, sigma2, mixing_index, profiles and time
    give the mixing series of a shear or mix run (strain since the red/blue colouring; sigma^2 [d^2];
    time [t_i]).
    """

    kind: str
    path: str
    summary: dict
    inputs: dict
    data: dict = field(default_factory=dict)
    attrs: dict = field(default_factory=dict)
    runs: dict = field(default_factory=dict)

    def __getitem__(self, key):
        return self.data[key]

    def _mixing(self, name):
        key = "mixing/" + name
        if key not in self.data:
            raise KeyError(f"{self.path}: a {self.kind} run has no {key}")
        return self.data[key]

    @property
    def strain(self):
        """Strain of each mixing record (shear: since the colouring at the start of measurement)."""
        return self._mixing("strain")

    @property
    def sigma2(self):
        """Fitted mixing width sigma^2 [d^2] at each record."""
        return self._mixing("sigma2")

    @property
    def mixing_index(self):
        """M = 1 - var(c)/var(c0) at each record."""
        return self._mixing("mixing_index")

    @property
    def profiles(self):
        """(records, bins) red fraction profiles c(y)."""
        return self._mixing("profiles")

    @property
    def time(self):
        """Time of each mixing record since the colouring [t_i] (strain / shear rate)."""
        if "mixing/time" in self.data:
            return self.data["mixing/time"]
        if self.kind == "shear":
            return self.strain / float(self.summary["inputs"]["derived"]["shear_rate"])
        return self.strain / float(self.attrs["/"]["shear_rate"])

    @property
    def fields(self):
        """mix: (snapshots, ny, nx) red fraction at the strains of data["fields/strain"]."""
        if self.kind != "mix":
            raise KeyError(f"{self.path}: only a mix run has fields")
        count = len(self.data["fields/strain"])
        return np.stack([self.data[f"fields/c_{k}"] for k in range(count)])


def _read_json(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except ValueError as e:
        raise ValueError(f"{path}: not valid JSON: {e}") from None
    except OSError as e:
        raise ValueError(f"{path}: cannot read: {e.strerror}") from None


def _attribute_value(value):
    if isinstance(value, bytes):
        return value.decode("utf-8")
    if isinstance(value, np.ndarray) and value.shape == ():
        value = value[()]
    if isinstance(value, np.generic):
        return value.item()
    return value


def _read_hdf5(path):
    """(datasets, attributes) of every object in an HDF5 file, as numpy arrays and Python scalars."""
    import h5py  # only the readers need it

    data, attrs = {}, {}
    try:
        with h5py.File(path, "r") as f:
            attrs["/"] = {k: _attribute_value(v) for k, v in f.attrs.items()}

            def visit(name, obj):
                if obj.attrs:
                    attrs[name] = {k: _attribute_value(v) for k, v in obj.attrs.items()}
                if isinstance(obj, h5py.Dataset):
                    data[name] = obj[()]

            f.visititems(visit)
    except OSError as e:
        raise ValueError(f"{path}: not a readable HDF5 file ({e})") from None
    return data, attrs


def _kind(summary, directory):
    if not isinstance(summary, dict):
        return None
    if "D_mix_dem" in summary:
        return "compare"
    if "diffusion" in summary and os.path.isfile(os.path.join(directory, "run.h5")):
        return "shear"
    if "conservation" in summary and os.path.isfile(os.path.join(directory, "fields.h5")):
        return "mix"
    return None


def _summary_and_kind(directory):
    directory = os.fspath(directory)
    if not os.path.isdir(directory):
        raise ValueError(f"{directory}: run directory does not exist")
    summary_path = os.path.join(directory, "summary.json")
    if not os.path.isfile(summary_path):
        raise ValueError(f"{directory}: no summary.json (not a finished granmix shear, mix or compare run)")
    summary = _read_json(summary_path)
    kind = _kind(summary, directory)
    if kind is None:
        raise ValueError(f"{summary_path}: not the summary of a granmix shear, mix or compare run "
                         "(or its run.h5 / fields.h5 is missing)")
    return summary, kind


def read_summary(directory, kind=None):
    """The summary.json of a finished `granmix shear`, `granmix mix` or `granmix compare` directory as a
    dict, without reading its HDF5 files (for tables over many runs). `kind` ("shear", "mix",
    "compare"), if given, is required. Raises ValueError as read_run does, or when the kind differs.
    """
    summary, found = _summary_and_kind(directory)
    if kind is not None and found != kind:
        raise ValueError(f"{os.fspath(directory)}: a granmix {found} run, not a {kind} run")
    return summary


def read_run(directory):
    """Reads a finished `granmix shear`, `granmix mix` or `granmix compare` (predict, demo) directory.

    Returns a granmix.Run: summary and inputs as dicts, every HDF5 dataset as a numpy array (h5py).
    Raises ValueError naming the directory or file when it is missing, unfinished (no summary.json),
    not one of these runs, or holds a file that is not valid JSON or HDF5.
    """
    directory = os.fspath(directory)
    summary, kind = _summary_and_kind(directory)
    inputs_path = os.path.join(directory, "inputs.json")
    inputs = _read_json(inputs_path) if os.path.isfile(inputs_path) else dict(summary.get("inputs", {}))
    run = Run(kind=kind, path=directory, summary=summary, inputs=inputs)
    if kind == "shear":
        run.data, run.attrs = _read_hdf5(os.path.join(directory, "run.h5"))
    elif kind == "mix":
        run.data, run.attrs = _read_hdf5(os.path.join(directory, "fields.h5"))
    else:
        named = summary.get("inputs", {})
        for key, named_key in (("dem", "dem"), ("continuum", "continuum"), ("continuum-bagnold", None)):
            candidates = [os.path.join(directory, key)]
            if named_key and isinstance(named.get(named_key), str):
                candidates.append(named[named_key])
            for candidate in candidates:
                if os.path.isfile(os.path.join(candidate, "summary.json")):
                    run.runs[key] = read_run(candidate)
                    break
    return run


__all__ = ["Run", "read_run", "read_summary"]
