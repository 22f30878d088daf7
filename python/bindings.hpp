#pragma once
// Declarations shared by the translation units of the granmix Python module (python/). pybind11 is a
// heavy header: it is included here and in python/*.cpp only, never from the libraries.
#include <pybind11/pybind11.h>

#include <memory>
#include <string>

namespace granmix::closure {
class DiffusivityLaw;
}

namespace granmix::python {

// Registers granmix.Closure, load_closure, constant_law, bagnold_law (bind_closure.cpp).
void bind_closure(pybind11::module_& module);
// Registers _run_mixing and _finalize_petsc (bind_mixing.cpp).
void bind_mixing(pybind11::module_& module);

// The module's warning categories, created in module.cpp: granmix.GranmixWarning (a UserWarning) and
// its subclass granmix.ClosureRangeWarning (a closure used outside its calibrated (I, C) range or cell).
pybind11::handle granmix_warning();
pybind11::handle closure_range_warning();

// warnings.warn(message, category, stacklevel). Throws error_already_set when a warnings filter turns
// the warning into an exception.
void warn(pybind11::handle category, const std::string& message, int stack_level = 1);

// The C++ law held by a granmix.Closure (for the mixing binding).
std::shared_ptr<const closure::DiffusivityLaw> law_of(pybind11::handle closure_object);

}  // namespace granmix::python
