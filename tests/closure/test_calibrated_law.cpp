// The calibrated law against eq 10 worked by hand, its cluster reading (eq 9), its refusals and its
// range flag; closure.json round trip and loader errors.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "closure/calibrated_law.hpp"
#include "closure/closure_file.hpp"
#include "synthetic_sweep.hpp"

namespace granmix::closure {
namespace {

namespace fs = std::filesystem;

// Closed-form evaluations agree to round-off of a few pow/exp calls.
constexpr double round_off = 1e-12;

CalibratedLawParameters paper_law() {
  CalibratedLawParameters p;
  p.alpha = {0.3, 0.01, 0.04, 0.002};
  p.beta = {0.22, 0.01, 0.019, 0.001};
  p.range = {0.02, 0.5, 0.0, 10.0};
  p.cell = {40, 40, 41.0, 43.0};
  return p;
}

LocalFlowState dem_state(double inertial_number, double cohesion_number) {
  LocalFlowState s;
  s.shear_rate = inertial_number;  // t_i = 1 in DEM units
  s.cohesion_number = cohesion_number;
  return s;
}

// DESIGN.md §2: with C = 0 the paper's law gives D/(γ̇d²) ≈ 1.05, 0.63, 0.19, 0.11, 0.033 at
// I = 0.005, 0.01, 0.05, 0.1, 0.5 (two significant figures, hence the 1.5% tolerance).
TEST(CalibratedLaw, MatchesTheDesignTableAtZeroCohesion) {
  constexpr double table_rounding = 0.015;
  const CalibratedDiffusivity law(paper_law());
  const std::vector<std::pair<double, double>> table{
      {0.005, 1.05}, {0.01, 0.63}, {0.05, 0.19}, {0.1, 0.11}, {0.5, 0.033}};
  for (const auto& [inertial, d_over] : table) {
    const double d = law.diffusivity(dem_state(inertial, 0.0));
    EXPECT_NEAR(d / inertial, d_over, table_rounding * d_over) << "I = " << inertial;
  }
}

// eq 10 by hand at C = 2, I = 0.03 (d = ρ = P = 1): α = 0.38, β = 0.258,
// D = γ̇ α² β I^(−0.75) = 0.03 · 0.1444 · 0.258 · 0.03^−0.75.
TEST(CalibratedLaw, MatchesEquationTenByHand) {
  const CalibratedDiffusivity law(paper_law());
  const auto v = law.evaluate(dem_state(0.03, 2.0));
  const double by_hand = 0.03 * 0.38 * 0.38 * 0.258 * std::pow(0.03, -0.75);
  EXPECT_NEAR(v.diffusivity, by_hand, round_off * by_hand);
  EXPECT_NEAR(v.velocity_fluctuation, 0.38 * 0.03 * std::pow(0.03, -0.5), round_off);  // δv = α γ̇ d I^−0.5
  EXPECT_NEAR(v.persistence_time, 0.258 * std::pow(0.03, -0.75), round_off);  // Ψ = β t_i I^−0.75
  EXPECT_NEAR(v.cluster_size, v.velocity_fluctuation / 0.03, round_off);      // ℓ = δv/γ̇
  EXPECT_DOUBLE_EQ(v.cluster_lifetime, v.persistence_time);                   // T = Ψ
  EXPECT_TRUE(v.inside_calibrated_range);
}

// In other units (d = 2, ρ = 3, P = 5, γ̇ = 0.4): I = γ̇ d sqrt(ρ/P), t_i = d sqrt(ρ/P); D = δv²Ψ = (ℓγ̇T)²/T.
TEST(CalibratedLaw, IsDimensionallyConsistentAndObeysTheClusterReading) {
  auto p = paper_law();
  p.delta_v_exponent = 0.45;  // free exponents take the same formula
  p.psi_exponent = 0.8;
  p.exponents = ExponentChoice::fitted_free;
  const CalibratedDiffusivity law(p);
  LocalFlowState s;
  s.grain_diameter = 2.0;
  s.density = 3.0;
  s.pressure = 5.0;
  s.shear_rate = 0.04;
  s.cohesion_number = 5.0;
  const double t_i = 2.0 * std::sqrt(3.0 / 5.0);
  const double inertial = 0.04 * t_i;
  const auto v = law.evaluate(s);
  EXPECT_NEAR(v.inertial_number, inertial, round_off);
  const double alpha = 0.3 + 0.04 * 5.0, beta = 0.22 + 0.019 * 5.0;
  const double by_hand = 4.0 * 0.04 * alpha * alpha * beta * std::pow(inertial, 1.0 - 0.9 - 0.8);
  EXPECT_NEAR(v.diffusivity, by_hand, round_off * by_hand);
  EXPECT_NEAR(v.diffusivity, v.velocity_fluctuation * v.velocity_fluctuation * v.persistence_time,
              round_off * by_hand);
  const double ell_gamma_t = v.cluster_size * s.shear_rate * v.cluster_lifetime;
  EXPECT_NEAR(v.diffusivity, ell_gamma_t * ell_gamma_t / v.cluster_lifetime, round_off * by_hand);
}

TEST(CalibratedLaw, RefusesZeroShearAndNegativeCohesionAndFlagsExtrapolation) {
  const CalibratedDiffusivity law(paper_law());
  EXPECT_THROW(law.diffusivity(dem_state(0.0, 1.0)), std::invalid_argument);
  EXPECT_THROW(law.diffusivity(dem_state(0.1, -0.5)), std::invalid_argument);
  EXPECT_TRUE(law.inside_calibrated_range(dem_state(0.1, 5.0)));
  EXPECT_FALSE(law.inside_calibrated_range(dem_state(0.005, 5.0)));  // below I_min
  EXPECT_FALSE(law.inside_calibrated_range(dem_state(0.1, 12.0)));   // above C_max
  EXPECT_FALSE(law.evaluate(dem_state(0.9, 0.0)).inside_calibrated_range);
  EXPECT_GT(law.diffusivity(dem_state(0.9, 0.0)), 0.0);  // still evaluates, flagged
  EXPECT_EQ(law.calibration_cell().grains_x, 40);
  EXPECT_NE(law.name().find("40x40"), std::string::npos);
}

// diffusivity_at(I, C) is diffusivity() of the DEM-unit state bit for bit (same association of the
// products, and d²γ̇ = I exactly), and refuses the same points with the same messages. Free exponents and
// a negative slope of β(C) (so that β ≤ 0 beyond C = 22) exercise every refusal.
TEST(CalibratedLaw, DiffusivityAtEqualsDiffusivityOfTheDemState) {
  auto p = paper_law();
  p.delta_v_exponent = 0.41;
  p.psi_exponent = 0.54;
  p.beta.slope = -0.01;
  const CalibratedDiffusivity law(p);
  std::mt19937_64 random(7);
  std::uniform_real_distribution<double> log_inertial(std::log(1e-4), 0.0), cohesion(0.0, 20.0);
  for (int k = 0; k < 1000; ++k) {
    const double i = std::exp(log_inertial(random)), c = cohesion(random);
    EXPECT_EQ(law.diffusivity_at(i, c), law.diffusivity(dem_state(i, c))) << "I = " << i << ", C = " << c;
  }
  const auto message = [](auto&& call) {
    try {
      call();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no exception");
  };
  for (const auto& [inertial, cohesion] : std::vector<std::pair<double, double>>{
           {0.0, 1.0}, {-0.1, 1.0}, {NAN, 1.0}, {INFINITY, 1.0}, {0.1, -0.5}, {0.1, NAN}, {0.1, 30.0}}) {
    const double i = inertial, c = cohesion;  // lambdas cannot capture structured bindings before clang 16
    const std::string expected = message([&] { law.diffusivity(dem_state(i, c)); });
    EXPECT_NE(expected, "no exception") << "I = " << i << ", C = " << c;
    EXPECT_EQ(message([&] { law.diffusivity_at(i, c); }), expected);
  }
}

TEST(CalibratedLaw, ValidatesItsParameters) {
  auto p = paper_law();
  p.alpha.intercept = std::nan("");
  EXPECT_THROW(CalibratedDiffusivity{p}, std::invalid_argument);
  p = paper_law();
  p.beta.slope = -0.1;  // β(10) = 0.22 − 1 < 0
  EXPECT_THROW(CalibratedDiffusivity{p}, std::invalid_argument);
  p = paper_law();
  p.range.inertial_min = 0.0;
  EXPECT_THROW(CalibratedDiffusivity{p}, std::invalid_argument);
}

class ClosureFile : public ::testing::Test {
 protected:
  fs::path dir = fs::temp_directory_path() / ("granmix_closure_file_" + std::to_string(::getpid()));
  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override { fs::remove_all(dir); }
  fs::path write(const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return dir / name;
  }
};

TEST_F(ClosureFile, RoundTripGivesTheCalibratedLaws) {
  std::mt19937_64 rng(5);
  CalibrationOptions options;
  options.bootstrap_resamples = 50;
  const auto cal =
      calibrate(testing::synthetic_sweep(testing::TrueLaw{}, testing::SweepDesign{}, rng), options);
  const auto path = write("closure.json", closure_json_text(cal, {"I0.01_C0"}));
  const auto state = dem_state(0.07, 3.0);
  for (auto [choice, exponents] :
       {std::pair{ClosureLawChoice::calibrated_paper_exponents, ExponentChoice::paper_fixed},
        std::pair{ClosureLawChoice::calibrated_free_exponents, ExponentChoice::fitted_free}}) {
    const auto law = load_closure(path, choice);
    const CalibratedDiffusivity direct(cal.law(exponents));
    EXPECT_NEAR(law->diffusivity(state), direct.diffusivity(state), round_off * direct.diffusivity(state));
  }
  const auto bagnold = load_closure(path, ClosureLawChoice::fitted_bagnold);
  EXPECT_NEAR(bagnold->diffusivity(state), cal.bagnold.value * 0.07, round_off);
}

// `best` (the default) builds the law the file's law_selection names; a file without it (written before
// granmix recorded it) is refused with the refit to run, and a hand-written law is what it says.
TEST_F(ClosureFile, BestLawIsTheOneTheFileRecords) {
  testing::TrueLaw shallow;  // exponents near this DEM's own, so the free law fits best
  shallow.delta_v_exponent = 0.4;
  shallow.psi_exponent = 0.55;
  std::mt19937_64 rng(9);
  CalibrationOptions options;
  options.bootstrap_resamples = 0;
  const auto cal = calibrate(testing::synthetic_sweep(shallow, testing::SweepDesign{}, rng), options);
  ASSERT_EQ(cal.law_selection.preferred, DiffusivityLawKind::free_exponents);
  const std::string text = closure_json_text(cal);
  const auto path = write("closure.json", text);
  EXPECT_EQ(resolve_closure_law_choice(path, ClosureLawChoice::best),
            ClosureLawChoice::calibrated_free_exponents);
  const auto state = dem_state(0.03, 7.0);
  const CalibratedDiffusivity free_law(cal.law(ExponentChoice::fitted_free));
  EXPECT_NEAR(load_closure(path)->diffusivity(state), free_law.diffusivity(state),
              round_off * free_law.diffusivity(state));
  EXPECT_EQ(resolve_closure_law_choice(path, ClosureLawChoice::calibrated_paper_exponents),
            ClosureLawChoice::calibrated_paper_exponents);

  const auto at = text.find("\"law_selection\"");
  ASSERT_NE(at, std::string::npos);
  const auto older = write("older.json", text.substr(0, at) + "\"law_selection_was_not_here\"" +
                                             text.substr(at + std::string("\"law_selection\"").size()));
  try {
    load_closure(older);
    ADD_FAILURE() << "a closure without law_selection was accepted for --closure-law best";
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("older.json"), std::string::npos) << m;
    EXPECT_NE(m.find("'law_selection' is missing"), std::string::npos) << m;
    EXPECT_NE(m.find("--fit-only"), std::string::npos) << m;
  }
  EXPECT_NO_THROW(load_closure(older, ClosureLawChoice::calibrated_paper_exponents));
  const auto constant = write("c.json", R"({"law": "constant", "D": 0.01})");
  EXPECT_EQ(resolve_closure_law_choice(constant, ClosureLawChoice::best), ClosureLawChoice::best);
  EXPECT_EQ(closure_law_choice_from_string(to_string(ClosureLawChoice::fitted_bagnold)),
            ClosureLawChoice::fitted_bagnold);
  EXPECT_THROW(closure_law_choice_from_string("Free"), std::invalid_argument);
}

TEST_F(ClosureFile, HandWrittenComparisonLaws) {
  EXPECT_DOUBLE_EQ(
      load_closure(write("c.json", R"({"law": "constant", "D": 0.01})"))->diffusivity(dem_state(0.1, 0)),
      0.01);
  EXPECT_DOUBLE_EQ(
      load_closure(write("b.json", R"({"law": "bagnold", "b": 0.042})"))->diffusivity(dem_state(0.1, 0)),
      0.0042);
  EXPECT_THROW(load_closure(write("u.json", R"({"law": "magic"})")), std::invalid_argument);
  EXPECT_THROW(load_closure(write("n.json", R"({"law": "constant", "D": -1})")), std::invalid_argument);
}

TEST_F(ClosureFile, ErrorsNameTheFileAndTheKey) {
  auto message_of = [&](const fs::path& path) {
    try {
      load_closure(path, ClosureLawChoice::calibrated_paper_exponents);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  std::mt19937_64 rng(5);
  CalibrationOptions options;
  options.bootstrap_resamples = 0;
  const auto cal =
      calibrate(testing::synthetic_sweep(testing::TrueLaw{}, testing::SweepDesign{}, rng), options);
  const std::string text = closure_json_text(cal);
  // text with the first `from` replaced by `to`
  auto edited = [&](const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    return text.substr(0, at) + to + text.substr(at + from.size());
  };
  const auto missing = write("missing.json", edited("\"a1\"", "\"zz\""));
  const std::string m = message_of(missing);
  EXPECT_NE(m.find("missing.json"), std::string::npos) << m;
  EXPECT_NE(m.find("alpha.a1"), std::string::npos) << m;
  const auto bad_type = write("bad.json", edited("\"I_min\": ", "\"I_min\": \"x\", \"q\": "));
  EXPECT_NE(message_of(bad_type).find("range.I_min"), std::string::npos) << message_of(bad_type);
  EXPECT_NE(message_of(write("broken.json", "{ not json")).find("not valid JSON"), std::string::npos);
  EXPECT_NE(message_of(dir / "absent.json").find("does not exist"), std::string::npos);
}

TEST_F(ClosureFile, CaseSummaryWithoutDiffusionIsIncomplete) {
  const auto path =
      write("summary.json", R"({"inputs": {"parameters": {"inertial_number": 0.1, "cohesion_number": 0,
      "grains_x": 8, "grains_y": 8, "measure_strain": 1, "transient_strain": 0.5, "seed": 1}, "box": {"Lx": 8, "Ly": 8}},
      "rheology": {"mu": 0.3}})");
  try {
    read_case_summary(path, "I0.1_C0");
    FAIL() << "summary without diffusion accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'diffusion'"), std::string::npos) << e.what();
  }
}

// The cell-size law (cell_size_law.hpp): each series' own form (power (N/N_cal)^p, converging
// (1 + r/N)/(1 + r/N_cal)) worked by hand, ln F linear in C at one I and in ln I between I, held
// beyond; the errors against a finite difference in the shape; and a closure that carries it
// round-trips through closure.json and scales D by exactly that factor.
CellSizeLaw two_level_size_law() {
  CellSizeLaw law;
  // I = 0.02: converging at C = 0 (r = -10 grains); I = 0.1: power at C = 0 and 5.
  law.series = {{0.02, 0.0, CellSizeForm::converging, -10.0, 0.8, 20, 200, 0.1},
                {0.1, 0.0, CellSizeForm::power, 0.43, 0.02, 20, 140, 1.0},
                {0.1, 5.0, CellSizeForm::power, 0.31, 0.03, 20, 140, 1.9}};
  law.source = "test";
  return law;
}

TEST(CellSizeLaw, EachSeriesFormAndItsInterpolation) {
  const auto size_law = two_level_size_law();
  ASSERT_NO_THROW(size_law.validate());
  const double power_c0 = std::pow(2.5, 0.43), power_c5 = std::pow(2.5, 0.31);
  const double converging = (1.0 - 10.0 / 100.0) / (1.0 - 10.0 / 40.0);  // 0.9/0.75 = 1.2
  EXPECT_NEAR(size_law.factor(0.1, 0.0, 100, 40), power_c0, round_off);
  EXPECT_NEAR(size_law.factor(0.02, 0.0, 100, 40), converging, round_off);
  // Linear in C at I = 0.1 (ln F), held beyond the last C; at I = 0.02 only C = 0: held for every C.
  EXPECT_NEAR(std::log(size_law.factor(0.1, 2.5, 100, 40)), 0.5 * (std::log(power_c0) + std::log(power_c5)),
              round_off);
  EXPECT_NEAR(size_law.factor(0.1, 10.0, 100, 40), power_c5, round_off);
  EXPECT_NEAR(size_law.factor(0.02, 5.0, 100, 40), converging, round_off);
  // Linear in ln I: at the geometric mean of 0.02 and 0.1, ln F is the mean of the two.
  EXPECT_NEAR(std::log(size_law.factor(std::sqrt(0.02 * 0.1), 0.0, 100, 40)),
              0.5 * (std::log(power_c0) + std::log(converging)), round_off);
  EXPECT_NEAR(size_law.factor(0.5, 0.0, 100, 40), power_c0, round_off);      // held above I = 0.1
  EXPECT_NEAR(size_law.factor(0.005, 0.0, 100, 40), converging, round_off);  // held below I = 0.02
  EXPECT_DOUBLE_EQ(size_law.factor(0.05, 3.0, 40, 40), 1.0);                 // the calibration cell itself

  // Errors: σ_F = |dF/dshape| σ_shape, checked against a central difference in the shape.
  constexpr double step = 1e-6, difference_tolerance = 1e-7;
  for (const std::size_t k : {0, 1}) {
    auto up = size_law, down = size_law;
    up.series[k].shape += step;
    down.series[k].shape -= step;
    const double inertial = size_law.series[k].inertial_number;
    const double slope =
        (up.factor(inertial, 0.0, 100, 40) - down.factor(inertial, 0.0, 100, 40)) / (2 * step);
    EXPECT_NEAR(size_law.factor_err(inertial, 0.0, 100, 40), std::abs(slope) * size_law.series[k].shape_err,
                difference_tolerance)
        << "series " << k;
  }

  EXPECT_TRUE(size_law.covers(0.1, 5.0, 140));
  EXPECT_TRUE(size_law.covers(0.05, 0.0, 100));
  EXPECT_FALSE(size_law.covers(0.05, 2.0, 100));  // C = 2 not measured at I = 0.02
  EXPECT_FALSE(size_law.covers(0.1, 5.1, 100));
  EXPECT_FALSE(size_law.covers(0.1, 0.0, 200));
  EXPECT_FALSE(size_law.covers(0.2, 0.0, 100));
  EXPECT_THROW(size_law.factor(0.02, 0.0, 8, 40), std::invalid_argument);  // below the pole N = 10
  // Messages name the series a factor is made of: both bracketing I between them, one at a measured I.
  EXPECT_NE(size_law.describe_at(0.05).find("I = 0.02"), std::string::npos) << size_law.describe_at(0.05);
  EXPECT_NE(size_law.describe_at(0.05).find("I = 0.1"), std::string::npos) << size_law.describe_at(0.05);
  EXPECT_EQ(size_law.describe_at(0.1).find("I = 0.02"), std::string::npos) << size_law.describe_at(0.1);
  auto unsorted = size_law;
  std::swap(unsorted.series[0], unsorted.series[1]);
  EXPECT_THROW(unsorted.validate(), std::invalid_argument);
  // At a measured C its series alone: a neighbouring converging series' pole (30 grains) does not refuse a
  // 25-grain cell that the C = 5 power series covers, while a C between the two needs both.
  CellSizeLaw with_pole;
  with_pole.series = {{0.1, 0.0, CellSizeForm::converging, -30.0, 1.0, 40, 200, 1.0},
                      {0.1, 5.0, CellSizeForm::power, 0.31, 0.03, 20, 200, 1.0}};
  ASSERT_NO_THROW(with_pole.validate());
  EXPECT_NEAR(with_pole.factor(0.1, 5.0, 25, 40), std::pow(25.0 / 40.0, 0.31), round_off);
  EXPECT_TRUE(with_pole.covers(0.1, 5.0, 25));
  EXPECT_THROW(with_pole.factor(0.1, 2.5, 25, 40), std::invalid_argument);
  auto pole_inside = size_law;
  pole_inside.series[0].shape = -25.0;  // pole at 25 grains, above the smallest cell (20)
  EXPECT_THROW(pole_inside.validate(), std::invalid_argument);
}

// The saturating form D = D_∞/(1 + (ξ/N)^q) (I = 0.1, C = 0 over 20–400 grains): the factor by hand, its
// limits (the power law N^q well below ξ, converged well above), the error with the (ξ, q) correlation
// against central differences, validation, and a round trip of all three parameters through closure.json.
CellSizeSeries saturating_series() {
  CellSizeSeries s;
  s.inertial_number = 0.1;
  s.form = CellSizeForm::saturating;
  s.shape = 60.0;  // ξ [grains]
  s.shape_err = 20.0;
  s.exponent = 0.8;
  s.exponent_err = 0.15;
  s.shape_exponent_correlation = -0.9;
  s.grains_min = 20;
  s.grains_max = 400;
  return s;
}

TEST(CellSizeLaw, SaturatingSeriesConvergesAboveItsScale) {
  CellSizeLaw law;
  law.series = {saturating_series()};
  ASSERT_NO_THROW(law.validate());
  const auto& s = law.series[0];
  const double by_hand = (1.0 + std::pow(60.0 / 40.0, 0.8)) / (1.0 + std::pow(60.0 / 100.0, 0.8));
  EXPECT_NEAR(law.factor(0.1, 0.0, 100, 40), by_hand, round_off);
  // Far above ξ the factor stops growing: D(10^8)/D(40) = 1 + (ξ/40)^q, up to (1 + (ξ/40)^q)(ξ/10^8)^q
  // ≈ 2.5e-5.
  constexpr double converged_tolerance = 1e-4;
  EXPECT_NEAR(law.factor(0.1, 0.0, 1e8, 40), 1.0 + std::pow(1.5, 0.8), converged_tolerance);
  // Far below ξ it is the power law with exponent q: D(N)/D(2N) → 2^−q, with a relative correction
  // O((N/ξ)^q) ≈ 2e-4 at N = 10^−3 grains (a mathematical limit, not a physical cell).
  constexpr double power_regime_tolerance = 1e-3;
  EXPECT_NEAR(std::log(law.factor(0.1, 0.0, 1e-3, 2e-3)) / std::log(0.5), 0.8, power_regime_tolerance);

  // σ² = g_ξ² σ_ξ² + g_q² σ_q² + 2ρ g_ξ g_q σ_ξ σ_q with g from central differences of ln F.
  constexpr double step = 1e-6, difference_tolerance = 1e-7;
  auto log_factor_with = [&](double scale, double exponent) {
    auto shifted = s;
    shifted.shape = scale;
    shifted.exponent = exponent;
    return shifted.log_factor(100, 40);
  };
  const double g_scale = (log_factor_with(60.0 + step, 0.8) - log_factor_with(60.0 - step, 0.8)) / (2 * step);
  const double g_exponent =
      (log_factor_with(60.0, 0.8 + step) - log_factor_with(60.0, 0.8 - step)) / (2 * step);
  const double by_scale = g_scale * s.shape_err, by_exponent = g_exponent * s.exponent_err;
  const double expected =
      std::sqrt(by_scale * by_scale + by_exponent * by_exponent + 2 * -0.9 * by_scale * by_exponent);
  EXPECT_NEAR(s.log_factor_err(100, 40), expected, difference_tolerance);
  // The strong anticorrelation matters: without it the error would be larger.
  EXPECT_LT(s.log_factor_err(100, 40), std::hypot(by_scale, by_exponent));
  // Coverage follows the series a factor is made of: with a shorter C = 5 series beside it, 400 grains
  // are covered at C = 0 but not where the C = 5 series enters.
  auto two_series = law;
  two_series.series.push_back({0.1, 5.0, CellSizeForm::power, 0.23, 0.01, 20, 200, 1.3});
  ASSERT_NO_THROW(two_series.validate());
  EXPECT_TRUE(two_series.covers(0.1, 0.0, 400));
  EXPECT_FALSE(two_series.covers(0.1, 2.5, 400));
  EXPECT_TRUE(two_series.covers(0.1, 2.5, 200));
  EXPECT_FALSE(two_series.covers(0.1, 5.0, 300));
  EXPECT_NE(law.describe().find("saturating xi = 60"), std::string::npos) << law.describe();
  EXPECT_NE(law.describe().find("q = 0.8"), std::string::npos) << law.describe();

  for (const auto& [what, mutate] : std::vector<std::pair<std::string, void (*)(CellSizeSeries&)>>{
           {".shape", [](CellSizeSeries& bad) { bad.shape = 0.0; }},
           {".exponent", [](CellSizeSeries& bad) { bad.exponent = -0.5; }},
           {".exponent", [](CellSizeSeries& bad) { bad.exponent = 5.0; }},
           {".exponent_err", [](CellSizeSeries& bad) { bad.exponent_err = -1.0; }},
           {".correlation", [](CellSizeSeries& bad) { bad.shape_exponent_correlation = 1.5; }}}) {
    auto bad = law;
    mutate(bad.series[0]);
    try {
      bad.validate();
      ADD_FAILURE() << what << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("series[0]" + what + " = "), std::string::npos) << e.what();
    }
  }
}

TEST_F(ClosureFile, SaturatingCellSizeLawRoundTrips) {
  std::mt19937_64 rng(7);
  CalibrationOptions options;
  options.bootstrap_resamples = 0;
  auto cal = calibrate(testing::synthetic_sweep(testing::TrueLaw{}, testing::SweepDesign{}, rng), options);
  CellSizeLaw size_law;
  size_law.series = {saturating_series()};
  size_law.source = "test";
  cal.cell_size_law = size_law;
  auto law = load_closure(write("saturating.json", closure_json_text(cal)),
                          ClosureLawChoice::calibrated_paper_exponents);
  const auto* calibrated = dynamic_cast<CalibratedDiffusivity*>(law.get());
  ASSERT_NE(calibrated, nullptr);
  const auto& read_back = calibrated->parameters().cell_size_law->series.at(0);
  EXPECT_EQ(read_back.form, CellSizeForm::saturating);
  EXPECT_DOUBLE_EQ(read_back.shape, 60.0);
  EXPECT_DOUBLE_EQ(read_back.shape_err, 20.0);
  EXPECT_DOUBLE_EQ(read_back.grains_max, 400.0);
  EXPECT_DOUBLE_EQ(read_back.exponent, 0.8);
  EXPECT_DOUBLE_EQ(read_back.exponent_err, 0.15);
  EXPECT_DOUBLE_EQ(read_back.shape_exponent_correlation, -0.9);
  // A saturating series without its exponent is incomplete, and the message names the key.
  auto doc = nlohmann::json::parse(closure_json_text(cal));
  doc["cell_size_law"]["series"][0].erase("exponent");
  try {
    load_closure(write("incomplete.json", doc.dump()), ClosureLawChoice::calibrated_paper_exponents);
    ADD_FAILURE() << "saturating series without exponent accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("series[0].exponent' is missing"), std::string::npos) << e.what();
  }
}

TEST_F(ClosureFile, CellSizeLawCarriesDToAnotherCell) {
  const auto size_law = two_level_size_law();
  std::mt19937_64 rng(5);
  CalibrationOptions options;
  options.bootstrap_resamples = 0;
  auto cal = calibrate(testing::synthetic_sweep(testing::TrueLaw{}, testing::SweepDesign{}, rng), options);
  cal.cell_size_law = size_law;
  const auto path = write("sized.json", closure_json_text(cal));
  auto law = load_closure(path, ClosureLawChoice::calibrated_paper_exponents);
  auto* calibrated = dynamic_cast<CalibratedDiffusivity*>(law.get());
  ASSERT_NE(calibrated, nullptr);
  ASSERT_TRUE(calibrated->parameters().cell_size_law.has_value());
  const auto& read_back = *calibrated->parameters().cell_size_law;
  ASSERT_EQ(read_back.series.size(), 3u);
  EXPECT_EQ(read_back.series[0].form, CellSizeForm::converging);
  EXPECT_DOUBLE_EQ(read_back.series[2].shape, 0.31);
  const auto state = dem_state(0.1, 2.0);
  const double in_calibration_cell = law->diffusivity(state);
  law.release();
  const CellSizeScaledDiffusivity scaled(std::unique_ptr<CalibratedDiffusivity>(calibrated), 100.0);
  // The synthetic sweep's cell is 40x40: N/N_cal = 2.5, p(C = 2) = 0.43 + 0.4 (0.31 − 0.43) at I = 0.1.
  EXPECT_NEAR(scaled.diffusivity(state), in_calibration_cell * std::pow(2.5, 0.43 - 0.4 * 0.12),
              round_off * in_calibration_cell);

  // A closure written before the law depended on I (one power exponent per C, one range of cells)
  // still reads, as power-law series.
  auto legacy = nlohmann::json::parse(closure_json_text(cal));
  legacy["cell_size_law"] = nlohmann::json::parse(
      R"({"exponents": [{"C": 0.0, "I": 0.1, "p": 0.43, "p_err": 0.02}], "grains": [20, 140], "source": "old"})");
  auto old_law =
      load_closure(write("legacy.json", legacy.dump()), ClosureLawChoice::calibrated_paper_exponents);
  const auto* old_calibrated = dynamic_cast<CalibratedDiffusivity*>(old_law.get());
  ASSERT_NE(old_calibrated, nullptr);
  const auto& old_size_law = *old_calibrated->parameters().cell_size_law;
  ASSERT_EQ(old_size_law.series.size(), 1u);
  EXPECT_EQ(old_size_law.series[0].form, CellSizeForm::power);
  EXPECT_NEAR(old_size_law.factor(0.02, 0.0, 100, 40), std::pow(2.5, 0.43), round_off);

  // A closure without the law cannot be carried, and says how to give it one.
  cal.cell_size_law.reset();
  auto plain =
      load_closure(write("plain.json", closure_json_text(cal)), ClosureLawChoice::calibrated_paper_exponents);
  auto* plain_calibrated = dynamic_cast<CalibratedDiffusivity*>(plain.get());
  plain.release();
  try {
    CellSizeScaledDiffusivity(std::unique_ptr<CalibratedDiffusivity>(plain_calibrated), 100.0);
    ADD_FAILURE() << "a closure without cell_size_law was carried to another cell";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--cell-size-law"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace granmix::closure
