#include "closure/sweep.hpp"

#include <fmt/core.h>
#include <toml++/toml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "closure/closure_file.hpp"
#include "common/child_process.hpp"
#include "common/exit_codes.hpp"
#include "common/grains_option.hpp"
#include "common/output_dir.hpp"
#include "common/version.hpp"

namespace granmix::closure {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Inputs of a finished case must equal the requested ones to this relative precision (they are
// written with round-trip precision, so any real difference is far larger).
constexpr double input_match_tolerance = 1e-12;

bool same_input(double a, double b) {
  return std::abs(a - b) <= input_match_tolerance * std::max(std::abs(a), std::abs(b));
}

json optional_json(const std::optional<double>& v) {
  return v ? json(*v) : json(nullptr);
}

json sweep_json(const SweepSpec& s) {
  json j = {{"inertial_numbers", s.inertial_numbers},
            {"cohesion_numbers", s.cohesion_numbers},
            {"grains", s.grains},
            {"threads_per_case", s.threads_per_case},
            {"version", granmix::version_string}};
  j["strain"] = optional_json(s.strain);
  j["transient_strain"] = optional_json(s.transient_strain);
  j["preparation_time"] = optional_json(s.preparation_time);
  j["seed"] = s.seed ? json(*s.seed) : json(nullptr);
  return j;
}

void print_line(const std::function<void(const std::string&)>& sink, std::FILE* fallback,
                const std::string& line) {
  if (sink) {
    sink(line);
  } else {
    std::fputs((line + "\n").c_str(), fallback);
    std::fflush(fallback);
  }
}

enum class Attempt { fresh, resume };

std::vector<std::string> shear_arguments(const SweepCase& c, const SweepSpec& s, Attempt attempt) {
  std::vector<std::string> args{"shear"};
  if (attempt == Attempt::resume) {
    args.insert(args.end(), {"--resume", c.dir.string()});
  } else {
    args.insert(args.end(),
                {"-I", fmt::format("{}", c.inertial_number), "-C", fmt::format("{}", c.cohesion_number),
                 "--grains", s.grains, "--out", c.dir.string(), "--force"});
    if (s.strain) args.insert(args.end(), {"--strain", fmt::format("{}", *s.strain)});
    if (s.transient_strain)
      args.insert(args.end(), {"--transient-strain", fmt::format("{}", *s.transient_strain)});
    if (s.preparation_time)
      args.insert(args.end(), {"--preparation-time", fmt::format("{}", *s.preparation_time)});
    if (s.seed) args.insert(args.end(), {"--seed", std::to_string(*s.seed)});
  }
  args.insert(args.end(), {"--threads", std::to_string(s.threads_per_case), "--quiet"});
  return args;
}

}  // namespace

// ---- the request ----------------------------------------------------------------------------------

std::pair<int, int> SweepSpec::grain_counts() const {
  return common::parse_grains(grains);
}

void SweepSpec::validate() const {
  auto check_list = [](const char* flag, const std::vector<double>& values, bool allow_zero) {
    if (values.empty())
      throw std::invalid_argument(std::string(flag) + " is required (a comma-separated list)");
    for (double v : values)
      if (!std::isfinite(v) || (allow_zero ? v < 0 : v <= 0))
        throw std::invalid_argument(
            fmt::format("{} value {} is invalid; valid range: {}", flag, v, allow_zero ? ">= 0" : "> 0"));
    for (std::size_t i = 0; i < values.size(); ++i)
      for (std::size_t j = i + 1; j < values.size(); ++j)
        if (sweep_case_name(values[i], 0) == sweep_case_name(values[j], 0))
          throw std::invalid_argument(
              fmt::format("{} lists {} twice (to 6 significant digits)", flag, values[i]));
  };
  check_list("--inertial-numbers", inertial_numbers, false);
  check_list("--cohesion-numbers", cohesion_numbers, true);
  grain_counts();
  if (threads_per_case < 1)
    throw std::invalid_argument(
        fmt::format("--threads-per-case = {} is invalid; valid range: >= 1", threads_per_case));
  if (strain && !(*strain > 0))
    throw std::invalid_argument(fmt::format("--strain = {} is invalid; valid range: > 0", *strain));
}

void apply_sweep_file(const fs::path& path, SweepSpec& spec, int& jobs,
                      const std::function<bool(std::string_view key)>& keep) {
  const std::string name = path.string();
  if (!fs::is_regular_file(path)) throw std::invalid_argument("--sweep: file '" + name + "' does not exist");
  toml::table table;
  try {
    table = toml::parse_file(name);
  } catch (const toml::parse_error& e) {
    throw std::invalid_argument(
        fmt::format("--sweep: {} line {}: {}", name, e.source().begin.line, std::string(e.description())));
  }
  for (const auto& [key, node] : table) {
    (void)node;
    if (std::find(std::begin(sweep_file_keys), std::end(sweep_file_keys), key.str()) ==
        std::end(sweep_file_keys))
      throw std::invalid_argument("--sweep: " + name + ": unknown key '" + std::string(key.str()) + "'");
  }
  auto wanted = [&](std::string_view key) { return table.contains(key) && !(keep && keep(key)); };
  auto number = [&](std::string_view key) -> double {
    if (auto v = table[key].value<double>()) return *v;
    throw std::invalid_argument(fmt::format("--sweep: {}: key '{}' must be a number", name, key));
  };
  auto list = [&](std::string_view key) {
    const auto bad = fmt::format("--sweep: {}: key '{}' must be an array of numbers", name, key);
    const auto* array = table[key].as_array();
    if (!array) throw std::invalid_argument(bad);
    std::vector<double> values;
    for (const auto& element : *array) {
      const auto v = element.value<double>();
      if (!v) throw std::invalid_argument(bad);
      values.push_back(*v);
    }
    return values;
  };
  if (wanted("inertial_numbers")) spec.inertial_numbers = list("inertial_numbers");
  if (wanted("cohesion_numbers")) spec.cohesion_numbers = list("cohesion_numbers");
  if (wanted("grains")) {
    const auto g = table["grains"].value<std::string>();
    if (!g)
      throw std::invalid_argument("--sweep: " + name + ": key 'grains' must be a string like \"40x40\"");
    spec.grains = *g;
  }
  if (wanted("strain")) spec.strain = number("strain");
  if (wanted("transient_strain")) spec.transient_strain = number("transient_strain");
  if (wanted("preparation_time")) spec.preparation_time = number("preparation_time");
  if (wanted("seed")) spec.seed = static_cast<std::uint64_t>(number("seed"));
  if (wanted("jobs")) jobs = static_cast<int>(number("jobs"));
  if (wanted("threads_per_case")) spec.threads_per_case = static_cast<int>(number("threads_per_case"));
}

std::string sweep_json_text(const SweepSpec& spec) {
  return sweep_json(spec).dump(2) + "\n";
}

SweepSpec read_sweep_json(const fs::path& dir) {
  const fs::path path = dir / "sweep.json";
  if (!fs::exists(path))
    throw std::invalid_argument("--fit-only: '" + dir.string() +
                                "' has no sweep.json (not a calibration directory)");
  SweepSpec s;
  try {
    const json recorded = json::parse(common::read_text_file(path));
    s.inertial_numbers = recorded.at("inertial_numbers").get<std::vector<double>>();
    s.cohesion_numbers = recorded.at("cohesion_numbers").get<std::vector<double>>();
    s.grains = recorded.at("grains").get<std::string>();
    if (!recorded.at("strain").is_null()) s.strain = recorded.at("strain").get<double>();
    if (!recorded.at("transient_strain").is_null())
      s.transient_strain = recorded.at("transient_strain").get<double>();
    if (!recorded.at("seed").is_null()) s.seed = recorded.at("seed").get<std::uint64_t>();
  } catch (const json::exception& e) {
    throw std::invalid_argument("--fit-only: " + path.string() + " is unreadable: " + e.what());
  }
  return s;
}

void check_same_sweep(const fs::path& dir, const SweepSpec& spec) {
  if (fs::exists(dir) && !fs::is_directory(dir))
    throw std::invalid_argument("--out: '" + dir.string() + "' is not a directory");
  if (!fs::exists(dir / "sweep.json")) return;
  const json recorded = json::parse(common::read_text_file(dir / "sweep.json"), nullptr, false);
  const json now = sweep_json(spec);
  for (const char* key : {"grains", "strain", "transient_strain", "seed", "preparation_time"})
    if (!recorded.is_object() || recorded.value(key, json()) != now[key])
      throw std::invalid_argument(fmt::format(
          "--out: '{}' holds a sweep with {} = {}, this one has {}; use another --out", dir.string(), key,
          recorded.is_object() ? recorded.value(key, json()).dump() : "?", now[key].dump()));
}

// ---- the cases ------------------------------------------------------------------------------------

std::string sweep_case_name(double inertial_number, double cohesion_number) {
  return fmt::format("I{:g}_C{:g}", inertial_number, cohesion_number);
}

std::vector<SweepCase> sweep_cases(const SweepSpec& spec, const fs::path& dir) {
  std::vector<SweepCase> cases;
  for (double c : spec.cohesion_numbers)
    for (double i : spec.inertial_numbers) {
      const auto name = sweep_case_name(i, c);
      cases.push_back({name, i, c, dir / "cases" / name});
    }
  return cases;
}

std::optional<std::string> case_problem(const SweepCase& c, const SweepSpec& spec, CaseMeasurement* out) {
  const fs::path summary = c.dir / "summary.json";
  if (!fs::exists(summary)) {
    // A case a driver left out on purpose says why (left_out.txt, one line: validation/archived_sweep.py).
    std::ifstream reason(c.dir / left_out_file_name);
    std::string line;
    if (reason && std::getline(reason, line) && !line.empty()) return "left out: " + line;
    return "no summary.json";
  }
  CaseMeasurement m;
  try {
    m = read_case_summary(summary, c.name);
  } catch (const std::exception& e) {
    return std::string(e.what());
  }
  const auto [gx, gy] = spec.grain_counts();
  if (!same_input(m.inertial_number, c.inertial_number) || !same_input(m.cohesion_number, c.cohesion_number))
    return fmt::format("summary.json is for I = {}, C = {}", m.inertial_number, m.cohesion_number);
  if (m.grains_x != gx || m.grains_y != gy)
    return fmt::format("summary.json has {}x{} grains", m.grains_x, m.grains_y);
  if (spec.strain && !same_input(m.measure_strain, *spec.strain))
    return fmt::format("summary.json has strain {}", m.measure_strain);
  if (spec.transient_strain && !same_input(m.transient_strain, *spec.transient_strain))
    return fmt::format("summary.json has transient strain {}", m.transient_strain);
  if (spec.seed && m.seed != *spec.seed) return fmt::format("summary.json has seed {}", m.seed);
  if (out) *out = m;
  return std::nullopt;
}

// ---- running them ---------------------------------------------------------------------------------

std::map<std::size_t, CaseOutcome> run_sweep_cases(const std::vector<SweepCase>& cases,
                                                   const std::vector<std::size_t>& which,
                                                   const SweepSpec& spec, const SweepRunOptions& o) {
  if (o.jobs < 1)
    throw std::invalid_argument(fmt::format("--jobs = {} is invalid; valid range: >= 1", o.jobs));
  if (o.shear_executable.empty())
    throw std::invalid_argument("the sweep needs a granmix executable to run its cases");
  auto progress = [&](const std::string& line) {
    if (!o.quiet) print_line(o.progress, stdout, "calibrate: " + o.label + line);
  };
  auto failure = [&](const std::string& line) {
    print_line(o.failure, stderr, "calibrate: " + o.label + line);
  };

  std::map<std::size_t, CaseOutcome> outcomes;
  struct Running {
    std::size_t index;
    Attempt attempt;
    std::chrono::steady_clock::time_point start;
  };
  std::map<pid_t, Running> running;
  std::deque<std::pair<std::size_t, Attempt>> queue;
  int finished = 0;
  const int total = static_cast<int>(which.size());
  for (std::size_t index : which) {
    const auto& c = cases.at(index);
    const auto problem = case_problem(c, spec);
    if (!problem) {
      outcomes[index] = {common::exit_success, true, 0.0};
      progress(fmt::format("[{}/{}] {} already complete, skipped", ++finished, total, c.name));
      continue;
    }
    // An interrupted run (inputs.json + checkpoint.h5, no summary) resumes; anything else starts afresh.
    const bool resumable = !fs::exists(c.dir / "summary.json") && fs::exists(c.dir / "checkpoint.h5") &&
                           fs::exists(c.dir / "inputs.json");
    if (fs::exists(c.dir / "summary.json"))
      progress(fmt::format("{} is broken or stale ({}); rerunning", c.name, *problem));
    queue.emplace_back(index, resumable ? Attempt::resume : Attempt::fresh);
  }
  const std::string exe = o.shear_executable.string();
  auto launch = [&](std::size_t index, Attempt attempt) {
    const auto& c = cases[index];
    fs::create_directories(c.dir);
    const pid_t pid = common::spawn(exe, shear_arguments(c, spec, attempt), c.dir / "shear.log");
    running[pid] = {index, attempt, std::chrono::steady_clock::now()};
    progress(fmt::format("{} started ({})", c.name,
                         attempt == Attempt::resume ? "resuming from checkpoint" : "fresh"));
  };
  while (!queue.empty() || !running.empty()) {
    while (!queue.empty() && static_cast<int>(running.size()) < o.jobs) {
      const auto [index, attempt] = queue.front();
      queue.pop_front();
      launch(index, attempt);
    }
    const auto child = common::wait_for_any();
    const auto it = running.find(child.pid);
    if (it == running.end()) continue;  // not one of ours
    const Running job = it->second;
    running.erase(it);
    const auto& c = cases[job.index];
    const int code = child.exit_code;
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - job.start).count();
    if (code != common::exit_success && job.attempt == Attempt::resume) {
      // A checkpoint that cannot be resumed (corrupt, or from another version) is not worth keeping.
      progress(fmt::format("{} could not resume (exit {}); starting it afresh", c.name, code));
      queue.emplace_front(job.index, Attempt::fresh);
      continue;
    }
    std::optional<std::string> problem;
    if (code == common::exit_success) problem = case_problem(c, spec);
    ++finished;
    if (code == common::exit_success && !problem) {
      outcomes[job.index] = {common::exit_success, false, seconds};
      progress(fmt::format("[{}/{}] {} done in {:.1f} s", finished, total, c.name, seconds));
    } else {
      const int reported = code == common::exit_success ? common::exit_failure : code;
      outcomes[job.index] = {reported, false, seconds};
      const std::string why = problem ? "finished but " + *problem : common::exit_meaning(code);
      failure(fmt::format("[{}/{}] {} FAILED (exit {}: {}) after {:.1f} s; last log line: {} (log: {})",
                          finished, total, c.name, reported, why, seconds,
                          common::last_line_of(c.dir / "shear.log"), (c.dir / "shear.log").string()));
    }
  }
  return outcomes;
}

// ---- the fit --------------------------------------------------------------------------------------

SweepMeasurements read_sweep_measurements(const std::vector<SweepCase>& cases, const SweepSpec& spec) {
  SweepMeasurements out;
  for (const auto& c : cases) {
    CaseMeasurement m;
    if (const auto problem = case_problem(c, spec, &m)) {
      out.missing.push_back(c.name);
      out.missing_reasons.push_back(*problem);
    } else {
      out.complete.push_back(m);
    }
  }
  return out;
}

SweepFit fit_sweep(const SweepMeasurements& measurements, const fs::path& dir,
                   const CalibrationOptions& options, const std::optional<CellSizeLaw>& cell_size_law) {
  SweepFit fit{calibrate(measurements.complete, options), measurements.missing};
  fit.calibration.cell_size_law = cell_size_law;
  common::write_text_atomically(dir / "closure.json", closure_json_text(fit.calibration, fit.missing));
  return fit;
}

SweepResult run_sweep(const SweepSpec& spec, const fs::path& dir, const SweepRunOptions& run,
                      const CalibrationOptions& fit, const std::optional<CellSizeLaw>& cell_size_law) {
  spec.validate();
  fit.validate();
  check_same_sweep(dir, spec);
  fs::create_directories(dir / "cases");
  common::write_text_atomically(dir / "sweep.json", sweep_json_text(spec));
  const auto cases = sweep_cases(spec, dir);
  std::vector<std::size_t> all(cases.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  SweepResult result;
  for (const auto& [index, outcome] : run_sweep_cases(cases, all, spec, run)) {
    (void)index;
    result.failed_cases += outcome.exit_code != common::exit_success;
  }
  result.fit = fit_sweep(read_sweep_measurements(cases, spec), dir, fit, cell_size_law);
  return result;
}

}  // namespace granmix::closure
