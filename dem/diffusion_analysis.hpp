#pragma once
// From correlation curves to diffusivities (paper eqs 5–7), as pure functions so they can be tested
// on synthetic signals.
#include <span>
#include <vector>

namespace granmix::dem {

// Ψ = ∫ C(τ) dτ of a normalised autocorrelation (C(0) = 1), trapezoid rule on the (non-uniform)
// multiple-tau lags, integrated up to the first zero crossing of C (linearly interpolated); if C never
// crosses zero, up to the last lag (and `reached_zero` is false). Eq 5.
struct CorrelationIntegral {
  double integral = 0.0;  // [time unit of `lags`]
  double cutoff = 0.0;    // lag where integration stopped
  bool reached_zero = false;
};
CorrelationIntegral integrate_to_first_zero(std::span<const double> lags,
                                            std::span<const double> correlation);

// Least-squares line Δ(τ) = 2Dτ + c through the points with window_start ≤ τ ≤ window_end; returns D
// (eq 6, the Einstein relation's long-time slope). Throws if fewer than 2 points fall in the window.
double einstein_diffusivity(std::span<const double> lags, std::span<const double> msd, double window_start,
                            double window_end);

// Mean and standard error of block estimates (NaN blocks skipped); error 0 with fewer than 2 blocks.
struct BlockEstimate {
  double mean = 0.0;
  double error = 0.0;
  int blocks = 0;
};
BlockEstimate block_estimate(std::span<const double> values);

}  // namespace granmix::dem
