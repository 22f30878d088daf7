"""granmix: shear-induced diffusion in dense granular flows, from Python.

The diffusivity closure D(I, C), the continuum mixing model and readers for what the granmix CLI
writes, with every result a numpy array:

    import granmix
    closure = granmix.load_closure("data/closure_reference.json")      # law="best" | "paper" | "free" | "bagnold"
    D = closure.D([0.02, 0.05, 0.1], C=2)                              # ufunc broadcasting
    result = granmix.mix(closure, I=0.05, C=2, strain=10)              # PETSc TS, nothing written
    result.strain, result.sigma2, result.fields[-1]                     # numpy arrays
    run = granmix.read_run("dem")                                      # granmix shear | mix | compare
    granmix.paper.D(0.05, C=2)                                         # the paper's own eq 10 fit
    run.summary["diffusion"]["D_einstein"], run["mixing/sigma2"]

Units everywhere (as in the CLI): mean grain diameter d = 1, grain density rho = 1, imposed normal
stress P = 1, so t_i = d sqrt(rho/P) = 1 and the shear rate is I. Lengths in d, times in t_i,
D in d^2/t_i (so D/(shear rate d^2) = D/I), sigma^2 in d^2.

Errors: bad input raises ValueError with the CLI's one-line message; PETSc and SUNDIALS failures raise
RuntimeError. Warnings: granmix.ClosureRangeWarning (a calibrated closure used outside its (I, C) range
or DEM cell, the CLI's warning text) and granmix.GranmixWarning (e.g. an unused PETSc option).
See docs/python.md.
"""

from ._granmix import (
    CalibrationCell,
    CalibrationRange,
    CellSizeLaw,
    Closure,
    ClosureRangeWarning,
    GranmixWarning,
    __version__,
    bagnold_law,
    cell_size_law_form,
    constant_law,
    dem_cell,
    typical_flowing_packing_fraction,
    load_cell_size_law,
    load_closure,
    paper,
)
from .mixing import MixResult, mix
from .runs import Run, read_run, read_summary

__all__ = [
    "CalibrationCell",
    "CalibrationRange",
    "CellSizeLaw",
    "Closure",
    "ClosureRangeWarning",
    "GranmixWarning",
    "MixResult",
    "Run",
    "__version__",
    "bagnold_law",
    "cell_size_law_form",
    "constant_law",
    "dem_cell",
    "typical_flowing_packing_fraction",
    "load_cell_size_law",
    "load_closure",
    "mix",
    "paper",
    "read_run",
    "read_summary",
]
