#pragma once
// Grain state as a structure of arrays (DESIGN.md §4). Grains are discs in the x–y plane, treated as
// cylinders of depth d: mass m = ρπd_i²d/4, moment of inertia m d_i²/8 (units d = ρ = P = 1).
// Index i is the storage slot, which changes when the cell reorders grains along space (shear_cell.hpp);
// id[i] is the grain's stable identity, by which measurements and outputs follow a grain.
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <span>
#include <vector>

#include "dem/grain_storage.hpp"

namespace granmix::dem {

// One per-grain array of doubles, indexed by storage slot.
using GrainArray = std::vector<double, GrainStorageAllocator<double>>;

struct Particles {
  std::vector<std::int64_t> id;
  GrainArray x, y;    // position in the cell [d]
  GrainArray vx, vy;  // lab-frame velocity [d/t_i]
  GrainArray omega;   // angular velocity [1/t_i]
  GrainArray radius;  // [d]
  // The inverse mass and moment of inertia are derived from the radius where they are used
  // (inverse_mass, inverse_inertia), not stored.
  GrainArray fx, fy, torque;  // contact force [Pd²] and torque [Pd³]
  // Continuous trajectories for diffusion measurements. The lab-frame displacement since the start,
  // never wrapped, is x + x_unwrap_offset (and y + y_unwrap_offset): the offsets start at −x, −y and
  // change only in a step where a grain crosses a boundary, by what the wrap took off it (L_x, the
  // Lees–Edwards shift, L_y), so the drift does not stream them (integrator.cpp). The x displacement
  // relative to the mean streaming flow is x_nonaffine up to the last list build, plus the cell's drift
  // since (ShearCell::nonaffine_x, which folds it in at each build). Read them through ShearCell.
  GrainArray x_unwrap_offset, y_unwrap_offset, x_nonaffine;

  std::size_t size() const { return id.size(); }

  // Every per-grain array of doubles, once: resize and permute go through this list.
  template <typename F>
  void for_each_array(F&& f) {
    for (auto* v : {&x, &y, &vx, &vy, &omega, &radius, &fx, &fy, &torque, &x_unwrap_offset, &y_unwrap_offset,
                    &x_nonaffine})
      f(*v);
  }

  void resize(std::size_t n) {
    for_each_array([n](GrainArray& v) { v.assign(n, 0.0); });
    id.resize(n);
    for (std::size_t i = 0; i < n; ++i) id[i] = static_cast<std::int64_t>(i);
  }

  // Moves grains to new storage slots: slot k receives the grain that was in slot order[k] (`order`
  // is a permutation of 0..n−1). Ids travel with the grains. `scratch` is reused between calls. The
  // slots are split among `threads` (from outside any parallel region).
  void permute(const std::vector<std::uint32_t>& order, GrainArray& scratch, int threads = 1);
};

// Where a force evaluation adds its contact forces and torques, and where the kicks read them: grain
// i's at [i & slot_mask]. The grains' own arrays (own_force_arrays, every bit of the mask set) or, in the
// tiled step, a thread's ring over the few thousand grains its current tile's pairs reach (ForceRing,
// shear_cell.hpp), whose lines then stay in cache instead of streaming through memory every step.
struct ForceSink {
  double* fx;
  double* fy;
  double* torque;
  std::uint32_t slot_mask;
};
inline ForceSink own_force_arrays(Particles& p) {
  return {p.fx.data(), p.fy.data(), p.torque.data(), ~std::uint32_t{0}};
}

// A per-slot value rearranged into id order (element id holds the value of grain id), into `by_id`:
// value_of(k) for each slot k, or a per-slot array.
template <class ValueOfSlot>
void to_id_order(const Particles& p, const ValueOfSlot& value_of, std::vector<double>& by_id) {
  by_id.resize(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) by_id[static_cast<std::size_t>(p.id[k])] = value_of(k);
}
inline void to_id_order(const Particles& p, std::span<const double> by_slot, std::vector<double>& by_id) {
  to_id_order(
      p, [&](std::size_t k) { return by_slot[k]; }, by_id);
}
inline std::vector<double> in_id_order(const Particles& p, std::span<const double> by_slot) {
  std::vector<double> by_id;
  to_id_order(p, by_slot, by_id);
  return by_id;
}

// Mass of a disc-cylinder of radius r, depth d = 1 and density ρ = 1.
inline double disc_mass(double radius) {
  return std::numbers::pi * radius * radius;
}

// A grain's inverse mass [1/(ρd³)] and inverse moment of inertia [1/(ρd⁵)], from its radius (every
// grain has density ρ = 1): I = m R²/2 for a disc-cylinder, so 1/I = (1/m) 2/R². Derived where they are
// used instead of stored: at 10⁶ grains each stored array was a stream of 8 B a grain from memory every
// step (the law gathered the inverse masses of both grains of a pair, the kicks read both inverses),
// while the radius is in cache there (the pair search has just read it); docs/dem-validation.md,
// 2026-12-24. The one definition every pass uses, so all of them round alike; 1/(πR²) is what the
// stored inverse mass held, so trajectories are the same bit for bit.
inline double inverse_mass(double radius) {
  return 1.0 / disc_mass(radius);
}
inline double inverse_inertia(double inverse_mass, double radius) {
  return inverse_mass * (2.0 / (radius * radius));
}

}  // namespace granmix::dem
