// granmix calibrate: the command line over the library's calibration sweep (closure/sweep.hpp): parses
// the flags (and a TOML sweep file), spreads the cases over MPI ranks under mpirun, runs them with
// closure::run_sweep_cases, fits with closure::fit_sweep, prints the fit and draws the paper's Figures
// 2–4 into DIR/figures/ (docs/calibration.md).
#include <fmt/core.h>
#include <mpi.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string_view>

#include "apps/child_process.hpp"
#include "apps/commands.hpp"
#include "closure/calibration.hpp"
#include "closure/closure_file.hpp"
#include "closure/paper_law.hpp"
#include "closure/sweep.hpp"
#include "common/mpi_launch.hpp"
#include "common/output_dir.hpp"

namespace granmix::apps {

namespace fs = std::filesystem;

namespace {

struct CalibrateOptions {
  closure::SweepSpec sweep;
  int jobs = 1;
  std::string out, sweep_file, fit_only, shear_executable, cell_size_law_file;
  int bootstrap = closure::CalibrationOptions{}.bootstrap_resamples;
  std::uint64_t bootstrap_seed = closure::CalibrationOptions{}.bootstrap_seed;
  bool no_figures = false, quiet = false;
};

fs::path plot_script_path() {
  if (const char* env = std::getenv("GRANMIX_PLOT_SCRIPT")) return env;
  return shipped_file("plot_calibration.py", GRANMIX_SOURCE_PLOT_SCRIPT);
}

void make_figures(const fs::path& dir, bool quiet) {
  const fs::path script = plot_script_path();
  const std::string later = fmt::format("PYTHONPATH={} {} {} {}", python_package_dir().string(),
                                        figure_python, script.string(), dir.string());
  if (!figure_python_available()) {
    fmt::print(stderr,
               "calibrate: figures skipped: {} with matplotlib and h5py not found (Debian: apt install "
               "python3-matplotlib python3-h5py); make them later with: {}\n",
               figure_python, later);
    return;
  }
  if (!fs::exists(script)) {
    fmt::print(stderr, "calibrate: figures skipped: plot script {} not found (set GRANMIX_PLOT_SCRIPT)\n",
               script.string());
    return;
  }
  if (python_package_dir().empty()) {
    fmt::print(
        stderr,
        "calibrate: figures skipped: the granmix Python package is not built (GRANMIX_BUILD_PYTHON)\n");
    return;
  }
  const fs::path log = dir / "figures.log";
  if (const int code = run_python_script(script, {dir.string()}, log); code != 0)
    fmt::print(stderr, "calibrate: figure script failed (exit {}): {}; see {}\n", code, last_line_of(log),
               log.string());
  else if (!quiet)
    fmt::print(
        "calibrate: figures in {}/figures/ (figure2_diffusivity.png, figure3_fluctuations.png, "
        "figure4_green_kubo.png)\n",
        dir.string());
}

std::string with_error(double value, double error) {
  return fmt::format("{:.4g} ± {:.2g}", value, error);
}
std::string interval(const closure::Interval& i, int resamples) {
  return resamples > 0 ? fmt::format("[{:.4g}, {:.4g}]", i.low, i.high) : "";
}

// The fit (closure::fit_sweep writes DIR/closure.json) and its printout; exit 1 when cases are missing.
int fit_and_report(const std::vector<closure::SweepCase>& cases, const CalibrateOptions& o,
                   const fs::path& dir, const std::optional<closure::CellSizeLaw>& cell_size_law) {
  closure::CalibrationOptions options;
  options.bootstrap_resamples = o.bootstrap;
  options.bootstrap_seed = o.bootstrap_seed;
  const auto measurements = closure::read_sweep_measurements(cases, o.sweep);
  for (std::size_t k = 0; k < measurements.missing.size(); ++k)
    fmt::print(stderr, "calibrate: case {} missing from the fit: {}\n", measurements.missing[k],
               measurements.missing_reasons[k]);
  const auto fit = closure::fit_sweep(measurements, dir, options, cell_size_law);
  const auto& cal = fit.calibration;
  const int n = cal.bootstrap.resamples;
  fmt::print("calibrate: fitted {} of {} cases ({}; I in [{}, {}], C in [{}, {}])\n", cal.cases.size(),
             cases.size(), cal.cell.describe(), cal.range.inertial_min, cal.range.inertial_max,
             cal.range.cohesion_min, cal.range.cohesion_max);
  if (!fit.missing.empty()) {
    std::string names;
    for (const auto& m : fit.missing) names += (names.empty() ? "" : ", ") + m;
    fmt::print("  missing: {}\n", names);
  }
  const auto& b = cal.bootstrap;
  fmt::print(
      "  fixed exponents (a = 0.5, b = 0.75), paper eq 8; ± standard error, [bootstrap {:g}% interval]\n",
      100 * cal.options.confidence);
  fmt::print("    alpha0 = {}  {}   alpha1 = {}  {}\n",
             with_error(cal.alpha.intercept, cal.alpha.intercept_err), interval(b.alpha0, n),
             with_error(cal.alpha.slope, cal.alpha.slope_err), interval(b.alpha1, n));
  fmt::print("    beta0  = {}  {}   beta1  = {}  {}\n",
             with_error(cal.beta.intercept, cal.beta.intercept_err), interval(b.beta0, n),
             with_error(cal.beta.slope, cal.beta.slope_err), interval(b.beta1, n));
  fmt::print("  free exponents (common to all C): a = {}  {}   b = {}  {}\n",
             with_error(cal.delta_v_shared.exponent, cal.delta_v_shared.exponent_err),
             interval(b.delta_v_exponent, n),
             with_error(cal.psi_shared.exponent, cal.psi_shared.exponent_err), interval(b.psi_exponent, n));
  fmt::print("  Bagnold D = b d² γ̇: b = {} (reduced χ² = {:.3g}: how far a constant is from the data)\n",
             with_error(cal.bagnold.value, cal.bagnold.value_err), cal.bagnold.quality.reduced_chi_square());
  fmt::print("  paper: alpha0 {}, alpha1 {}, beta0 {}, beta1 {}, exponents {} and {}\n",
             closure::paper::alpha0, closure::paper::alpha1, closure::paper::beta0, closure::paper::beta1,
             closure::paper::delta_v_exponent, closure::paper::psi_exponent);
  {
    std::string laws;
    for (const auto& entry : closure::diffusivity_law_names)
      laws += fmt::format("{}{} {:.3g}", laws.empty() ? "" : ", ", entry.name,
                          cal.law_selection.quality(entry.kind).reduced_chi_square());
    fmt::print("  D_einstein against each law, chi2/dof: {} -> default law (--closure-law best): {}\n", laws,
               closure::to_string(cal.law_selection.preferred));
  }
  if (cal.cell_size_law)
    fmt::print("  carries the cell-size law from {}: {}\n", o.cell_size_law_file,
               cal.cell_size_law->describe());
  fmt::print("  closure written to {}\n", (dir / "closure.json").string());
  std::fflush(stdout);
  if (!o.no_figures) make_figures(dir, o.quiet);
  return fit.missing.empty() ? exit_success : exit_failure;
}

// ---- options ------------------------------------------------------------------------------------

// Flag of each sweep-file key: a flag given on the command line wins over the file.
bool flag_given(const CLI::App& app, std::string_view key) {
  std::string flag = "--" + std::string(key);
  std::replace(flag.begin(), flag.end(), '_', '-');
  return app.count(flag) > 0;
}

void validate(const CalibrateOptions& o) {
  o.sweep.validate();
  if (o.jobs < 1)
    throw std::invalid_argument(fmt::format("--jobs = {} is invalid; valid range: >= 1", o.jobs));
  if (o.bootstrap < 0)
    throw std::invalid_argument(fmt::format("--bootstrap = {} is invalid; valid range: >= 0", o.bootstrap));
}

struct MpiSession {
  int rank = 0, size = 1;
  bool active = false;
  MpiSession() {
    if (!common::launched_under_mpi()) return;  // MPI only when launched by mpirun
    MPI_Init(nullptr, nullptr);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    active = true;
  }
  ~MpiSession() {
    if (active) MPI_Finalize();
  }
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
};

int run_calibrate(CLI::App& app, CalibrateOptions o) {
  std::optional<closure::CellSizeLaw> cell_size_law;
  if (!o.cell_size_law_file.empty()) {
    try {
      cell_size_law = closure::load_cell_size_law(o.cell_size_law_file);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("--cell-size-law: ") + e.what());
    }
  }
  const bool fit_only = !o.fit_only.empty();
  if (fit_only && !o.out.empty()) throw std::invalid_argument("--fit-only DIR and --out DIR are exclusive");
  const fs::path dir = fit_only ? fs::path(o.fit_only) : fs::path(o.out);
  if (dir.empty()) throw std::invalid_argument("--out DIR is required (or --fit-only DIR)");
  if (fit_only) {
    const int threads = o.sweep.threads_per_case;
    o.sweep = closure::read_sweep_json(dir);
    o.sweep.threads_per_case = threads;
  } else if (!o.sweep_file.empty()) {
    closure::apply_sweep_file(o.sweep_file, o.sweep, o.jobs,
                              [&app](std::string_view key) { return flag_given(app, key); });
  }
  validate(o);
  const auto cases = closure::sweep_cases(o.sweep, dir);
  if (fit_only) return fit_and_report(cases, o, dir, cell_size_law);

  closure::check_same_sweep(dir, o.sweep);
  const std::string exe = o.shear_executable.empty() ? self_executable().string() : o.shear_executable;
  if (!o.shear_executable.empty() && (!fs::is_regular_file(exe) || ::access(exe.c_str(), X_OK) != 0))
    throw std::invalid_argument("--shear-executable: '" + exe + "' is not an executable file");

  MpiSession mpi;
  if (mpi.rank == 0) {
    fs::create_directories(dir / "cases");
    // Union of I and C lists over reruns is not kept: sweep.json is the latest request.
    common::write_text_atomically(dir / "sweep.json", closure::sweep_json_text(o.sweep));
    if (!o.quiet)
      fmt::print("calibrate: {} cases ({} I x {} C), {} grains, {} at a time{} into {}\n", cases.size(),
                 o.sweep.inertial_numbers.size(), o.sweep.cohesion_numbers.size(), o.sweep.grains, o.jobs,
                 mpi.active ? fmt::format(" on each of {} MPI ranks", mpi.size) : "", dir.string());
    std::fflush(stdout);
  }
  if (mpi.active) MPI_Barrier(MPI_COMM_WORLD);
  // Round-robin over the ranks; each rank runs its share `jobs` at a time.
  std::vector<std::size_t> mine;
  for (std::size_t i = 0; i < cases.size(); ++i)
    if (static_cast<int>(i % static_cast<std::size_t>(mpi.size)) == mpi.rank) mine.push_back(i);
  closure::SweepRunOptions run;
  run.jobs = o.jobs;
  run.shear_executable = exe;
  run.label = mpi.active ? fmt::format("rank {} ", mpi.rank) : "";
  run.quiet = o.quiet;
  const auto outcomes = closure::run_sweep_cases(cases, mine, o.sweep, run);

  // Rank 0 learns every case's exit code, then fits; the others return its result.
  std::vector<int> codes(cases.size(), 0), all(cases.size(), 0);
  for (const auto& [index, outcome] : outcomes) codes[index] = outcome.exit_code;
  if (mpi.active)
    MPI_Allreduce(codes.data(), all.data(), static_cast<int>(codes.size()), MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  else
    all = codes;
  int result = exit_success;
  if (mpi.rank == 0) {
    int failed = 0;
    for (int code : all) failed += code != 0;
    if (failed)
      fmt::print(stderr, "calibrate: {} of {} cases failed; fitting the others\n", failed, cases.size());
    try {
      result = fit_and_report(cases, o, dir, cell_size_law);
    } catch (const std::invalid_argument& e) {
      fmt::print(stderr, "calibrate: fit not possible: {}\n", e.what());
      result = exit_failure;
    }
    if (failed && result == exit_success) result = exit_failure;
  }
  if (mpi.active) MPI_Bcast(&result, 1, MPI_INT, 0, MPI_COMM_WORLD);
  return result;
}

}  // namespace

Subcommand add_calibrate_command(CLI::App& parent) {
  auto* app = parent.add_subcommand(
      "calibrate",
      "Run a DEM sweep over (I, C) and fit the diffusivity closure (paper eqs 8–10, Figures 2–4)");
  auto o = std::make_shared<CalibrateOptions>();
  app->add_option("--inertial-numbers", o->sweep.inertial_numbers, "inertial numbers I, comma-separated")
      ->delimiter(',');
  app->add_option("--cohesion-numbers", o->sweep.cohesion_numbers, "cohesion numbers C, comma-separated")
      ->delimiter(',');
  app->add_option("--grains", o->sweep.grains, "grains per case, NXxNY")->default_str("40x40");
  app->add_option("--strain", o->sweep.strain, "measured strain per case (default: granmix shear's)");
  app->add_option("--transient-strain", o->sweep.transient_strain,
                  "discarded strain per case (default: granmix shear's)");
  app->add_option("--preparation-time", o->sweep.preparation_time,
                  "compression time per case [t_i] (default: granmix shear's)");
  app->add_option("--seed", o->sweep.seed, "packing seed of every case (default: granmix shear's)")
      ->check(CLI::NonNegativeNumber);  // a negative seed would wrap around in the unsigned seed
  app->add_option("--jobs", o->jobs, "cases run at once (per MPI rank under mpirun)")->default_val(1);
  app->add_option("--threads-per-case", o->sweep.threads_per_case, "OpenMP threads of each case")
      ->default_val(1);
  app->add_option("--out", o->out, "sweep directory: DIR/cases/I<I>_C<C>/, DIR/closure.json, DIR/figures/");
  app->add_option("--sweep", o->sweep_file,
                  "TOML sweep file (keys as the flags, e.g. inertial_numbers = [0.02, 0.05])");
  app->add_option("--fit-only", o->fit_only, "refit the finished cases of an existing sweep DIR (no DEM)");
  app->add_option(
      "--cell-size-law", o->cell_size_law_file,
      "JSON file with a cell_size_law block (data/cell_size_law.json, validation/finite_size.py): "
      "the closure carries it, so D can be used at another cell size");
  app->add_option("--bootstrap", o->bootstrap, "bootstrap resamples over cases (0: none)")
      ->default_val(o->bootstrap);
  app->add_option("--bootstrap-seed", o->bootstrap_seed, "bootstrap random seed")
      ->default_val(o->bootstrap_seed);
  app->add_option(
      "--shear-executable", o->shear_executable,
      "program run as `PROGRAM shear ...` for each case (default: this granmix; e.g. a site wrapper)");
  app->add_flag("--no-figures", o->no_figures, "do not draw Figures 2–4");
  app->add_flag("--quiet", o->quiet, "only failures and the fit summary");
  return {app, [app, o] { return run_calibrate(*app, *o); }};
}

}  // namespace granmix::apps
