#pragma once
// Small helpers for DEM tests: hand-built cells of a few grains.
#include <vector>

#include "dem/shear_cell.hpp"

namespace granmix::dem::testing {

struct Grain {
  double x, y, vx, vy, omega, radius;  // the mass and inertia follow from the radius (particles.hpp)
};

inline Particles make_particles(const std::vector<Grain>& grains) {
  Particles p;
  p.resize(grains.size());
  for (std::size_t i = 0; i < grains.size(); ++i) {
    const auto& g = grains[i];
    p.x[i] = g.x;
    p.y[i] = g.y;
    p.vx[i] = g.vx;
    p.vy[i] = g.vy;
    p.omega[i] = g.omega;
    p.radius[i] = g.radius;
  }
  return p;
}

inline LeesEdwardsBox make_box(double length_x, double length_y, double shear_rate = 0.0,
                               double offset = 0.0) {
  LeesEdwardsBox box;
  box.length_x = length_x;
  box.length_y = length_y;
  box.shear_rate = shear_rate;
  box.shear_offset = offset;
  return box;
}

}  // namespace granmix::dem::testing
