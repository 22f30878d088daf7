#include "continuum/mixing_run.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "closure/calibrated_law.hpp"
#include "common/hdf5_file.hpp"
#include "common/mixing.hpp"
#include "common/number_format.hpp"
#include "common/output_dir.hpp"
#include "common/xdmf.hpp"

namespace granmix::continuum {

namespace {
std::string number(double value) {
  return common::format_number(value, 17);
}
// var(c0) of the half-red initial step: c is 1 on half the cells and 0 on the other half.
constexpr double half_red_initial_variance = 0.25;
// Strains closer than this fraction of a record interval are the same record time.
constexpr double strain_merge_fraction = 1e-9;
// Default width of a single band (--initial band without --band-width), in cells.
constexpr double band_cells_default = 2.0;

// Length of the overlap of [a, b) with [lo, hi).
double overlap(double a, double b, double lo, double hi) {
  return std::max(0.0, std::min(b, hi) - std::max(a, lo));
}
}  // namespace

InitialCondition parse_initial_condition(const std::string& name) {
  return common::parse_enum<InitialCondition>(initial_condition_names, "--initial", name);
}

std::string to_string(InitialCondition condition) {
  return common::enum_name<InitialCondition>(initial_condition_names, condition);
}

double MixRunParameters::resolved_band_width() const {
  if (band_width > 0.0 || initial_condition == InitialCondition::half) return band_width;
  if (initial_condition == InitialCondition::band) return band_cells_default * grid.dy();
  return band_centres.empty() ? 0.0 : grid.height / (2.0 * static_cast<double>(band_centres.size()));
}

void MixRunParameters::validate() const {
  grid.validate();
  integrator.validate();
  if (!(inertial_number > 0.0 && inertial_number <= 1.0))
    throw std::invalid_argument("-I = " + number(inertial_number) + " is invalid; valid range: (0, 1]");
  if (!(cohesion_number >= 0.0) || !std::isfinite(cohesion_number))
    throw std::invalid_argument("-C = " + number(cohesion_number) + " is invalid; valid range: >= 0");
  if (!(strain > 0.0) || !std::isfinite(strain))
    throw std::invalid_argument("--strain = " + number(strain) + " is invalid; valid range: > 0");
  if (!(record_every_strain > 0.0 && record_every_strain <= strain))
    throw std::invalid_argument("--record-every = " + number(record_every_strain) +
                                " is invalid; valid range: (0, strain = " + number(strain) + "]");
  for (double s : field_strains)
    if (!(s >= 0.0 && s <= strain))
      throw std::invalid_argument("--fields-at strain " + number(s) + " is invalid; valid range: [0, " +
                                  number(strain) + "]");
  if (!(anisotropy > 0.0) || !std::isfinite(anisotropy))
    throw std::invalid_argument("--anisotropy = " + number(anisotropy) + " is invalid; valid range: > 0");
  if (initial_condition == InitialCondition::half && grid.ny % 2 != 0)
    throw std::invalid_argument("--grid ny = " + std::to_string(grid.ny) +
                                " is invalid; valid: even, so that y = L_y/2 is a cell face");
  // The flow profiles: one value per row, φ in (0, 1], u finite (TransportProblem::validate words).
  TransportProblem flow;
  flow.grid = grid;
  flow.diffusivity_yy.assign(grid.ny, 1.0);
  flow.diffusivity_xx = flow.diffusivity_yy;
  flow.packing_fraction = packing_fraction;
  flow.velocity_x = velocity_x;
  flow.validate();
  if (initial_condition == InitialCondition::half) {
    if (!band_centres.empty() || band_width != 0.0)
      throw std::invalid_argument(
          "--bands/--band-width with --initial half is invalid; valid: --initial stripes|band");
    return;
  }
  const std::string ic = to_string(initial_condition);
  if (initial_condition == InitialCondition::band && band_centres.size() != 1)
    throw std::invalid_argument("--bands has " + std::to_string(band_centres.size()) +
                                " centres with --initial band; valid: exactly 1");
  if (band_centres.empty())
    throw std::invalid_argument("--bands has no centres with --initial " + ic + "; valid: >= 1");
  if (!(band_width >= 0.0) || !std::isfinite(band_width))
    throw std::invalid_argument("--band-width = " + number(band_width) +
                                " is invalid; valid range: >= 0 (0: default)");
  const double w = resolved_band_width();
  const bool walls = y_boundary == YBoundary::walls;
  for (std::size_t b = 0; b < band_centres.size(); ++b) {
    const double y0 = band_centres[b];
    if (!(y0 >= 0.0 && y0 < grid.height))
      throw std::invalid_argument("--bands centre " + number(y0) +
                                  " is invalid; valid range: [0, L_y = " + number(grid.height) + ")");
    if (b > 0 && !(y0 > band_centres[b - 1]))
      throw std::invalid_argument("--bands centre " + number(y0) + " is invalid; valid: increasing centres");
    if (walls && (y0 - 0.5 * w < 0.0 || y0 + 0.5 * w > grid.height))
      throw std::invalid_argument("--bands centre " + number(y0) + " with width " + number(w) +
                                  " is invalid with walls; valid range: [w/2, L_y - w/2]");
  }
  if (!(w > 0.0 && w <= grid.height))
    throw std::invalid_argument("--band-width = " + number(w) +
                                " is invalid; valid range: (0, L_y = " + number(grid.height) + "]");
  const auto check_gap = [&](double gap) {
    if (gap < w)
      throw std::invalid_argument("--band-width = " + number(w) + " is invalid for --bands spaced " +
                                  number(gap) +
                                  " apart; valid: bands that do not overlap (width <= spacing)");
  };
  const std::size_t bands = band_centres.size();
  for (std::size_t b = 0; b + 1 < bands; ++b) check_gap(band_centres[b + 1] - band_centres[b]);
  if (!walls && bands > 1) check_gap(band_centres[0] + grid.height - band_centres[bands - 1]);
}

std::vector<double> initial_concentration(const MixRunParameters& parameters) {
  parameters.validate();
  const auto& grid = parameters.grid;
  std::vector<double> profile(grid.ny, 0.0);
  if (parameters.initial_condition == InitialCondition::half) {
    for (int j = 0; j < grid.ny; ++j) profile[j] = j < grid.ny / 2 ? 1.0 : 0.0;
  } else {
    const double w = parameters.resolved_band_width(), dy = grid.dy();
    const bool periodic = parameters.y_boundary == YBoundary::lees_edwards;
    for (double y0 : parameters.band_centres) {
      const double a = y0 - 0.5 * w, b = y0 + 0.5 * w;
      for (int j = 0; j < grid.ny; ++j) {
        const double lo = j * dy, hi = (j + 1) * dy;
        double covered = overlap(a, b, lo, hi);
        if (periodic)
          covered += overlap(a, b, lo - grid.height, hi - grid.height) +
                     overlap(a, b, lo + grid.height, hi + grid.height);
        profile[j] += covered / dy;
      }
    }
    for (auto& value : profile) value = std::min(value, 1.0);  // abutting bands: round-off above 1
  }
  std::vector<double> field(grid.cells());
  for (int j = 0; j < grid.ny; ++j)
    for (int i = 0; i < grid.nx; ++i) field[j * grid.nx + i] = profile[j];
  return field;
}

std::vector<BandMoments> band_moments(const CellGrid& grid, YBoundary boundary,
                                      std::span<const double> profile,
                                      std::span<const double> packing_fraction,
                                      std::span<const double> centres) {
  const bool periodic = boundary == YBoundary::lees_edwards;
  const double height = grid.height, dy = grid.dy();
  // Displacement of y from y0: wrapped into (−L_y/2, L_y/2] with periodic images, else plain.
  const auto displacement = [&](double y, double y0) {
    double d = y - y0;
    if (periodic) {
      d -= height * std::floor(d / height);  // [0, L_y)
      if (d > 0.5 * height) d -= height;
    }
    return d;
  };
  std::vector<double> weight(centres.size(), 0.0), first(centres.size(), 0.0), second(centres.size(), 0.0);
  const double cell_variance = dy * dy / 12.0;  // of c uniform over one cell
  for (int j = 0; j < grid.ny; ++j) {
    const double y = grid.y_center(j);
    std::size_t nearest = 0;
    for (std::size_t b = 1; b < centres.size(); ++b)
      if (std::abs(displacement(y, centres[b])) < std::abs(displacement(y, centres[nearest]))) nearest = b;
    const double n = (packing_fraction.empty() ? 1.0 : packing_fraction[j]) * profile[j];
    const double d = displacement(y, centres[nearest]);
    weight[nearest] += n;
    first[nearest] += n * d;
    second[nearest] += n * (d * d + cell_variance);
  }
  std::vector<BandMoments> moments(centres.size());
  for (std::size_t b = 0; b < centres.size(); ++b) {
    if (!(weight[b] > 0.0)) {
      moments[b] = {std::nan(""), std::nan("")};
      continue;
    }
    const double mean = first[b] / weight[b];
    moments[b] = {mean, second[b] / weight[b] - mean * mean};
  }
  return moments;
}

MixRunResult run_mixing(const MixRunParameters& parameters, const closure::DiffusivityLaw& law,
                        MPI_Comm communicator, const std::function<void(double)>& progress) {
  parameters.validate();
  closure::LocalFlowState state;
  state.shear_rate = parameters.inertial_number;  // γ̇ = I / t_i with t_i = 1
  state.cohesion_number = parameters.cohesion_number;
  const double diffusivity = law.diffusivity(state);
  const std::vector<double> profile(parameters.grid.ny, diffusivity);
  auto result = run_mixing(parameters, profile, communicator, progress);
  result.diffusivity = diffusivity;
  result.law_name = law.name();
  return result;
}

MixRunResult run_mixing(const MixRunParameters& parameters, std::span<const double> diffusivity_profile,
                        MPI_Comm communicator, const std::function<void(double)>& progress) {
  parameters.validate();
  const auto start = std::chrono::steady_clock::now();
  const auto& grid = parameters.grid;
  const double shear_rate = parameters.inertial_number;  // γ̇ = I / t_i with t_i = 1
  TransportProblem problem;
  problem.grid = grid;
  problem.shear_rate = shear_rate;
  problem.diffusivity_yy.assign(diffusivity_profile.begin(), diffusivity_profile.end());
  problem.diffusivity_xx = problem.diffusivity_yy;
  for (auto& d : problem.diffusivity_xx) d *= parameters.anisotropy;
  problem.y_boundary = parameters.y_boundary;
  problem.reconstruction = parameters.reconstruction;
  problem.packing_fraction = parameters.packing_fraction;
  problem.velocity_x = parameters.velocity_x;
  problem.validate();  // one D per row, each > 0, before any solver starts
  MixRunResult result;
  result.diffusivity_yy = problem.diffusivity_yy;
  double inverse_sum = 0.0;
  for (double d : problem.diffusivity_yy) inverse_sum += 1.0 / d;
  result.diffusivity = grid.ny / inverse_sum;
  result.law_name = "D_yy profile over y (" + std::to_string(grid.ny) + " rows, harmonic mean " +
                    number(result.diffusivity) + " d^2/t_i)";

  const bool half = parameters.initial_condition == InitialCondition::half;
  const auto initial = initial_concentration(parameters);
  const double mass0 = total_mass(problem, initial);
  const auto x_average = [&](const std::vector<double>& field) {
    std::vector<double> profile(grid.ny, 0.0);
    for (int j = 0; j < grid.ny; ++j) {
      for (int i = 0; i < grid.nx; ++i) profile[j] += field[j * grid.nx + i];
      profile[j] /= grid.nx;
    }
    return profile;
  };
  // var(c0) of M: 1/4 for the half-red step, else that of the initial profile.
  const double initial_variance =
      half ? half_red_initial_variance : common::profile_variance(x_average(initial));
  std::vector<double> initial_band_variance;  // per band, at strain 0

  // Record strains: every record_every_strain, the requested field strains, and the end.
  std::vector<double> strains;
  const long records =
      static_cast<long>(std::floor(parameters.strain / parameters.record_every_strain + 1e-9));
  for (long k = 0; k <= records; ++k) strains.push_back(k * parameters.record_every_strain);
  strains.push_back(parameters.strain);
  strains.insert(strains.end(), parameters.field_strains.begin(), parameters.field_strains.end());
  std::sort(strains.begin(), strains.end());
  const double merge = strain_merge_fraction * parameters.record_every_strain;
  strains.erase(
      std::unique(strains.begin(), strains.end(), [&](double a, double b) { return b - a < merge; }),
      strains.end());
  const auto is_field_strain = [&](double s) {
    if (s == 0.0 || std::abs(s - parameters.strain) < merge) return true;
    return std::any_of(parameters.field_strains.begin(), parameters.field_strains.end(),
                       [&](double f) { return std::abs(f - s) < merge; });
  };

  auto integrator = make_time_integrator(problem, parameters.integrator, initial, communicator);
  result.integrator_description = integrator->description();
  for (double s : strains) {
    integrator->advance_to(s / shear_rate);
    const auto field = integrator->gather_field();
    auto profile = x_average(field);
    const auto [low, high] = std::minmax_element(field.begin(), field.end());
    result.c_min = std::min(result.c_min, *low);
    result.c_max = std::max(result.c_max, *high);
    result.mass_relative_drift =
        std::max(result.mass_relative_drift, std::abs(total_mass(problem, field) - mass0) / mass0);
    double sigma2 = 0.0;
    if (!half) {  // moments of the unclamped profile (clamping would break conservation)
      const auto moments = band_moments(grid, parameters.y_boundary, profile, parameters.packing_fraction,
                                        parameters.band_centres);
      std::vector<double> drift, variance;
      for (const auto& m : moments) drift.push_back(m.drift), variance.push_back(m.variance);
      if (initial_band_variance.empty()) initial_band_variance = variance;
      for (std::size_t b = 0; b < variance.size(); ++b)
        sigma2 += (variance[b] - initial_band_variance[b]) / static_cast<double>(variance.size());
      result.band_drift.push_back(std::move(drift));
      result.band_variance.push_back(std::move(variance));
    }
    // The fit rejects values outside [0, 1] by more than round-off; limited schemes stay inside.
    for (auto& value : profile) value = std::clamp(value, 0.0, 1.0);
    result.strain.push_back(s);
    if (half) sigma2 = common::fit_mixing_width(profile, grid.height).sigma2;
    result.sigma2.push_back(sigma2);
    result.mixing_index.push_back(common::variance_mixing_index(profile, initial_variance));
    result.profiles.push_back(std::move(profile));
    if (is_field_strain(s)) result.snapshots.push_back({s, field});
    if (progress) progress(s);
  }
  result.statistics = integrator->statistics();
  result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

void write_fields(const std::filesystem::path& directory, const MixRunParameters& parameters,
                  const MixRunResult& result) {
  const auto& grid = parameters.grid;
  common::write_file_atomically(directory / "fields.h5", [&](const std::filesystem::path& path) {
    common::Hdf5File file(path, common::Hdf5File::Mode::create_truncate);
    file.set_attribute("/", "nx", static_cast<std::int64_t>(grid.nx));
    file.set_attribute("/", "ny", static_cast<std::int64_t>(grid.ny));
    file.set_attribute("/", "width", grid.width);
    file.set_attribute("/", "height", grid.height);
    file.set_attribute("/", "length_unit", std::string("d"));
    file.set_attribute("/", "shear_rate", parameters.inertial_number);
    file.set_attribute("/", "diffusivity", result.diffusivity);
    file.set_attribute("/", "law", result.law_name);
    std::vector<double> x(grid.nx), y(grid.ny);
    for (int i = 0; i < grid.nx; ++i) x[i] = grid.x_center(i);
    for (int j = 0; j < grid.ny; ++j) y[j] = grid.y_center(j);
    file.write("grid/x_centers", x);
    file.write("grid/y_centers", y);
    std::vector<double> phi(grid.ny), u(grid.ny);
    TransportProblem flow;  // resolves the defaults of the profiles
    flow.grid = grid;
    flow.shear_rate = parameters.inertial_number;
    flow.packing_fraction = parameters.packing_fraction;
    flow.velocity_x = parameters.velocity_x;
    for (int j = 0; j < grid.ny; ++j) phi[j] = flow.packing(j), u[j] = flow.velocity(j);
    file.write("grid/packing_fraction", phi);
    file.write("grid/velocity_x", u);
    if (!result.diffusivity_yy.empty()) file.write("grid/diffusivity_yy", result.diffusivity_yy);
    file.set_attribute("/", "initial_condition", to_string(parameters.initial_condition));
    std::vector<double> snapshot_strains;
    for (std::size_t k = 0; k < result.snapshots.size(); ++k) {
      const auto& snapshot = result.snapshots[k];
      const std::string name = "fields/c_" + std::to_string(k);
      file.write_2d(name, snapshot.concentration, grid.ny, grid.nx);
      file.set_attribute(name, "strain", snapshot.strain);
      file.set_attribute(name, "time", snapshot.strain / parameters.inertial_number);
      snapshot_strains.push_back(snapshot.strain);
    }
    file.write("fields/strain", snapshot_strains);
    file.write("mixing/strain", result.strain);
    file.write("mixing/sigma2", result.sigma2);
    file.write("mixing/mixing_index", result.mixing_index);
    std::vector<double> profiles;
    for (const auto& p : result.profiles) profiles.insert(profiles.end(), p.begin(), p.end());
    file.write_2d("mixing/profiles", profiles, result.profiles.size(), grid.ny);
    if (!result.band_drift.empty()) {
      const std::size_t bands = parameters.band_centres.size();
      file.write("mixing/band_centers", parameters.band_centres);
      file.set_attribute("mixing/band_centers", "band_width", parameters.resolved_band_width());
      std::vector<double> drift, variance;
      for (const auto& row : result.band_drift) drift.insert(drift.end(), row.begin(), row.end());
      for (const auto& row : result.band_variance) variance.insert(variance.end(), row.begin(), row.end());
      file.write_2d("mixing/band_drift", drift, result.band_drift.size(), bands);
      file.write_2d("mixing/band_variance", variance, result.band_variance.size(), bands);
    }
  });
  // XDMF: a temporal collection of 2D co-rectilinear meshes with cell-centred c (ParaView reads it).
  std::vector<common::XdmfGrid> grids;
  for (std::size_t k = 0; k < result.snapshots.size(); ++k) {
    common::XdmfGrid g;
    g.name = "c_";
    g.name += std::to_string(k);
    g.time = result.snapshots[k].strain;
    g.nx = static_cast<std::size_t>(grid.nx);
    g.ny = static_cast<std::size_t>(grid.ny);
    g.dx = grid.dx();
    g.dy = grid.dy();
    g.attributes = {{"c", "Scalar", "Cell", {{g.ny, g.nx}, "fields.h5:/fields/" + g.name}}};
    grids.push_back(std::move(g));
  }
  common::write_xdmf(directory / "fields.xmf", grids, true, "concentration");
}

std::vector<std::string> closure_warnings(const closure::DiffusivityLaw& law, const MixRunParameters& p) {
  std::vector<std::string> warnings;
  const auto* scaled = dynamic_cast<const closure::CellSizeScaledDiffusivity*>(&law);
  const auto* calibrated =
      scaled ? &scaled->calibrated() : dynamic_cast<const closure::CalibratedDiffusivity*>(&law);
  if (!calibrated) return warnings;
  closure::LocalFlowState state;
  state.shear_rate = p.inertial_number;
  state.cohesion_number = p.cohesion_number;
  const auto& range = calibrated->calibration_range();
  if (!calibrated->inside_calibrated_range(state))
    warnings.push_back(
        fmt::format("I = {}, C = {} lies outside the calibrated range I in [{}, {}], C in [{}, {}]; "
                    "D is extrapolated",
                    p.inertial_number, p.cohesion_number, range.inertial_min, range.inertial_max,
                    range.cohesion_min, range.cohesion_max));
  const auto& cell = calibrated->calibration_cell();
  if (scaled) {
    const auto& size_law = scaled->cell_size_law();
    if (!size_law.covers(p.inertial_number, p.cohesion_number, scaled->grains()))
      warnings.push_back(
          fmt::format("D is carried from the {} calibration cell to {:g} grains across by a cell-size law "
                      "measured for {}; I = {}, C = {} extrapolates it",
                      cell.describe(), scaled->grains(), size_law.describe_at(p.inertial_number),
                      p.inertial_number, p.cohesion_number));
    return warnings;
  }
  if (p.grid.height < (1 - calibration_cell_tolerance) * cell.length_y_min ||
      p.grid.height > (1 + calibration_cell_tolerance) * cell.length_y_max)
    warnings.push_back(fmt::format(
        "the closure was calibrated in a {} cell; this cell is L_y = {:.4g} d. In 2D the "
        "measured Psi and D grow with the cell size{}",
        cell.describe(), p.grid.height,
        calibrated->parameters().cell_size_law
            ? "; the closure carries a cell-size law: give the cell's grains across (--cell-grains N; "
              "Python cell_grains=N) to carry D to it"
            : ""));
  return warnings;
}

}  // namespace granmix::continuum
