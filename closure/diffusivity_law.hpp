#pragma once
// The diffusivity law interface: the only way the continuum model sees the shear-induced
// diffusivity D. A law is a pure function of the local flow state. The calibrated cluster law of the
// paper (eq 10, D = d²γ̇ α²β / I^0.75) implements this interface in its own header; the two laws here
// are the comparison baselines. Units: everything in the DEM units of DESIGN.md §1 (d, ρ, P = 1, so
// t_i = 1); D comes out in d²/t_i, i.e. D/(γ̇d²) = D/I when γ̇ = I.
#include <string>

namespace granmix::closure {

// Local state of the flow at one point, in DEM units.
struct LocalFlowState {
  double shear_rate = 0.0;       // γ̇ [1/t_i]
  double pressure = 1.0;         // P [P]
  double grain_diameter = 1.0;   // d [d]
  double density = 1.0;          // grain density ρ [ρ]
  double cohesion_number = 0.0;  // C = f0/(P d²) [-]

  // Inertial number I = γ̇ d sqrt(ρ/P) [-].
  double inertial_number() const;
  // Throws std::invalid_argument naming the field, its value and the valid range.
  void validate() const;
};

class DiffusivityLaw {
 public:
  virtual ~DiffusivityLaw() = default;
  // D [d²/t_i] at the given state (the state is validated by the law).
  virtual double diffusivity(const LocalFlowState& state) const = 0;
  // Short human-readable name with coefficients, written into outputs.
  virtual std::string name() const = 0;
};

// D independent of the flow state (a verification baseline).
class ConstantDiffusivity final : public DiffusivityLaw {
 public:
  explicit ConstantDiffusivity(double diffusivity);  // D > 0 [d²/t_i]
  double diffusivity(const LocalFlowState& state) const override;
  std::string name() const override;
  double value() const { return diffusivity_; }

 private:
  double diffusivity_;
};

// Bagnold scaling D = b d² γ̇ (paper eq 1).
class BagnoldDiffusivity final : public DiffusivityLaw {
 public:
  // b = 0.042 is the constant used in continuum segregation models (paper, §1).
  static constexpr double segregation_model_coefficient = 0.042;
  explicit BagnoldDiffusivity(double coefficient = segregation_model_coefficient);  // b > 0
  double diffusivity(const LocalFlowState& state) const override;
  std::string name() const override;
  double coefficient() const { return coefficient_; }

 private:
  double coefficient_;
};

}  // namespace granmix::closure
