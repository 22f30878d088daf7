// The diffusivity-law interface the continuum model takes D through (closure/diffusivity_law.hpp).
#include <gtest/gtest.h>

#include <memory>

#include "closure/diffusivity_law.hpp"

namespace granmix::closure {
namespace {

TEST(DiffusivityLaw, BagnoldIsCoefficientTimesShearRateTimesDiameterSquared) {
  const BagnoldDiffusivity law;  // b = 0.042
  LocalFlowState state;
  state.shear_rate = 0.1;
  state.grain_diameter = 2.0;
  EXPECT_DOUBLE_EQ(law.diffusivity(state), 0.042 * 4.0 * 0.1);
  EXPECT_DOUBLE_EQ(state.inertial_number(), 0.2);
  EXPECT_THROW(BagnoldDiffusivity(0.0), std::invalid_argument);
  EXPECT_THROW(BagnoldDiffusivity(-0.01), std::invalid_argument);
}

TEST(DiffusivityLaw, ConstantLawIgnoresTheStateButValidatesIt) {
  const std::unique_ptr<DiffusivityLaw> law = std::make_unique<ConstantDiffusivity>(0.5);
  LocalFlowState state;
  state.shear_rate = 0.3;
  EXPECT_DOUBLE_EQ(law->diffusivity(state), 0.5);
  state.pressure = -1.0;
  EXPECT_THROW(law->diffusivity(state), std::invalid_argument);
  EXPECT_THROW(ConstantDiffusivity(0.0), std::invalid_argument);
}

}  // namespace
}  // namespace granmix::closure
