#include "continuum/shear_remap.hpp"

#include <cassert>
#include <cmath>

#include "continuum/slope_limiter.hpp"

namespace granmix::continuum {

RemapStencil remap_stencil(double shift, double cell_width, int cells) {
  const double in_cells = shift / cell_width;
  double whole = std::floor(in_cells);
  double fraction = in_cells - whole;
  // Round-off can put an integer shift at fraction 1 − ε; treat shifts within a few ulps of an
  // integer as that integer, so an integer-cell shift is an exact permutation.
  constexpr double integer_snap = 64 * 2.220446049250313e-16;
  if (fraction > 1.0 - integer_snap * std::max(1.0, std::abs(in_cells))) {
    whole += 1.0;
    fraction = 0.0;
  } else if (fraction < integer_snap * std::max(1.0, std::abs(in_cells))) {
    fraction = 0.0;
  }
  long m = static_cast<long>(whole) % cells;
  if (m < 0) m += cells;
  return {static_cast<int>(m), fraction};
}

void remap_row(std::span<const double> source, double shift, double cell_width, Reconstruction scheme,
               std::span<double> target) {
  assert(source.size() == target.size());
  const int n = static_cast<int>(source.size());
  const auto stencil = remap_stencil(shift, cell_width, n);
  const auto at = [&](int i) { return source[static_cast<std::size_t>(((i % n) + n) % n)]; };
  if (stencil.fraction == 0.0) {
    for (int i = 0; i < n; ++i) target[i] = at(i - stencil.whole_cells);
    return;
  }
  const double f = stencil.fraction;
  const double slope_weight = 0.5 * f * (1.0 - f);  // ∫ξ dξ over the right part of length f
  const auto slope = [&](int q) { return limited_slope(scheme, at(q) - at(q - 1), at(q + 1) - at(q)); };
  for (int i = 0; i < n; ++i) {
    const int k = i - stencil.whole_cells;
    // Right end (length f) of cell k−1 plus left end (length 1−f) of cell k.
    const double from_left_cell = f * at(k - 1) + slope_weight * slope(k - 1);
    const double from_this_cell = (1.0 - f) * at(k) - slope_weight * slope(k);
    target[i] = from_left_cell + from_this_cell;
  }
}

}  // namespace granmix::continuum
