#pragma once
// The mixing width of the red/blue shear cell (DESIGN.md §3, paper Figure 1): one definition shared by
// the DEM and the continuum model, so their widths can be laid over each other.
//
// Profile: the red fraction c over N equal bins of y/L_y in [0, 1), periodic in y; initially red in
// y < L_y/2, so there are two interfaces (near y = 0 ≡ L_y and near y = L_y/2). The fitted model is the
// bin-averaged periodic erf profile of those two interfaces, summed over periodic images:
//   c(y) = Σ_n ½[erf((y − y_lo + nL_y)/(√2σ)) − erf((y − y_hi + nL_y)/(√2σ))],
// which is the exact solution of Fickian spreading with σ² = 2Dt. Fitted: σ, y_lo, y_hi.
#include <cstddef>
#include <span>
#include <vector>

namespace granmix::common {

struct MixingWidthFit {
  double sigma2 = 0.0;           // σ² [length², unit of the height passed in]
  double lower_interface = 0.0;  // y_lo [length]
  double upper_interface = 0.0;  // y_hi [length]
  double rms_residual = 0.0;     // RMS of (model − profile) over the bins [-]
  int iterations = 0;            // Levenberg–Marquardt iterations of the best start
  // The last step changed the parameters or the cost by less than the tolerance, or no downhill step
  // was left and the Gauss–Newton step promised no decrease: a minimum, not a stalled or capped fit.
  bool converged = false;
};

// Bin averages of the periodic two-interface erf model over `bins` bins of [0, height).
// sigma = 0 gives the sharp step.
std::vector<double> periodic_erf_profile(std::size_t bins, double height, double sigma, double lower_interface,
                                         double upper_interface);

// Least-squares fit (Levenberg–Marquardt on log σ, y_lo, y_hi) of the model to a red-fraction profile.
// Throws std::invalid_argument for fewer than 4 bins, a non-positive height or values outside [0, 1]
// by more than `profile_value_slack`.
// `lower_start` is where the fit looks for y_lo first (the red band of a colouring starts there and is
// half the height wide; 0 for the paper's colouring).
MixingWidthFit fit_mixing_width(std::span<const double> red_fraction, double height,
                                double lower_start = 0.0);

// Tolerance on red-fraction values outside [0, 1] (round-off of a solver, not data errors).
inline constexpr double profile_value_slack = 1e-6;

// Population variance of the bin values (equal-width bins, so equal weights).
double profile_variance(std::span<const double> red_fraction);

// Variance mixing index M = 1 − var(c)/var(c0): 0 unmixed, 1 fully mixed. var(c0) = 1/4 for the
// half-red initial step.
double variance_mixing_index(std::span<const double> red_fraction, double initial_variance);

}  // namespace granmix::common
