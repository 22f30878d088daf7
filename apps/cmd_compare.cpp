// granmix compare / predict / demo: the continuum model with a calibrated closure against direct DEM
// in the Figure-1 mixing cell. compare reads two finished runs; predict runs both sides (DEM with
// granmix shear, continuum with granmix mix for the closure and for Bagnold's b = 0.042) and compares;
// demo is predict on built-in defaults with the shipped reference closure, writing a report.
#include <fmt/core.h>
#include <fmt/ranges.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>

#include "apps/child_process.hpp"
#include "apps/commands.hpp"
#include "closure/closure_file.hpp"
#include "common/output_dir.hpp"
#include "common/version.hpp"
#include "compare/mixing_comparison.hpp"
#include "continuum/time_integrator.hpp"

namespace granmix::apps {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Fitted Bagnold constant of a closure file (its `bagnold_b.b`), if it has one.
std::optional<double> fitted_bagnold_b(const fs::path& closure) {
  if (closure.empty()) return std::nullopt;
  try {
    const auto j = json::parse(common::read_text_file(closure));
    if (j.contains("bagnold_b")) {
      const auto& b = j["bagnold_b"];
      if (b.is_number()) return b.get<double>();
      if (b.is_object() && b.contains("b") && b["b"].is_number()) return b["b"].get<double>();
    }
  } catch (const std::exception& e) {
    throw std::invalid_argument("--closure: " + closure.string() +
                                " is not a readable closure file: " + e.what());
  }
  return std::nullopt;
}

json comparison_json(const compare::MixingComparison& c, const compare::DemMixing& dem,
                     const compare::ContinuumMixing& continuum, const fs::path& dem_dir,
                     const fs::path& continuum_dir) {
  json out;
  out["inputs"] = {{"dem", fs::absolute(dem_dir).string()},
                   {"continuum", fs::absolute(continuum_dir).string()},
                   {"inertial_number", dem.inertial_number},
                   {"cohesion_number", dem.cohesion_number},
                   {"dem_grains", fmt::format("{}x{}", dem.grains_x, dem.grains_y)},
                   {"continuum_law", continuum.law},
                   {"version", version_string}};
  out["D_mix_dem"] = c.D_mix_dem;
  out["D_mix_dem_err"] = c.D_mix_dem_err;
  out["dem_colourings"] = c.dem_colourings;
  out["D_mix_continuum"] = c.D_mix_continuum;
  out["D_law"] = c.D_law;
  if (c.D_einstein_dem > 0) {
    out["D_einstein_dem"] = c.D_einstein_dem;
    out["D_einstein_dem_err"] = c.D_einstein_dem_err;
    out["relative_error_vs_einstein"] = c.relative_error_vs_einstein;
  }
  out["relative_error"] = c.relative_error;
  out["bagnold_b"] = c.bagnold_b;
  out["bagnold_relative_error"] = c.bagnold_relative_error;
  if (c.bagnold_fitted_b > 0) {
    out["bagnold_fitted_b"] = c.bagnold_fitted_b;
    out["bagnold_fitted_relative_error"] = c.bagnold_fitted_relative_error;
  }
  out["fickian_from_strain"] = c.fickian_from_strain;
  out["fit_window_strain"] = {c.window_start_strain, c.window_end_strain};
  out["profile_l2_error"] = {{"strain", c.profile_strain},
                             {"value", c.profile_l2_error},
                             {"mean_before_fickian", c.profile_l2_error_ballistic},
                             {"mean_after_fickian", c.profile_l2_error_fickian}};
  out["ballistic_start"] = {{"dem_sigma2_intercept", c.dem_sigma2_intercept},
                            {"delay_strain", c.ballistic_delay_strain}};
  out["units"] =
      "D in gamma_dot d^2; relative errors as fractions (continuum or Bagnold D / D_mix_dem - 1); "
      "strain since the red/blue colouring; sigma2 in d^2; D_mix_dem: mean over dem_colourings "
      "independent colourings, D_mix_dem_err its standard error";
  return out;
}

void make_report(const fs::path& out, const fs::path& dem, const fs::path& continuum,
                 const fs::path& bagnold) {
  const fs::path script = shipped_file("compare_report.py", GRANMIX_SOURCE_COMPARE_SCRIPT);
  if (!figure_python_available()) {
    fmt::print(stderr,
               "compare: figures and report skipped: {} with matplotlib and h5py not found "
               "(Debian: apt install python3-matplotlib python3-h5py)\n",
               figure_python);
    return;
  }
  std::vector<std::string> args{script.string(),    "--dem", dem.string(), "--continuum",
                                continuum.string(), "--out", out.string()};
  if (!bagnold.empty()) args.insert(args.end(), {"--bagnold", bagnold.string()});
  const int code = run_child(figure_python, args, out / "report.log");
  if (code != 0)
    fmt::print(stderr, "compare: report script failed (exit {}); see {}\n", code,
               (out / "report.log").string());
}

int compare_runs(const fs::path& dem_dir, const fs::path& continuum_dir, const fs::path& bagnold_dir,
                 const fs::path& closure, const fs::path& out, bool force, bool figures, bool quiet) {
  const auto dem = compare::load_dem_mixing(dem_dir);
  const auto continuum = compare::load_continuum_mixing(continuum_dir);
  if (!bagnold_dir.empty()) compare::load_continuum_mixing(bagnold_dir);  // validate before writing
  const auto b = fitted_bagnold_b(closure);
  const auto comparison = compare::compare_mixing(dem, continuum, b.value_or(0.0));
  common::prepare_output_dir(out, "summary.json", force);
  fs::create_directories(out);
  const json summary = comparison_json(comparison, dem, continuum, dem_dir, continuum_dir);
  common::write_text_atomically(out / "summary.json", summary.dump(2) + "\n");
  if (figures) make_report(out, dem_dir, continuum_dir, bagnold_dir);  // reads summary.json
  if (!quiet) {
    fmt::print("granmix compare: I = {} C = {} ({} DEM grains; continuum law: {})\n", dem.inertial_number,
               dem.cohesion_number, fmt::format("{}x{}", dem.grains_x, dem.grains_y), continuum.law);
    fmt::print("  Fickian mixing from strain {:.2f}; D_mix fitted over strain {:.2f}–{:.2f}\n",
               comparison.fickian_from_strain, comparison.window_start_strain, comparison.window_end_strain);
    fmt::print(
        "  D_mix/(γ̇d²): DEM {:.4f} ± {:.4f} ({} colouring{}), continuum {:.4f}  → relative error {:+.1f}%\n",
        comparison.D_mix_dem, comparison.D_mix_dem_err, comparison.dem_colourings,
        comparison.dem_colourings > 1 ? "s" : "", comparison.D_mix_continuum,
        100 * comparison.relative_error);
    if (comparison.D_einstein_dem > 0)
      fmt::print(
          "  DEM Einstein D from the MSD of all grains {:.4f} ± {:.4f}  → continuum relative error "
          "{:+.1f}%\n",
          comparison.D_einstein_dem, comparison.D_einstein_dem_err,
          100 * comparison.relative_error_vs_einstein);
    fmt::print("  Bagnold b = {:.3f}: relative error {:+.1f}%", comparison.bagnold_b,
               100 * comparison.bagnold_relative_error);
    if (comparison.bagnold_fitted_b > 0)
      fmt::print("; fitted b = {:.3f}: {:+.1f}%", comparison.bagnold_fitted_b,
                 100 * comparison.bagnold_fitted_relative_error);
    fmt::print("\n  profile RMS error: {:.3f} before the Fickian onset, {:.3f} after\n",
               comparison.profile_l2_error_ballistic, comparison.profile_l2_error_fickian);
    fmt::print("  results in {}/ (summary.json{})\n", out.string(),
               fs::exists(out / "report.html") ? ", report.html, figures/" : "");
  }
  return exit_success;
}

struct PredictOptions {
  double inertial_number = 0.05, cohesion_number = 2.0, strain = 20.0, transient_strain = 5.0;
  std::string grains = "40x40", closure, out, grid = "1x256", integrator = "petsc",
              closure_law = closure::to_string(closure::default_closure_law_choice);
  std::uint64_t seed = 1;
  int threads = 1;
  bool force = false, quiet = false, calibrate = false, no_figures = false;
};

void add_predict_options(CLI::App* app, PredictOptions& o) {
  app->add_option("-I,--inertial-number", o.inertial_number, "inertial number I")->capture_default_str();
  app->add_option("-C,--cohesion-number", o.cohesion_number, "cohesion number C")->capture_default_str();
  app->add_option("--grains", o.grains, "DEM grains NXxNY")->capture_default_str();
  app->add_option("--strain", o.strain, "measured strain (both sides)")->capture_default_str();
  app->add_option("--transient-strain", o.transient_strain, "DEM transient before the colouring")
      ->capture_default_str();
  app->add_option("--seed", o.seed, "DEM packing seed")->capture_default_str();
  app->add_option("--threads", o.threads, "DEM OpenMP threads")->capture_default_str();
  app->add_option("--grid", o.grid, "continuum grid NXxNY")->capture_default_str();
  app->add_option("--integrator", o.integrator,
                  "continuum integrator: " + common::enum_valid_values<continuum::IntegratorKind>(
                                                 continuum::integrator_kind_names, " | "))
      ->capture_default_str();
  app->add_option("--closure-law", o.closure_law,
                  "which law of the closure file: " + closure::closure_law_choice_help())
      ->capture_default_str();
  app->add_flag("--force", o.force,
                "rerun every step (default: reuse the finished DEM/continuum runs in --out)");
  app->add_flag("--quiet", o.quiet, "less output");
  app->add_flag("--no-figures", o.no_figures, "skip figures and report");
}

// Runs one child granmix command, unless its output directory already holds a finished result.
void run_step(const std::string& what, const std::vector<std::string>& args, const fs::path& dir,
              const std::string& marker, bool quiet) {
  if (fs::exists(dir / marker)) {
    if (!quiet) fmt::print("  {}: already done in {}, reused\n", what, dir.string());
    return;
  }
  fs::create_directories(dir.parent_path());
  const fs::path log = dir.string() + ".log";
  if (!quiet) fmt::print("  {}: granmix {} (log {})\n", what, fmt::join(args, " "), log.string());
  std::fflush(stdout);
  std::vector<std::string> full = args;
  if (fs::exists(dir)) full.push_back("--force");
  const int code = run_child(self_executable().string(), full, log);
  if (code != exit_success)
    throw std::runtime_error(fmt::format("{} failed (exit {}: {}): {} (log {})", what, code,
                                         exit_meaning(code), last_line_of(log), log.string()));
}

int predict(const PredictOptions& o, const fs::path& closure) {
  const fs::path out(o.out);
  if (!fs::exists(closure))
    throw std::invalid_argument("--closure: file '" + closure.string() + "' does not exist");
  if (fs::exists(out) && !fs::is_directory(out))
    throw std::invalid_argument("--out: '" + out.string() + "' exists and is not a directory");
  // Resumable: finished steps are reused, unless --force asks for everything anew.
  if (o.force)
    for (const char* step : {"dem", "continuum", "continuum-bagnold"}) fs::remove_all(out / step);
  const auto number = [](double v) { return fmt::format("{}", v); };
  const fs::path dem = out / "dem", continuum = out / "continuum", bagnold = out / "continuum-bagnold";
  run_step("DEM",
           {"shear", "-I", number(o.inertial_number), "-C", number(o.cohesion_number), "--grains", o.grains,
            "--strain", number(o.strain), "--transient-strain", number(o.transient_strain), "--seed",
            std::to_string(o.seed), "--threads", std::to_string(o.threads), "--quiet", "--out", dem.string()},
           dem, "summary.json", o.quiet);
  const std::vector<std::string> mix_common{"mix",
                                            "-I",
                                            number(o.inertial_number),
                                            "-C",
                                            number(o.cohesion_number),
                                            "--strain",
                                            number(o.strain),
                                            "--like",
                                            dem.string(),
                                            "--grid",
                                            o.grid,
                                            "--integrator",
                                            o.integrator,
                                            "--record-every",
                                            "0.1"};
  auto with = [&](std::vector<std::string> extra, const fs::path& dir) {
    auto args = mix_common;
    args.insert(args.end(), extra.begin(), extra.end());
    args.insert(args.end(), {"--out", dir.string()});
    return args;
  };
  run_step("continuum (closure)",
           with({"--closure", fs::absolute(closure).string(), "--closure-law", o.closure_law}, continuum),
           continuum, "summary.json", o.quiet);
  run_step("continuum (Bagnold b = 0.042)", with({"--bagnold", "0.042"}, bagnold), bagnold, "summary.json",
           o.quiet);
  return compare_runs(dem, continuum, bagnold, closure, out, true, !o.no_figures, o.quiet);
}

fs::path reference_closure() {
  return shipped_file("closure_reference.json", GRANMIX_SOURCE_REFERENCE_CLOSURE);
}

}  // namespace

Subcommand add_compare_command(CLI::App& parent) {
  auto* app = parent.add_subcommand(
      "compare", "Compare a granmix mix run with a granmix shear run of the same (I, C) and cell");
  struct Options {
    std::string dem, continuum, bagnold, closure, out;
    bool force = false, no_figures = false, quiet = false;
  };
  auto o = std::make_shared<Options>();
  app->add_option("--dem", o->dem, "granmix shear run directory (with mixing profiles)")->required();
  app->add_option("--continuum", o->continuum, "granmix mix run directory (the closure prediction)")
      ->required();
  app->add_option("--bagnold-continuum", o->bagnold, "granmix mix run with --bagnold, drawn beside it");
  app->add_option("--closure", o->closure, "closure.json whose fitted Bagnold b is also compared");
  app->add_option("--out", o->out, "output directory")->required();
  app->add_flag("--force", o->force, "overwrite a finished comparison in --out");
  app->add_flag("--no-figures", o->no_figures, "skip figures and report");
  app->add_flag("--quiet", o->quiet, "no summary on stdout");
  return {app, [o] {
            return compare_runs(o->dem, o->continuum, o->bagnold, o->closure, o->out, o->force,
                                !o->no_figures, o->quiet);
          }};
}

Subcommand add_predict_command(CLI::App& parent) {
  auto* app = parent.add_subcommand(
      "predict", "Run DEM and the continuum model with a closure for one (I, C), and compare them");
  auto o = std::make_shared<PredictOptions>();
  add_predict_options(app, *o);
  app->add_option("--closure", o->closure, "closure.json (from granmix calibrate)")->required();
  app->add_option("--out", o->out, "output directory (dem/, continuum/, continuum-bagnold/, report)")
      ->required();
  return {app, [o] { return predict(*o, o->closure); }};
}

Subcommand add_demo_command(CLI::App& parent) {
  auto* app = parent.add_subcommand("demo",
                                    "The main job on built-in defaults: the shipped reference closure "
                                    "predicts red/blue mixing at I = 0.05, "
                                    "C = 2, checked against a direct 40x40 DEM run; writes report.html");
  auto o = std::make_shared<PredictOptions>();
  o->seed = 2;  // an independent DEM packing: the reference calibration used seed 1 at this (I, C)
  add_predict_options(app, *o);
  o->out = "results";
  app->add_option("--out", o->out, "output directory")->capture_default_str();
  app->add_flag(
      "--calibrate", o->calibrate,
      "first calibrate a small closure (20x20 grains, I = 0.05–0.5, C = 0, 2, 5, 5 strains) and use it");
  return {app, [o] {
            fs::path closure = reference_closure();
            const fs::path out(o->out);
            if (o->calibrate) {
              const fs::path sweep = out / "calibration";
              fmt::print("granmix demo: calibrating a small closure in {}\n", sweep.string());
              std::fflush(stdout);
              const int code =
                  run_child(self_executable().string(),
                            {"calibrate", "--inertial-numbers", "0.05,0.1,0.2,0.5", "--cohesion-numbers",
                             "0,2,5", "--grains", "20x20", "--strain", "5", "--transient-strain", "2",
                             "--jobs", "2", "--quiet", "--out", sweep.string()},
                            out.string() + "-calibration.log");
              if (code != exit_success)
                throw std::runtime_error("demo: the calibration sweep failed; see " + out.string() +
                                         "-calibration.log");
              closure = sweep / "closure.json";
            }
            if (!fs::exists(closure))
              throw std::runtime_error("demo: reference closure " + closure.string() + " not found");
            fmt::print("granmix demo: I = {} C = {}, closure {}, DEM {} grains, {} strains\n",
                       o->inertial_number, o->cohesion_number, closure.string(), o->grains, o->strain);
            std::fflush(stdout);
            const int code = predict(*o, closure);
            if (fs::exists(out / "report.html"))
              fmt::print("granmix demo: report at {}\n", fs::absolute(out / "report.html").string());
            return code;
          }};
}

}  // namespace granmix::apps
