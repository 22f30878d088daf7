// granmix calibrate end to end with a fast stand-in for `granmix shear` (fake_shear.cpp, passed with
// --shear-executable): the sweep fits, a rerun skips finished cases, a corrupted case is rerun and an
// interrupted one resumed, a failing case is isolated and reported, --fit-only refits, and a two-rank
// MPI sweep gives the same closure.json as a serial one.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The stand-in's true law (fake_shear.cpp): α = 0.3 + 0.04C, exponents 0.5 and 0.75. A 4σ band keeps
// the chance failure of this fixed, untuned draw negligible while still catching a wrong fit.
constexpr double recovery_sigmas = 4.0;

const std::string sweep_flags =
    " calibrate --inertial-numbers 0.02,0.05,0.1,0.2,0.5 --cohesion-numbers 0,5 --grains 8x8 --strain 0.5"
    " --transient-strain 0.2 --jobs 2 --bootstrap 200 --no-figures --shear-executable " FAKE_SHEAR_EXECUTABLE;

struct CommandResult {
  int exit_code;
  std::string output;
};

std::string read(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class CalibrateSweep : public ::testing::Test {
 protected:
  fs::path root =
      fs::temp_directory_path() / ("granmix_calibrate_" + std::to_string(::getpid()) + "_" +
                                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::path log = root / "invocations.log";
  void SetUp() override {
    fs::remove_all(root);
    fs::create_directories(root);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(root);
  }
  CommandResult run(const std::string& prefix, const std::string& args, const std::string& env = "") {
    const fs::path captured = root / "output.txt";
    const std::string command = "GRANMIX_FAKE_SHEAR_LOG='" + log.string() + "' " + env + " " + prefix + " " +
                                GRANMIX_EXECUTABLE + args + " > '" + captured.string() + "' 2>&1";
    const int status = std::system(command.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read(captured)};
  }
  int invocations(const std::string& what) {
    std::istringstream in(read(log));
    int count = 0;
    for (std::string line; std::getline(in, line);) count += line == what;
    return count;
  }
  int invocation_lines() {
    std::istringstream in(read(log));
    int count = 0;
    for (std::string line; std::getline(in, line);) ++count;
    return count;
  }
  json closure(const fs::path& dir) { return json::parse(read(dir / "closure.json")); }
};

TEST_F(CalibrateSweep, FitsResumesAndRerunsBrokenCases) {
  const fs::path dir = root / "sweep";
  auto first = run("", sweep_flags + " --out " + dir.string());
  ASSERT_EQ(first.exit_code, 0) << first.output;
  EXPECT_EQ(invocation_lines(), 10);
  const json c1 = closure(dir);
  EXPECT_EQ(c1["cases"].size(), 10u);
  EXPECT_TRUE(c1["fit"]["missing_cases"].empty());
  EXPECT_LT(std::abs(c1["alpha"]["a0"].get<double>() - 0.3),
            recovery_sigmas * c1["alpha"]["a0_err"].get<double>());
  EXPECT_LT(std::abs(c1["exponents"]["psi"].get<double>() - 0.75),
            recovery_sigmas * c1["exponents"]["psi_err"].get<double>());
  EXPECT_EQ(c1["calibration_cell"]["grains_x"], 8);
  EXPECT_EQ(c1["cases"][0]["grains"], "8x8");

  // Rerun: everything is complete, nothing is run, the closure is the same.
  auto second = run("", sweep_flags + " --out " + dir.string());
  ASSERT_EQ(second.exit_code, 0) << second.output;
  EXPECT_EQ(invocation_lines(), 10);
  EXPECT_NE(second.output.find("already complete, skipped"), std::string::npos);
  EXPECT_EQ(closure(dir), c1);

  // Corrupt one summary; make another look interrupted (inputs.json + checkpoint.h5, no summary).
  std::ofstream(dir / "cases" / "I0.1_C5" / "summary.json") << "{\"inputs\": {";
  fs::remove(dir / "cases" / "I0.2_C0" / "summary.json");
  std::ofstream(dir / "cases" / "I0.2_C0" / "checkpoint.h5") << "checkpoint";
  auto third = run("", sweep_flags + " --out " + dir.string());
  ASSERT_EQ(third.exit_code, 0) << third.output;
  EXPECT_EQ(invocation_lines(), 12);
  EXPECT_EQ(invocations("fresh I0.1_C5"), 2);   // first sweep + rerun of the corrupted case
  EXPECT_EQ(invocations("resume I0.2_C0"), 1);  // continued from its checkpoint
  EXPECT_NE(third.output.find("I0.1_C5 is broken or stale"), std::string::npos) << third.output;
  EXPECT_EQ(closure(dir), c1);  // the stand-in is deterministic per case
}

TEST_F(CalibrateSweep, FailingCaseIsIsolatedAndReported) {
  const fs::path dir = root / "sweep";
  auto result = run("", sweep_flags + " --out " + dir.string(), "GRANMIX_FAKE_SHEAR_FAIL=I0.1_C5");
  EXPECT_EQ(result.exit_code, 1) << result.output;  // a case failed: not a clean success
  EXPECT_NE(result.output.find("I0.1_C5 FAILED (exit 3: physical breakdown)"), std::string::npos)
      << result.output;
  EXPECT_EQ(invocation_lines(), 10);  // the others all ran
  const json c = closure(dir);
  EXPECT_EQ(c["cases"].size(), 9u);
  EXPECT_EQ(c["fit"]["missing_cases"], json::array({"I0.1_C5"}));
  EXPECT_EQ(c["per_cohesion"][1]["cases"], 4);

  // Fixed, the rerun runs only that case.
  auto rerun = run("", sweep_flags + " --out " + dir.string());
  EXPECT_EQ(rerun.exit_code, 0) << rerun.output;
  EXPECT_EQ(invocation_lines(), 11);
  EXPECT_EQ(closure(dir)["cases"].size(), 10u);
}

TEST_F(CalibrateSweep, FitOnlyRefitsWithNewOptions) {
  const fs::path dir = root / "sweep";
  ASSERT_EQ(run("", sweep_flags + " --out " + dir.string()).exit_code, 0);
  auto refit = run("", " calibrate --fit-only " + dir.string() + " --bootstrap 0 --no-figures");
  ASSERT_EQ(refit.exit_code, 0) << refit.output;
  EXPECT_EQ(invocation_lines(), 10);  // no DEM
  const json c = closure(dir);
  EXPECT_EQ(c["fit"]["bootstrap_resamples"], 0);
  EXPECT_TRUE(c["alpha"]["a0_ci"].is_null());

  // A case a driver left out on purpose (its summary removed, left_out.txt saying why) is missing from
  // the refit, and calibrate says why rather than "no summary.json".
  fs::remove(dir / "cases" / "I0.02_C5" / "summary.json");
  std::ofstream(dir / "cases" / "I0.02_C5" / "left_out.txt") << "shear not homogeneous (test)\n";
  auto left_out = run("", " calibrate --fit-only " + dir.string() + " --bootstrap 0 --no-figures");
  EXPECT_EQ(left_out.exit_code, 1) << left_out.output;  // fitted, with a case missing
  EXPECT_NE(
      left_out.output.find("case I0.02_C5 missing from the fit: left out: shear not homogeneous (test)"),
      std::string::npos)
      << left_out.output;
  EXPECT_EQ(closure(dir)["fit"]["missing_cases"], json::array({"I0.02_C5"}));
}

TEST_F(CalibrateSweep, TwoRankMpiSweepMatchesSerial) {
  const fs::path serial = root / "serial", parallel = root / "mpi";
  ASSERT_EQ(run("", sweep_flags + " --out " + serial.string()).exit_code, 0);
  auto mpi = run("OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun -n 2",
                 sweep_flags + " --out " + parallel.string());
  ASSERT_EQ(mpi.exit_code, 0) << mpi.output;
  EXPECT_NE(mpi.output.find("on each of 2 MPI ranks"), std::string::npos) << mpi.output;
  EXPECT_NE(mpi.output.find("calibrate: rank 1 "), std::string::npos) << mpi.output;  // rank 1 ran cases
  EXPECT_EQ(invocation_lines(), 20);
  json a = closure(serial), b = closure(parallel);
  // Case folder paths differ by design; everything fitted must not.
  EXPECT_EQ(a, b);
}

}  // namespace
