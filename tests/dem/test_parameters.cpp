// Parameter validation and the JSON form of the resolved inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

#include "dem/parameters_json.hpp"

using namespace granmix::dem;

// The defaults are valid and give what DESIGN.md §1 derives for the paper's law: t_c of the 0.8 d pair ≈
// 0.016 t_i, a time step of t_c/25, and a dashpot whose damping ratio returns the restitution through
// the free damped oscillator's e = exp(−πζ/√(1 − ζ²)) (the inverse of the map the code uses). The cell
// of 40x40 grains is about square at the flowing packing fraction (L_x within 5% of √(N⟨A⟩/φ) for
// φ = 0.75..0.82, the range the reference calibration measured).
TEST(Parameters, DefaultsAreValidAndGiveTheDesignsContact) {
  const ShearCellParameters params;
  EXPECT_NO_THROW(params.validate());
  const auto d = derive(params);
  EXPECT_NEAR(d.contact_time_min, 0.0161, 0.0002);
  EXPECT_DOUBLE_EQ(d.time_step, d.contact_time_min / params.steps_per_contact_time);
  const double zeta = d.damping_ratio;
  EXPECT_NEAR(std::exp(-std::numbers::pi * zeta / std::sqrt(1.0 - zeta * zeta)), params.restitution, 1e-12);
  const double a = params.diameter_min, b = params.diameter_max;
  const double mean_area = std::numbers::pi / 4.0 * (a * a + a * b + b * b) / 3.0;  // ⟨πd²/4⟩, d ~ U[a, b]
  for (double phi : {0.75, 0.82}) {
    const double square_side = std::sqrt(params.grains_x * params.grains_y * mean_area / phi);
    EXPECT_NEAR(d.length_x, square_side, 0.05 * square_side) << phi;
  }
}

TEST(Parameters, JsonRoundTripKeepsEveryKey) {
  ShearCellParameters params;
  params.grains_x = 17;
  params.inertial_number = 0.03;
  params.cohesion_number = 7.5;
  params.friction_cap = FrictionCap::total;
  params.seed = 123456789012345ULL;
  const auto json = to_json(params);
  EXPECT_EQ(json.size(), parameter_keys().size());
  const auto back = parameters_from_json(json);
  EXPECT_EQ(to_json(back), json);
  EXPECT_EQ(back.friction_cap, FrictionCap::total);
  EXPECT_EQ(json["friction_cap"], "total");
}

TEST(Parameters, BadValuesNameKeyValueAndRange) {
  auto expect_message = [](ShearCellParameters params, const std::string& key) {
    try {
      params.validate();
      FAIL() << key << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("valid"), std::string::npos) << e.what();
    }
  };
  ShearCellParameters p;
  p.inertial_number = 0.0;
  expect_message(p, "inertial_number");
  p = {};
  p.cohesion_number = -1;
  expect_message(p, "cohesion_number");
  p = {};
  p.grains_y = 3;
  expect_message(p, "grains_y");
  p = {};
  p.measure_strain = 0;
  expect_message(p, "measure_strain");
  p = {};
  p.barostat_time = 1.0;  // below the explicit-update stability bound
  expect_message(p, "barostat_time");
  EXPECT_THROW(parameters_from_json(nlohmann::json{{"no_such_key", 1}}), std::invalid_argument);
  EXPECT_THROW(parameters_from_json(nlohmann::json{{"grains_x", "forty"}}), std::invalid_argument);
  EXPECT_THROW(parameters_from_json(nlohmann::json{{"seed", -4}}), std::invalid_argument);
}
