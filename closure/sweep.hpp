#pragma once
// A calibration sweep (docs/calibration.md): `granmix shear` cases over a grid of (I, C), each in
// DIR/cases/I<I>_C<C>/, run as child processes a few at a time, resumable (a finished case is kept, an
// interrupted one resumes from its checkpoint, a broken or stale one is rerun), then fitted
// (calibration.hpp) into DIR/closure.json. DIR/sweep.json records the request, so a rerun into the same
// DIR continues the same sweep and refuses a different one. `granmix calibrate` is a thin command line
// over this; a C++ program runs the same sweep with run_sweep (tests/closure/test_sweep.cpp).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "closure/calibration.hpp"

namespace granmix::closure {

// What every case of the sweep shares; unset options take `granmix shear`'s defaults.
struct SweepSpec {
  std::vector<double> inertial_numbers;    // I, > 0, distinct to 6 significant digits
  std::vector<double> cohesion_numbers;    // C, >= 0, distinct to 6 significant digits
  std::string grains = "40x40";            // NXxNY grains per case
  std::optional<double> strain;            // measured strain per case (> 0)
  std::optional<double> transient_strain;  // discarded strain per case
  std::optional<double> preparation_time;  // compression time per case [t_i]
  std::optional<std::uint64_t> seed;       // packing seed of every case
  int threads_per_case = 1;                // OpenMP threads of each case (>= 1)

  // Throws std::invalid_argument naming the option (as the command-line flag) and what is wrong.
  void validate() const;
  std::pair<int, int> grain_counts() const;  // (NX, NY) of `grains`
};

// The keys of a TOML sweep file: those of SweepSpec, plus `jobs` (cases run at once).
inline constexpr std::string_view sweep_file_keys[] = {
    "inertial_numbers", "cohesion_numbers", "grains", "strain",
    "transient_strain", "preparation_time", "seed",   "jobs",
    "threads_per_case"};

// Reads a TOML sweep file (keys as sweep_file_keys, e.g. inertial_numbers = [0.02, 0.05]) into `spec`
// and `jobs`; a key for which `keep(key)` is true keeps the caller's value (a command-line flag given
// beside the file). Throws std::invalid_argument ("--sweep: FILE ...") for a missing file, a TOML error
// (with its line), an unknown key or a value of the wrong type.
void apply_sweep_file(const std::filesystem::path& path, SweepSpec& spec, int& jobs,
                      const std::function<bool(std::string_view key)>& keep);

// DIR/sweep.json: the request as run (with the granmix version), enough to reproduce it.
std::string sweep_json_text(const SweepSpec& spec);
// The sweep recorded in DIR/sweep.json (for a refit); throws std::invalid_argument when DIR is not a
// sweep directory or its sweep.json is unreadable.
SweepSpec read_sweep_json(const std::filesystem::path& dir);
// Throws std::invalid_argument when DIR already holds a sweep with other case settings (grains, strain,
// transient strain, seed, preparation time), which its finished cases would silently mix with.
void check_same_sweep(const std::filesystem::path& dir, const SweepSpec& spec);

struct SweepCase {
  std::string name;  // I<I>_C<C>, 6 significant digits
  double inertial_number = 0.0;
  double cohesion_number = 0.0;
  std::filesystem::path dir;  // DIR/cases/<name>
};
std::string sweep_case_name(double inertial_number, double cohesion_number);
// A case directory without summary.json may hold this file, one line saying why a driver left the case
// out on purpose (e.g. its shear is not homogeneous); case_problem reports that line.
inline constexpr const char* left_out_file_name = "left_out.txt";
// Every (C, I) pair, C the outer loop.
std::vector<SweepCase> sweep_cases(const SweepSpec& spec, const std::filesystem::path& dir);

// Why a case is not complete and valid (left out, with the reason of its left_out.txt; no summary.json,
// unreadable, without the diffusion block, or run with other inputs than `spec` asks for), or nothing; `out`
// receives the measurement when valid.
std::optional<std::string> case_problem(const SweepCase& c, const SweepSpec& spec,
                                        CaseMeasurement* out = nullptr);

struct SweepRunOptions {
  int jobs = 1;                            // cases run at once (>= 1)
  std::filesystem::path shear_executable;  // run as `EXE shear ...` for each case (a granmix binary)
  std::string label;                       // prefix of every progress line, e.g. "rank 1 "
  bool quiet = false;                      // only failures
  // Where progress lines and failure lines go (one line each, no newline); default: stdout / stderr.
  std::function<void(const std::string&)> progress, failure;
};

struct CaseOutcome {
  int exit_code = 0;     // 0 when complete (run now or before); a failed child's code (1 if it exited
                         // 0 without a valid summary)
  bool skipped = false;  // complete before this run
  double seconds = 0.0;  // wall time of the case's run (0 when skipped)
};

// Runs the cases `which` (indices into `cases`) that are not complete, at most `jobs` at once: an
// interrupted one (checkpoint, no summary) resumes, and starts afresh if its checkpoint cannot be
// resumed; prints a line per case. Returns an outcome for each index of `which`.
std::map<std::size_t, CaseOutcome> run_sweep_cases(const std::vector<SweepCase>& cases,
                                                   const std::vector<std::size_t>& which,
                                                   const SweepSpec& spec, const SweepRunOptions& options);

// The sweep's cases as they stand on disk: the complete ones read, the others named with why.
struct SweepMeasurements {
  std::vector<CaseMeasurement> complete;
  std::vector<std::string> missing;          // cases not complete (left out of a fit)
  std::vector<std::string> missing_reasons;  // why, one per missing case
};
SweepMeasurements read_sweep_measurements(const std::vector<SweepCase>& cases, const SweepSpec& spec);

struct SweepFit {
  Calibration calibration;
  std::vector<std::string> missing;  // cases left out of the fit
};
// Fits the complete cases (calibrate()) and writes DIR/closure.json atomically, naming the missing
// ones. Throws std::invalid_argument when the complete cases cannot be fitted (calibrate()'s message).
SweepFit fit_sweep(const SweepMeasurements& measurements, const std::filesystem::path& dir,
                   const CalibrationOptions& options, const std::optional<CellSizeLaw>& cell_size_law = {});

struct SweepResult {
  SweepFit fit;
  int failed_cases = 0;
};
// The whole sweep in this process: validates `spec`, refuses a DIR holding another sweep, writes
// DIR/sweep.json, runs the missing cases and fits the complete ones.
SweepResult run_sweep(const SweepSpec& spec, const std::filesystem::path& dir, const SweepRunOptions& run,
                      const CalibrationOptions& fit, const std::optional<CellSizeLaw>& cell_size_law = {});

}  // namespace granmix::closure
