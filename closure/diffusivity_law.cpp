#include "closure/diffusivity_law.hpp"

#include "common/number_format.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace granmix::closure {

namespace {
std::string number(double value) { return common::format_number(value, 17); }
void require_positive(const char* key, double value) {
  if (!(value > 0.0) || !std::isfinite(value))
    throw std::invalid_argument(std::string(key) + " = " + number(value) + " is invalid; valid range: > 0");
}
}  // namespace

double LocalFlowState::inertial_number() const {
  return shear_rate * grain_diameter * std::sqrt(density / pressure);
}

void LocalFlowState::validate() const {
  if (!(shear_rate >= 0.0) || !std::isfinite(shear_rate))
    throw std::invalid_argument("shear_rate = " + number(shear_rate) + " is invalid; valid range: >= 0");
  require_positive("pressure", pressure);
  require_positive("grain_diameter", grain_diameter);
  require_positive("density", density);
  if (!(cohesion_number >= 0.0) || !std::isfinite(cohesion_number))
    throw std::invalid_argument("cohesion_number = " + number(cohesion_number) +
                                " is invalid; valid range: >= 0");
}

ConstantDiffusivity::ConstantDiffusivity(double diffusivity) : diffusivity_(diffusivity) {
  require_positive("diffusivity", diffusivity);
}

double ConstantDiffusivity::diffusivity(const LocalFlowState& state) const {
  state.validate();
  return diffusivity_;
}

std::string ConstantDiffusivity::name() const { return "constant D = " + number(diffusivity_) + " d^2/t_i"; }

BagnoldDiffusivity::BagnoldDiffusivity(double coefficient) : coefficient_(coefficient) {
  require_positive("bagnold coefficient b", coefficient);
}

double BagnoldDiffusivity::diffusivity(const LocalFlowState& state) const {
  state.validate();
  return coefficient_ * state.grain_diameter * state.grain_diameter * state.shear_rate;
}

std::string BagnoldDiffusivity::name() const { return "Bagnold D = " + number(coefficient_) + " d^2 gamma_dot"; }

}  // namespace granmix::closure
