// granmix mix: the continuum mixing model of the sheared cell (DESIGN.md §3). Thin: parse, validate,
// call continuum::run_mixing, write summary.json, inputs.json, fields.h5 and fields.xmf. PETSc is
// started here (and only here); options CLI11 does not know (-ts_type bdf, -ksp_type ...) go to it.
#include <fmt/core.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "apps/commands.hpp"
#include "apps/progress.hpp"
#include "closure/calibrated_law.hpp"
#include "closure/closure_file.hpp"
#include "closure/diffusivity_law.hpp"
#include "closure/rheology.hpp"
#include "common/output_dir.hpp"
#include "common/shear_summary.hpp"
#include "common/version.hpp"
#include "continuum/mixing_run.hpp"
#include "continuum/petsc_session.hpp"
#include "dem/parameters.hpp"

namespace granmix::apps {

namespace {

struct MixOptions {
  std::string closure_file, closure_law = closure::to_string(closure::default_closure_law_choice);
  std::optional<double> bagnold, diffusivity;
  double inertial_number = 0.1, cohesion_number = 0.0, strain = 20.0;
  std::string grid = "1x256";
  std::string integrator = "petsc";
  std::optional<double> height, width;
  std::optional<double> cell_grains;  // grains across the cell predicted for (closure's cell-size law)
  std::string like;
  std::string out;
  std::string scheme = "mc", boundary = "lees-edwards";
  double rtol = 1e-6, atol = 1e-9, fixed_step = 0.0, record_every = 0.5, anisotropy = 1.0;
  std::vector<double> fields_at;
  std::string profile_file;
  std::string initial = "half";
  std::vector<double> bands;
  double band_width = 0.0;
  bool force = false;
};

// ---- --profile FILE: y, D [, phi, u] per line, interpolated onto the cell centres ----------------
//
// Format (docs/continuum-output.md): text, '#' starts a comment line, blank lines are skipped. The
// first other line is a header naming the comma-separated columns: y and D are required, phi and u
// optional, in any order (e.g. "y,D,phi,u"). Each following line holds one number per column:
// y [d] strictly increasing within [0, L_y], D = D_yy [d²/t_i] > 0, phi in (0, 1], u = u_x [d/t_i].
struct ProfileFile {
  std::vector<double> y, diffusivity, packing_fraction, velocity;  // the last two may be empty
};

std::string trim(const std::string& text) {
  const auto first = text.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  return text.substr(first, text.find_last_not_of(" \t\r") - first + 1);
}

std::vector<std::string> split_commas(const std::string& line) {
  std::vector<std::string> parts;
  std::stringstream stream(line);
  std::string part;
  while (std::getline(stream, part, ',')) parts.push_back(trim(part));
  if (!line.empty() && line.back() == ',') parts.push_back("");
  return parts;
}

ProfileFile read_profile_file(const std::string& name, double height) {
  const std::filesystem::path path(name);
  const std::string key = "--profile " + name;
  if (!std::filesystem::exists(path))
    throw std::invalid_argument("--profile = '" + name + "' is invalid: no such file");
  if (std::filesystem::is_directory(path))
    throw std::invalid_argument("--profile = '" + name + "' is invalid: a directory, not a file");
  std::stringstream text(common::read_text_file(path));
  std::string line;
  int line_number = 0;
  std::vector<std::string> columns;
  ProfileFile profile;
  std::vector<std::vector<double>*> targets;
  while (std::getline(text, line)) {
    ++line_number;
    line = trim(line);
    if (line.empty() || line[0] == '#') continue;
    const auto parts = split_commas(line);
    if (columns.empty()) {
      columns = parts;
      for (const auto& column : columns) {
        std::vector<double>* target = column == "y"     ? &profile.y
                                      : column == "D"   ? &profile.diffusivity
                                      : column == "phi" ? &profile.packing_fraction
                                      : column == "u"   ? &profile.velocity
                                                        : nullptr;
        if (!target || std::find(targets.begin(), targets.end(), target) != targets.end())
          throw std::invalid_argument(
              key + ": header '" + line +
              "' is invalid; valid: columns y and D, optionally phi and u, each once, "
              "comma-separated (e.g. y,D,phi,u)");
        targets.push_back(target);
      }
      if (std::find(targets.begin(), targets.end(), &profile.y) == targets.end() ||
          std::find(targets.begin(), targets.end(), &profile.diffusivity) == targets.end())
        throw std::invalid_argument(
            key + ": header '" + line +
            "' is invalid; valid: columns y and D, optionally phi and u (e.g. y,D,phi,u)");
      continue;
    }
    const std::string where = key + " line " + std::to_string(line_number);
    if (parts.size() != columns.size())
      throw std::invalid_argument(where + ": " + std::to_string(parts.size()) + " values; valid: " +
                                  std::to_string(columns.size()) + " (one per header column)");
    for (std::size_t c = 0; c < parts.size(); ++c) {
      double value = 0.0;
      std::size_t used = 0;
      try {
        value = std::stod(parts[c], &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != parts[c].size() || !std::isfinite(value))
        throw std::invalid_argument(where + ": " + columns[c] + " = '" + parts[c] +
                                    "' is invalid; valid: a finite number");
      const auto bad = [&](const char* range) {
        return std::invalid_argument(where + ": " + columns[c] + " = " + parts[c] +
                                     " is invalid; valid range: " + range);
      };
      if (targets[c] == &profile.diffusivity && !(value > 0.0)) throw bad("> 0");
      if (targets[c] == &profile.packing_fraction && !(value > 0.0 && value <= 1.0)) throw bad("(0, 1]");
      if (targets[c] == &profile.y) {
        if (!(value >= 0.0 && value <= height))
          throw bad(("[0, L_y = " + fmt::format("{}", height) + "]").c_str());
        if (!profile.y.empty() && !(value > profile.y.back()))
          throw std::invalid_argument(where + ": y = " + parts[c] +
                                      " is invalid; valid: strictly increasing y");
      }
      targets[c]->push_back(value);
    }
  }
  if (columns.empty())
    throw std::invalid_argument(key + ": no header line; valid: a header such as y,D,phi,u");
  if (profile.y.size() < 2)
    throw std::invalid_argument(key + ": " + std::to_string(profile.y.size()) +
                                " data row(s); valid: at least 2");
  return profile;
}

// Linear interpolation of (y_k, v_k) onto the cell centres: periodic in y (the segment from the last
// point to the first + L_y closes the loop) with Lees–Edwards, constant beyond the end points with walls.
std::vector<double> interpolate_onto_rows(const std::vector<double>& y, const std::vector<double>& v,
                                          const continuum::CellGrid& grid, bool periodic) {
  std::vector<double> points = y, values = v;
  if (periodic) {  // close the loop: a point at y_0 + L_y (and one at y_last − L_y before y_0)
    points.insert(points.begin(), y.back() - grid.height);
    values.insert(values.begin(), v.back());
    points.push_back(y.front() + grid.height);
    values.push_back(v.front());
  }
  std::vector<double> rows(grid.ny);
  for (int j = 0; j < grid.ny; ++j) {
    const double at = grid.y_center(j);
    if (at <= points.front()) {
      rows[j] = values.front();
      continue;
    }
    if (at >= points.back()) {
      rows[j] = values.back();
      continue;
    }
    const auto k =
        static_cast<std::size_t>(std::upper_bound(points.begin(), points.end(), at) - points.begin());
    const double span = points[k] - points[k - 1];  // > 0: at lies strictly inside this segment
    const double weight = (at - points[k - 1]) / span;
    rows[j] = (1.0 - weight) * values[k - 1] + weight * values[k];
  }
  return rows;
}

// The profile's D_yy, φ and u_x on the rows of p.grid (φ, u_x left empty when the file has no column).
// With Lees–Edwards, u_x − I (y − L_y/2) is interpolated (it is the periodic part; see
// TransportProblem::velocity_x) and the mean shear added back.
std::vector<double> apply_profile_file(const ProfileFile& file, continuum::MixRunParameters& p) {
  const bool periodic = p.y_boundary == continuum::YBoundary::lees_edwards;
  const auto diffusivity = interpolate_onto_rows(file.y, file.diffusivity, p.grid, periodic);
  if (!file.packing_fraction.empty())
    p.packing_fraction = interpolate_onto_rows(file.y, file.packing_fraction, p.grid, periodic);
  if (!file.velocity.empty()) {
    const auto mean_flow = [&](double y) {
      return periodic ? p.inertial_number * (y - 0.5 * p.grid.height) : 0.0;
    };
    std::vector<double> deviation(file.y.size());
    for (std::size_t k = 0; k < file.y.size(); ++k) deviation[k] = file.velocity[k] - mean_flow(file.y[k]);
    p.velocity_x = interpolate_onto_rows(file.y, deviation, p.grid, periodic);
    for (int j = 0; j < p.grid.ny; ++j) p.velocity_x[j] += mean_flow(p.grid.y_center(j));
  }
  return diffusivity;
}

continuum::CellGrid parse_grid(const std::string& text) {
  const auto x = text.find('x');
  int nx = 0, ny = 0;
  try {
    if (x == std::string::npos) throw std::invalid_argument("");
    std::size_t used = 0;
    nx = std::stoi(text.substr(0, x), &used);
    if (used != x) throw std::invalid_argument("");
    ny = std::stoi(text.substr(x + 1), &used);
    if (used != text.size() - x - 1) throw std::invalid_argument("");
  } catch (const std::exception&) {
    throw std::invalid_argument("--grid = '" + text + "' is invalid; valid: NXxNY, e.g. 1x256 or 128x128");
  }
  continuum::CellGrid grid;  // L_x, L_y: from --like, --height/--width or default_dem_cell
  grid.nx = nx;
  grid.ny = ny;
  return grid;
}

// `cell_grains`: the cell the prediction is for (--cell-grains, or the --like run's); a calibrated
// closure that carries a cell-size law is carried to it (an explicit --cell-grains requires one).
std::unique_ptr<closure::DiffusivityLaw> make_law(const MixOptions& o, std::optional<double> cell_grains) {
  const int chosen = (o.closure_file.empty() ? 0 : 1) + (o.bagnold ? 1 : 0) + (o.diffusivity ? 1 : 0) +
                     (o.profile_file.empty() ? 0 : 1);
  if (chosen != 1)
    throw std::invalid_argument(
        "diffusivity law: give exactly one of --closure FILE, --bagnold B, --diffusivity D, "
        "--profile FILE (" +
        std::to_string(chosen) + " given)");
  if (!o.profile_file.empty()) return nullptr;  // D_yy(y) from the profile file
  if (o.cell_grains && o.closure_file.empty())
    throw std::invalid_argument("--cell-grains applies to a calibrated --closure (its cell-size law)");
  if (!o.closure_file.empty()) {
    auto law = load_closure_option(o.closure_file, o.closure_law);
    auto* calibrated = dynamic_cast<closure::CalibratedDiffusivity*>(law.get());
    if (o.cell_grains && !calibrated)
      throw std::invalid_argument("--cell-grains applies to a calibrated closure; " + o.closure_file +
                                  " is " + law->name());
    if (!cell_grains || !calibrated) return law;
    if (!calibrated->parameters().cell_size_law) {
      if (!o.cell_grains) return law;  // from --like: the cell warning says what is missing
      throw std::invalid_argument(
          "--cell-grains: " + o.closure_file +
          " carries no cell_size_law; refit it with `granmix calibrate --fit-only DIR "
          "--cell-size-law data/cell_size_law.json`");
    }
    law.release();
    return std::make_unique<closure::CellSizeScaledDiffusivity>(
        std::unique_ptr<closure::CalibratedDiffusivity>(calibrated), *cell_grains);
  }
  if (o.bagnold) return std::make_unique<closure::BagnoldDiffusivity>(*o.bagnold);
  return std::make_unique<closure::ConstantDiffusivity>(*o.diffusivity);
}

nlohmann::json resolved_inputs(const MixOptions& o, const continuum::MixRunParameters& p,
                               const std::string& law_name, double diffusivity,
                               const std::vector<std::string>& petsc_options, int ranks) {
  nlohmann::json inputs;
  inputs["version"] = granmix::version_string;
  inputs["law"] = law_name;
  if (!o.closure_file.empty()) inputs["closure_file"] = o.closure_file, inputs["closure_law"] = o.closure_law;
  inputs["diffusivity"] = diffusivity;
  inputs["diffusivity_unit"] = "d^2/t_i";
  inputs["inertial_number"] = p.inertial_number;
  inputs["cohesion_number"] = p.cohesion_number;
  inputs["shear_rate"] = p.inertial_number;
  inputs["shear_rate_unit"] = "1/t_i";
  inputs["strain"] = p.strain;
  inputs["end_time"] = p.strain / p.inertial_number;
  inputs["time_unit"] = "t_i";
  inputs["grid"] = {{"nx", p.grid.nx},       {"ny", p.grid.ny},
                    {"width", p.grid.width}, {"height", p.grid.height},
                    {"length_unit", "d"},    {"cell_size_from", o.like.empty() ? "options/default" : o.like}};
  inputs["boundary_y"] = continuum::to_string(p.y_boundary);
  inputs["scheme"] = continuum::to_string(p.reconstruction);
  inputs["anisotropy_dxx_over_dyy"] = p.anisotropy;
  inputs["integrator"] = {{"kind", continuum::to_string(p.integrator.kind)},
                          {"rtol", p.integrator.relative_tolerance},
                          {"atol", p.integrator.absolute_tolerance},
                          {"fixed_step", p.integrator.fixed_step},
                          {"max_steps", p.integrator.max_steps},
                          {"petsc_options", petsc_options}};
  inputs["record_every_strain"] = p.record_every_strain;
  inputs["fields_at_strain"] = p.field_strains;
  inputs["mpi_ranks"] = ranks;
  if (p.initial_condition == continuum::InitialCondition::half) {
    inputs["initial_condition"] = "red (c = 1) for y < L_y/2, blue (c = 0) above";
  } else {
    inputs["initial_condition"] =
        continuum::to_string(p.initial_condition) +
        ": red (c = 1) in [y_b - w/2, y_b + w/2) around each band centre y_b, blue elsewhere";
    inputs["band_centers"] = p.band_centres;
    inputs["band_width"] = p.resolved_band_width();
  }
  inputs["initial"] = continuum::to_string(p.initial_condition);
  if (!o.profile_file.empty()) {
    inputs["profile_file"] = o.profile_file;
    inputs["profile_columns"] = {
        {"D_yy", true}, {"phi", !p.packing_fraction.empty()}, {"u_x", !p.velocity_x.empty()}};
  }
  inputs["packing_fraction"] =
      p.packing_fraction.empty() ? nlohmann::json("uniform 1") : nlohmann::json(p.packing_fraction);
  inputs["velocity_x"] =
      p.velocity_x.empty() ? nlohmann::json("gamma_dot (y - L_y/2)") : nlohmann::json(p.velocity_x);
  return inputs;
}

// The DEM cell the prediction is for when no --like/--height/--width gives one: the DEM's own cell of
// N x N grains (N = --cell-grains, else the DEM default) in steady shear, its height at the packing
// fraction φ(I, C) of the closure's rheology when it has one, else at the DEM's typical flowing φ.
struct DefaultCell {
  dem::SteadyCell size;
  std::string description;
};

DefaultCell default_dem_cell(const MixOptions& o, std::optional<double> cell_grains) {
  dem::ShearCellParameters dem_cell;
  if (cell_grains) dem_cell.grains_x = dem_cell.grains_y = static_cast<int>(std::lround(*cell_grains));
  double phi = dem::typical_flowing_packing_fraction;
  std::string phi_source = "the DEM's typical flowing packing fraction";
  if (!o.closure_file.empty()) {
    try {
      const auto rheology = closure::load_rheology(o.closure_file);
      phi = rheology.packing_fraction(o.inertial_number, o.cohesion_number);
      phi_source = "phi(I, C) of the closure's rheology";
    } catch (const std::invalid_argument&) {
      // No rheology (or a bad file, which loading the law reports): the typical φ.
    }
  }
  const auto size = dem::steady_cell(dem_cell, phi);
  return {size,
          fmt::format("the {}x{}-grain DEM cell at phi = {:.4g} ({}): L_x = {:.5g} d, L_y = {:.5g} d",
                      dem_cell.grains_x, dem_cell.grains_y, phi, phi_source, size.length_x, size.length_y)};
}

int run_mix(const MixOptions& o, const std::vector<std::string>& petsc_options) {
  // Everything is validated before PETSc starts or anything is written.
  continuum::MixRunParameters p;
  p.grid = parse_grid(o.grid);
  if (!o.like.empty() && (o.height || o.width))
    throw std::invalid_argument("--like and --height/--width: give one or the other");
  std::optional<double> cell_grains = o.cell_grains;
  if (!o.like.empty()) {
    const auto run = common::read_shear_run_cell(o.like, "--like");
    p.grid.width = run.length_x;
    p.grid.height = run.length_y;
    if (!cell_grains) cell_grains = run.grains_y;  // the cell the prediction is compared with
  }
  if (o.height) p.grid.height = *o.height;
  if (o.width) p.grid.width = *o.width;
  std::string cell_description = o.like.empty() ? "--height/--width" : "the --like run's box";
  if (o.like.empty() && (!o.height || !o.width)) {
    const auto cell = default_dem_cell(o, cell_grains);
    if (!o.width) p.grid.width = cell.size.length_x;
    if (!o.height) p.grid.height = cell.size.length_y;
    cell_description = cell.description;
  }
  p.inertial_number = o.inertial_number;
  p.cohesion_number = o.cohesion_number;
  p.strain = o.strain;
  p.record_every_strain = std::min(o.record_every, o.strain);
  p.field_strains = o.fields_at;
  p.anisotropy = o.anisotropy;
  p.y_boundary = continuum::parse_y_boundary(o.boundary);
  p.reconstruction = continuum::parse_reconstruction(o.scheme);
  p.integrator.kind = continuum::parse_integrator_kind(o.integrator);
  p.integrator.relative_tolerance = o.rtol;
  p.integrator.absolute_tolerance = o.atol;
  p.integrator.fixed_step = o.fixed_step;
  p.initial_condition = continuum::parse_initial_condition(o.initial);
  p.band_centres = o.bands;
  p.band_width = o.band_width;
  p.validate();  // parameters are checked before the law (the Python binding's order too)
  const auto law = make_law(o, cell_grains);
  std::vector<double> diffusivity_profile;
  if (!o.profile_file.empty()) {
    diffusivity_profile = apply_profile_file(read_profile_file(o.profile_file, p.grid.height), p);
    p.validate();  // with the φ and u_x profiles
  }
  const auto warnings = law ? continuum::closure_warnings(*law, p) : std::vector<std::string>{};
  if (o.out.empty()) throw std::invalid_argument("--out is required");
  const std::filesystem::path out(o.out);
  common::prepare_output_dir(out, "summary.json", o.force);

  continuum::PetscSession session(petsc_options);
  const int rank = continuum::PetscSession::rank();
  ProgressBar progress(rank == 0 && ::isatty(STDERR_FILENO));
  const auto on_record = [&](double strain) {
    progress.update(strain / p.strain, fmt::format("strain {:.2f}/{:g}", strain, p.strain));
  };
  const auto result = law ? continuum::run_mixing(p, *law, MPI_COMM_WORLD, on_record)
                          : continuum::run_mixing(p, diffusivity_profile, MPI_COMM_WORLD, on_record);
  progress.finish();
  if (rank != 0) return exit_success;
  for (const auto& w : warnings) fmt::print(stderr, "granmix mix: warning: {}\n", w);

  auto inputs = resolved_inputs(o, p, result.law_name, result.diffusivity, petsc_options,
                                continuum::PetscSession::size());
  inputs["cell_source"] = cell_description;
  std::filesystem::create_directories(out);
  continuum::write_fields(out, p, result);
  common::write_text_atomically(out / "inputs.json", inputs.dump(2) + "\n");
  nlohmann::json summary;
  summary["inputs"] = inputs;
  summary["warnings"] = warnings;
  summary["mixing"] = {{"strain", result.strain},
                       {"sigma2", result.sigma2},
                       {"sigma2_unit", "d^2"},
                       {"mixing_index", result.mixing_index},
                       {"definition",
                        "common::fit_mixing_width (periodic two-interface erf, sigma^2) and "
                        "M = 1 - var(c)/var(c0) on the x-averaged profile"}};
  if (p.initial_condition != continuum::InitialCondition::half) {
    auto& mixing = summary["mixing"];
    mixing["definition"] =
        "sigma^2: mean over bands of variance - variance at strain 0 (2 D t for Fickian spreading); "
        "M = 1 - var(c)/var(c0) on the x-averaged profile";
    mixing["band_centers"] = p.band_centres;
    mixing["band_width"] = p.resolved_band_width();
    mixing["band_drift"] = result.band_drift;
    mixing["band_drift_unit"] = "d";
    mixing["band_variance"] = result.band_variance;
    mixing["band_variance_unit"] = "d^2";
    mixing["band_definition"] =
        "per record, per band: phi-weighted mean and variance of y - y_b over the cells nearest y_b "
        "(wrapped into (-L_y/2, L_y/2] with lees-edwards); valid while the spread is small against the band "
        "spacing";
  }
  summary["conservation"] = {{"mass_relative_drift", result.mass_relative_drift},
                             {"mass_definition", "integral of phi c dA"},
                             {"c_min", result.c_min},
                             {"c_max", result.c_max}};
  const auto& s = result.statistics;
  summary["performance"] = {{"wall_seconds", result.wall_seconds},
                            {"steps", s.steps},
                            {"rhs_evaluations", s.rhs_evaluations},
                            {"rejected_steps", s.rejected_steps},
                            {"jacobian_evaluations", s.jacobian_evaluations},
                            {"nonlinear_iterations", s.nonlinear_iterations},
                            {"linear_iterations", s.linear_iterations},
                            {"integrator", result.integrator_description}};
  common::write_text_atomically(out / "summary.json", summary.dump(2) + "\n");
  fmt::print(
      "granmix mix: D = {:.6g} d^2/t_i ({}), strain {:g}: sigma^2 = {:.6g} d^2, M = {:.4f}; "
      "mass drift {:.2e}; {} steps, {:.2f} s -> {}\n",
      result.diffusivity, result.law_name, p.strain, result.sigma2.back(), result.mixing_index.back(),
      result.mass_relative_drift, s.steps, result.wall_seconds, out.string());
  return exit_success;
}

}  // namespace

Subcommand add_mix_command(CLI::App& parent) {
  auto options = std::make_shared<MixOptions>();
  auto* app = parent.add_subcommand(
      "mix",
      "Continuum mixing model of the sheared cell: d(phi c)/dt + div(phi c u) = div(phi D grad c) (phi = 1 "
      "and "
      "u = gamma_dot (y - L_y/2) unless --profile gives them), red below L_y/2 at strain 0 (or --initial "
      "stripes|band), gamma_dot = I (lengths in d, times in t_i). Unrecognised -options go to PETSc (e.g. "
      "-ts_type bdf).");
  app->allow_extras();
  app->add_option("--closure", options->closure_file,
                  "closure.json from granmix calibrate (D = d^2 gamma_dot a^2 b / I^0.75)");
  app->add_option("--closure-law", options->closure_law,
                  "with --closure, which law: " + closure::closure_law_choice_help())
      ->capture_default_str();
  app->add_option("--bagnold", options->bagnold,
                  "Bagnold law D = B d^2 gamma_dot (segregation models use 0.042)");
  app->add_option("--diffusivity", options->diffusivity, "constant D [d^2/t_i]");
  app->add_option("-I,--inertial-number", options->inertial_number, "inertial number I; gamma_dot = I/t_i")
      ->capture_default_str();
  app->add_option("-C,--cohesion", options->cohesion_number, "cohesion number C")->capture_default_str();
  app->add_option("--strain", options->strain, "final strain gamma_dot t")->capture_default_str();
  app->add_option("--grid", options->grid, "cells NXxNY (1xNY: the x-averaged 1D problem)")
      ->capture_default_str();
  app->add_option(
         "--integrator", options->integrator,
         common::enum_valid_values<continuum::IntegratorKind>(continuum::integrator_kind_names, " | "))
      ->capture_default_str();
  app->add_option("--height", options->height,
                  "L_y [d] (default 39.897 = 40 sqrt(0.7959/0.80), the 40x40-grain DEM cell)");
  app->add_option("--width", options->width, "L_x [d] (default 39.897, as --height)");
  app->add_option("--cell-grains", options->cell_grains,
                  "with a calibrated --closure: carry D to a square cell of N grains across by the closure's "
                  "cell-size law, D ∝ N^p(C) (docs/finite-size.md; with --like, N is the run's)");
  app->add_option("--like", options->like,
                  "take L_x, L_y from a granmix shear run directory (summary.json inputs.box)");
  app->add_option("--out", options->out, "output directory")->required();
  app->add_option("--scheme", options->scheme,
                  "advection/remap reconstruction: " + common::enum_valid_values<continuum::Reconstruction>(
                                                           continuum::reconstruction_names, " | "))
      ->capture_default_str();
  app->add_option(
         "--boundary", options->boundary,
         "y boundary: " + common::enum_valid_values<continuum::YBoundary>(continuum::y_boundary_names, " | "))
      ->capture_default_str();
  app->add_option("--rtol", options->rtol, "relative tolerance of the time integrator")
      ->capture_default_str();
  app->add_option("--atol", options->atol, "absolute tolerance of the time integrator")
      ->capture_default_str();
  app->add_option("--fixed-step", options->fixed_step,
                  "fixed time step [t_i] instead of error control (not cvode)");
  app->add_option("--record-every", options->record_every, "record sigma^2 and M every this strain")
      ->capture_default_str();
  app->add_option("--fields-at", options->fields_at, "also save c at these strains (0 and the end always)")
      ->delimiter(',');
  app->add_option("--anisotropy", options->anisotropy, "D_xx / D_yy")->capture_default_str();
  app->add_option(
      "--profile", options->profile_file,
      "CSV of y [d], D_yy [d^2/t_i] and optionally phi, u_x [d/t_i] (header y,D[,phi][,u]), interpolated "
      "linearly onto the cells (periodic in y with lees-edwards); instead of a law");
  app->add_option("--initial", options->initial, "initial red: half (y < L_y/2) | stripes | band")
      ->capture_default_str();
  app->add_option("--bands", options->bands, "with --initial stripes|band: band centres y_b [d], increasing")
      ->delimiter(',');
  app->add_option("--band-width", options->band_width,
                  "band width w [d] (default: stripes L_y/(2K) for K bands, band 2 cells)");
  app->add_flag("--force", options->force, "overwrite an existing result in --out");
  return {app, [options, app]() -> int { return run_mix(*options, app->remaining()); }};
}

}  // namespace granmix::apps
