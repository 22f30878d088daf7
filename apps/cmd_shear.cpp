// granmix shear: one Lees–Edwards plane-shear DEM run (DESIGN.md §1) from defaults, a TOML config and
// flags (in that order of precedence), with progress, checkpoints, resume and documented outputs.
#include <fmt/core.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>

#include "apps/commands.hpp"
#include "apps/progress.hpp"
#include "apps/toml_config.hpp"
#include "common/grains_option.hpp"
#include "common/output_dir.hpp"
#include "common/version.hpp"
#include "dem/diffusion_observer.hpp"
#include "dem/local_diffusion_observer.hpp"
#include "dem/mixing_observer.hpp"
#include "dem/parameters_json.hpp"
#include "dem/profile_observer.hpp"
#include "dem/shear_run.hpp"

namespace granmix::apps {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::atomic<bool> stop_requested{false};
extern "C" void request_stop(int) {
  stop_requested.store(true);
}

// A TOML config is a flat table of parameter keys (those of dem/parameters_json.cpp).
json read_config(const fs::path& path) {
  if (!fs::exists(path)) throw std::invalid_argument("--config: file '" + path.string() + "' does not exist");
  if (!fs::is_regular_file(path))
    throw std::invalid_argument("--config: '" + path.string() + "' is not a file");
  std::string text;
  try {
    text = common::read_text_file(path);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(std::string("--config: ") + e.what());
  }
  return toml_config_to_json(text, path.string());
}

json diffusion_json(const dem::DiffusionSummary& d) {
  // Reported in the paper's units: δv/(γ̇d), Ψ/t_i, D/(γ̇d²) (d = t_i = 1, γ̇ = I).
  const double g = d.shear_rate;
  auto direction = [&](const dem::DirectionalDiffusion& v) {
    return json{{"delta_v", v.delta_v / g},
                {"delta_v_err", v.delta_v_err / g},
                {"psi", v.psi},
                {"psi_err", v.psi_err},
                {"psi_cutoff", v.psi_cutoff},
                {"psi_reached_zero", v.psi_reached_zero},
                {"D_einstein", v.D_einstein / g},
                {"D_einstein_err", v.D_einstein_err / g},
                {"D_green_kubo", v.D_green_kubo / g},
                {"D_green_kubo_err", v.D_green_kubo_err / g}};
  };
  json out = direction(d.y);
  out["D_xx"] = d.x.D_einstein / g;
  out["D_xx_err"] = d.x.D_einstein_err / g;
  out["x"] = direction(d.x);
  out["fit_window_strain"] = {d.fit_window_start * g, d.fit_window_end * g};
  out["fit_window_short"] = d.fit_window_short;
  out["units"] =
      "delta_v in gamma_dot*d, psi and psi_cutoff in t_i, D in gamma_dot*d^2; x relative to the mean flow";
  out["psi_rule"] = "integral of the normalised VACF up to its first zero crossing";
  return out;
}

json mixing_json(const dem::MixingObserver& m) {
  const auto a = m.averages();
  const auto& s = m.settings();
  return json{{"strain", a.strain},
              {"sigma2", a.sigma2},
              {"sigma2_err", a.sigma2_err},
              {"mixing_index", a.mixing_index},
              {"bins", s.bins},
              {"colourings", m.finished_colourings()},
              {"unconverged_fits", m.unconverged_fits()},
              {"stripes", s.stripes},
              {"stripe_width", s.stripe_width},
              {"units",
               "averages over back-to-back colourings at equal strain since colouring (strain); sigma2 in "
               "d^2, sigma2_err its standard error over the colourings; stripe results in run.h5 /stripes"}};
}

json local_diffusion_json(const dem::LocalDiffusionSummary& s) {
  return json{{"y_over_height", s.y_over_height},
              {"diffusivity", s.diffusivity},
              {"diffusivity_err", s.diffusivity_err},
              {"fit_start", s.fit_start},
              {"fit_end", s.fit_end},
              {"grains_per_origin", s.grains_per_origin},
              {"origins", s.origins},
              {"units",
               "bins of the starting height y0/L_y; diffusivity D(y0) in d^2/t_i (not divided by a shear "
               "rate: the local rate varies); fit window in t_i; curves in run.h5 /local_diffusion"}};
}

json profile_json(const dem::ProfileSummary& s) {
  auto profile = [](const dem::Profile& p) { return json{{"mean", p.mean}, {"err", p.error}}; };
  return json{{"y_over_height", s.y_over_height},
              {"packing_fraction", profile(s.packing_fraction)},
              {"velocity_x", profile(s.velocity_x)},
              {"shear_rate", profile(s.shear_rate)},
              {"inertial_number", profile(s.inertial_number)},
              {"sigma_yy", profile(s.sigma_yy)},
              {"shear_stress", profile(s.shear_stress)},
              {"friction", profile(s.friction)},
              {"body_force_density", profile(s.body_force_density)},
              {"shear_stress_from_body_force", profile(s.shear_stress_from_body_force)},
              {"momentum_residual", profile(s.momentum_residual)},
              {"momentum_chi2_per_bin", s.momentum_chi2_per_bin},
              {"max_abs_residual_over_error", s.max_abs_residual_over_error},
              {"friction_mean", s.friction_mean},
              {"friction_mean_err", s.friction_mean_err},
              {"modulation_measured", s.modulation_measured},
              {"modulation_measured_err", s.modulation_measured_err},
              {"inertial_number_min", s.inertial_min},
              {"inertial_number_max", s.inertial_max},
              {"plug", s.plug},
              {"samples", s.samples},
              {"units",
               "bins of y/L_y; velocity_x in d/t_i; shear_rate in 1/t_i; stresses in P (tau = -sigma_yx, "
               "the x-momentum flux through y-planes); body_force_density in P/d; err: standard errors"}};
}

json summary_json(const dem::ShearRun& run, const fs::path& dir, const dem::DiffusionObserver* diffusion,
                  const dem::MixingObserver* mixing, const dem::ProfileObserver* profiles,
                  const dem::LocalDiffusionObserver* local_diffusion) {
  const auto rheology = run.rheology();
  const auto& cell = run.cell();
  const auto& params = run.parameters();
  json inputs = dem::resolved_inputs(params);
  inputs["box"] = {
      {"Lx", cell.box().length_x}, {"Ly", rheology.length_y.mean}, {"Ly_err", rheology.length_y.error}};
  json summary;
  summary["inputs"] = inputs;
  summary["rheology"] = {{"mu", rheology.friction.mean},
                         {"mu_err", rheology.friction.error},
                         {"phi", rheology.packing_fraction.mean},
                         {"phi_err", rheology.packing_fraction.error},
                         {"coordination", rheology.coordination.mean},
                         {"coordination_err", rheology.coordination.error},
                         {"sigma_yy_over_P", rheology.sigma_yy_over_p.mean},
                         {"sigma_yy_over_P_err", rheology.sigma_yy_over_p.error},
                         {"stress_asymmetry", rheology.stress_asymmetry.mean},
                         {"stress_asymmetry_err", rheology.stress_asymmetry.error},
                         {"samples", rheology.friction.samples},
                         {"velocity_profile", rheology.velocity_profile},
                         {"local_shear_rate_min", rheology.local_shear_rate_min},
                         {"local_shear_rate_max", rheology.local_shear_rate_max},
                         {"homogeneous", rheology.homogeneous}};
  const double wall = run.wall_seconds();
  const auto steps = cell.steps();
  summary["performance"] = {
      {"particle_steps_per_second",
       wall > 0 ? static_cast<double>(steps) * static_cast<double>(cell.particles().size()) / wall : 0.0},
      {"steps", steps},
      {"wall_seconds", wall},
      {"threads", params.threads},
      {"neighbor_list_builds", cell.neighbor_list().builds()}};
  summary["units"] = "mu, phi, coordination dimensionless; sigma in P; lengths in d; times in t_i";
  if (diffusion) summary["diffusion"] = diffusion_json(diffusion->summary());
  if (mixing) summary["mixing"] = mixing_json(*mixing);
  if (local_diffusion && diffusion) {
    const auto d = diffusion->summary();
    summary["local_diffusion"] =
        local_diffusion_json(local_diffusion->summary(d.fit_window_start, d.fit_window_end));
  }
  if (profiles) summary["profiles"] = profile_json(profiles->summary());
  summary["files"] = {{"results", "run.h5"},
                      {"paraview", "run.xmf"},
                      {"checkpoint", "checkpoint.h5"},
                      {"inputs", "inputs.json"},
                      {"directory", dir.string()}};
  return summary;
}

// Memory a run needs [bytes]: grain state, pair list and force buffers (measured ≈ 300 B per grain,
// see bench_dem's resident_bytes_per_grain), plus the diffusion correlators (4 × p × L doubles per
// grain) and the mixing snapshots.
double estimated_memory_bytes(const dem::ShearCellParameters& params) {
  constexpr double engine_bytes_per_grain = 300.0;
  constexpr double correlators = 4.0;
  const auto settings = dem::default_diffusion_settings(params);
  const double grains = static_cast<double>(params.grains_x) * params.grains_y;
  const double per_grain = engine_bytes_per_grain + 24.0 * params.threads +
                           correlators * (settings.points_per_level + 1) * settings.levels * sizeof(double) +
                           2 * 2 * sizeof(double);
  return grains * per_grain;
}

// Disk a run writes [bytes]: checkpoint (≈ 20 doubles per grain + pairs + correlators) written twice
// (temporary + final) and run.h5 (≈ 12 doubles per grain + series).
double estimated_disk_bytes(const dem::ShearCellParameters& params) {
  const double grains = static_cast<double>(params.grains_x) * params.grains_y;
  return 2.0 * (estimated_memory_bytes(params)) + grains * 12 * sizeof(double);
}

double available_memory_bytes() {
  std::ifstream meminfo("/proc/meminfo");
  std::string key;
  double kilobytes = 0;
  while (meminfo >> key >> kilobytes) {
    if (key == "MemAvailable:") return kilobytes * 1024.0;
    meminfo.ignore(1 << 10, '\n');
  }
  return std::numeric_limits<double>::infinity();
}

void check_resources(const dem::ShearCellParameters& params, const fs::path& dir) {
  const double memory = estimated_memory_bytes(params);
  const double available = available_memory_bytes();
  if (memory > available)
    throw std::invalid_argument(
        fmt::format("--grains {}x{} needs about {:.3g} GB of memory, {:.3g} GB are available",
                    params.grains_x, params.grains_y, memory / 1e9, available / 1e9));
  fs::path existing = dir;
  while (!existing.empty() && !fs::exists(existing)) existing = existing.parent_path();
  if (existing.empty()) existing = ".";
  std::error_code error;
  const auto space = fs::space(existing, error);
  const double disk = estimated_disk_bytes(params);
  if (!error && disk > static_cast<double>(space.available))
    throw std::invalid_argument(
        fmt::format("--out {}: the run writes about {:.3g} GB, {:.3g} GB are free there", dir.string(),
                    disk / 1e9, static_cast<double>(space.available) / 1e9));
}

// A run killed while writing leaves NAME.tmp.PID behind (common::write_file_atomically); only one
// process writes a run directory, so on resume every such file is a dead writer's and is removed.
void remove_partial_files(const fs::path& dir, bool quiet) {
  int removed = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    const auto tmp = name.rfind(".tmp.");
    if (!entry.is_regular_file() || tmp == std::string::npos) continue;
    const std::string pid = name.substr(tmp + 5);
    if (pid.empty() || pid.find_first_not_of("0123456789") != std::string::npos) continue;
    std::error_code ignored;
    if (fs::remove(entry.path(), ignored)) ++removed;
  }
  if (removed > 0 && !quiet)
    fmt::print("granmix shear: removed {} partial file{} left by an interrupted write\n", removed,
               removed > 1 ? "s" : "");
}

struct ShearOptions {
  double inertial_number = 0, cohesion_number = 0, strain = 0, transient_strain = 0, checkpoint_every = 0;
  double barostat_time = 0, steps_per_contact_time = 0, stiffness_ratio = 0, skin = 0, preparation_time = 0;
  double modulation = 0;
  bool allow_plug = false;
  std::string grains, friction_cap, config, out, resume;
  std::uint64_t seed = 0;
  int threads = 0;
  bool force = false, quiet = false;
};

int run_shear(CLI::App& app, const ShearOptions& o) {
  const bool resuming = app.count("--resume") > 0;
  if (resuming && app.count("--out"))
    throw std::invalid_argument(
        "--resume and --out are exclusive: a resumed run writes into its own directory");
  if (!resuming && o.out.empty()) throw std::invalid_argument("--out DIR is required (or --resume DIR)");

  dem::ShearCellParameters params;
  const fs::path dir = resuming ? fs::path(o.resume) : fs::path(o.out);
  if (resuming) {
    for (const char* flag :
         {"-I", "-C", "--grains", "--strain", "--transient-strain", "--seed", "--config", "--friction-cap",
          "--barostat-time", "--steps-per-contact-time", "--stiffness-ratio", "--skin", "--preparation-time",
          "--checkpoint-every", "--modulation", "--allow-plug"})
      if (app.count(flag))
        throw std::invalid_argument(std::string(flag) +
                                    " cannot change a resumed run; it keeps its inputs.json");
    if (!fs::is_directory(dir))
      throw std::invalid_argument("--resume: '" + dir.string() + "' is not a directory");
    if (fs::exists(dir / "summary.json")) {
      // A batch that resumes all its runs meets finished ones: nothing to do is a success.
      fmt::print("granmix shear: {} is already finished (summary.json exists); nothing to resume\n",
                 dir.string());
      return exit_success;
    }
    if (!fs::exists(dir / "inputs.json") || !fs::exists(dir / "checkpoint.h5"))
      throw std::invalid_argument("--resume: '" + dir.string() +
                                  "' has no inputs.json + checkpoint.h5 to resume from");
    json inputs;
    try {
      inputs = json::parse(common::read_text_file(dir / "inputs.json"));
    } catch (const json::exception& e) {
      throw std::invalid_argument("--resume: " + (dir / "inputs.json").string() +
                                  " is not valid JSON: " + e.what());
    }
    if (!inputs.is_object() || !inputs.contains("parameters"))
      throw std::invalid_argument("--resume: " + (dir / "inputs.json").string() +
                                  " has no 'parameters' block");
    params = dem::parameters_from_json(inputs["parameters"]);
    if (app.count("--threads")) params.threads = o.threads;
  } else {
    if (!o.config.empty()) params = dem::parameters_from_json(read_config(o.config), params);
    if (app.count("-I")) params.inertial_number = o.inertial_number;
    if (app.count("-C")) params.cohesion_number = o.cohesion_number;
    if (app.count("--grains")) std::tie(params.grains_x, params.grains_y) = common::parse_grains(o.grains);
    if (app.count("--strain")) params.measure_strain = o.strain;
    if (app.count("--transient-strain")) params.transient_strain = o.transient_strain;
    if (app.count("--seed")) params.seed = o.seed;
    if (app.count("--threads")) params.threads = o.threads;
    if (app.count("--friction-cap")) params.friction_cap = dem::friction_cap_from_string(o.friction_cap);
    if (app.count("--barostat-time")) params.barostat_time = o.barostat_time;
    if (app.count("--steps-per-contact-time")) params.steps_per_contact_time = o.steps_per_contact_time;
    if (app.count("--stiffness-ratio")) params.stiffness_ratio = o.stiffness_ratio;
    if (app.count("--skin")) params.skin = o.skin;
    if (app.count("--modulation")) params.modulation = o.modulation;
    if (o.allow_plug) params.allow_plug = 1;
    if (app.count("--preparation-time")) params.preparation_time = o.preparation_time;
    if (app.count("--checkpoint-every")) params.checkpoint_strain = o.checkpoint_every;
  }
  params.validate();
  check_resources(params, dir);

  if (!resuming) {
    if (fs::exists(dir) && !fs::is_directory(dir))
      throw std::invalid_argument("--out: '" + dir.string() + "' exists and is not a directory");
    if (fs::is_directory(dir) && !fs::is_empty(dir) && !o.force)
      throw std::invalid_argument(
          "--out: '" + dir.string() +
          "' is not empty; use --force to overwrite, or --resume to continue an interrupted run");
  }
  // All input is valid: from here on the directory is written.
  if (resuming) remove_partial_files(dir, o.quiet);
  auto run = resuming ? std::make_unique<dem::ShearRun>(params, dir / "checkpoint.h5")
                      : std::make_unique<dem::ShearRun>(params);
  if (!resuming) {
    if (o.force && fs::is_directory(dir))
      for (const char* name : {"summary.json", "run.h5", "run.xmf", "checkpoint.h5", "inputs.json"})
        fs::remove(dir / name);
    fs::create_directories(dir);
    common::write_text_atomically(dir / "inputs.json", dem::resolved_inputs(params).dump(2) + "\n");
  }

  auto diffusion_owner =
      std::make_unique<dem::DiffusionObserver>(params, dem::default_diffusion_settings(params));
  auto mixing_owner = std::make_unique<dem::MixingObserver>(dem::default_mixing_settings(params));
  auto profiles_owner = std::make_unique<dem::ProfileObserver>(params, dem::default_profile_settings(params));
  auto local_owner =
      std::make_unique<dem::LocalDiffusionObserver>(params, dem::default_local_diffusion_settings(params));
  const auto* diffusion = diffusion_owner.get();
  const auto* mixing = mixing_owner.get();
  const auto* profiles = profiles_owner.get();
  auto* local_diffusion_ptr = local_owner.get();
  const auto* local_diffusion = local_diffusion_ptr;
  run->add_observer(std::move(diffusion_owner));
  run->add_observer(std::move(mixing_owner));
  run->add_observer(std::move(profiles_owner));
  run->add_observer(std::move(local_owner));

  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
  ProgressBar bar(!o.quiet && ::isatty(STDERR_FILENO));
  dem::ShearRun::Callbacks callbacks;
  callbacks.checkpoint = [&] { run->save_checkpoint(dir / "checkpoint.h5"); };
  callbacks.progress = [&](const dem::RunProgress& p) {
    if (p.phase == dem::RunPhase::preparation)
      bar.update(0.1 * p.preparation_fraction, fmt::format("preparing  t = {:.1f} t_i", p.time));
    else
      bar.update(0.1 + 0.9 * p.strain / p.total_strain,
                 fmt::format("{:<11} strain {:.2f}/{:.2f}", to_string(p.phase), p.strain, p.total_strain));
  };
  const bool finished = run->advance(callbacks, &stop_requested);
  bar.finish();
  if (!finished) {
    run->save_checkpoint(dir / "checkpoint.h5");
    fmt::print(stderr,
               "granmix shear: stopped at strain {:.3f}; checkpoint written, continue with: granmix shear "
               "--resume {}\n",
               run->cell().strain(), dir.string());
    return exit_failure;
  }
  run->save_checkpoint(dir / "checkpoint.h5");
  {
    const auto d = diffusion->summary();
    local_diffusion_ptr->set_fit_window(d.fit_window_start, d.fit_window_end);
  }
  run->write_results(dir / "run.h5");
  dem::write_grains_xdmf(dir / "run.xmf", "run.h5", run->cell().particles().size(), run->cell().time());
  const json summary = summary_json(*run, dir, diffusion, mixing, profiles, local_diffusion);
  common::write_text_atomically(dir / "summary.json", summary.dump(2) + "\n");  // last: marks completion

  const auto& r = summary["rheology"];
  const auto& perf = summary["performance"];
  fmt::print("granmix shear: I = {} C = {} grains {}x{} strain {} (after {} transient)\n",
             params.inertial_number, params.cohesion_number, params.grains_x, params.grains_y,
             params.measure_strain, params.transient_strain);
  fmt::print("  mu              = {:.4f} ± {:.4f}\n", r["mu"].get<double>(), r["mu_err"].get<double>());
  fmt::print("  phi             = {:.4f} ± {:.4f}\n", r["phi"].get<double>(), r["phi_err"].get<double>());
  fmt::print("  coordination Z  = {:.3f} ± {:.3f}\n", r["coordination"].get<double>(),
             r["coordination_err"].get<double>());
  fmt::print("  sigma_yy / P    = {:.4f} ± {:.4f}\n", r["sigma_yy_over_P"].get<double>(),
             r["sigma_yy_over_P_err"].get<double>());
  const auto& d = summary["diffusion"];
  fmt::print("  delta_v/(γ̇d)    = {:.4f} ± {:.4f}\n", d["delta_v"].get<double>(),
             d["delta_v_err"].get<double>());
  fmt::print("  Psi/t_i         = {:.4f} ± {:.4f}\n", d["psi"].get<double>(), d["psi_err"].get<double>());
  fmt::print("  D_einstein/(γ̇d²) = {:.4f} ± {:.4f}  (fit over strain {:.2f}–{:.2f})\n",
             d["D_einstein"].get<double>(), d["D_einstein_err"].get<double>(),
             d["fit_window_strain"][0].get<double>(), d["fit_window_strain"][1].get<double>());
  fmt::print("  D_green_kubo/(γ̇d²) = {:.4f} ± {:.4f}   D_xx/(γ̇d²) = {:.4f}\n",
             d["D_green_kubo"].get<double>(), d["D_green_kubo_err"].get<double>(), d["D_xx"].get<double>());
  fmt::print("  speed           = {:.3g} particle-steps/s ({} steps, {:.1f} s, {} thread{})\n",
             perf["particle_steps_per_second"].get<double>(), perf["steps"].get<long long>(),
             perf["wall_seconds"].get<double>(), params.threads, params.threads > 1 ? "s" : "");
  if (params.modulation > 0.0) {
    const auto& pr = summary["profiles"];
    fmt::print("  modulation A    = {:.4f} ± {:.4f} measured (requested {}); I(y) = {:.3g}–{:.3g}\n",
               pr["modulation_measured"].get<double>(), pr["modulation_measured_err"].get<double>(),
               params.modulation, pr["inertial_number_min"].get<double>(),
               pr["inertial_number_max"].get<double>());
    fmt::print("  momentum balance dtau/dy = -b: chi2/bin = {:.2f}, largest |residual| = {:.1f} sigma\n",
               pr["momentum_chi2_per_bin"].get<double>(), pr["max_abs_residual_over_error"].get<double>());
    if (pr["plug"].get<bool>())
      fmt::print("  WARNING: a plug: I(y) falls to {:.3g}, below the quasi-static bound somewhere\n",
                 pr["inertial_number_min"].get<double>());
  }
  if (params.modulation == 0.0 && !r["homogeneous"].get<bool>())
    fmt::print(
        "  WARNING: the shear is not homogeneous (local shear rate {:.2f}–{:.2f} × γ̇ across the cell, a "
        "shear "
        "band?); the diffusion and mixing analysis assume homogeneous shear\n",
        r["local_shear_rate_min"].get<double>(), r["local_shear_rate_max"].get<double>());
  fmt::print("  results in {}/ (summary.json, run.h5, run.xmf)\n", dir.string());
  return exit_success;
}

}  // namespace

Subcommand add_shear_command(CLI::App& parent) {
  auto* app = parent.add_subcommand(
      "shear", "Run the Lees–Edwards plane-shear DEM cell (paper §2) and measure its rheology");
  auto options = std::make_shared<ShearOptions>();
  const dem::ShearCellParameters defaults;
  app->add_option("-I,--inertial-number", options->inertial_number, "inertial number I = γ̇ t_i, in (0, 1]")
      ->default_val(defaults.inertial_number);
  app->add_option("-C,--cohesion-number", options->cohesion_number,
                  "cohesion number C = f0/(Pd²), in [0, 100]")
      ->default_val(defaults.cohesion_number);
  app->add_option("--grains", options->grains, "grains across x high, e.g. 40x40 (paper: 100x100)")
      ->default_str("40x40");
  app->add_option("--strain", options->strain, "measured strain after the transient")
      ->default_val(defaults.measure_strain);
  app->add_option("--transient-strain", options->transient_strain,
                  "sheared strain discarded before measuring")
      ->default_val(defaults.transient_strain);
  app->add_option("--seed", options->seed, "random seed of the initial packing")
      // A negative seed would wrap around in the unsigned seed; refuse it in one short line (CLI11's
      // NonNegativeNumber prints its range up to DBL_MAX in full).
      ->check(CLI::Validator(
          [](std::string& text) {
            return text.rfind('-', 0) == 0 ? text + " is invalid; valid: an integer >= 0" : std::string();
          },
          "UINT"))
      ->default_val(defaults.seed);
  app->add_option("--threads", options->threads,
                  "OpenMP threads (any count gives the same results bit for bit; 2 threads pay from ~100x100 "
                  "grains, and slow a 40x40 cell down: docs/dem-validation.md#speed)")
      ->default_val(defaults.threads);
  app->add_option("--out", options->out, "output directory");
  app->add_option("--resume", options->resume, "continue the interrupted run in this directory");
  app->add_option("--config", options->config, "TOML file of parameter keys (see docs/dem-output.md)");
  app->add_option("--checkpoint-every", options->checkpoint_every, "strain between checkpoints")
      ->default_val(defaults.checkpoint_strain);
  app->add_option(
         "--friction-cap", options->friction_cap,
         "normal load capping Coulomb friction: elastic (k_n δ), total (f_n) or damped (|k_n δ + η δ̇|, "
         "LAMMPS's)")
      ->default_str("elastic");
  app->add_option("--barostat-time", options->barostat_time, "barostat time τ_p [t_i]")
      ->default_val(defaults.barostat_time);
  app->add_option("--steps-per-contact-time", options->steps_per_contact_time, "dt = t_c(0.8d pair)/n")
      ->default_val(defaults.steps_per_contact_time);
  app->add_option("--stiffness-ratio", options->stiffness_ratio, "k_t/k_n")
      ->default_val(defaults.stiffness_ratio);
  app->add_option("--skin", options->skin, "Verlet skin [d]")->default_val(defaults.skin);
  app->add_option("--preparation-time", options->preparation_time, "compression time at zero shear [t_i]")
      ->default_val(defaults.preparation_time);
  app->add_option(
         "--modulation", options->modulation,
         "heterogeneous cell: body force f_x = m G sin(2πy/L_y) giving τ(y)/P = μ0 + A cos(2πy/L_y); "
         "A = 0.07 at I = 0.1 gives I(y) ≈ 0.02–0.18")
      ->default_val(defaults.modulation);
  app->add_flag(
      "--allow-plug", options->allow_plug,
      "run a modulation that the local rheology predicts to stop the flow somewhere (reports the plug)");
  app->add_flag("--force", options->force, "overwrite a non-empty output directory");
  app->add_flag("--quiet", options->quiet, "no progress bar");
  return {app, [app, options] { return run_shear(*app, *options); }};
}

}  // namespace granmix::apps
