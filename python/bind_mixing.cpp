// granmix._run_mixing: the continuum mixing problem of `granmix mix` (continuum::run_mixing) run in the
// interpreter, results returned as numpy arrays and nothing written. PETSc is initialised once per
// process at the first run (and finalised at interpreter exit); each run's PETSc options live in a
// database of their own, and PETSc errors come back as Python exceptions instead of tracebacks on stderr.
#include <fmt/core.h>
#include <petscsys.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cstdlib>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "closure/calibrated_law.hpp"
#include "closure/diffusivity_law.hpp"
#include "common/shear_summary.hpp"
#include "continuum/mixing_run.hpp"
#include "continuum/petsc_session.hpp"
#include "python/bindings.hpp"

namespace py = pybind11;
using namespace py::literals;

namespace granmix::python {

namespace {

// ---- PETSc lifetime ---------------------------------------------------------------------------

std::unique_ptr<continuum::PetscSession> petsc_session;  // from the first run to interpreter exit
bool petsc_finalised = false;

void finalise_petsc() {
  petsc_session.reset();  // PetscFinalize, and MPI_Finalize if PETSc started MPI
  petsc_finalised = true;
}

void ensure_petsc() {
  if (petsc_session) return;
  if (petsc_finalised)
    throw std::runtime_error("PETSc has been finalised in this process (MPI cannot be started twice)");
  // OpenMPI refuses to start as root without these (DESIGN.md §5); a user's own setting wins.
  setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 0);
  setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 0);
  // Python keeps its own signal handling (Ctrl-C, faulthandler): PETSc installs none.
  petsc_session = std::make_unique<continuum::PetscSession>(std::vector<std::string>{"-no_signal_handler"});
  py::module_::import("atexit").attr("register")(py::cpp_function(&finalise_petsc));
}

// ---- PETSc errors and options ----------------------------------------------------------------

// Keeps the first message of the current PETSc error (the traceback's initial frame) instead of
// printing the traceback; the continuum code turns the error code into std::runtime_error.
PetscErrorCode record_petsc_error(MPI_Comm, int line, const char* function, const char* file,
                                  PetscErrorCode code, PetscErrorType type, const char* message,
                                  void* context) {
  auto& log = *static_cast<std::string*>(context);
  if (type == PETSC_ERROR_INITIAL)
    log = fmt::format("{} (PETSc error {} in {}, {}:{})", message ? message : "", static_cast<int>(code),
                      function ? function : "?", file ? file : "?", line);
  return code;
}

void petsc_check(PetscErrorCode code, const char* call) {
  if (code != 0)
    throw std::runtime_error(fmt::format("PETSc call failed (error {}): {}", static_cast<int>(code), call));
}

using PetscOptionList = std::vector<std::pair<std::string, std::optional<std::string>>>;

// The run's options ({"-ts_type": "bdf"}) as PETSc's default database while it lives, so that runs do
// not see each other's options; the error handler that records messages is pushed with it.
class RunPetscScope {
 public:
  explicit RunPetscScope(const PetscOptionList& options) {
    petsc_check(PetscOptionsCreate(&options_), "PetscOptionsCreate");
    for (const auto& [name, value] : options) {
      if (PetscOptionsSetValue(options_, name.c_str(), value ? value->c_str() : nullptr) != 0) {
        PetscOptionsDestroy(&options_);
        throw std::invalid_argument(
            fmt::format("PETSc option '{}' is invalid; valid: a name starting with '-'", name));
      }
    }
    petsc_check(PetscOptionsPush(options_), "PetscOptionsPush");
    PetscPushErrorHandler(&record_petsc_error, &error_message_);
  }
  ~RunPetscScope() {
    PetscPopErrorHandler();
    PetscOptionsPop();
    PetscOptionsDestroy(&options_);
  }
  RunPetscScope(const RunPetscScope&) = delete;
  RunPetscScope& operator=(const RunPetscScope&) = delete;

  const std::string& error_message() const { return error_message_; }
  // Options that nothing read (misspelt, or for a component this integrator does not use).
  std::vector<std::string> unused() const {
    PetscInt count = 0;
    char** names = nullptr;
    char** values = nullptr;
    std::vector<std::string> out;
    if (PetscOptionsLeftGet(options_, &count, &names, &values) != 0) return out;
    for (PetscInt k = 0; k < count; ++k) out.push_back(std::string("-") + names[k]);
    PetscOptionsLeftRestore(options_, &count, &names, &values);
    return out;
  }

 private:
  PetscOptions options_ = nullptr;
  std::string error_message_;
};

// ---- results as numpy arrays ------------------------------------------------------------------

py::array_t<double> to_array(const std::vector<double>& values) {
  py::array_t<double> out(static_cast<py::ssize_t>(values.size()));
  std::copy(values.begin(), values.end(), out.mutable_data());
  return out;
}

// rows of equal length `columns` as a (rows.size(), columns) array
py::array_t<double> to_array(const std::vector<std::vector<double>>& rows, std::size_t columns) {
  py::array_t<double> out({static_cast<py::ssize_t>(rows.size()), static_cast<py::ssize_t>(columns)});
  double* data = out.mutable_data();
  for (const auto& row : rows) data = std::copy(row.begin(), row.end(), data);
  return out;
}

py::dict result_dict(const continuum::MixRunParameters& p, const continuum::MixRunResult& r,
                     const std::vector<double>& diffusivity_yy, const std::vector<std::string>& warnings) {
  const auto& grid = p.grid;
  std::vector<double> x(grid.nx), y(grid.ny), field_strain;
  for (int i = 0; i < grid.nx; ++i) x[i] = grid.x_center(i);
  for (int j = 0; j < grid.ny; ++j) y[j] = grid.y_center(j);
  py::array_t<double> fields({static_cast<py::ssize_t>(r.snapshots.size()), static_cast<py::ssize_t>(grid.ny),
                              static_cast<py::ssize_t>(grid.nx)});
  double* data = fields.mutable_data();
  for (const auto& snapshot : r.snapshots) {
    field_strain.push_back(snapshot.strain);
    data = std::copy(snapshot.concentration.begin(), snapshot.concentration.end(), data);
  }
  const auto& s = r.statistics;
  return py::dict(
      "strain"_a = to_array(r.strain), "sigma2"_a = to_array(r.sigma2),
      "mixing_index"_a = to_array(r.mixing_index), "profiles"_a = to_array(r.profiles, grid.ny),
      "field_strain"_a = to_array(field_strain), "fields"_a = fields, "x"_a = to_array(x),
      "y"_a = to_array(y), "diffusivity"_a = r.diffusivity, "diffusivity_yy"_a = to_array(diffusivity_yy),
      "law"_a = r.law_name, "integrator"_a = r.integrator_description,
      "mass_relative_drift"_a = r.mass_relative_drift, "c_min"_a = r.c_min, "c_max"_a = r.c_max,
      "wall_seconds"_a = r.wall_seconds, "warnings"_a = warnings,
      "statistics"_a = py::dict(
          "steps"_a = s.steps, "rejected_steps"_a = s.rejected_steps, "rhs_evaluations"_a = s.rhs_evaluations,
          "jacobian_evaluations"_a = s.jacobian_evaluations,
          "nonlinear_iterations"_a = s.nonlinear_iterations, "linear_iterations"_a = s.linear_iterations));
}

// ---- the run ------------------------------------------------------------------------------------

// The law of granmix.mix from its closure / closure_law / bagnold / diffusivity arguments, checked after
// the run parameters as in the CLI (apps/cmd_mix.cpp make_law). None when a D profile is given.
py::object mix_law(const py::module_& module, const py::object& closure_object,
                   const std::optional<std::string>& law, std::optional<double> bagnold,
                   std::optional<double> diffusivity, bool profile) {
  const int chosen =
      (closure_object.is_none() ? 0 : 1) + (bagnold ? 1 : 0) + (diffusivity ? 1 : 0) + (profile ? 1 : 0);
  if (chosen != 1)
    throw std::invalid_argument(fmt::format(
        "diffusivity law: give exactly one of closure, bagnold, diffusivity, diffusivity_profile ({} given)",
        chosen));
  if (bagnold) return module.attr("bagnold_law")(*bagnold);
  if (diffusivity) return module.attr("constant_law")(*diffusivity);
  if (profile) return py::none();
  if (py::isinstance(closure_object, module.attr("Closure"))) {
    if (law)
      throw std::invalid_argument(
          "closure_law applies to a closure file; this closure is loaded already (law '" +
          closure_object.attr("law").cast<std::string>() + "')");
    return closure_object;
  }
  return module.attr("load_closure")(py::module_::import("os").attr("fspath")(closure_object), law);
}

// An optional per-row profile (None: empty, the library's default) as ny doubles; anything else than ny
// numbers is refused naming the key, its shape and what one value per row is.
std::vector<double> row_profile(const py::object& object, const char* key, const char* what, int ny) {
  if (object.is_none()) return {};
  const auto array = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(object);
  if (!array || array.ndim() != 1 || array.shape(0) != ny)
    throw std::invalid_argument(fmt::format("{} has shape {}; valid: one {} per row of cells, shape ({},)",
                                            key, py::str(object.attr("shape")).cast<std::string>(), what,
                                            ny));
  return {array.data(), array.data() + ny};
}

py::dict run_mixing(const py::object& closure_object, const std::optional<std::string>& closure_law,
                    std::optional<double> bagnold, std::optional<double> diffusivity,
                    const py::object& profile_object, int nx, int ny, double width, double height,
                    double inertial_number, double cohesion_number, double strain, double record_every,
                    const std::vector<double>& fields_at, double anisotropy, const std::string& boundary,
                    const std::string& scheme, const std::string& integrator, double rtol, double atol,
                    double fixed_step, const PetscOptionList& petsc_options, const py::object& progress,
                    int warning_stack_level, const py::object& packing_object,
                    const py::object& velocity_object, const std::string& initial,
                    const std::vector<double>& bands, double band_width, std::optional<double> cell_grains,
                    bool cell_grains_given) {
  // Everything is validated before PETSc starts, in the CLI's order and with its messages.
  continuum::MixRunParameters p;
  p.grid = {nx, ny, width, height};
  p.inertial_number = inertial_number;
  p.cohesion_number = cohesion_number;
  p.strain = strain;
  p.record_every_strain = std::min(record_every, strain);
  p.field_strains = fields_at;
  p.anisotropy = anisotropy;
  p.y_boundary = continuum::parse_y_boundary(boundary);
  p.reconstruction = continuum::parse_reconstruction(scheme);
  p.integrator.kind = continuum::parse_integrator_kind(integrator);
  p.integrator.relative_tolerance = rtol;
  p.integrator.absolute_tolerance = atol;
  p.integrator.fixed_step = fixed_step;
  p.packing_fraction = row_profile(packing_object, "packing_fraction", "phi in (0, 1]", ny);
  p.velocity_x = row_profile(velocity_object, "velocity_x", "u_x [d/t_i]", ny);
  p.initial_condition = continuum::parse_initial_condition(initial);
  p.band_centres = bands;
  p.band_width = band_width;
  p.validate();
  const py::object law_object = mix_law(py::module_::import("granmix._granmix"), closure_object, closure_law,
                                        bagnold, diffusivity, !profile_object.is_none());
  std::shared_ptr<const closure::DiffusivityLaw> law;
  std::vector<double> profile;
  std::vector<std::string> warnings;
  if (!law_object.is_none()) {
    law = law_of(law_object);
    // Carried to cell_grains by the closure's cell-size law, as `granmix mix --cell-grains` / --like.
    const auto* calibrated = dynamic_cast<const closure::CalibratedDiffusivity*>(law.get());
    if (cell_grains_given && !calibrated)
      throw std::invalid_argument(
          "cell_grains applies to a calibrated closure (its cell-size law); this one is " + law->name());
    if (cell_grains && calibrated && (cell_grains_given || calibrated->parameters().cell_size_law))
      law = std::make_shared<closure::CellSizeScaledDiffusivity>(
          std::make_unique<closure::CalibratedDiffusivity>(*calibrated), *cell_grains);
    warnings = continuum::closure_warnings(*law, p);
  } else {
    profile = row_profile(profile_object, "diffusivity_profile", "D [d^2/t_i]", ny);
  }
  for (const auto& w : warnings) warn(closure_range_warning(), w, warning_stack_level);

  ensure_petsc();
  std::function<void(double)> on_record;
  if (!progress.is_none())
    on_record = [&progress](double s) {
      py::gil_scoped_acquire gil;
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();  // Ctrl-C stops at the next record
      progress(s);
    };
  else
    on_record = [](double) {
      py::gil_scoped_acquire gil;
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    };
  continuum::MixRunResult result;
  std::vector<std::string> unused;
  {
    RunPetscScope scope(petsc_options);
    try {
      py::gil_scoped_release release;
      result = law ? continuum::run_mixing(p, *law, PETSC_COMM_WORLD, on_record)
                   : continuum::run_mixing(p, profile, PETSC_COMM_WORLD, on_record);
    } catch (const std::runtime_error& e) {
      if (scope.error_message().empty()) throw;
      throw std::runtime_error(std::string(e.what()) + ": " + scope.error_message());
    }
    unused = scope.unused();
  }
  for (const auto& option : unused)
    warn(granmix_warning(),
         fmt::format("PETSc option {} was not used (misspelt, or not read by integrator '{}')", option,
                     integrator),
         warning_stack_level);
  if (law) profile.assign(ny, result.diffusivity);
  py::dict out = result_dict(p, result, profile, warnings);
  const std::size_t bands_recorded = result.band_drift.empty() ? 0 : result.band_drift.front().size();
  out["band_drift"] = to_array(result.band_drift, bands_recorded);
  out["band_variance"] = to_array(result.band_variance, bands_recorded);
  out["band_centres"] = to_array(p.band_centres);
  out["band_width"] =
      p.initial_condition == continuum::InitialCondition::half ? 0.0 : p.resolved_band_width();
  out["packing_fraction"] =
      to_array(p.packing_fraction.empty() ? std::vector<double>(ny, 1.0) : p.packing_fraction);
  const py::object path = law_object.is_none() ? py::object(py::none()) : law_object.attr("path");
  out["closure_file"] = path;
  out["closure_law"] = path.is_none() ? py::object(py::none()) : law_object.attr("law");
  return out;
}

}  // namespace

void bind_mixing(py::module_& m) {
  m.def("_run_mixing", &run_mixing, "closure"_a, "closure_law"_a, "bagnold"_a, "diffusivity"_a, "profile"_a,
        "nx"_a, "ny"_a, "width"_a, "height"_a, "I"_a, "C"_a, "strain"_a, "record_every"_a, "fields_at"_a,
        "anisotropy"_a, "boundary"_a, "scheme"_a, "integrator"_a, "rtol"_a, "atol"_a, "fixed_step"_a,
        "petsc_options"_a, "progress"_a, "warning_stacklevel"_a, "packing_fraction"_a, "velocity_x"_a,
        "initial"_a, "bands"_a, "band_width"_a, "cell_grains"_a, "cell_grains_given"_a,
        "Runs continuum::run_mixing; use granmix.mix, which documents the arguments.");
  m.def("_finalize_petsc", &finalise_petsc,
        "PetscFinalize now (registered with atexit at the first run); no run is possible afterwards.");
  m.def(
      "_shear_run_cell",
      [](const std::string& directory) {
        const auto cell = common::read_shear_run_cell(directory, "--like");
        return py::make_tuple(cell.length_x, cell.length_y, cell.grains_y);
      },
      "directory"_a,
      "(L_x, L_y [d], grains_y) of a granmix shear run (common::read_shear_run_cell, the C++ reader of "
      "summary.json); ValueError with the CLI's --like message.");
  m.def(
      "_petsc_initialized", [] { return static_cast<bool>(petsc_session); },
      "True between the first continuum run and PETSc's finalisation.");
}

}  // namespace granmix::python
