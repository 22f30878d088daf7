#pragma once
// Grain state as a structure of arrays (DESIGN.md §4). Grains are discs in the x–y plane, treated as
// cylinders of depth d: mass m = ρπd_i²d/4, moment of inertia m d_i²/8 (units d = ρ = P = 1).
// Index i is the storage slot; id[i] is the grain's stable identity, used to key contact history.
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <vector>

namespace granmix::dem {

struct Particles {
  std::vector<std::int64_t> id;
  std::vector<double> x, y;            // position in the cell [d]
  std::vector<double> vx, vy;          // lab-frame velocity [d/t_i]
  std::vector<double> omega;           // angular velocity [1/t_i]
  std::vector<double> radius;          // [d]
  std::vector<double> inv_mass;        // [1/(ρd³)]
  std::vector<double> inv_inertia;     // [1/(ρd⁵)]
  std::vector<double> fx, fy, torque;  // contact force [Pd²] and torque [Pd³]
  // Continuous trajectories for diffusion measurements: the lab-frame displacement integrated step
  // by step (never wrapped, so crossing the Lees–Edwards boundary takes the shift automatically),
  // and the x displacement relative to the mean streaming flow.
  std::vector<double> x_unwrapped, y_unwrapped, x_nonaffine;

  std::size_t size() const { return id.size(); }

  void resize(std::size_t n) {
    for (auto* v : {&x, &y, &vx, &vy, &omega, &radius, &inv_mass, &inv_inertia, &fx, &fy, &torque,
                    &x_unwrapped, &y_unwrapped, &x_nonaffine})
      v->assign(n, 0.0);
    id.resize(n);
    for (std::size_t i = 0; i < n; ++i) id[i] = static_cast<std::int64_t>(i);
  }
};

// Mass and inertia of a disc-cylinder of radius r, depth d = 1 and density ρ = 1.
inline double disc_mass(double radius) { return std::numbers::pi * radius * radius; }
inline double disc_inertia(double radius) { return 0.5 * disc_mass(radius) * radius * radius; }

}  // namespace granmix::dem
