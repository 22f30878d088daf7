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

// Periodic images needed so that the omitted terms are below double precision: erf saturates to
// round-off 8 widths from its centre.
constexpr double erf_saturation_widths = 8.0;
// |z| beyond which erf(z) = ±1 and exp(−z²) = 0 in double precision (erfc(6) ≈ 2e-17): the edge terms
// are then exact without calling erf or exp.
constexpr double erf_saturated_argument = 6.0;

// Levenberg–Marquardt controls. The damping starts small (Gauss–Newton near the optimum) and is
// multiplied/divided by 10 on rejected/accepted steps, the textbook schedule (Nocedal & Wright §10.3).
constexpr int max_iterations = 200;
constexpr double initial_damping = 1e-3;
constexpr double damping_factor = 10.0;
constexpr double max_damping = 1e12;
constexpr double step_tolerance = 1e-12;  // relative parameter change that counts as converged
// With no downhill step left, the fit counts as converged when the Gauss–Newton step would lower the
// cost by less than this fraction (round-off of a cost summed over ~100 bins is ~1e-14 of it).
constexpr double predicted_decrease_tolerance = 1e-10;
// Starting widths, fractions of the height: sharp, intermediate and wide profiles; the best fit wins,
// which keeps the fit from stalling on the flat branch at large σ.
constexpr std::array<double, 4> starting_width_fractions = {0.005, 0.03, 0.1, 0.25};
// σ above this fraction of the height means the profile is flat (its first Fourier mode is damped by
// exp(−2π² 0.5²) < 1e-2): the width is no longer measurable, and the fit stops growing it there.
constexpr double max_width_fraction = 0.5;

// The model c_k(log σ, y_lo, y_hi) over the bins and its derivatives with respect to the three
// parameters. With s = √2σ and z = (e − y0)/s at a bin edge e, the bin mean of ½ erf((y − y0)/s) over
// [a, b] is ½ s [F(z_b) − F(z_a)]/(b − a) with F(z) = z erf z + exp(−z²)/√π (F' = erf), so
//   ∂/∂y0 = ½ [erf z_a − erf z_b]/(b − a),   ∂/∂s = ½ [exp(−z_b²) − exp(−z_a²)]/(√π (b − a)),
// and ∂s/∂ log σ = s. Each edge is shared by two bins, so erf and exp are evaluated once per edge.
struct ModelValues {
  std::vector<double> value, d_log_sigma, d_lower, d_upper;
};

void evaluate_model(std::size_t bins, double height, double sigma, double lower_interface,
                    double upper_interface, ModelValues& out, bool derivatives) {
  out.value.assign(bins, 0.0);
  if (derivatives) {
    out.d_log_sigma.assign(bins, 0.0);
    out.d_lower.assign(bins, 0.0);
    out.d_upper.assign(bins, 0.0);
  }
  const double bin = height / static_cast<double>(bins);
  if (sigma <= 0.0) {  // the sharp step: the part of each bin above y0 counts +½, below −½
    for (std::size_t k = 0; k < bins; ++k) {
      const double a = bin * static_cast<double>(k), b = a + bin;
      auto step_mean = [&](double y0) {
        const double above = std::clamp(b - std::max(a, y0), 0.0, b - a);
        return 0.5 * (2.0 * above - (b - a)) / (b - a);
      };
      for (int n = -2; n <= 2; ++n)
        out.value[k] += step_mean(lower_interface + n * height) - step_mean(upper_interface + n * height);
    }
    return;
  }
  const double s = std::sqrt(2.0) * sigma;
  const double inverse_sqrt_pi = 1.0 / std::sqrt(std::numbers::pi);
  const int images = 2 + static_cast<int>(std::ceil(erf_saturation_widths * sigma / height));
  // Per edge: F(z), erf z and exp(−z²) of one interface image; bin k spans edges k and k + 1. Only the
  // edges with |z| < erf_saturated_argument need erf and exp: below them erf z = −1, exp(−z²) = 0 and
  // F(z) = −z, above them +1, 0 and z, so a bin with both edges on one side takes the constant ∓½
  // (F difference ±bin/s) and no derivative. The window is 12 s wide: a small part of the height while
  // σ is small, and far images of a wide profile fall outside it altogether.
  std::vector<double> F(bins + 1), erf_z(bins + 1), gauss(bins + 1);
  const double half_window = erf_saturated_argument * s;
  for (int interface = 0; interface < 2; ++interface) {
    const double sign = interface == 0 ? 1.0 : -1.0;  // c = ½erf(·−y_lo) − ½erf(·−y_hi)
    const double y_interface = interface == 0 ? lower_interface : upper_interface;
    std::vector<double>* d_position = interface == 0 ? &out.d_lower : &out.d_upper;
    for (int n = -images; n <= images; ++n) {
      const double y0 = y_interface + n * height;
      // Edges e_first..e_last (inclusive) lie inside the window; clamp to the edge range [0, bins].
      const double first = std::ceil((y0 - half_window) / bin), last = std::floor((y0 + half_window) / bin);
      const auto e_first = static_cast<std::size_t>(std::clamp(first, 0.0, static_cast<double>(bins) + 1.0));
      const auto e_last_plus_one =
          static_cast<std::size_t>(std::clamp(last + 1.0, 0.0, static_cast<double>(bins) + 1.0));
      // Bins wholly below the window (both edges at z <= −6) take −½ sign, wholly above +½ sign.
      const std::size_t below_end = e_first == 0 ? 0 : e_first - 1;  // bins [0, below_end)
      const std::size_t above_begin =
          std::min(std::max(e_last_plus_one, below_end), bins);  // [above_begin, bins)
      for (std::size_t k = 0; k < below_end; ++k) out.value[k] -= sign * 0.5;
      for (std::size_t k = above_begin; k < bins; ++k) out.value[k] += sign * 0.5;
      if (below_end >= above_begin) continue;
      // Bins [below_end, above_begin) touch the window: exact F at their edges.
      for (std::size_t e = below_end; e <= above_begin; ++e) {
        const double z = (bin * static_cast<double>(e) - y0) / s;
        if (std::abs(z) >= erf_saturated_argument) {
          erf_z[e] = std::copysign(1.0, z);
          gauss[e] = 0.0;
        } else {
          erf_z[e] = std::erf(z);
          gauss[e] = std::exp(-z * z);
        }
        F[e] = z * erf_z[e] + gauss[e] * inverse_sqrt_pi;
      }
      for (std::size_t k = below_end; k < above_begin; ++k) {
        out.value[k] += sign * 0.5 * s * (F[k + 1] - F[k]) / bin;
        if (!derivatives) continue;
        (*d_position)[k] += sign * 0.5 * (erf_z[k] - erf_z[k + 1]) / bin;
        out.d_log_sigma[k] += sign * 0.5 * s * (gauss[k + 1] - gauss[k]) * inverse_sqrt_pi / bin;
      }
    }
  }
}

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

MixingWidthFit fit_from(std::span<const double> data, double height, std::array<double, 3> p) {
  const std::size_t bins = data.size();
  const double log_sigma_max = std::log(max_width_fraction * height);
  ModelValues current, trial_values;
  evaluate_model(bins, height, std::exp(p[0]), p[1], p[2], current, true);
  double cost = sum_of_squares(current.value, data);
  double damping = initial_damping;
  MixingWidthFit fit;
  const std::array<double, 3> scale = {1.0, height, height};
  for (int iteration = 1; iteration <= max_iterations; ++iteration) {
    fit.iterations = iteration;
    const std::array<const std::vector<double>*, 3> jacobian = {&current.d_log_sigma, &current.d_lower,
                                                                &current.d_upper};
    std::array<std::array<double, 3>, 3> normal{};
    std::array<double, 3> gradient{};
    for (int q = 0; q < 3; ++q) {
      for (std::size_t k = 0; k < bins; ++k) gradient[q] -= (*jacobian[q])[k] * (current.value[k] - data[k]);
      for (int r = 0; r < 3; ++r)
        for (std::size_t k = 0; k < bins; ++k) normal[q][r] += (*jacobian[q])[k] * (*jacobian[r])[k];
    }
    bool accepted = false;
    std::array<double, 3> step{};
    while (!accepted && damping < max_damping) {
      auto damped = normal;
      for (int q = 0; q < 3; ++q) damped[q][q] += damping * std::max(normal[q][q], 1e-300);
      if (!solve3(damped, gradient, step)) {
        damping *= damping_factor;
        continue;
      }
      auto trial = p;
      for (int q = 0; q < 3; ++q) trial[q] += step[q];
      trial[0] = std::min(trial[0], log_sigma_max);
      evaluate_model(bins, height, std::exp(trial[0]), trial[1], trial[2], trial_values, false);
      const double trial_cost = sum_of_squares(trial_values.value, data);
      if (trial_cost <= cost) {
        accepted = true;
        p = trial;
        const bool small_change = cost - trial_cost <= std::numeric_limits<double>::epsilon() * cost;
        cost = trial_cost;
        evaluate_model(bins, height, std::exp(p[0]), p[1], p[2], current, true);
        damping = std::max(damping / damping_factor, 1e-12);
        double relative_step = 0.0;
        for (int q = 0; q < 3; ++q) relative_step = std::max(relative_step, std::abs(step[q]) / scale[q]);
        if (relative_step < step_tolerance || small_change) fit.converged = true;
      } else {
        damping *= damping_factor;
      }
    }
    if (!accepted) {
      // No downhill step at any damping: a minimum to round-off if the undamped Gauss–Newton step
      // promises (almost) nothing, otherwise the fit is stuck.
      std::array<double, 3> gauss_newton{};
      const bool solved = solve3(normal, gradient, gauss_newton);
      double predicted = 0.0;
      for (int q = 0; q < 3; ++q) predicted += gauss_newton[q] * gradient[q];
      fit.converged = solved && predicted <= predicted_decrease_tolerance * cost;
    }
    if (!accepted || fit.converged) break;
  }
  const double sigma = std::exp(p[0]);
  fit.sigma2 = sigma * sigma;
  fit.lower_interface = p[1];
  fit.upper_interface = p[2];
  fit.rms_residual = std::sqrt(cost / static_cast<double>(bins));
  return fit;
}

}  // namespace

std::vector<double> periodic_erf_profile(std::size_t bins, double height, double sigma,
                                         double lower_interface, double upper_interface) {
  ModelValues values;
  evaluate_model(bins, height, sigma, lower_interface, upper_interface, values, false);
  return values.value;
}

MixingWidthFit fit_mixing_width(std::span<const double> red_fraction, double height, double lower_start) {
  constexpr std::size_t min_bins = 4;  // three parameters need more data points than that
  if (red_fraction.size() < min_bins)
    throw std::invalid_argument("mixing profile bins = " + std::to_string(red_fraction.size()) +
                                " is invalid; valid range: >= 4");
  if (!(height > 0.0)) throw std::invalid_argument("mixing profile height must be > 0");
  for (double value : red_fraction)
    if (!(value >= -profile_value_slack && value <= 1.0 + profile_value_slack))
      throw std::invalid_argument("mixing profile value " + std::to_string(value) +
                                  " is invalid; valid range: [0, 1]");
  // First start: the width the profile's own interfacial content gives. For one erf interface of
  // width σ, ∫ c(1 − c) dy = σ/√π, so two interfaces give σ ≈ (√π/2) Σ c(1 − c) Δy (an underestimate
  // once the interfaces overlap, still on the right branch). From there Levenberg–Marquardt converges
  // in a few iterations; only if it does not are the fixed starting widths tried, and the best wins.
  const double bin = height / static_cast<double>(red_fraction.size());
  double interfacial = 0.0;
  for (double value : red_fraction) {
    const double c = std::clamp(value, 0.0, 1.0);
    interfacial += c * (1.0 - c) * bin;
  }
  const double moment_sigma =
      std::clamp(0.5 * std::sqrt(std::numbers::pi) * interfacial, starting_width_fractions.front() * height,
                 max_width_fraction * height);
  MixingWidthFit best =
      fit_from(red_fraction, height, {std::log(moment_sigma), lower_start, lower_start + 0.5 * height});
  if (best.converged) return best;
  for (double fraction : starting_width_fractions) {
    const auto fit = fit_from(red_fraction, height,
                              {std::log(fraction * height), lower_start, lower_start + 0.5 * height});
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
