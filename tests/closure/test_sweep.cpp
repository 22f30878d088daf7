// The calibration sweep as a library (closure/sweep.hpp), called from C++ the way a user's program would,
// with the millisecond stand-in for `granmix shear` (fake_shear.cpp): it runs and fits, a second call
// runs nothing, a failing case is isolated and named, a directory holding another sweep is refused,
// sweep.json reads back what was asked, and a TOML sweep file fills what the caller did not set.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "closure/paper_law.hpp"
#include "closure/sweep.hpp"

namespace {

namespace fs = std::filesystem;
using namespace granmix;

// The stand-in draws δv and Ψ from the paper's law with 4% scatter; a 4σ band keeps the chance failure
// of this fixed draw negligible while catching a wrong fit (the same bound as test_calibrate_sweep).
constexpr double recovery_sigmas = 4.0;

std::string read(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int lines_of(const fs::path& path) {
  std::istringstream in(read(path));
  int count = 0;
  for (std::string line; std::getline(in, line);) ++count;
  return count;
}

class SweepLibrary : public ::testing::Test {
 protected:
  fs::path root =
      fs::temp_directory_path() / ("granmix_sweep_" + std::to_string(::getpid()) + "_" +
                                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::path log = root / "invocations.log";
  std::vector<std::string> progress, failures;
  closure::SweepSpec spec;
  closure::SweepRunOptions run;
  closure::CalibrationOptions fit;

  void SetUp() override {
    fs::remove_all(root);
    fs::create_directories(root);
    ::setenv("GRANMIX_FAKE_SHEAR_LOG", log.c_str(), 1);
    ::unsetenv("GRANMIX_FAKE_SHEAR_FAIL");
    spec.inertial_numbers = {0.02, 0.05, 0.1, 0.2, 0.5};
    spec.cohesion_numbers = {0, 5};
    spec.grains = "8x8";
    spec.strain = 0.5;
    spec.transient_strain = 0.2;
    run.jobs = 2;
    run.shear_executable = FAKE_SHEAR_EXECUTABLE;
    run.progress = [this](const std::string& line) { progress.push_back(line); };
    run.failure = [this](const std::string& line) { failures.push_back(line); };
    fit.bootstrap_resamples = 200;
  }
  void TearDown() override {
    ::unsetenv("GRANMIX_FAKE_SHEAR_LOG");
    ::unsetenv("GRANMIX_FAKE_SHEAR_FAIL");
    if (!HasFailure()) fs::remove_all(root);
  }
  int count(const std::vector<std::string>& lines, const std::string& text) {
    int n = 0;
    for (const auto& line : lines) n += line.find(text) != std::string::npos;
    return n;
  }
};

TEST_F(SweepLibrary, RunsFitsAndSkipsFinishedCases) {
  const fs::path dir = root / "sweep";
  const auto first = closure::run_sweep(spec, dir, run, fit);
  EXPECT_EQ(first.failed_cases, 0);
  EXPECT_TRUE(first.fit.missing.empty());
  EXPECT_EQ(lines_of(log), 10);  // each of the 5 x 2 cases run once
  EXPECT_EQ(count(progress, "done in"), 10);
  const auto& cal = first.fit.calibration;
  EXPECT_EQ(cal.cases.size(), 10u);
  EXPECT_NEAR(cal.alpha.intercept, closure::paper::alpha0, recovery_sigmas * cal.alpha.intercept_err);
  EXPECT_NEAR(cal.alpha.slope, closure::paper::alpha1, recovery_sigmas * cal.alpha.slope_err);
  EXPECT_NEAR(cal.beta.intercept, closure::paper::beta0, recovery_sigmas * cal.beta.intercept_err);
  EXPECT_NEAR(cal.beta.slope, closure::paper::beta1, recovery_sigmas * cal.beta.slope_err);
  EXPECT_TRUE(fs::is_regular_file(dir / "closure.json"));

  progress.clear();
  const auto second = closure::run_sweep(spec, dir, run, fit);
  EXPECT_EQ(lines_of(log), 10) << "a finished case must not run again";
  EXPECT_EQ(count(progress, "already complete, skipped"), 10);
  EXPECT_EQ(second.fit.calibration.alpha.intercept, cal.alpha.intercept);
}

TEST_F(SweepLibrary, FailingCaseIsNamedAndLeftOutOfTheFit) {
  ::setenv("GRANMIX_FAKE_SHEAR_FAIL", "I0.1_C5", 1);
  const auto result = closure::run_sweep(spec, root / "sweep", run, fit);
  EXPECT_EQ(result.failed_cases, 1);
  ASSERT_EQ(result.fit.missing.size(), 1u);
  EXPECT_EQ(result.fit.missing[0], "I0.1_C5");
  ASSERT_EQ(failures.size(), 1u);
  EXPECT_NE(failures[0].find("I0.1_C5 FAILED (exit 3: physical breakdown)"), std::string::npos)
      << failures[0];
  EXPECT_EQ(result.fit.calibration.cases.size(), 9u);
}

TEST_F(SweepLibrary, RefusesADirectoryHoldingAnotherSweepAndReadsItsOwnBack) {
  const fs::path dir = root / "sweep";
  closure::run_sweep(spec, dir, run, fit);
  const auto recorded = closure::read_sweep_json(dir);
  EXPECT_EQ(recorded.inertial_numbers, spec.inertial_numbers);
  EXPECT_EQ(recorded.cohesion_numbers, spec.cohesion_numbers);
  EXPECT_EQ(recorded.grains, spec.grains);
  EXPECT_EQ(recorded.strain, spec.strain);
  EXPECT_EQ(recorded.transient_strain, spec.transient_strain);

  auto other = spec;
  other.strain = 1.0;
  try {
    closure::run_sweep(other, dir, run, fit);
    FAIL() << "a sweep with another strain was accepted into " << dir;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("holds a sweep with strain = 0.5, this one has 1.0"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(lines_of(log), 10) << "nothing may run for a refused sweep";
}

TEST_F(SweepLibrary, SweepFileFillsWhatTheCallerDidNotKeep) {
  const fs::path file = root / "sweep.toml";
  std::ofstream(file) << "inertial_numbers = [0.1, 0.3]\ncohesion_numbers = [0, 2]\ngrains = \"12x12\"\n"
                         "strain = 2.0\njobs = 3\n";
  closure::SweepSpec s;
  s.inertial_numbers = {0.05};
  int jobs = 1;
  closure::apply_sweep_file(file, s, jobs, [](std::string_view key) { return key == "inertial_numbers"; });
  EXPECT_EQ(s.inertial_numbers, std::vector<double>{0.05});  // kept: the caller's flag wins
  EXPECT_EQ(s.cohesion_numbers, (std::vector<double>{0, 2}));
  EXPECT_EQ(s.grains, "12x12");
  EXPECT_EQ(s.strain, 2.0);
  EXPECT_EQ(jobs, 3);

  std::ofstream(file) << "inertial_number = [0.1]\n";  // a typo of a key
  EXPECT_THROW(closure::apply_sweep_file(file, s, jobs, {}), std::invalid_argument);
  closure::SweepSpec bad = spec;
  bad.cohesion_numbers = {0, -1};
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

}  // namespace
