#include "compare/mixing_growth.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace granmix::compare {

namespace {
struct Line {
  double slope = 0, intercept = 0;
  int points = 0;
};
Line fit_line(std::span<const double> x, std::span<const double> y, double lo, double hi) {
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    if (x[k] < lo || x[k] > hi || !std::isfinite(y[k])) continue;
    n += 1;
    sx += x[k];
    sy += y[k];
    sxx += x[k] * x[k];
    sxy += x[k] * y[k];
  }
  Line line;
  line.points = static_cast<int>(n);
  const double denominator = n * sxx - sx * sx;
  if (n < 2 || denominator <= 0) return line;
  line.slope = (n * sxy - sx * sy) / denominator;
  line.intercept = (sy - line.slope * sx) / n;
  return line;
}
}  // namespace

MixingGrowthFit fit_mixing_growth(std::span<const double> time, std::span<const double> sigma2, double window_start,
                                  double window_end) {
  if (time.size() != sigma2.size()) throw std::invalid_argument("fit_mixing_growth: time and sigma2 differ in length");
  if (!(window_end > window_start)) throw std::invalid_argument("fit_mixing_growth: empty fit window");
  const Line all = fit_line(time, sigma2, window_start, window_end);
  if (all.points < 2 * growth_error_subwindows)
    throw std::invalid_argument("fit_mixing_growth: only " + std::to_string(all.points) +
                                " widths in the fit window; need at least " + std::to_string(2 * growth_error_subwindows));
  MixingGrowthFit fit;
  fit.diffusivity = 0.5 * all.slope;
  fit.intercept = all.intercept;
  fit.window_start = window_start;
  fit.window_end = window_end;
  fit.points = all.points;
  std::vector<double> slopes;
  const double width = (window_end - window_start) / growth_error_subwindows;
  for (int k = 0; k < growth_error_subwindows; ++k) {
    const Line part = fit_line(time, sigma2, window_start + k * width, window_start + (k + 1) * width);
    if (part.points >= 2) slopes.push_back(0.5 * part.slope);
  }
  if (slopes.size() >= 2) {
    double mean = 0, sq = 0;
    for (double s : slopes) mean += s / static_cast<double>(slopes.size());
    for (double s : slopes) sq += (s - mean) * (s - mean);
    // With independent increments (a diffusing width), the slope over a window of length w has variance
    // ∝ 1/w, so one of K sub-windows scatters √K times more than the whole window: error = spread/√K.
    // (White measurement noise would give spread/K^1.5; the larger, conservative value is used.)
    const double spread = std::sqrt(sq / static_cast<double>(slopes.size() - 1));
    fit.diffusivity_err = spread / std::sqrt(static_cast<double>(slopes.size()));
  }
  return fit;
}

double fickian_onset(std::span<const double> lags, std::span<const double> msd, double max_exponent) {
  if (lags.size() != msd.size() || lags.size() < 3) throw std::invalid_argument("fickian_onset: need >= 3 lags");
  // Local exponents between consecutive positive lags.
  std::vector<double> lag_mid, exponent;
  for (std::size_t k = 1; k < lags.size(); ++k) {
    if (lags[k - 1] <= 0 || msd[k - 1] <= 0 || msd[k] <= 0) continue;
    lag_mid.push_back(std::sqrt(lags[k] * lags[k - 1]));
    exponent.push_back(std::log(msd[k] / msd[k - 1]) / std::log(lags[k] / lags[k - 1]));
  }
  for (std::size_t k = 0; k < exponent.size(); ++k)
    if (exponent[k] < max_exponent) return lag_mid[k];
  return lags.back();
}

}  // namespace granmix::compare
