#include "dem/packing.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>

namespace granmix::dem {

namespace {
// Random sequential addition stalls near φ ≈ 0.55 in 2D; attempts per grain before giving up.
constexpr int max_attempts_per_grain = 100000;
}  // namespace

Packing random_loose_packing(const ShearCellParameters& params) {
  const auto derived = derive(params);
  const auto n = static_cast<std::size_t>(derived.grain_count);
  std::mt19937_64 rng(params.seed);
  std::uniform_real_distribution<double> diameter(params.diameter_min, params.diameter_max);

  std::vector<double> radius(n);
  double grain_area = 0.0;
  for (auto& r : radius) {
    r = 0.5 * diameter(rng);
    grain_area += std::numbers::pi * r * r;
  }
  // Place the largest first: it makes random sequential addition reach higher densities.
  std::sort(radius.begin(), radius.end(), std::greater<>());

  Packing packing;
  auto& box = packing.box;
  box.length_x = derived.length_x;
  box.length_y = grain_area / (params.initial_packing_fraction * box.length_x);
  box.shear_rate = 0.0;
  box.shear_offset = 0.0;

  // Overlap checks through a grid of cells one largest diameter wide.
  const double cell_size = 2.0 * radius.front();
  const int cells_x = std::max(1, static_cast<int>(box.length_x / cell_size));
  const int cells_y = std::max(1, static_cast<int>(box.length_y / cell_size));
  std::vector<std::vector<std::uint32_t>> cells(static_cast<std::size_t>(cells_x * cells_y));
  std::vector<double> x(n), y(n);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto cell_of = [&](double px, double py) {
    const int cx = std::min(static_cast<int>(px / box.length_x * cells_x), cells_x - 1);
    const int cy = std::min(static_cast<int>(py / box.length_y * cells_y), cells_y - 1);
    return std::pair{cx, cy};
  };
  for (std::size_t i = 0; i < n; ++i) {
    bool placed = false;
    for (int attempt = 0; attempt < max_attempts_per_grain && !placed; ++attempt) {
      const double px = unit(rng) * box.length_x, py = unit(rng) * box.length_y;
      const auto [cx, cy] = cell_of(px, py);
      bool free = true;
      for (int oy = -1; oy <= 1 && free; ++oy)
        for (int ox = -1; ox <= 1 && free; ++ox) {
          const int nx = (cx + ox + cells_x) % cells_x, ny = (cy + oy + cells_y) % cells_y;
          for (auto j : cells[static_cast<std::size_t>(ny * cells_x + nx)]) {
            const auto s = box.min_image(x[j] - px, y[j] - py);
            const double contact = radius[i] + radius[j];
            if (s.dx * s.dx + s.dy * s.dy < contact * contact) {
              free = false;
              break;
            }
          }
        }
      if (free) {
        x[i] = px;
        y[i] = py;
        cells[static_cast<std::size_t>(cy * cells_x + cx)].push_back(static_cast<std::uint32_t>(i));
        placed = true;
      }
    }
    if (!placed)
      throw std::runtime_error("random packing: could not place grain " + std::to_string(i) +
                               " at packing fraction " + std::to_string(params.initial_packing_fraction) +
                               "; lower initial_packing_fraction");
  }

  // Number grains in row-major order of the placement cells, so memory order follows space.
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const auto [ax, ay] = cell_of(x[a], y[a]);
    const auto [bx, by] = cell_of(x[b], y[b]);
    return ay != by ? ay < by : (ax != bx ? ax < bx : a < b);
  });
  auto& p = packing.particles;
  p.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = order[k];
    p.x[k] = x[i];
    p.y[k] = y[i];
    p.radius[k] = radius[i];
  }
  return packing;
}

}  // namespace granmix::dem
