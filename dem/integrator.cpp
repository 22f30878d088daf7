#include "dem/integrator.hpp"

#include <algorithm>

#include "dem/exact_sum.hpp"

namespace granmix::dem {

// v += F/m dt/2, ω += τ/I dt/2, r += v dt (remapped by the barostat, wrapped through the box) for
// grains [begin, end); returns their largest squared drift since the list was built. Branch-free (the
// wrap uses selects) and written on plain pointers, so the compiler vectorises it; a function of its
// own, so every caller runs the same vectorised code.
double first_half_step(Particles& p, double* drift_x, double* drift_y, const LeesEdwardsBox& box,
                       std::size_t begin, std::size_t end, const HalfStep& c) {
  double* x = p.x.data();
  double* y = p.y.data();
  double* vx = p.vx.data();
  double* vy = p.vy.data();
  double* omega = p.omega.data();
  double* x_unwrapped = p.x_unwrapped.data();
  double* y_unwrapped = p.y_unwrapped.data();
  double* x_nonaffine = p.x_nonaffine.data();
  const double* fx = p.fx.data();
  const double* fy = p.fy.data();
  const double* torque = p.torque.data();
  const double* inv_mass = p.inv_mass.data();
  const double* inv_inertia = p.inv_inertia.data();
  const double half_dt = c.half_dt, dt = c.dt, shear_rate = c.shear_rate, mid_height = c.mid_height;
  const double remap = c.scale - 1.0;
  const LeesEdwardsBox cell_box = box;
  double max_drift = 0.0;
#pragma omp simd reduction(max : max_drift)
  for (std::size_t i = begin; i < end; ++i) {
    vx[i] += half_dt * fx[i] * inv_mass[i];
    vy[i] += half_dt * fy[i] * inv_mass[i];
    omega[i] += half_dt * torque[i] * inv_inertia[i];
    const double dx = vx[i] * dt;
    const double dy = vy[i] * dt;
    // The mean flow at the step's mid-height (midpoint rule: exact for straight motion).
    const double nonaffine_dx = (vx[i] - shear_rate * (y[i] + 0.5 * dy - mid_height)) * dt;
    const double y_moved = y[i] + dy;
    const double remap_dy = remap * y_moved;
    x_unwrapped[i] += dx;
    y_unwrapped[i] += dy + remap_dy;
    x_nonaffine[i] += nonaffine_dx;
    drift_x[i] += nonaffine_dx;
    drift_y[i] += dy;
    max_drift = std::max(max_drift, drift_x[i] * drift_x[i] + drift_y[i] * drift_y[i]);
    const auto wrapped = cell_box.wrapped(x[i] + dx, y_moved + remap_dy, vx[i]);
    x[i] = wrapped.x;
    y[i] = wrapped.y;
    vx[i] = wrapped.vx;
  }
  return max_drift;
}

// v += F/m dt/2, ω += τ/I dt/2 for grains [begin, end); returns their Σ m v_y² [Pd³] (the barostat's
// kinetic part of σ_yy). Vectorised like first_half_step.
double second_half_kick(Particles& p, double half_dt, std::size_t begin, std::size_t end) {
  double* vx = p.vx.data();
  double* vy = p.vy.data();
  double* omega = p.omega.data();
  const double* fx = p.fx.data();
  const double* fy = p.fy.data();
  const double* torque = p.torque.data();
  const double* inv_mass = p.inv_mass.data();
  const double* inv_inertia = p.inv_inertia.data();
  double virial = 0.0;
#pragma omp simd reduction(+ : virial)
  for (std::size_t i = begin; i < end; ++i) {
    vx[i] += half_dt * fx[i] * inv_mass[i];
    vy[i] += half_dt * fy[i] * inv_mass[i];
    omega[i] += half_dt * torque[i] * inv_inertia[i];
    virial += to_virial_quantum(vy[i] * vy[i] / inv_mass[i]);  // exact: the same sum for any blocks
  }
  return virial;
}

}  // namespace granmix::dem
