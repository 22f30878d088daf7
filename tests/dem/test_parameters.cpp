// Parameter validation and the JSON form of the resolved inputs.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "dem/parameters_json.hpp"

using namespace granmix::dem;

TEST(Parameters, DefaultsAreThePapersAndValid) {
  const ShearCellParameters params;
  EXPECT_NO_THROW(params.validate());
  EXPECT_EQ(params.normal_stiffness, 1e4);
  EXPECT_EQ(params.restitution, 0.5);
  EXPECT_EQ(params.friction, 0.5);
  EXPECT_EQ(params.stiffness_ratio, 0.5);
  EXPECT_EQ(params.diameter_min, 0.8);
  EXPECT_EQ(params.diameter_max, 1.2);
  // t_c of the 0.8d pair ≈ 0.016 t_i (DESIGN.md §1).
  EXPECT_NEAR(derive(params).contact_time_min, 0.0161, 0.0002);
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
