#include "continuum/time_integrator.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "common/number_format.hpp"
#include "continuum/detail/integrator_backends.hpp"

namespace granmix::continuum {

namespace {
std::string number(double value) {
  return common::format_number(value, 17);
}
}  // namespace

IntegratorKind parse_integrator_kind(const std::string& name) {
  return common::parse_enum<IntegratorKind>(integrator_kind_names, "integrator", name);
}

std::string to_string(IntegratorKind kind) {
  return common::enum_name<IntegratorKind>(integrator_kind_names, kind);
}

void IntegratorSettings::validate() const {
  if (!(relative_tolerance > 0.0 && relative_tolerance < 1.0))
    throw std::invalid_argument("rtol = " + number(relative_tolerance) + " is invalid; valid range: (0, 1)");
  if (!(absolute_tolerance > 0.0 && absolute_tolerance < 1.0))
    throw std::invalid_argument("atol = " + number(absolute_tolerance) + " is invalid; valid range: (0, 1)");
  if (!(fixed_step >= 0.0) || !std::isfinite(fixed_step))
    throw std::invalid_argument("fixed_step = " + number(fixed_step) + " is invalid; valid range: >= 0");
  if (fixed_step > 0.0 && kind == IntegratorKind::cvode)
    throw std::invalid_argument("fixed_step = " + number(fixed_step) +
                                " is invalid for integrator cvode (adaptive only); valid: 0 with cvode");
  if (!(initial_step >= 0.0) || !std::isfinite(initial_step))
    throw std::invalid_argument("initial_step = " + number(initial_step) + " is invalid; valid range: >= 0");
  if (max_steps < 1)
    throw std::invalid_argument("max_steps = " + std::to_string(max_steps) +
                                " is invalid; valid range: >= 1");
}

std::unique_ptr<TimeIntegrator> make_time_integrator(const TransportProblem& problem,
                                                     const IntegratorSettings& settings,
                                                     std::span<const double> initial_field,
                                                     MPI_Comm communicator) {
  problem.validate();
  settings.validate();
  if (initial_field.size() != static_cast<std::size_t>(problem.grid.cells()))
    throw std::invalid_argument("initial field has " + std::to_string(initial_field.size()) +
                                " values; valid: nx * ny = " + std::to_string(problem.grid.cells()));
  if (settings.kind == IntegratorKind::petsc)
    return detail::make_petsc_integrator(problem, settings, initial_field, communicator);
  int ranks = 1;
  MPI_Comm_size(communicator, &ranks);
  if (ranks != 1)
    throw std::invalid_argument("integrator = " + to_string(settings.kind) + " with " +
                                std::to_string(ranks) +
                                " MPI ranks is invalid; valid: 1 rank (use petsc for MPI runs)");
  return detail::make_sundials_integrator(problem, settings, initial_field);
}

double total_mass(const CellGrid& grid, std::span<const double> field) {
  // Pairwise-free but compensated (Kahan) sum: the conservation test compares masses to 1e-12
  // relative, so the sum itself must not lose digits on large grids.
  double sum = 0.0, compensation = 0.0;
  for (double value : field) {
    const double y = value - compensation;
    const double t = sum + y;
    compensation = (t - sum) - y;
    sum = t;
  }
  return sum * grid.dx() * grid.dy();
}

double total_mass(const CellGrid& grid, std::span<const double> field,
                  std::span<const double> packing_fraction) {
  if (packing_fraction.empty()) return total_mass(grid, field);
  if (packing_fraction.size() != static_cast<std::size_t>(grid.ny) ||
      field.size() != static_cast<std::size_t>(grid.cells()))
    throw std::invalid_argument("total_mass: packing_fraction has " +
                                std::to_string(packing_fraction.size()) + " values and the field " +
                                std::to_string(field.size()) + "; valid: ny and nx * ny values");
  double sum = 0.0, compensation = 0.0;  // Kahan, as above
  for (int j = 0; j < grid.ny; ++j)
    for (int i = 0; i < grid.nx; ++i) {
      const double y = packing_fraction[j] * field[static_cast<std::size_t>(j) * grid.nx + i] - compensation;
      const double t = sum + y;
      compensation = (t - sum) - y;
      sum = t;
    }
  return sum * grid.dx() * grid.dy();
}

double total_mass(const TransportProblem& problem, std::span<const double> field) {
  return total_mass(problem.grid, field, problem.packing_fraction);
}

}  // namespace granmix::continuum
