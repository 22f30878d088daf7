"""granmix.mix: the continuum mixing model of `granmix mix`, run in-process, results as numpy arrays."""

import os
import warnings
from dataclasses import dataclass, field

import numpy as np

from . import _granmix


@dataclass(frozen=True)
class MixResult:
    """What a continuum mixing run gives back (nothing is written to disk).

    Units: lengths in d, times in t_i, D in d^2/t_i (d = rho = P = 1, shear rate = I).

    strain, time       (records,) strain since the start and t = strain / I [t_i]
    sigma2             (records,) fitted mixing width sigma^2 [d^2] (periodic two-interface erf; the
                       DEM uses the same fit), so sigma^2 = 2 D t while the growth is Fickian
    mixing_index       (records,) M = 1 - var(c)/var(c0) of the x-averaged profile
    profiles           (records, ny) x-averaged red fraction c(y)
    y, x               cell centres [d], (ny,) and (nx,)
    field_strain       (snapshots,) strains of the saved fields: 0, fields_at, the end
    fields             (snapshots, ny, nx) red fraction c, row j = y index
    diffusivity        D_yy [d^2/t_i] of the law at (I, C), or the harmonic mean of a D profile
    diffusivity_yy     (ny,) D_yy per row of cells [d^2/t_i]
    packing_fraction   (ny,) phi per row of cells (1 unless given)
    band_centres, band_width   the bands of initial='stripes' | 'band' [d] (empty, 0 for 'half')
    band_drift, band_variance  (records, bands) phi-weighted mean displacement [d] and variance [d^2]
                       of each band's red about its initial centre (valid while the spread is small
                       against the band spacing); (records, 0) for 'half'
    law, integrator    descriptions, as in the CLI's outputs
    mass_relative_drift, c_min, c_max   conservation and bounds over all records
    wall_seconds, statistics            cost (steps, rhs_evaluations, ...)
    warnings           the closure warnings issued (also as granmix.ClosureRangeWarning)
    inputs             the resolved inputs (the keys of the CLI's inputs.json that apply)
    """

    strain: np.ndarray
    time: np.ndarray
    sigma2: np.ndarray
    mixing_index: np.ndarray
    profiles: np.ndarray
    y: np.ndarray
    x: np.ndarray
    field_strain: np.ndarray
    fields: np.ndarray
    diffusivity: float
    diffusivity_yy: np.ndarray
    law: str
    integrator: str
    mass_relative_drift: float
    c_min: float
    c_max: float
    wall_seconds: float
    statistics: dict
    warnings: list
    inputs: dict = field(default_factory=dict)
    packing_fraction: np.ndarray = None
    band_centres: np.ndarray = None
    band_width: float = 0.0
    band_drift: np.ndarray = None
    band_variance: np.ndarray = None

    @property
    def c(self):
        """The red fraction at the end of the run, shape (ny, nx)."""
        return self.fields[-1]


def _parse_grid(grid):
    """(nx, ny) from "NXxNY" or a pair, with the CLI's message (--grid) for anything else."""
    if isinstance(grid, str):
        nx, sep, ny = grid.partition("x")
        try:
            if not sep:
                raise ValueError
            return int(nx, 10), int(ny, 10)
        except ValueError:
            raise ValueError(
                f"--grid = '{grid}' is invalid; valid: NXxNY, e.g. 1x256 or 128x128") from None
    try:
        nx, ny = grid
        if int(nx) != nx or int(ny) != ny:
            raise ValueError
        return int(nx), int(ny)
    except (TypeError, ValueError):
        raise ValueError(
            f"--grid = {grid!r} is invalid; valid: NXxNY, e.g. 1x256 or (1, 256)") from None


def _default_dem_cell(closure, closure_law, inertial, cohesion, cell_grains):
    """The CLI's default domain (apps/cmd_mix.cpp default_dem_cell): the DEM's N x N cell in steady shear
    (N = cell_grains, else 40), at phi(I, C) of the closure's rheology when it has one, else the DEM's
    typical flowing packing fraction."""
    grains = 40 if cell_grains is None else int(round(cell_grains))
    phi = _granmix.typical_flowing_packing_fraction
    if closure is not None:
        try:
            loaded = closure if isinstance(closure, _granmix.Closure) else _granmix.load_closure(
                os.fspath(closure), closure_law)
            if loaded.has_rheology:
                with warnings.catch_warnings():  # the range warning comes once, from the law's D
                    warnings.simplefilter("ignore", _granmix.ClosureRangeWarning)
                    phi = float(loaded.packing_fraction(inertial, cohesion))
        except (ValueError, TypeError):
            pass  # a bad closure is reported when the law is built, with the CLI's message
    return _granmix.dem_cell(grains, phi)


def _cell_size_of_run(directory):
    """(L_x, L_y [d], grains_y) of a `granmix shear` run, read by the C++ reader the CLI's --like uses
    (common::read_shear_run_cell), with its messages."""
    return _granmix._shear_run_cell(os.fspath(directory))


def _petsc_option_list(options):
    """{"ts_type": "bdf", "-snes_monitor": None} -> [("-ts_type", "bdf"), ("-snes_monitor", None)]."""
    if options is None:
        return []
    if not isinstance(options, dict):
        raise ValueError("petsc_options must be a dict such as {'ts_type': 'bdf'}")
    out = []
    for name, value in options.items():
        name = str(name)
        if not name.startswith("-"):
            name = "-" + name
        if value is None:
            out.append((name, None))
        elif isinstance(value, bool):
            out.append((name, "true" if value else "false"))
        else:
            out.append((name, str(value)))
    return out


def mix(closure=None, *, closure_law=None, bagnold=None, diffusivity=None, diffusivity_profile=None,
        I=0.1, C=0.0, strain=20.0, grid=(1, 256), height=None, width=None, like=None,
        integrator="petsc", scheme="mc", boundary="lees-edwards", rtol=1e-6, atol=1e-9,
        fixed_step=0.0, record_every=0.5, fields_at=(), anisotropy=1.0, petsc_options=None,
        progress=None, packing_fraction=None, velocity_x=None, initial="half", bands=(), band_width=0.0,
        cell_grains=None):
    """Runs the continuum mixing model of `granmix mix` and returns a granmix.MixResult.

    d(phi c)/dt + div(phi c u) = div(phi D grad c) with u = (I (y - L_y/2), 0) and phi = 1 unless
    given, red (c = 1) below L_y/2 at strain 0 unless `initial` says otherwise; lengths in d, times in
    t_i, shear rate = I. The diffusivity, exactly one of:
      closure              a closure file path or a granmix.Closure; D at the uniform (I, C)
      closure_law          with a closure path: 'best' (default: the law the file records as fitting
                           its D best) | 'paper' | 'free' | 'bagnold'
      bagnold              b of D = b I (paper eq 1; segregation models use 0.042)
      diffusivity          a constant D [d^2/t_i]
      diffusivity_profile  D_yy per row of cells, an array of ny values [d^2/t_i] (row j centred at
                           y = (j + 1/2) L_y/ny); D_xx = anisotropy * D_yy
    Other arguments (the CLI's options of the same names and defaults):
      I, C                 inertial and cohesion numbers; the shear rate is I [1/t_i]
      strain               final strain (end time strain / I [t_i])
      grid                 (nx, ny) or "NXxNY"; nx = 1 is the x-averaged 1D problem in y
      height, width        L_y, L_x [d] (default: granmix.dem_cell(N, phi), the DEM's N x N cell in steady
                           shear, N = cell_grains or 40, phi of the closure's rheology at (I, C) or 0.80)
      like                 a `granmix shear` run directory: L_x, L_y from its summary.json (and
                           cell_grains, unless given)
      cell_grains          with a calibrated closure that carries a cell-size law: carry D to a square
                           cell of this many grains across, D = D_cal F(I, C; N, N_cal) (docs/finite-size.md)
      integrator           'petsc' (PETSc TS, ARKIMEX unless petsc_options say otherwise) | 'cvode' | 'arkode'
      scheme               advection/remap reconstruction 'upwind' | 'minmod' | 'vanleer' | 'mc'
      boundary             y boundary 'lees-edwards' | 'walls'
      rtol, atol           local error tolerances of the integrator
      fixed_step           > 0: fixed steps of this size [t_i] (not cvode)
      record_every         record sigma^2, M and the profile every this strain
      fields_at            also keep the 2D field at these strains (0 and the end always)
      anisotropy           D_xx / D_yy
      petsc_options        PETSc options database for this run only, e.g. {"ts_type": "bdf"}
                           ({"-ksp_monitor": None} for a flag); an option nothing read gives a
                           granmix.GranmixWarning
      progress             callable(strain) after each record (Ctrl-C also stops the run there)
      packing_fraction     phi per row of cells, ny values in (0, 1] (grain density of a flow whose
                           packing varies across y; conservative form, docs/verification-continuum.md)
      velocity_x           u_x per row of cells, ny values [d/t_i] (with lees-edwards, u_x - I y must be
                           periodic: the image offset is I L_y t)
      initial              'half' | 'stripes' (red bands around each of `bands`) | 'band' (one band: a
                           thin one is the propagator of a grain starting there)
      bands, band_width    band centres y_b [d] and width [d] (0: L_y/(2K) for K stripes, 2 cells for
                           a band)

    Raises ValueError with the CLI's message for bad input (before anything runs), RuntimeError when
    PETSc or SUNDIALS fails. A calibrated closure used outside its (I, C) range or its DEM cell gives
    granmix.ClosureRangeWarning with the text `granmix mix` prints. Under `mpirun -n K python3 ...`
    the petsc integrator decomposes the grid over the K ranks and every rank gets the whole result.
    """
    nx, ny = _parse_grid(grid)
    cell_grains_given = cell_grains is not None
    if like is not None and (height is not None or width is not None):
        raise ValueError("--like and --height/--width: give one or the other")
    cell_width = cell_height = None
    if like is not None:
        cell_width, cell_height, run_grains = _cell_size_of_run(like)
        if cell_grains is None:
            cell_grains = run_grains  # the cell the prediction is compared with, as the CLI
    if height is not None:
        cell_height = float(height)
    if width is not None:
        cell_width = float(width)
    if cell_width is None or cell_height is None:
        default_width, default_height = _default_dem_cell(closure, closure_law, I, C, cell_grains)
        cell_width = default_width if cell_width is None else cell_width
        cell_height = default_height if cell_height is None else cell_height
    options = _petsc_option_list(petsc_options)

    profile = None if diffusivity_profile is None else np.asarray(diffusivity_profile, dtype=float)

    # warning_stacklevel 2: warnings point at the caller of granmix.mix.
    raw = _granmix._run_mixing(
        closure=closure, closure_law=closure_law,
        bagnold=None if bagnold is None else float(bagnold),
        diffusivity=None if diffusivity is None else float(diffusivity), profile=profile, nx=nx, ny=ny, width=cell_width, height=cell_height, I=float(I),
        C=float(C), strain=float(strain), record_every=float(record_every),
        fields_at=[float(s) for s in fields_at], anisotropy=float(anisotropy), boundary=boundary,
        scheme=scheme, integrator=integrator, rtol=float(rtol), atol=float(atol),
        fixed_step=float(fixed_step), petsc_options=options, progress=progress, warning_stacklevel=2,
        packing_fraction=None if packing_fraction is None else np.asarray(packing_fraction, dtype=float),
        velocity_x=None if velocity_x is None else np.asarray(velocity_x, dtype=float), initial=initial,
        bands=[float(b) for b in bands], band_width=float(band_width),
        cell_grains=None if cell_grains is None else float(cell_grains), cell_grains_given=cell_grains_given)

    inputs = {
        "law": raw["law"],
        "diffusivity": raw["diffusivity"],
        "diffusivity_unit": "d^2/t_i",
        "inertial_number": float(I),
        "cohesion_number": float(C),
        "shear_rate": float(I),
        "shear_rate_unit": "1/t_i",
        "strain": float(strain),
        "end_time": float(strain) / float(I),
        "time_unit": "t_i",
        "grid": {"nx": nx, "ny": ny, "width": cell_width, "height": cell_height, "length_unit": "d",
                 "cell_size_from": "options/default" if like is None else os.fspath(like)},
        "boundary_y": boundary,
        "scheme": scheme,
        "anisotropy_dxx_over_dyy": float(anisotropy),
        "integrator": {"kind": integrator, "rtol": float(rtol), "atol": float(atol),
                       "fixed_step": float(fixed_step),
                       "petsc_options": [x for pair in options for x in pair if x is not None]},
        "record_every_strain": min(float(record_every), float(strain)),
        "fields_at_strain": [float(s) for s in fields_at],
        "initial_condition": initial,
        "band_centers": [float(b) for b in bands],
        "version": _granmix.__version__,
    }
    if raw["closure_file"] is not None:
        inputs["closure_file"] = raw["closure_file"]
        inputs["closure_law"] = raw["closure_law"]
    strain_records = raw["strain"]
    return MixResult(
        strain=strain_records, time=strain_records / float(I), sigma2=raw["sigma2"],
        mixing_index=raw["mixing_index"], profiles=raw["profiles"], y=raw["y"], x=raw["x"],
        field_strain=raw["field_strain"], fields=raw["fields"], diffusivity=raw["diffusivity"],
        diffusivity_yy=raw["diffusivity_yy"], law=raw["law"], integrator=raw["integrator"],
        mass_relative_drift=raw["mass_relative_drift"], c_min=raw["c_min"], c_max=raw["c_max"],
        wall_seconds=raw["wall_seconds"], statistics=dict(raw["statistics"]),
        warnings=list(raw["warnings"]), inputs=inputs, packing_fraction=raw["packing_fraction"],
        band_centres=raw["band_centres"], band_width=raw["band_width"], band_drift=raw["band_drift"],
        band_variance=raw["band_variance"])


__all__ = ["MixResult", "mix"]
