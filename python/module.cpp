// The compiled part of the granmix Python package (granmix._granmix). The pure-Python part
// (granmix/__init__.py, granmix/runs.py) wraps it; users import `granmix`, not this module.
#include <Python.h>

#include "common/version.hpp"
#include "continuum/mixing_run.hpp"
#include "dem/parameters.hpp"
#include "python/bindings.hpp"

namespace py = pybind11;

namespace granmix::python {

namespace {
// Owned by the module object (added as attributes in PYBIND11_MODULE), so these borrowed handles live
// as long as the module.
PyObject* granmix_warning_type = nullptr;
PyObject* closure_range_warning_type = nullptr;
}  // namespace

py::handle granmix_warning() {
  return granmix_warning_type;
}
py::handle closure_range_warning() {
  return closure_range_warning_type;
}

void warn(py::handle category, const std::string& message, int stack_level) {
  if (PyErr_WarnEx(category.ptr(), message.c_str(), stack_level) != 0) throw py::error_already_set();
}

}  // namespace granmix::python

PYBIND11_MODULE(_granmix, module) {
  using namespace granmix::python;
  module.doc() =
      "granmix compiled core: closure laws and the continuum mixing model (use the granmix package)";
  granmix_warning_type = PyErr_NewExceptionWithDoc(
      "granmix.GranmixWarning", "Base class of the warnings granmix issues.", PyExc_UserWarning, nullptr);
  if (granmix_warning_type == nullptr) throw py::error_already_set();
  module.add_object("GranmixWarning", py::handle(granmix_warning_type));
  closure_range_warning_type = PyErr_NewExceptionWithDoc(
      "granmix.ClosureRangeWarning",
      "A calibrated closure evaluated outside the (I, C) range or the DEM cell it was calibrated in: the "
      "values are an extrapolation (the CLI prints the same text as 'warning: ...').",
      granmix_warning_type, nullptr);
  if (closure_range_warning_type == nullptr) throw py::error_already_set();
  module.add_object("ClosureRangeWarning", py::handle(closure_range_warning_type));
  module.attr("__version__") = granmix::version_string;
  // The DEM's cell in steady shear (dem/parameters.hpp steady_cell): granmix.mix's default domain, as the
  // CLI's.
  module.attr("typical_flowing_packing_fraction") = granmix::dem::typical_flowing_packing_fraction;
  module.def(
      "dem_cell",
      [](int grains, double packing_fraction) {
        granmix::dem::ShearCellParameters params;
        params.grains_x = params.grains_y = grains;
        params.validate();
        const auto cell = granmix::dem::steady_cell(params, packing_fraction);
        return py::make_tuple(cell.length_x, cell.length_y);
      },
      py::arg("grains") = granmix::dem::ShearCellParameters{}.grains_x,
      py::arg("packing_fraction") = granmix::dem::typical_flowing_packing_fraction,
      "(L_x, L_y) [d] of the DEM's square cell of `grains` x `grains` discs (the DEM's default diameters) in "
      "steady shear at packing fraction phi: L_x fixed by the DEM's parameters, L_y = N<A>/(phi L_x). "
      "granmix.mix's default domain, as `granmix mix`'s (phi from the closure's rheology when it has one).");
  bind_closure(module);
  bind_mixing(module);
}
