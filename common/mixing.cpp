#include "common/mixing.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

namespace granmix::common {

namespace {

// Antiderivative of erf: ∫ erf(z) dz = z erf(z) + exp(−z²)/√π.
double erf_antiderivative(double z) { return z * std::erf(z) + std::exp(-z * z) / std::sqrt(std::numbers::pi); }

// Mean of ½ erf((y − y0)/s) over [a, b]; s = 0 gives the step ½ sign(y − y0).
double bin_mean_half_erf(double a, double b, double y0, double s) {
  if (s <= 0.0) {
    const double above = std::clamp(b - std::max(a, y0), 0.0, b - a);
    return 0.5 * (2.0 * above - (b - a)) / (b - a);
  }
  return 0.5 * s * (erf_antiderivative((b - y0) / s) - erf_antiderivative((a - y0) / s)) / (b - a);
}

// Periodic images needed so that the omitted terms are below double precision: erf saturates to
// round-off 8 widths from its centre.
constexpr double erf_saturation_widths = 8.0;

// Levenberg–Marquardt controls. The damping starts small (Gauss–Newton near the optimum) and is
// multiplied/divided by 10 on rejected/accepted steps, the textbook schedule (Nocedal & Wright §10.3).
constexpr int max_iterations = 200;
constexpr double initial_damping = 1e-3;
constexpr double damping_factor = 10.0;
constexpr double step_tolerance = 1e-12;       // relative parameter change that counts as converged
constexpr double derivative_step = 1e-7;       // central-difference step, relative to parameter scale
// Starting widths, fractions of the height: sharp, intermediate and wide profiles; the best fit wins,
// which keeps the fit from stalling on the flat branch at large σ.
constexpr std::array<double, 4> starting_width_fractions = {0.005, 0.03, 0.1, 0.25};
// σ above this fraction of the height means the profile is flat (its first Fourier mode is damped by
// exp(−2π² 0.5²) < 1e-2): the width is no longer measurable, and the fit stops growing it there.
constexpr double max_width_fraction = 0.5;

struct Model {
  std::size_t bins;
  double height;
  std::vector<double> evaluate(const std::array<double, 3>& p) const {
    return periodic_erf_profile(bins, height, std::exp(p[0]), p[1], p[2]);
  }
};

double sum_of_squares(const std::vector<double>& model, std::span<const double> data) {
  double sum = 0.0;
  for (std::size_t k = 0; k < data.size(); ++k) sum += (model[k] - data[k]) * (model[k] - data[k]);
  return sum;
}

// Solves the 3x3 symmetric system A x = b by Gaussian elimination with partial pivoting.
bool solve3(std::array<std::array<double, 3>, 3> a, std::array<double, 3> b, std::array<double, 3>& x) {
  for (int col = 0; col < 3; ++col) {
    int pivot = col;
    for (int r = col + 1; r < 3; ++r)
      if (std::abs(a[r][col]) > std::abs(a[pivot][col])) pivot = r;
    if (a[pivot][col] == 0.0) return false;
    std::swap(a[col], a[pivot]);
    std::swap(b[col], b[pivot]);
    for (int r = col + 1; r < 3; ++r) {
      const double factor = a[r][col] / a[col][col];
      for (int c = col; c < 3; ++c) a[r][c] -= factor * a[col][c];
      b[r] -= factor * b[col];
    }
  }
  for (int r = 2; r >= 0; --r) {
    double sum = b[r];
    for (int c = r + 1; c < 3; ++c) sum -= a[r][c] * x[c];
    x[r] = sum / a[r][r];
  }
  return true;
}

MixingWidthFit fit_from(const Model& model, std::span<const double> data, std::array<double, 3> p) {
  const double log_sigma_max = std::log(max_width_fraction * model.height);
  std::vector<double> current = model.evaluate(p);
  double cost = sum_of_squares(current, data);
  double damping = initial_damping;
  MixingWidthFit fit;
  const std::array<double, 3> scale = {1.0, model.height, model.height};
  for (int iteration = 1; iteration <= max_iterations; ++iteration) {
    fit.iterations = iteration;
    // Central-difference Jacobian of the model.
    std::array<std::vector<double>, 3> jacobian;
    for (int q = 0; q < 3; ++q) {
      const double h = derivative_step * scale[q];
      auto plus = p, minus = p;
      plus[q] += h;
      minus[q] -= h;
      const auto model_plus = model.evaluate(plus);
      const auto model_minus = model.evaluate(minus);
      jacobian[q].resize(data.size());
      for (std::size_t k = 0; k < data.size(); ++k) jacobian[q][k] = (model_plus[k] - model_minus[k]) / (2 * h);
    }
    std::array<std::array<double, 3>, 3> normal{};
    std::array<double, 3> gradient{};
    for (int q = 0; q < 3; ++q) {
      for (std::size_t k = 0; k < data.size(); ++k) gradient[q] -= jacobian[q][k] * (current[k] - data[k]);
      for (int r = 0; r < 3; ++r)
        for (std::size_t k = 0; k < data.size(); ++k) normal[q][r] += jacobian[q][k] * jacobian[r][k];
    }
    bool accepted = false;
    std::array<double, 3> step{};
    while (!accepted && damping < 1e12) {
      auto damped = normal;
      for (int q = 0; q < 3; ++q) damped[q][q] += damping * std::max(normal[q][q], 1e-300);
      if (!solve3(damped, gradient, step)) {
        damping *= damping_factor;
        continue;
      }
      auto trial = p;
      for (int q = 0; q < 3; ++q) trial[q] += step[q];
      trial[0] = std::min(trial[0], log_sigma_max);
      const auto trial_model = model.evaluate(trial);
      const double trial_cost = sum_of_squares(trial_model, data);
      if (trial_cost <= cost) {
        accepted = true;
        p = trial;
        current = trial_model;
        const bool small_change = cost - trial_cost <= std::numeric_limits<double>::epsilon() * cost;
        cost = trial_cost;
        damping = std::max(damping / damping_factor, 1e-12);
        double relative_step = 0.0;
        for (int q = 0; q < 3; ++q) relative_step = std::max(relative_step, std::abs(step[q]) / scale[q]);
        if (relative_step < step_tolerance || small_change) fit.converged = true;
      } else {
        damping *= damping_factor;
      }
    }
    if (!accepted || fit.converged) {
      fit.converged = fit.converged || !accepted;  // no downhill step left: a (local) minimum
      break;
    }
  }
  const double sigma = std::exp(p[0]);
  fit.sigma2 = sigma * sigma;
  fit.lower_interface = p[1];
  fit.upper_interface = p[2];
  fit.rms_residual = std::sqrt(cost / static_cast<double>(data.size()));
  return fit;
}

}  // namespace

std::vector<double> periodic_erf_profile(std::size_t bins, double height, double sigma, double lower_interface,
                                         double upper_interface) {
  const double s = std::sqrt(2.0) * sigma;
  const int images = 2 + static_cast<int>(std::ceil(erf_saturation_widths * sigma / height));
  const double bin = height / static_cast<double>(bins);
  std::vector<double> profile(bins, 0.0);
  for (std::size_t k = 0; k < bins; ++k) {
    const double a = bin * static_cast<double>(k);
    const double b = a + bin;
    double value = 0.0;
    for (int n = -images; n <= images; ++n) {
      const double shift = n * height;
      value += bin_mean_half_erf(a, b, lower_interface + shift, s) - bin_mean_half_erf(a, b, upper_interface + shift, s);
    }
    profile[k] = value;
  }
  return profile;
}

MixingWidthFit fit_mixing_width(std::span<const double> red_fraction, double height) {
  constexpr std::size_t min_bins = 4;  // three parameters need more data points than that
  if (red_fraction.size() < min_bins)
    throw std::invalid_argument("mixing profile bins = " + std::to_string(red_fraction.size()) +
                                " is invalid; valid range: >= 4");
  if (!(height > 0.0)) throw std::invalid_argument("mixing profile height must be > 0");
  for (double value : red_fraction)
    if (!(value >= -profile_value_slack && value <= 1.0 + profile_value_slack))
      throw std::invalid_argument("mixing profile value " + std::to_string(value) +
                                  " is invalid; valid range: [0, 1]");
  const Model model{red_fraction.size(), height};
  MixingWidthFit best;
  best.rms_residual = std::numeric_limits<double>::infinity();
  for (double fraction : starting_width_fractions) {
    const auto fit = fit_from(model, red_fraction, {std::log(fraction * height), 0.0, 0.5 * height});
    if (fit.rms_residual < best.rms_residual) best = fit;
  }
  return best;
}

double profile_variance(std::span<const double> red_fraction) {
  if (red_fraction.empty()) return 0.0;
  double mean = 0.0;
  for (double value : red_fraction) mean += value;
  mean /= static_cast<double>(red_fraction.size());
  double variance = 0.0;
  for (double value : red_fraction) variance += (value - mean) * (value - mean);
  return variance / static_cast<double>(red_fraction.size());
}

double variance_mixing_index(std::span<const double> red_fraction, double initial_variance) {
  if (!(initial_variance > 0.0))
    throw std::invalid_argument("initial profile variance must be > 0 (an unmixed initial profile)");
  return 1.0 - profile_variance(red_fraction) / initial_variance;
}

}  // namespace granmix::common
