#include "dem/diffusion_analysis.hpp"

#include <cmath>
#include <stdexcept>

namespace granmix::dem {

CorrelationIntegral integrate_to_first_zero(std::span<const double> lags,
                                            std::span<const double> correlation) {
  if (lags.size() != correlation.size() || lags.empty())
    throw std::invalid_argument(
        "integrate_to_first_zero: lags and correlation must be non-empty and of equal length");
  CorrelationIntegral result;
  result.cutoff = lags.front();
  for (std::size_t k = 1; k < lags.size(); ++k) {
    const double c0 = correlation[k - 1], c1 = correlation[k];
    const double width = lags[k] - lags[k - 1];
    if (c1 <= 0.0) {
      // Crossing between the two lags: integrate the positive triangle/trapezoid up to it.
      const double fraction = c0 > 0.0 ? c0 / (c0 - c1) : 0.0;
      result.integral += 0.5 * c0 * fraction * width;
      result.cutoff = lags[k - 1] + fraction * width;
      result.reached_zero = true;
      return result;
    }
    result.integral += 0.5 * (c0 + c1) * width;
    result.cutoff = lags[k];
  }
  return result;
}

double einstein_diffusivity(std::span<const double> lags, std::span<const double> msd, double window_start,
                            double window_end) {
  double n = 0, st = 0, sm = 0, stt = 0, stm = 0;
  for (std::size_t k = 0; k < lags.size() && k < msd.size(); ++k) {
    if (lags[k] < window_start || lags[k] > window_end || !std::isfinite(msd[k])) continue;
    n += 1;
    st += lags[k];
    sm += msd[k];
    stt += lags[k] * lags[k];
    stm += lags[k] * msd[k];
  }
  if (n < 2) throw std::invalid_argument("einstein_diffusivity: fewer than 2 lags in the fit window");
  const double slope = (n * stm - st * sm) / (n * stt - st * st);
  return 0.5 * slope;
}

BlockEstimate block_estimate(std::span<const double> values) {
  BlockEstimate e;
  double sum = 0, sum_sq = 0;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    ++e.blocks;
    sum += v;
    sum_sq += v * v;
  }
  if (e.blocks == 0) return e;
  e.mean = sum / e.blocks;
  if (e.blocks > 1) {
    const double variance = (sum_sq - e.blocks * e.mean * e.mean) / (e.blocks - 1);
    e.error = std::sqrt(std::max(variance, 0.0) / e.blocks);
  }
  return e;
}

}  // namespace granmix::dem
