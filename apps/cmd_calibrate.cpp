// granmix calibrate: a sweep of `granmix shear` cases over (I, C), run as child processes (--jobs at a
// time, spread over MPI ranks under mpirun), resumable, then the closure fits (closure/calibration.hpp)
// into DIR/closure.json and the paper's Figures 2–4 into DIR/figures/ (docs/calibration.md).
#include <fcntl.h>
#include <fmt/core.h>
#include <mpi.h>
#include <sys/wait.h>
#include <toml++/toml.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>

#include "apps/child_process.hpp"
#include "apps/commands.hpp"
#include "apps/grains_option.hpp"
#include "closure/calibration.hpp"
#include "closure/closure_file.hpp"
#include "closure/paper_law.hpp"
#include "common/mpi_launch.hpp"
#include "common/output_dir.hpp"
#include "common/version.hpp"

namespace granmix::apps {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Inputs of a finished case must equal the requested ones to this relative precision (they are
// written with 17 significant digits, so any real difference is far larger).
constexpr double input_match_tolerance = 1e-12;

struct SweepOptions {
  std::vector<double> inertial_numbers, cohesion_numbers;
  std::string grains = "40x40";
  std::optional<double> strain, transient_strain, preparation_time;
  std::optional<std::uint64_t> seed;
  int jobs = 1;
  int threads_per_case = 1;
  std::string out, sweep_file, fit_only, shear_executable, cell_size_law_file;
  std::optional<closure::CellSizeLaw> cell_size_law;  // read from cell_size_law_file before anything runs
  int bootstrap = closure::CalibrationOptions{}.bootstrap_resamples;
  std::uint64_t bootstrap_seed = closure::CalibrationOptions{}.bootstrap_seed;
  bool no_figures = false, quiet = false;
};

struct CaseSpec {
  std::string name;
  double inertial_number = 0, cohesion_number = 0;
  fs::path dir;
};

// The sweep as run: enough to reproduce it and to check a finished case against it.
json sweep_json(const SweepOptions& o) {
  json j = {{"inertial_numbers", o.inertial_numbers},
            {"cohesion_numbers", o.cohesion_numbers},
            {"grains", o.grains},
            {"threads_per_case", o.threads_per_case},
            {"version", granmix::version_string}};
  j["strain"] = o.strain ? json(*o.strain) : json(nullptr);
  j["transient_strain"] = o.transient_strain ? json(*o.transient_strain) : json(nullptr);
  j["preparation_time"] = o.preparation_time ? json(*o.preparation_time) : json(nullptr);
  j["seed"] = o.seed ? json(*o.seed) : json(nullptr);
  return j;
}

std::string case_name(double inertial, double cohesion) {
  return fmt::format("I{:g}_C{:g}", inertial, cohesion);
}

std::vector<CaseSpec> case_list(const SweepOptions& o, const fs::path& dir) {
  std::vector<CaseSpec> cases;
  for (double c : o.cohesion_numbers)
    for (double i : o.inertial_numbers) {
      const auto name = case_name(i, c);
      cases.push_back({name, i, c, dir / "cases" / name});
    }
  return cases;
}

bool close(double a, double b) {
  return std::abs(a - b) <= input_match_tolerance * std::max(std::abs(a), std::abs(b));
}

// A case is complete and valid when its summary.json parses, has the diffusion block, and was run with
// the requested inputs. Returns why not, or nothing.
std::optional<std::string> case_problem(const CaseSpec& c, const SweepOptions& o,
                                        closure::CaseMeasurement* out) {
  const fs::path summary = c.dir / "summary.json";
  if (!fs::exists(summary)) return "no summary.json";
  closure::CaseMeasurement m;
  try {
    m = closure::read_case_summary(summary, c.name);
  } catch (const std::exception& e) {
    return std::string(e.what());
  }
  const auto [gx, gy] = parse_grains(o.grains);
  if (!close(m.inertial_number, c.inertial_number) || !close(m.cohesion_number, c.cohesion_number))
    return fmt::format("summary.json is for I = {}, C = {}", m.inertial_number, m.cohesion_number);
  if (m.grains_x != gx || m.grains_y != gy)
    return fmt::format("summary.json has {}x{} grains", m.grains_x, m.grains_y);
  if (o.strain && !close(m.measure_strain, *o.strain))
    return fmt::format("summary.json has strain {}", m.measure_strain);
  if (o.transient_strain && !close(m.transient_strain, *o.transient_strain))
    return fmt::format("summary.json has transient strain {}", m.transient_strain);
  if (o.seed && m.seed != *o.seed) return fmt::format("summary.json has seed {}", m.seed);
  if (out) *out = m;
  return std::nullopt;
}

// ---- child processes ----------------------------------------------------------------------------

enum class Attempt { fresh, resume };

std::vector<std::string> shear_arguments(const CaseSpec& c, const SweepOptions& o, Attempt attempt) {
  std::vector<std::string> args{"shear"};
  if (attempt == Attempt::resume) {
    args.insert(args.end(), {"--resume", c.dir.string()});
  } else {
    args.insert(args.end(),
                {"-I", fmt::format("{}", c.inertial_number), "-C", fmt::format("{}", c.cohesion_number),
                 "--grains", o.grains, "--out", c.dir.string(), "--force"});
    if (o.strain) args.insert(args.end(), {"--strain", fmt::format("{}", *o.strain)});
    if (o.transient_strain)
      args.insert(args.end(), {"--transient-strain", fmt::format("{}", *o.transient_strain)});
    if (o.preparation_time)
      args.insert(args.end(), {"--preparation-time", fmt::format("{}", *o.preparation_time)});
    if (o.seed) args.insert(args.end(), {"--seed", std::to_string(*o.seed)});
  }
  args.insert(args.end(), {"--threads", std::to_string(o.threads_per_case), "--quiet"});
  return args;
}

struct CaseOutcome {
  int exit_code = 0;  // 0 when complete (run now or before)
  bool skipped = false;
};

// Runs the given cases (indices into `cases`), at most `jobs` at once; prints a line per case.
std::map<std::size_t, CaseOutcome> run_cases(const std::vector<CaseSpec>& cases,
                                             const std::vector<std::size_t>& mine, const SweepOptions& o,
                                             const std::string& exe, int rank) {
  std::map<std::size_t, CaseOutcome> outcomes;
  const std::string who = rank >= 0 ? fmt::format("rank {} ", rank) : "";
  struct Running {
    std::size_t index;
    Attempt attempt;
    std::chrono::steady_clock::time_point start;
  };
  std::map<pid_t, Running> running;
  std::deque<std::pair<std::size_t, Attempt>> queue;
  int finished = 0;
  const int total = static_cast<int>(mine.size());
  for (std::size_t index : mine) {
    const auto& c = cases[index];
    const auto problem = case_problem(c, o, nullptr);
    if (!problem) {
      outcomes[index] = {0, true};
      ++finished;
      if (!o.quiet)
        fmt::print("calibrate: {}[{}/{}] {} already complete, skipped\n", who, finished, total, c.name);
      continue;
    }
    // An interrupted run (inputs.json + checkpoint.h5, no summary) resumes; anything else starts afresh.
    const bool resumable = !fs::exists(c.dir / "summary.json") && fs::exists(c.dir / "checkpoint.h5") &&
                           fs::exists(c.dir / "inputs.json");
    if (fs::exists(c.dir / "summary.json") && !o.quiet)
      fmt::print("calibrate: {}{} is broken or stale ({}); rerunning\n", who, c.name, *problem);
    queue.emplace_back(index, resumable ? Attempt::resume : Attempt::fresh);
  }
  std::fflush(stdout);
  auto launch = [&](std::size_t index, Attempt attempt) {
    const auto& c = cases[index];
    fs::create_directories(c.dir);
    const pid_t pid = spawn(exe, shear_arguments(c, o, attempt), c.dir / "shear.log");
    running[pid] = {index, attempt, std::chrono::steady_clock::now()};
    if (!o.quiet)
      fmt::print("calibrate: {}{} started ({}{})\n", who, c.name,
                 attempt == Attempt::resume ? "resuming from checkpoint" : "fresh", "");
    std::fflush(stdout);
  };
  while (!queue.empty() || !running.empty()) {
    while (!queue.empty() && static_cast<int>(running.size()) < o.jobs) {
      const auto [index, attempt] = queue.front();
      queue.pop_front();
      launch(index, attempt);
    }
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error("waitpid failed while running calibration cases");
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const Running job = it->second;
    running.erase(it);
    const auto& c = cases[job.index];
    const int code =
        WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - job.start).count();
    if (code != exit_success && job.attempt == Attempt::resume) {
      // A checkpoint that cannot be resumed (corrupt, or from another version) is not worth keeping.
      if (!o.quiet)
        fmt::print("calibrate: {}{} could not resume (exit {}); starting it afresh\n", who, c.name, code);
      queue.emplace_front(job.index, Attempt::fresh);
      continue;
    }
    std::optional<std::string> problem;
    if (code == exit_success) problem = case_problem(c, o, nullptr);
    ++finished;
    if (code == exit_success && !problem) {
      outcomes[job.index] = {0, false};
      if (!o.quiet)
        fmt::print("calibrate: {}[{}/{}] {} done in {:.1f} s\n", who, finished, total, c.name, seconds);
    } else {
      const int reported = code == exit_success ? exit_failure : code;
      outcomes[job.index] = {reported, false};
      const std::string why = problem ? "finished but " + *problem : exit_meaning(code);
      fmt::print(stderr,
                 "calibrate: {}[{}/{}] {} FAILED (exit {}: {}) after {:.1f} s; last log line: {} (log: {})\n",
                 who, finished, total, c.name, reported, why, seconds, last_line_of(c.dir / "shear.log"),
                 (c.dir / "shear.log").string());
    }
    std::fflush(stdout);
  }
  return outcomes;
}

// ---- fit + figures --------------------------------------------------------------------------------

fs::path plot_script_path() {
  if (const char* env = std::getenv("GRANMIX_PLOT_SCRIPT")) return env;
  return shipped_file("plot_calibration.py", GRANMIX_SOURCE_PLOT_SCRIPT);
}

void make_figures(const fs::path& dir, bool quiet) {
  const fs::path script = plot_script_path();
  if (!figure_python_available()) {
    fmt::print(
        stderr,
        "calibrate: figures skipped: {} with matplotlib not found (Debian: apt install python3-matplotlib); "
        "make them later with: {} {} {}\n",
        figure_python, figure_python, script.string(), dir.string());
    return;
  }
  if (!fs::exists(script)) {
    fmt::print(stderr, "calibrate: figures skipped: plot script {} not found (set GRANMIX_PLOT_SCRIPT)\n",
               script.string());
    return;
  }
  const std::string command = fmt::format("'{}' '{}' '{}'", figure_python, script.string(), dir.string());
  if (std::system(command.c_str()) != 0)
    fmt::print(stderr, "calibrate: figure script failed: {}\n", command);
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

int fit_and_report(const std::vector<CaseSpec>& cases, const SweepOptions& o, const fs::path& dir) {
  std::vector<closure::CaseMeasurement> finished;
  std::vector<std::string> missing;
  for (const auto& c : cases) {
    closure::CaseMeasurement m;
    if (const auto problem = case_problem(c, o, &m)) {
      missing.push_back(c.name);
      fmt::print(stderr, "calibrate: case {} missing from the fit: {}\n", c.name, *problem);
    } else {
      finished.push_back(m);
    }
  }
  closure::CalibrationOptions options;
  options.bootstrap_resamples = o.bootstrap;
  options.bootstrap_seed = o.bootstrap_seed;
  auto cal = closure::calibrate(finished, options);
  cal.cell_size_law = o.cell_size_law;
  common::write_text_atomically(dir / "closure.json", closure::closure_json_text(cal, missing));
  const int n = cal.bootstrap.resamples;
  fmt::print("calibrate: fitted {} of {} cases ({}; I in [{}, {}], C in [{}, {}])\n", finished.size(),
             cases.size(), cal.cell.describe(), cal.range.inertial_min, cal.range.inertial_max,
             cal.range.cohesion_min, cal.range.cohesion_max);
  if (!missing.empty()) {
    std::string names;
    for (const auto& m : missing) names += (names.empty() ? "" : ", ") + m;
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
  if (cal.cell_size_law) {
    std::string levels;
    for (const auto& e : cal.cell_size_law->exponents)
      levels += fmt::format("{}C = {:g}: p = {:.3g} ± {:.2g}", levels.empty() ? "" : ", ", e.cohesion_number,
                            e.exponent, e.exponent_err);
    fmt::print("  carries the cell-size law D ∝ N^p(C) from {} ({})\n", o.cell_size_law_file, levels);
  }
  fmt::print("  closure written to {}\n", (dir / "closure.json").string());
  std::fflush(stdout);
  if (!o.no_figures) make_figures(dir, o.quiet);
  return missing.empty() ? exit_success : exit_failure;
}

// ---- options ------------------------------------------------------------------------------------

// A sweep file is a TOML table with the keys of the flags (inertial_numbers = [..], cohesion_numbers,
// grains, strain, transient_strain, preparation_time, seed, jobs, threads_per_case). Flags override it.
void apply_sweep_file(const std::string& path, SweepOptions& o, const CLI::App& app) {
  if (!fs::is_regular_file(path)) throw std::invalid_argument("--sweep: file '" + path + "' does not exist");
  toml::table table;
  try {
    table = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw std::invalid_argument(
        fmt::format("--sweep: {} line {}: {}", path, e.source().begin.line, std::string(e.description())));
  }
  auto number = [&](const std::string& key) -> double {
    const auto node = table[key];
    if (auto v = node.value<double>()) return *v;
    throw std::invalid_argument("--sweep: " + path + ": key '" + key + "' must be a number");
  };
  auto list = [&](const std::string& key) {
    std::vector<double> values;
    const auto* array = table[key].as_array();
    if (!array)
      throw std::invalid_argument("--sweep: " + path + ": key '" + key + "' must be an array of numbers");
    for (const auto& element : *array) {
      const auto v = element.value<double>();
      if (!v)
        throw std::invalid_argument("--sweep: " + path + ": key '" + key + "' must be an array of numbers");
      values.push_back(*v);
    }
    return values;
  };
  static const std::vector<std::string> known{"inertial_numbers", "cohesion_numbers", "grains", "strain",
                                              "transient_strain", "preparation_time", "seed",   "jobs",
                                              "threads_per_case"};
  for (const auto& [key, node] : table) {
    (void)node;
    if (std::find(known.begin(), known.end(), std::string(key.str())) == known.end())
      throw std::invalid_argument("--sweep: " + path + ": unknown key '" + std::string(key.str()) + "'");
  }
  if (table.contains("inertial_numbers") && !app.count("--inertial-numbers"))
    o.inertial_numbers = list("inertial_numbers");
  if (table.contains("cohesion_numbers") && !app.count("--cohesion-numbers"))
    o.cohesion_numbers = list("cohesion_numbers");
  if (table.contains("grains") && !app.count("--grains")) {
    const auto g = table["grains"].value<std::string>();
    if (!g)
      throw std::invalid_argument("--sweep: " + path + ": key 'grains' must be a string like \"40x40\"");
    o.grains = *g;
  }
  if (table.contains("strain") && !app.count("--strain")) o.strain = number("strain");
  if (table.contains("transient_strain") && !app.count("--transient-strain"))
    o.transient_strain = number("transient_strain");
  if (table.contains("preparation_time") && !app.count("--preparation-time"))
    o.preparation_time = number("preparation_time");
  if (table.contains("seed") && !app.count("--seed")) o.seed = static_cast<std::uint64_t>(number("seed"));
  if (table.contains("jobs") && !app.count("--jobs")) o.jobs = static_cast<int>(number("jobs"));
  if (table.contains("threads_per_case") && !app.count("--threads-per-case"))
    o.threads_per_case = static_cast<int>(number("threads_per_case"));
}

void validate(const SweepOptions& o) {
  auto check_list = [](const char* flag, const std::vector<double>& values, bool allow_zero) {
    if (values.empty())
      throw std::invalid_argument(std::string(flag) + " is required (a comma-separated list)");
    for (double v : values)
      if (!std::isfinite(v) || (allow_zero ? v < 0 : v <= 0))
        throw std::invalid_argument(
            fmt::format("{} value {} is invalid; valid range: {}", flag, v, allow_zero ? ">= 0" : "> 0"));
    for (std::size_t i = 0; i < values.size(); ++i)
      for (std::size_t j = i + 1; j < values.size(); ++j)
        if (case_name(values[i], 0) == case_name(values[j], 0))
          throw std::invalid_argument(
              fmt::format("{} lists {} twice (to 6 significant digits)", flag, values[i]));
  };
  check_list("--inertial-numbers", o.inertial_numbers, false);
  check_list("--cohesion-numbers", o.cohesion_numbers, true);
  parse_grains(o.grains);
  if (o.jobs < 1)
    throw std::invalid_argument(fmt::format("--jobs = {} is invalid; valid range: >= 1", o.jobs));
  if (o.threads_per_case < 1)
    throw std::invalid_argument(
        fmt::format("--threads-per-case = {} is invalid; valid range: >= 1", o.threads_per_case));
  if (o.bootstrap < 0)
    throw std::invalid_argument(fmt::format("--bootstrap = {} is invalid; valid range: >= 0", o.bootstrap));
  if (o.strain && !(*o.strain > 0))
    throw std::invalid_argument(fmt::format("--strain = {} is invalid; valid range: > 0", *o.strain));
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

int run_calibrate(CLI::App& app, SweepOptions o) {
  if (!o.cell_size_law_file.empty()) {
    try {
      o.cell_size_law = closure::load_cell_size_law(o.cell_size_law_file);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("--cell-size-law: ") + e.what());
    }
  }
  const bool fit_only = !o.fit_only.empty();
  if (fit_only && !o.out.empty()) throw std::invalid_argument("--fit-only DIR and --out DIR are exclusive");
  const fs::path dir = fit_only ? fs::path(o.fit_only) : fs::path(o.out);
  if (dir.empty()) throw std::invalid_argument("--out DIR is required (or --fit-only DIR)");
  if (fit_only) {
    if (!fs::exists(dir / "sweep.json"))
      throw std::invalid_argument("--fit-only: '" + dir.string() +
                                  "' has no sweep.json (not a calibration directory)");
    json recorded;
    try {
      recorded = json::parse(common::read_text_file(dir / "sweep.json"));
      o.inertial_numbers = recorded.at("inertial_numbers").get<std::vector<double>>();
      o.cohesion_numbers = recorded.at("cohesion_numbers").get<std::vector<double>>();
      o.grains = recorded.at("grains").get<std::string>();
      if (!recorded.at("strain").is_null()) o.strain = recorded.at("strain").get<double>();
      if (!recorded.at("transient_strain").is_null())
        o.transient_strain = recorded.at("transient_strain").get<double>();
      if (!recorded.at("seed").is_null()) o.seed = recorded.at("seed").get<std::uint64_t>();
    } catch (const json::exception& e) {
      throw std::invalid_argument("--fit-only: " + (dir / "sweep.json").string() +
                                  " is unreadable: " + e.what());
    }
  } else if (!o.sweep_file.empty()) {
    apply_sweep_file(o.sweep_file, o, app);
  }
  validate(o);
  const auto cases = case_list(o, dir);
  if (fit_only) return fit_and_report(cases, o, dir);

  if (fs::exists(dir) && !fs::is_directory(dir))
    throw std::invalid_argument("--out: '" + dir.string() + "' is not a directory");
  if (fs::exists(dir / "sweep.json")) {
    json recorded = json::parse(common::read_text_file(dir / "sweep.json"), nullptr, false);
    const json now = sweep_json(o);
    for (const char* key : {"grains", "strain", "transient_strain", "seed", "preparation_time"})
      if (!recorded.is_object() || recorded.value(key, json()) != now[key])
        throw std::invalid_argument(fmt::format(
            "--out: '{}' holds a sweep with {} = {}, this one has {}; use another --out", dir.string(), key,
            recorded.is_object() ? recorded.value(key, json()).dump() : "?", now[key].dump()));
  }
  const std::string exe = o.shear_executable.empty() ? std::string("/proc/self/exe") : o.shear_executable;
  if (!o.shear_executable.empty() && (!fs::is_regular_file(exe) || ::access(exe.c_str(), X_OK) != 0))
    throw std::invalid_argument("--shear-executable: '" + exe + "' is not an executable file");

  MpiSession mpi;
  if (mpi.rank == 0) {
    fs::create_directories(dir / "cases");
    // Union of I and C lists over reruns is not kept: sweep.json is the latest request.
    common::write_text_atomically(dir / "sweep.json", sweep_json(o).dump(2) + "\n");
    if (!o.quiet)
      fmt::print("calibrate: {} cases ({} I x {} C), {} grains, {} at a time{} into {}\n", cases.size(),
                 o.inertial_numbers.size(), o.cohesion_numbers.size(), o.grains, o.jobs,
                 mpi.active ? fmt::format(" on each of {} MPI ranks", mpi.size) : "", dir.string());
  }
  if (mpi.active) MPI_Barrier(MPI_COMM_WORLD);
  std::vector<std::size_t> mine;
  for (std::size_t i = 0; i < cases.size(); ++i)
    if (static_cast<int>(i % static_cast<std::size_t>(mpi.size)) == mpi.rank) mine.push_back(i);
  const auto outcomes = run_cases(cases, mine, o, exe, mpi.active ? mpi.rank : -1);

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
      result = fit_and_report(cases, o, dir);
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
  auto o = std::make_shared<SweepOptions>();
  app->add_option("--inertial-numbers", o->inertial_numbers, "inertial numbers I, comma-separated")
      ->delimiter(',');
  app->add_option("--cohesion-numbers", o->cohesion_numbers, "cohesion numbers C, comma-separated")
      ->delimiter(',');
  app->add_option("--grains", o->grains, "grains per case, NXxNY")->default_str("40x40");
  app->add_option("--strain", o->strain, "measured strain per case (default: granmix shear's)");
  app->add_option("--transient-strain", o->transient_strain,
                  "discarded strain per case (default: granmix shear's)");
  app->add_option("--preparation-time", o->preparation_time,
                  "compression time per case [t_i] (default: granmix shear's)");
  app->add_option("--seed", o->seed, "packing seed of every case (default: granmix shear's)")
      ->check(CLI::NonNegativeNumber);  // a negative seed would wrap around in the unsigned seed
  app->add_option("--jobs", o->jobs, "cases run at once (per MPI rank under mpirun)")->default_val(1);
  app->add_option("--threads-per-case", o->threads_per_case, "OpenMP threads of each case")->default_val(1);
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
