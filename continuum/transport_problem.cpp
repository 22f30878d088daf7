#include "continuum/transport_problem.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "common/number_format.hpp"

namespace granmix::continuum {

namespace {
std::string number(double value) {
  return common::format_number(value, 17);
}
// Fewer cells than this along y cannot hold the two-face diffusion stencil on each MPI rank.
constexpr int min_cells_y = 2;
}  // namespace

void CellGrid::validate() const {
  if (nx < 1)
    throw std::invalid_argument("grid nx = " + std::to_string(nx) + " is invalid; valid range: >= 1");
  if (ny < min_cells_y)
    throw std::invalid_argument("grid ny = " + std::to_string(ny) + " is invalid; valid range: >= 2");
  if (!(width > 0.0) || !std::isfinite(width))
    throw std::invalid_argument("width = " + number(width) + " is invalid; valid range: > 0");
  if (!(height > 0.0) || !std::isfinite(height))
    throw std::invalid_argument("height = " + number(height) + " is invalid; valid range: > 0");
}

Reconstruction parse_reconstruction(const std::string& name) {
  return common::parse_enum<Reconstruction>(reconstruction_names, "scheme", name);
}

std::string to_string(Reconstruction scheme) {
  return common::enum_name<Reconstruction>(reconstruction_names, scheme);
}

YBoundary parse_y_boundary(const std::string& name) {
  return common::parse_enum<YBoundary>(y_boundary_names, "boundary", name);
}

std::string to_string(YBoundary boundary) {
  return common::enum_name<YBoundary>(y_boundary_names, boundary);
}

TransportProblem TransportProblem::uniform(const CellGrid& grid, double shear_rate, double diffusivity) {
  TransportProblem problem;
  problem.grid = grid;
  problem.shear_rate = shear_rate;
  problem.diffusivity_yy.assign(grid.ny > 0 ? grid.ny : 0, diffusivity);
  problem.diffusivity_xx = problem.diffusivity_yy;
  return problem;
}

double TransportProblem::lees_edwards_offset(double time) const {
  const double offset = std::fmod(shear_rate * grid.height * time, grid.width);
  return offset < 0.0 ? offset + grid.width : offset;
}

double TransportProblem::velocity(int row) const {
  return velocity_x.empty() ? shear_rate * (grid.y_center(row) - 0.5 * grid.height) : velocity_x[row];
}

void TransportProblem::validate() const {
  grid.validate();
  if (!std::isfinite(shear_rate))
    throw std::invalid_argument("shear_rate = " + number(shear_rate) + " is invalid; valid range: finite");
  const auto check_profile = [&](const std::vector<double>& profile, const char* key) {
    if (profile.size() != static_cast<std::size_t>(grid.ny))
      throw std::invalid_argument(std::string(key) + " has " + std::to_string(profile.size()) +
                                  " values; valid: one per row, ny = " + std::to_string(grid.ny));
    for (double value : profile)
      if (!(value > 0.0) || !std::isfinite(value))
        throw std::invalid_argument(std::string(key) + " value " + number(value) +
                                    " is invalid; valid range: > 0");
  };
  check_profile(diffusivity_yy, "diffusivity_yy");
  check_profile(diffusivity_xx, "diffusivity_xx");
  const auto check_size = [&](const std::vector<double>& profile, const char* key) {
    if (!profile.empty() && profile.size() != static_cast<std::size_t>(grid.ny))
      throw std::invalid_argument(
          std::string(key) + " has " + std::to_string(profile.size()) +
          " values; valid: none (default) or one per row, ny = " + std::to_string(grid.ny));
  };
  check_size(packing_fraction, "packing_fraction");
  for (double value : packing_fraction)
    if (!(value > 0.0 && value <= 1.0))
      throw std::invalid_argument("packing_fraction value " + number(value) +
                                  " is invalid; valid range: (0, 1]");
  check_size(velocity_x, "velocity_x");
  for (double value : velocity_x)
    if (!std::isfinite(value))
      throw std::invalid_argument("velocity_x value " + number(value) + " is invalid; valid range: finite");
}

}  // namespace granmix::continuum
