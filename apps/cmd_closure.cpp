// granmix closure eval: evaluate a closure file at (I, C): D, δv, Ψ, ℓ, T (paper eqs 8–10), with a
// warning when (I, C) lies outside the calibrated range or the law is used beyond its cell.
#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <memory>
#include <optional>

#include "apps/commands.hpp"
#include "closure/calibrated_law.hpp"
#include "closure/closure_file.hpp"

namespace granmix::apps {

std::unique_ptr<closure::DiffusivityLaw> load_closure_option(const std::string& file,
                                                             const std::string& law) {
  const auto choice = closure::closure_law_choice_from_string(law);
  try {
    return closure::load_closure(file, choice);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--closure: ") + e.what());
  }
}

namespace {

struct EvalOptions {
  std::string closure_file, law = closure::to_string(closure::default_closure_law_choice);
  double inertial_number = 0, cohesion_number = 0;
  double grain_diameter = 1, density = 1, pressure = 1;
  std::optional<double> cell_grains;  // grains across the cell D is wanted for (cell-size law)
};

int run_eval(const EvalOptions& o) {
  if (!(o.inertial_number > 0.0))
    throw std::invalid_argument(fmt::format("-I = {} is invalid; valid range: > 0", o.inertial_number));
  const auto law = load_closure_option(o.closure_file, o.law);
  closure::LocalFlowState state;
  state.grain_diameter = o.grain_diameter;
  state.density = o.density;
  state.pressure = o.pressure;
  state.cohesion_number = o.cohesion_number;
  // I = γ̇ t_i with t_i = d sqrt(ρ/P).
  const double inertial_time = o.grain_diameter * std::sqrt(o.density / o.pressure);
  state.shear_rate = o.inertial_number / inertial_time;
  state.validate();
  const double scale = o.grain_diameter * o.grain_diameter * state.shear_rate;  // γ̇d²
  fmt::print("closure {}: {}\n", o.closure_file, law->name());
  fmt::print("  at I = {:g}, C = {:g} (d = {:g}, rho = {:g}, P = {:g}; gamma_dot = {:g}, t_i = {:g})\n",
             o.inertial_number, o.cohesion_number, o.grain_diameter, o.density, o.pressure, state.shear_rate,
             inertial_time);
  const auto* calibrated = dynamic_cast<const closure::CalibratedDiffusivity*>(law.get());
  if (!calibrated) {
    if (o.cell_grains)
      throw std::invalid_argument(
          "--cell-grains applies to a calibrated closure (its cell-size law); this one is " + law->name());
    const double d = law->diffusivity(state);
    fmt::print("  D            = {:.6g}  (D/(gamma_dot d^2) = {:.6g})\n", d, d / scale);
    return exit_success;
  }
  const auto v = calibrated->evaluate(state);
  fmt::print("  D            = {:.6g}  (D/(gamma_dot d^2) = {:.6g}), eq 10\n", v.diffusivity,
             v.diffusivity / scale);
  fmt::print("  delta_v      = {:.6g}  (delta_v/(gamma_dot d) = {:.6g}), eq 8\n", v.velocity_fluctuation,
             v.velocity_fluctuation / (state.shear_rate * o.grain_diameter));
  fmt::print("  Psi          = {:.6g}  (Psi/t_i = {:.6g}), eq 8\n", v.persistence_time,
             v.persistence_time / inertial_time);
  fmt::print("  cluster size l = delta_v/gamma_dot = {:.6g}  (l/d = {:.6g}), eq 9\n", v.cluster_size,
             v.cluster_size / o.grain_diameter);
  fmt::print("  cluster lifetime T = Psi = {:.6g}  (T gamma_dot = {:.6g})\n", v.cluster_lifetime,
             v.cluster_lifetime * state.shear_rate);
  fmt::print("  calibrated in a {} cell\n", calibrated->calibration_cell().describe());
  if (o.cell_grains) {
    // Carried to another cell by the closure's cell-size law (closure/cell_size_law.hpp).
    const closure::CellSizeScaledDiffusivity scaled(
        std::make_unique<closure::CalibratedDiffusivity>(*calibrated), *o.cell_grains);
    const auto& size_law = scaled.cell_size_law();
    const double inertial = state.inertial_number();
    const double factor = scaled.factor(inertial, o.cohesion_number);
    const double factor_err = scaled.factor_err(inertial, o.cohesion_number);
    fmt::print(
        "  in a {:g}x{:g} cell: D = {:.6g} ± {:.2g}  (D/(gamma_dot d^2) = {:.6g}; factor D(N)/D({}) = {:.4g} "
        "± "
        "{:.2g} at I = {:g}, C = {:g}, from the series at {}; cell_size_law from {})\n",
        *o.cell_grains, *o.cell_grains, v.diffusivity * factor, v.diffusivity * factor_err,
        v.diffusivity * factor / scale, calibrated->calibration_cell().grains_y, factor, factor_err, inertial,
        o.cohesion_number, size_law.describe_at(inertial), size_law.source);
    if (!size_law.covers(inertial, o.cohesion_number, *o.cell_grains))
      fmt::print(stderr,
                 "granmix closure eval: warning: the cell-size law was measured for {}; this use "
                 "(I = {:g}, C = {:g}, {:g} grains) extrapolates it\n",
                 size_law.describe_at(inertial), inertial, o.cohesion_number, *o.cell_grains);
  }
  if (!v.inside_calibrated_range) {
    const auto& r = calibrated->calibration_range();
    fmt::print(stderr,
               "granmix closure eval: warning: (I, C) = ({:g}, {:g}) is outside the calibrated range I in "
               "[{:g}, {:g}], "
               "C in [{:g}, {:g}]; the values are an extrapolation\n",
               o.inertial_number, o.cohesion_number, r.inertial_min, r.inertial_max, r.cohesion_min,
               r.cohesion_max);
  }
  return exit_success;
}

}  // namespace

Subcommand add_closure_command(CLI::App& parent) {
  auto* app = parent.add_subcommand("closure", "Work with a diffusivity closure file (closure.json)");
  app->require_subcommand(1);
  auto* eval = app->add_subcommand("eval", "Evaluate D, delta_v, Psi, cluster size and lifetime at (I, C)");
  auto o = std::make_shared<EvalOptions>();
  eval->add_option("--closure", o->closure_file,
                   "closure file (closure.json of granmix calibrate, or a hand-written law)")
      ->required();
  eval->add_option("-I,--inertial-number", o->inertial_number, "inertial number I > 0")->required();
  eval->add_option("-C,--cohesion-number", o->cohesion_number, "cohesion number C >= 0")->default_val(0.0);
  eval->add_option("--closure-law,--law", o->law,
                   "which law of the closure file: " + closure::closure_law_choice_help())
      ->capture_default_str();
  eval->add_option("--cell-grains", o->cell_grains,
                   "also give D in a square cell of this many grains across, by the closure's cell-size law "
                   "(D ∝ N^p(C), docs/finite-size.md)");
  eval->add_option("--diameter", o->grain_diameter, "grain diameter d")->default_val(1.0);
  eval->add_option("--density", o->density, "grain density rho")->default_val(1.0);
  eval->add_option("--pressure", o->pressure, "pressure P")->default_val(1.0);
  return {app, [o] { return run_eval(*o); }};
}

}  // namespace granmix::apps
