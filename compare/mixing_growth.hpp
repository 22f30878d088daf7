#pragma once
// The mixing diffusivity from the growth of the mixing width, σ²(t) = σ0² + 2Dt (Fick), used to
// compare DEM and continuum on the same footing (DESIGN.md §3). DEM widths are noisy and start
// ballistically (Δ ∝ τ² for τ ≲ Ψ), so the fit is restricted to a window after the ballistic start.
#include <span>

namespace granmix::compare {

struct MixingGrowthFit {
  double diffusivity = 0.0;        // D [length²/time, units of the inputs]
  double diffusivity_err = 0.0;    // standard error from the spread of sub-window slopes
  double intercept = 0.0;          // σ0² of the fitted line
  double window_start = 0.0;       // [time]
  double window_end = 0.0;         // [time]
  int points = 0;
};

// Sub-windows whose slopes give the error: increments of a diffusive width are nearly independent,
// so the spread of the slopes of consecutive fifths of the window measures the slope's uncertainty.
inline constexpr int growth_error_subwindows = 5;

// Least-squares line through (time, σ²) on [window_start, window_end]; D = slope/2. Throws
// std::invalid_argument with fewer than 2 × growth_error_subwindows points in the window.
MixingGrowthFit fit_mixing_growth(std::span<const double> time, std::span<const double> sigma2,
                                  double window_start, double window_end);

// Where Fickian (linear-in-time) spreading begins: the first lag τ at which the local exponent
// d ln Δ / d ln τ of a mean-square displacement drops below `max_exponent` (1.1 by default;
// ballistic motion gives 2, diffusion 1). The crossover is monotonic; the exponent's later noise at
// long lags (few independent origins) is not allowed to move the onset. Returns the last lag if the
// exponent never drops below the threshold.
double fickian_onset(std::span<const double> lags, std::span<const double> msd, double max_exponent = 1.1);

}  // namespace granmix::compare
