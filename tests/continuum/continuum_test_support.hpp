#pragma once
// Helpers shared by the continuum verification tests: exact solutions as cell averages, error norms,
// order fits, and one-call runs of a problem with a chosen integrator.
#include <mpi.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <initializer_list>
#include <numbers>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "continuum/time_integrator.hpp"
#include "continuum/transport_problem.hpp"

namespace granmix::continuum::testing {

inline constexpr double two_pi = 2.0 * std::numbers::pi;

// sin(z)/z, the cell-average factor of a plane wave over a cell of half-width dx/2 (z = k dx/2).
inline double sinc(double z) { return std::abs(z) < 1e-8 ? 1.0 - z * z / 6.0 : std::sin(z) / z; }

inline std::vector<double> sample(const CellGrid& grid, const std::function<double(double, double)>& f) {
  std::vector<double> field(grid.cells());
  for (int j = 0; j < grid.ny; ++j)
    for (int i = 0; i < grid.nx; ++i) field[j * grid.nx + i] = f(grid.x_center(i), grid.y_center(j));
  return field;
}

inline double max_difference(std::span<const double> a, std::span<const double> b) {
  double worst = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) worst = std::max(worst, std::abs(a[k] - b[k]));
  return worst;
}

inline double rms_difference(std::span<const double> a, std::span<const double> b) {
  double sum = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) sum += (a[k] - b[k]) * (a[k] - b[k]);
  return std::sqrt(sum / static_cast<double>(a.size()));
}

// Least-squares slope of log(error) against log(h): the observed order of accuracy.
inline double fitted_order(std::span<const double> spacing, std::span<const double> error) {
  const std::size_t n = spacing.size();
  double mx = 0, my = 0;
  for (std::size_t k = 0; k < n; ++k) {
    mx += std::log(spacing[k]) / n;
    my += std::log(error[k]) / n;
  }
  double sxy = 0, sxx = 0;
  for (std::size_t k = 0; k < n; ++k) {
    sxy += (std::log(spacing[k]) - mx) * (std::log(error[k]) - my);
    sxx += (std::log(spacing[k]) - mx) * (std::log(spacing[k]) - mx);
  }
  return sxy / sxx;
}

struct RunResult {
  std::vector<double> field;
  IntegratorStatistics statistics;
};

inline RunResult run(const TransportProblem& problem, const IntegratorSettings& settings,
                     std::span<const double> initial, double end_time, MPI_Comm communicator = MPI_COMM_SELF) {
  auto integrator = make_time_integrator(problem, settings, initial, communicator);
  integrator->advance_to(end_time);
  return {integrator->gather_field(), integrator->statistics()};
}

inline IntegratorSettings tight(IntegratorKind kind, double rtol = 1e-10, double atol = 1e-12) {
  IntegratorSettings settings;
  settings.kind = kind;
  settings.relative_tolerance = rtol;
  settings.absolute_tolerance = atol;
  return settings;
}

// The observed order of a manufactured solution under refinement: for each n in `cells`, the problem of
// grid_of(n) is run from the exact cell averages at t = 0 to end_time, and its RMS difference from the
// exact averages then is the error; the spacing is dy for the 1D problem (nx = 1), else dx.
struct RefinementStudy {
  std::vector<double> spacing, error;
  double order = 0.0;
};
template <class GridOf, class ProblemOf, class ExactAverages>
RefinementStudy refine(std::initializer_list<int> cells, GridOf grid_of, ProblemOf problem_of,
                       ExactAverages exact, const IntegratorSettings& settings, double end_time) {
  RefinementStudy study;
  for (int n : cells) {
    const CellGrid grid = grid_of(n);
    const auto result = run(problem_of(grid), settings, exact(grid, 0.0), end_time);
    study.spacing.push_back(grid.nx == 1 ? grid.dy() : grid.dx());
    study.error.push_back(rms_difference(result.field, exact(grid, end_time)));
  }
  study.order = fitted_order(study.spacing, study.error);
  return study;
}

// The message of the std::invalid_argument that parameters.validate() throws after change(parameters), or
// "" when it accepts them.
template <class Parameters, class Change>
std::string validation_message(Parameters parameters, Change change) {
  change(parameters);
  try {
    parameters.validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// Red disc of radius r centred at (x0, y0): sharp 0/1 cells (by cell centre), a hard test of
// boundedness and conservation across the sheared boundary.
inline std::vector<double> red_disc(const CellGrid& grid, double x0, double y0, double radius) {
  return sample(grid, [&](double x, double y) {
    double dx = std::abs(x - x0), dy = std::abs(y - y0);
    dx = std::min(dx, grid.width - dx);
    dy = std::min(dy, grid.height - dy);
    return dx * dx + dy * dy < radius * radius ? 1.0 : 0.0;
  });
}

// The DEM's initial condition: red below L_y/2.
inline std::vector<double> red_lower_half(const CellGrid& grid) {
  return sample(grid, [&](double, double y) { return y < 0.5 * grid.height ? 1.0 : 0.0; });
}

}  // namespace granmix::continuum::testing
