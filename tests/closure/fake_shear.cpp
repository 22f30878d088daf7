// Test double for `granmix shear` used by the calibrate sweep tests (granmix calibrate
// --shear-executable): takes the same arguments, writes inputs.json and a summary.json whose diffusion
// block follows the paper's law (eq 8) with deterministic noise per (I, C, seed), in milliseconds.
// It appends "fresh <case>" or "resume <case>" to $GRANMIX_FAKE_SHEAR_LOG, and fails like a physical
// breakdown (exit 3) for the case named by $GRANMIX_FAKE_SHEAR_FAIL (e.g. "I0.1_C5").
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>

#include "closure/paper_law.hpp"
#include "common/exit_codes.hpp"
#include "synthetic_sweep.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// The fake's true law and noise: the paper's coefficients (closure/paper_law.hpp), 4% relative scatter
// and stated error.
using namespace granmix::closure::paper;
constexpr double relative_error = 0.04;
constexpr int exit_breakdown = granmix::common::exit_breakdown;

std::string case_name(double i, double c) {
  std::ostringstream out;
  out << "I" << i << "_C" << c;
  return out.str();
}

std::uint64_t bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) != "shear") {
    std::fprintf(stderr, "fake_shear: expected 'shear' as the first argument\n");
    return 2;
  }
  double inertial = 0.1, cohesion = 0, strain = 20, transient = 5;
  int gx = 40, gy = 40;
  std::uint64_t seed = 1;
  std::string out, resume;
  for (int k = 2; k < argc; ++k) {
    const std::string a = argv[k];
    auto next = [&] { return std::string(k + 1 < argc ? argv[++k] : ""); };
    if (a == "-I")
      inertial = std::stod(next());
    else if (a == "-C")
      cohesion = std::stod(next());
    else if (a == "--grains")
      std::sscanf(next().c_str(), "%dx%d", &gx, &gy);
    else if (a == "--strain")
      strain = std::stod(next());
    else if (a == "--transient-strain")
      transient = std::stod(next());
    else if (a == "--seed")
      seed = std::stoull(next());
    else if (a == "--out")
      out = next();
    else if (a == "--resume")
      resume = next();
    else if (a == "--threads" || a == "--preparation-time")
      next();
  }
  const fs::path dir = resume.empty() ? fs::path(out) : fs::path(resume);
  json parameters;
  if (!resume.empty()) {
    std::ifstream in(dir / "inputs.json");
    parameters = json::parse(in).at("parameters");
  } else {
    parameters = {
        {"inertial_number", inertial}, {"cohesion_number", cohesion},   {"grains_x", gx}, {"grains_y", gy},
        {"measure_strain", strain},    {"transient_strain", transient}, {"seed", seed}};
    fs::create_directories(dir);
    std::ofstream(dir / "inputs.json") << json{{"parameters", parameters}}.dump(2);
  }
  inertial = parameters["inertial_number"];
  cohesion = parameters["cohesion_number"];
  seed = parameters["seed"];
  gx = parameters["grains_x"];
  gy = parameters["grains_y"];
  const std::string name = case_name(inertial, cohesion);
  if (const char* log = std::getenv("GRANMIX_FAKE_SHEAR_LOG"))
    std::ofstream(log, std::ios::app) << (resume.empty() ? "fresh " : "resume ") << name << "\n";
  if (const char* fail = std::getenv("GRANMIX_FAKE_SHEAR_FAIL"); fail && name == fail) {
    std::fprintf(stderr, "granmix shear: physical breakdown: grain 7 overlap 0.2 d at (1, 2) (fake)\n");
    return exit_breakdown;
  }
  std::mt19937_64 rng(bits(inertial) ^ (bits(cohesion) * 0x9E3779B97F4A7C15ull) ^ seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  auto noisy = [&](double v) { return v * std::exp(relative_error * normal(rng)); };
  const double delta_v = noisy(alpha(cohesion) * std::pow(inertial, -delta_v_exponent));
  const double psi = noisy(beta(cohesion) * std::pow(inertial, -psi_exponent));
  const double green_kubo = delta_v * delta_v * inertial * psi;  // D/(γ̇d²)
  const double einstein = noisy(green_kubo);
  const granmix::closure::testing::TrueRheology rheology;
  json summary = {
      {"inputs",
       {{"parameters", parameters}, {"box", {{"Lx", gx * 1.0}, {"Ly", gy * 1.05 + cohesion * 0.01}}}}},
      {"rheology",
       {{"mu", rheology.friction(inertial, cohesion)},
        {"mu_err", granmix::closure::testing::TrueRheology::friction_relative_error *
                       rheology.friction(inertial, cohesion)},
        {"phi", rheology.packing_fraction(inertial, cohesion)},
        {"phi_err", granmix::closure::testing::TrueRheology::packing_relative_error *
                        rheology.packing_fraction(inertial, cohesion)}}},
      {"diffusion",
       {{"delta_v", delta_v},
        {"delta_v_err", relative_error * delta_v},
        {"psi", psi},
        {"psi_err", relative_error * psi},
        {"D_einstein", einstein},
        {"D_einstein_err", relative_error * einstein},
        {"D_green_kubo", green_kubo},
        {"D_green_kubo_err", 2 * relative_error * green_kubo},
        {"D_xx", einstein},
        {"fit_window_strain", {1.0, 5.0}}}}};
  std::ofstream(dir / "summary.json") << summary.dump(2);
  std::printf("fake shear %s done\n", name.c_str());
  return 0;
}
