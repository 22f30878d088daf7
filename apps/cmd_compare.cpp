// granmix compare / predict / demo: the continuum model with a calibrated closure against direct DEM.
// In the Figure-1 mixing cell, compare reads two finished runs (granmix shear, granmix mix); predict runs
// both sides (DEM with granmix shear, continuum with granmix mix for the closure and for Bagnold's
// segregation-model b) and compares. In the modulated cell (granmix shear --modulation A), compare tests
// the closure as a local law D(I(y), C) against the DEM's local D(y0) and stripes through the Python
// package's granmix.heterogeneous (docs/heterogeneous-flow.md), and predict --modulation A runs that DEM
// first. demo is predict on built-in defaults with the shipped reference closure, a homogeneous panel
// and a modulated one, writing a report.
#include <fmt/core.h>
#include <fmt/ranges.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>

#include "apps/child_process.hpp"
#include "apps/commands.hpp"
#include "closure/closure_file.hpp"
#include "closure/diffusivity_law.hpp"
#include "common/grains_option.hpp"
#include "common/output_dir.hpp"
#include "common/shear_summary.hpp"
#include "common/version.hpp"
#include "compare/mixing_comparison.hpp"
#include "continuum/time_integrator.hpp"
#include "dem/parameters.hpp"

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

void make_report(const fs::path& out, const fs::path& dem, const fs::path& continuum, const fs::path& bagnold,
                 const fs::path& local) {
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
  if (!local.empty()) args.insert(args.end(), {"--local", local.string()});
  const int code = run_child(figure_python, args, out / "report.log");
  if (code != 0)
    fmt::print(stderr, "compare: report script failed (exit {}); see {}\n", code,
               (out / "report.log").string());
}

// `local`: a local-law comparison (compare_local's output) whose panel the report shows as well.
int compare_runs(const fs::path& dem_dir, const fs::path& continuum_dir, const fs::path& bagnold_dir,
                 const fs::path& closure, const fs::path& out, bool force, bool figures, bool quiet,
                 const fs::path& local = {}) {
  const auto dem = compare::load_dem_mixing(dem_dir);
  const auto continuum = compare::load_continuum_mixing(continuum_dir);
  if (!bagnold_dir.empty()) compare::load_continuum_mixing(bagnold_dir);  // validate before writing
  const auto b = fitted_bagnold_b(closure);
  const auto comparison = compare::compare_mixing(dem, continuum, b.value_or(0.0));
  common::prepare_output_dir(out, "summary.json", force);
  fs::create_directories(out);
  const json summary = comparison_json(comparison, dem, continuum, dem_dir, continuum_dir);
  common::write_text_atomically(out / "summary.json", summary.dump(2) + "\n");
  if (figures) make_report(out, dem_dir, continuum_dir, bagnold_dir, local);  // reads summary.json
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

// The closure as a local law in a modulated DEM run (granmix.heterogeneous, run as a child with the
// package on its PYTHONPATH): OUT/heterogeneous.json (every compared number with its error),
// OUT/heterogeneous.png and OUT/report.html; its table goes to stdout unless `quiet`.
int compare_local(const fs::path& dem_dir, const fs::path& closure, const std::string& closure_law,
                  const fs::path& out, bool force, bool quiet) {
  if (closure.empty())
    throw std::invalid_argument("--closure is required to compare --dem '" + dem_dir.string() +
                                "' as a local law (a modulated run, or a run given without --continuum): the "
                                "closure is the law under test");
  if (!fs::is_regular_file(closure))
    throw std::invalid_argument("--closure: file '" + closure.string() + "' does not exist");
  common::prepare_output_dir(out, "heterogeneous.json", force);
  const bool created = !fs::exists(out);
  fs::create_directories(out);
  const fs::path log = out / "heterogeneous.log";
  fs::remove(log);
  std::vector<std::string> args{fs::absolute(dem_dir).string(), "--closure", fs::absolute(closure).string(),
                                "--out", fs::absolute(out).string()};
  if (!closure_law.empty()) args.insert(args.end(), {"--law", closure_law});
  const int code = run_python_module("granmix.heterogeneous", args, log);
  if (code == exit_bad_input) {
    std::string message = last_line_of(log);
    const std::string prefix = "granmix.heterogeneous: ";
    if (message.rfind(prefix, 0) == 0) message = message.substr(prefix.size());
    // Bad input leaves nothing behind (the module wrote nothing; only its log is ours).
    fs::remove(log);
    if (created) fs::remove(out);
    throw std::invalid_argument(message);
  }
  if (code != exit_success)
    throw std::runtime_error(fmt::format("the local-law comparison failed (exit {}): {} (log {})", code,
                                         last_line_of(log), log.string()));
  if (!quiet) fmt::print("{}  report at {}\n", common::read_text_file(log), (out / "report.html").string());
  return exit_success;
}

struct PredictOptions {
  double inertial_number = 0.05, cohesion_number = 2.0, strain = 20.0, transient_strain = 5.0;
  double modulation =
      0.0;  // predict: A of a modulated DEM cell, compared as a local law (0: the mixing cell)
  // demo: the modulated panel (mean I, C, A; A = 0 leaves it out): the study's strongest 40x40 case
  // (docs/heterogeneous-flow.md), I(y) spanning 0.02–0.2.
  double local_inertial_number = 0.1, local_cohesion_number = 0.0, local_modulation = 0.085;
  fs::path local_report;  // demo: the modulated panel's comparison, shown in the report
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
  // The DEM side's inputs are checked before anything runs (a modulation that would stop the flow, ...).
  dem::ShearCellParameters dem_side;
  dem_side.inertial_number = o.inertial_number;
  dem_side.cohesion_number = o.cohesion_number;
  std::tie(dem_side.grains_x, dem_side.grains_y) = common::parse_grains(o.grains);
  dem_side.measure_strain = o.strain;
  dem_side.transient_strain = o.transient_strain;
  dem_side.seed = o.seed;
  dem_side.threads = o.threads;
  dem_side.modulation = o.modulation;
  dem_side.validate();
  if (fs::exists(out) && !fs::is_directory(out))
    throw std::invalid_argument("--out: '" + out.string() + "' exists and is not a directory");
  // Resumable: finished steps are reused, unless --force asks for everything anew.
  if (o.force)
    for (const char* step : {"dem", "continuum", "continuum-bagnold"}) fs::remove_all(out / step);
  const auto number = [](double v) { return fmt::format("{}", v); };
  const fs::path dem = out / "dem", continuum = out / "continuum", bagnold = out / "continuum-bagnold";
  std::vector<std::string> shear{"shear",
                                 "-I",
                                 number(o.inertial_number),
                                 "-C",
                                 number(o.cohesion_number),
                                 "--grains",
                                 o.grains,
                                 "--strain",
                                 number(o.strain),
                                 "--transient-strain",
                                 number(o.transient_strain),
                                 "--seed",
                                 std::to_string(o.seed),
                                 "--threads",
                                 std::to_string(o.threads),
                                 "--quiet",
                                 "--out",
                                 dem.string()};
  if (o.modulation != 0.0) shear.insert(shear.end(), {"--modulation", number(o.modulation)});
  run_step(o.modulation != 0.0 ? "DEM (modulated cell)" : "DEM", shear, dem, "summary.json", o.quiet);
  if (o.modulation != 0.0) return compare_local(dem, closure, o.closure_law, out, true, o.quiet);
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
  const std::string bagnold_b = number(closure::BagnoldDiffusivity::segregation_model_coefficient);
  run_step("continuum (Bagnold b = " + bagnold_b + ")", with({"--bagnold", bagnold_b}, bagnold), bagnold,
           "summary.json", o.quiet);
  return compare_runs(dem, continuum, bagnold, closure, out, true, !o.no_figures, o.quiet, o.local_report);
}

fs::path reference_closure() {
  return shipped_file("closure_reference.json", GRANMIX_SOURCE_REFERENCE_CLOSURE);
}

}  // namespace

Subcommand add_compare_command(CLI::App& parent) {
  auto* app = parent.add_subcommand(
      "compare", "Compare a granmix mix run with a granmix shear run of the same (I, C) and cell");
  struct Options {
    std::string dem, continuum, bagnold, closure, closure_law, out;
    bool force = false, no_figures = false, quiet = false;
  };
  auto o = std::make_shared<Options>();
  app->add_option("--dem", o->dem,
                  "granmix shear run directory (with mixing profiles; a --modulation run is compared as a "
                  "local law)")
      ->required();
  app->add_option("--continuum", o->continuum,
                  "granmix mix run directory (the closure prediction); not with a modulated --dem run");
  app->add_option("--bagnold-continuum", o->bagnold, "granmix mix run with --bagnold, drawn beside it");
  app->add_option("--closure", o->closure,
                  "closure.json whose fitted Bagnold b is also compared (for a modulated --dem run: the law "
                  "under test, required)");
  app->add_option("--closure-law", o->closure_law,
                  "modulated run: which law of the closure file: " + closure::closure_law_choice_help());
  app->add_option("--out", o->out, "output directory")->required();
  app->add_flag("--force", o->force, "overwrite a finished comparison in --out");
  app->add_flag("--no-figures", o->no_figures, "skip figures and report");
  app->add_flag("--quiet", o->quiet, "no summary on stdout");
  return {
      app, [o] {
        // A modulated run is compared as a local law; so is any run that measured the local diffusion
        // (every run of this version, A = 0 included) when no --continuum run is given to compare with.
        const fs::path summary = fs::path(o->dem) / "summary.json";
        common::ShearSummary dem;
        if (fs::exists(summary)) dem = common::read_shear_summary(summary, /*require_results=*/false);
        const bool modulated = dem.modulation != 0.0;
        if (modulated && !o->continuum.empty())
          throw std::invalid_argument("--continuum: --dem '" + o->dem +
                                      "' is a modulated run, compared with the closure as a local law, not "
                                      "with a granmix mix run; drop --continuum");
        if (modulated || (o->continuum.empty() && dem.has_local_diffusion))
          return compare_local(o->dem, o->closure, o->closure_law, o->out, o->force, o->quiet);
        if (o->continuum.empty()) {
          compare::load_dem_mixing(o->dem);  // an unfinished --dem is reported as such first
          throw std::invalid_argument("--continuum is required (a granmix mix run): --dem '" + o->dem +
                                      "' has no local diffusion to compare as a local law");
        }
        if (!o->closure_law.empty())
          throw std::invalid_argument(
              "--closure-law: only for a local-law comparison (without --continuum; the mix run fixed its "
              "law)");
        return compare_runs(o->dem, o->continuum, o->bagnold, o->closure, o->out, o->force, !o->no_figures,
                            o->quiet);
      }};
}

Subcommand add_predict_command(CLI::App& parent) {
  auto* app = parent.add_subcommand(
      "predict", "Run DEM and the continuum model with a closure for one (I, C), and compare them");
  auto o = std::make_shared<PredictOptions>();
  add_predict_options(app, *o);
  app->add_option("--closure", o->closure, "closure.json (from granmix calibrate)")->required();
  app->add_option("--modulation", o->modulation,
                  "stress modulation A of a modulated DEM cell (granmix shear --modulation): the closure is "
                  "then tested as a local law D(I(y), C) (docs/heterogeneous-flow.md)")
      ->capture_default_str();
  app->add_option("--out", o->out, "output directory (dem/, continuum/, continuum-bagnold/, report)")
      ->required();
  return {app, [o] { return predict(*o, o->closure); }};
}

Subcommand add_demo_command(CLI::App& parent) {
  auto* app = parent.add_subcommand("demo",
                                    "The main job on built-in defaults: the shipped reference closure "
                                    "predicts red/blue mixing at I = 0.05, "
                                    "C = 2, checked against a direct 40x40 DEM run, and is tested as a local "
                                    "law in a modulated cell; writes report.html");
  auto o = std::make_shared<PredictOptions>();
  o->seed = 2;  // an independent DEM packing: the reference calibration used seed 1 at this (I, C)
  add_predict_options(app, *o);
  o->out = "results";
  app->add_option("--out", o->out, "output directory")->capture_default_str();
  app->add_option("--local-modulation", o->local_modulation,
                  "stress modulation A of the second, modulated panel (the closure as a local law; 0: none)")
      ->capture_default_str();
  app->add_option("--local-inertial-number", o->local_inertial_number, "mean I of the modulated panel")
      ->capture_default_str();
  app->add_option("--local-cohesion-number", o->local_cohesion_number, "C of the modulated panel")
      ->capture_default_str();
  app->add_flag(
      "--calibrate", o->calibrate,
      "first calibrate a small closure (20x20 grains, I = 0.05–0.5, C = 0, 2, 5, 5 strains) and use it");
  return {
      app, [o] {
        fs::path closure = reference_closure();
        const fs::path out(o->out);
        if (o->calibrate) {
          const fs::path sweep = out / "calibration";
          fmt::print("granmix demo: calibrating a small closure in {}\n", sweep.string());
          std::fflush(stdout);
          const int code =
              run_child(self_executable().string(),
                        {"calibrate", "--inertial-numbers", "0.05,0.1,0.2,0.5", "--cohesion-numbers", "0,2,5",
                         "--grains", "20x20", "--strain", "5", "--transient-strain", "2", "--jobs", "2",
                         "--quiet", "--out", sweep.string()},
                        out.string() + "-calibration.log");
          if (code != exit_success)
            throw std::runtime_error("demo: the calibration sweep failed; see " + out.string() +
                                     "-calibration.log");
          closure = sweep / "closure.json";
        }
        if (!fs::exists(closure))
          throw std::runtime_error("demo: reference closure " + closure.string() + " not found");
        if (o->local_modulation != 0.0 && python_package_dir().empty()) {
          fmt::print(stderr,
                     "granmix demo: the modulated panel is skipped: it needs the granmix Python package, "
                     "which is not built (ninja -C build granmix_python)\n");
        } else if (o->local_modulation != 0.0) {
          // Panel 2 first, so that panel 1's report can show it: the same cell and strains, modulated.
          PredictOptions local = *o;
          local.inertial_number = o->local_inertial_number;
          local.cohesion_number = o->local_cohesion_number;
          local.modulation = o->local_modulation;
          local.out = (out / "local").string();
          fmt::print(
              "granmix demo: modulated panel, mean I = {} C = {} A = {}, closure {} as a local law, DEM {} "
              "grains, {} strains\n",
              local.inertial_number, local.cohesion_number, local.modulation, closure.string(), o->grains,
              o->strain);
          std::fflush(stdout);
          predict(local, closure);
          o->local_report = out / "local";
        }
        fmt::print("granmix demo: I = {} C = {}, closure {}, DEM {} grains, {} strains\n", o->inertial_number,
                   o->cohesion_number, closure.string(), o->grains, o->strain);
        std::fflush(stdout);
        const int code = predict(*o, closure);
        if (fs::exists(out / "report.html"))
          fmt::print("granmix demo: report at {}\n", fs::absolute(out / "report.html").string());
        return code;
      }};
}

}  // namespace granmix::apps
