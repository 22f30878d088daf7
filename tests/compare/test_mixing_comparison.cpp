// granmix compare on synthetic runs with known answers: a DEM-like noisy erf series built from a
// given D must come back as that D, and the continuum's D and the relative error as constructed.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>

#include "closure/diffusivity_law.hpp"
#include "common/hdf5_file.hpp"
#include "common/mixing.hpp"
#include "common/output_dir.hpp"
#include "compare/mixing_comparison.hpp"

using namespace granmix::common;
using namespace granmix::compare;
namespace fs = std::filesystem;

namespace {

constexpr double shear_rate = 0.1, height = 40.0;
constexpr double true_diffusivity = 0.015;       // DEM [d²/t_i] = 0.15 γ̇d²
constexpr double continuum_diffusivity = 0.018;  // continuum [d²/t_i]
constexpr double persistence = 1.0;              // VACF time of the synthetic MSD [t_i]

struct Series {
  std::vector<double> strain, sigma2, index, profiles;
};

Series make_series(int bins, double diffusivity, double strain_step, int grains_per_bin,
                   std::mt19937_64* rng) {
  Series s;
  for (double strain = 0; strain <= 20.0 + 1e-9; strain += strain_step) {
    const double t = strain / shear_rate;
    auto profile = periodic_erf_profile(bins, height, std::sqrt(2.0 * diffusivity * t), 0.0, 0.5 * height);
    if (rng)
      for (auto& c : profile) {
        std::binomial_distribution<int> draw(grains_per_bin, std::clamp(c, 0.0, 1.0));
        c = static_cast<double>(draw(*rng)) / grains_per_bin;
      }
    s.strain.push_back(strain);
    s.sigma2.push_back(fit_mixing_width(profile, height).sigma2);
    s.index.push_back(variance_mixing_index(profile, 0.25));
    s.profiles.insert(s.profiles.end(), profile.begin(), profile.end());
  }
  return s;
}

void write_mixing(Hdf5File& file, const Series& s, int bins) {
  file.write("mixing/strain", s.strain);
  file.write("mixing/sigma2", s.sigma2);
  file.write("mixing/mixing_index", s.index);
  file.write_2d("mixing/profiles", s.profiles, s.strain.size(), static_cast<std::size_t>(bins));
}

}  // namespace

TEST(MixingComparison, SyntheticRunsReturnTheirDiffusivities) {
  constexpr double allowed_sigmas = 3.0;
  const fs::path root = fs::temp_directory_path() / "granmix_test_compare";
  fs::remove_all(root);
  fs::create_directories(root / "dem");
  fs::create_directories(root / "continuum");
  std::mt19937_64 rng(17);
  {
    nlohmann::json summary;
    // The inputs block of a real summary.json (common/shear_summary.hpp reads it), no results.
    summary["inputs"]["parameters"] = {
        {"inertial_number", shear_rate}, {"cohesion_number", 0.0},  {"grains_x", 40}, {"grains_y", 40},
        {"measure_strain", 20.0},        {"transient_strain", 5.0}, {"seed", 1}};
    summary["inputs"]["box"] = {{"Lx", height}, {"Ly", height}};
    write_text_atomically(root / "dem" / "summary.json", summary.dump());
    Hdf5File file(root / "dem" / "run.h5", Hdf5File::Mode::create_truncate);
    write_mixing(file, make_series(20, true_diffusivity, 0.1, 80, &rng), 20);
    // Ornstein–Uhlenbeck MSD with the same D: Δ = 2D(τ − T(1 − e^{−τ/T})).
    std::vector<double> lag, msd;
    for (double tau = 0.01; tau < 100.0; tau *= 1.1) {
      lag.push_back(tau);
      msd.push_back(2.0 * true_diffusivity * (tau - persistence * (1.0 - std::exp(-tau / persistence))));
    }
    file.write("msd/lag", lag);
    file.write("msd/value", msd);
  }
  {
    Hdf5File file(root / "continuum" / "fields.h5", Hdf5File::Mode::create_truncate);
    file.set_attribute("/", "shear_rate", shear_rate);
    file.set_attribute("/", "height", height);
    file.set_attribute("/", "diffusivity", continuum_diffusivity);
    file.set_attribute("/", "law", std::string("constant"));
    write_mixing(file, make_series(64, continuum_diffusivity, 0.2, 0, nullptr), 64);
  }
  const auto dem = load_dem_mixing(root / "dem");
  const auto continuum = load_continuum_mixing(root / "continuum");
  constexpr double fitted_bagnold_b = 0.1;  // a calibration's fitted b in D = b γ̇d²
  const auto c = compare_mixing(dem, continuum, fitted_bagnold_b);
  // Units of the comparison: γ̇d².
  EXPECT_NEAR(c.D_mix_dem, true_diffusivity / shear_rate, allowed_sigmas * c.D_mix_dem_err);
  // Sanity of the error: σ² from 2d-wide bins is noisy, the sub-window estimate is conservative.
  EXPECT_LT(c.D_mix_dem_err, 0.25 * true_diffusivity / shear_rate);
  // The continuum series is exact: its D comes back to the fit's round-off (1e-3 relative covers
  // the mixing-width fit tolerance on 64 cells).
  EXPECT_NEAR(c.D_mix_continuum, continuum_diffusivity / shear_rate,
              1e-3 * continuum_diffusivity / shear_rate);
  // The relative errors against what the runs were built from: continuum D/D_DEM − 1 = 0.018/0.015 − 1
  // = 0.2, Bagnold's b/(D_DEM/γ̇d²) − 1 with b = 0.042 and the fitted 0.1. Only the DEM side is noisy: an
  // estimate D(1 + ε) moves x/D − 1 by (x/D)·ε, so each is allowed (x/D) times the DEM's 3σ.
  const double dem_exact = true_diffusivity / shear_rate;  // γ̇d²
  const double dem_relative_band = allowed_sigmas * c.D_mix_dem_err / c.D_mix_dem;
  auto expect_relative_error = [&](double measured, double other) {
    EXPECT_NEAR(measured, other / dem_exact - 1.0, other / dem_exact * dem_relative_band) << other;
  };
  expect_relative_error(c.relative_error, continuum_diffusivity / shear_rate);
  expect_relative_error(c.bagnold_relative_error,
                        granmix::closure::BagnoldDiffusivity::segregation_model_coefficient);
  expect_relative_error(c.bagnold_fitted_relative_error, fitted_bagnold_b);
  // OU with T = 1 t_i: Fickian (exponent < 1.1) after ≈ 11 T = 1.1 strain at γ̇ = 0.1.
  EXPECT_GT(c.fickian_from_strain, 1.0);
  EXPECT_LT(c.fickian_from_strain, 1.3);
  // Profiles: binomial noise of 80 grains per bin is ≲ 0.056 RMS; the D mismatch adds a little.
  EXPECT_GT(c.profile_l2_error_fickian, 0.0);
  EXPECT_LT(c.profile_l2_error_fickian, 0.08);
  fs::remove_all(root);
}

TEST(MixingComparison, RebinningConservesTheProfile) {
  std::vector<double> cells(256);
  for (std::size_t k = 0; k < cells.size(); ++k) cells[k] = std::sin(0.1 * static_cast<double>(k)) + 1.0;
  const auto bins = rebin_profile(cells, 20);
  double sum_cells = 0, sum_bins = 0;
  for (double v : cells) sum_cells += v / 256.0;
  for (double v : bins) sum_bins += v / 20.0;
  EXPECT_NEAR(sum_bins, sum_cells, 1e-12);
}

TEST(MixingComparison, MissingRunsAreClearErrors) {
  EXPECT_THROW(load_dem_mixing("/nonexistent/dem"), std::invalid_argument);
  EXPECT_THROW(load_continuum_mixing("/nonexistent/mix"), std::invalid_argument);
}
