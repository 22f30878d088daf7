#include "dem/integrator.hpp"

#include <algorithm>

#include "dem/exact_sum.hpp"

namespace granmix::dem {

namespace {

// One grain's half kick, v += F/m dt/2, ω += τ/I dt/2 [d/t_i, 1/t_i]: the one definition both passes
// use, so a fused pass rounds exactly as second_half_kick followed by first_half_step.
inline void half_kick(double& vx, double& vy, double& omega, double fx, double fy, double torque,
                      double inverse_mass, double inverse_inertia, double half_dt) {
  vx += half_dt * fx * inverse_mass;
  vy += half_dt * fy * inverse_mass;
  omega += half_dt * torque * inverse_inertia;
}

// A grain's move in one drift relative to the mean flow [d]: dy = v_y dt and the non-affine part of dx,
// the flow taken at the step's mid-height (midpoint rule: exact for straight motion). The one
// definition the drift and the kicks' prediction of it use, so the prediction is exact.
struct Move {
  double nonaffine_dx, dy;
};
inline Move nonaffine_move(double vx, double vy, double y, double dt, double shear_rate, double mid_height) {
  const double dy = vy * dt;
  return {(vx - shear_rate * (y + 0.5 * dy - mid_height)) * dt, dy};
}

// Grains per run of the drift whose wraps are looked at together: the offsets of a run's grains are
// updated only when one of them crossed a boundary (a few grains in 10⁴ per step), and the run's
// unwrapped moves wait in L1 (2 x 2 KB) until then.
constexpr std::size_t wrap_run = 256;
constexpr std::size_t cache_line_doubles = cache_line_bytes / sizeof(double);

// The drift of one step, r += v dt (remapped by the barostat, wrapped through the box), for grains
// [begin, end), after `Kicks` half kicks v += F/m dt/2, ω += τ/I dt/2 with the current forces: 1 for a
// step that starts from a whole step, 2 when the last step's second half kick is fused into this pass,
// 0 when the kicks were already given right after the forces (the tiled step, kick_and_predict). The
// state streams from memory once; each grain's arithmetic is exactly that of the separate kicks and
// drift (no contraction in this file), so how the kicks are grouped never changes a trajectory.
// Branch-free (the wrap uses selects) and written on plain pointers, so the compiler vectorises it.
// The unwrap offsets (particles.hpp) take, for a grain that crossed a boundary, its unwrapped move
// minus its wrapped position: exactly 0 for the others, so a run with a crossing adds it to all.
template <int Kicks>
FirstHalfResult half_step_pass(Particles& p, float* drift_x, float* drift_y, const LeesEdwardsBox& box,
                               std::size_t begin, std::size_t end, const HalfStep& c) {
  double* x = p.x.data();
  double* y = p.y.data();
  double* vx = p.vx.data();
  double* vy = p.vy.data();
  double* omega = p.omega.data();
  double* x_unwrap_offset = p.x_unwrap_offset.data();
  double* y_unwrap_offset = p.y_unwrap_offset.data();
  const double* fx = p.fx.data();
  const double* fy = p.fy.data();
  const double* torque = p.torque.data();
  const double* radius = p.radius.data();
  const double half_dt = c.half_dt, dt = c.dt, shear_rate = c.shear_rate, mid_height = c.mid_height;
  const double remap = c.scale - 1.0;
  const LeesEdwardsBox cell_box = box;
  double max_drift = 0.0;
  double virial = 0.0;
  // The run's moved positions, unwrapped.
  alignas(cache_line_bytes) double pre_wrap_x[wrap_run], pre_wrap_y[wrap_run];
  for (std::size_t run = begin; run < end; run += wrap_run) {
    const std::size_t run_end = std::min(end, run + wrap_run);
    // The tiled step's drift (no kicks) asks for the run's radii and spins too, which it does not
    // read: the pairs evaluated right after it gather them for both grains, and at 10⁶ grains they are
    // a whole sweep old by then (the last pass to touch them was the kicks of the step before), so the
    // gathers waited on memory; fetched here they come in with the drift's own streams. −5.5% per
    // grain-step at 10⁶ (docs/dem-validation.md, 2026-12-25). One prefetch per cache line.
    if constexpr (Kicks == 0)
      for (std::size_t i = run; i < run_end; i += cache_line_doubles) {
        __builtin_prefetch(radius + i, /*read*/ 0, /*keep in all levels*/ 3);
        __builtin_prefetch(omega + i, 0, 3);
      }
    int crossed = 0;
#pragma omp simd reduction(max : max_drift) reduction(+ : virial) reduction(| : crossed)
    for (std::size_t i = run; i < run_end; ++i) {
      double grain_vx = vx[i], grain_vy = vy[i];
      if constexpr (Kicks > 0) {
        double grain_omega = omega[i];
        const double grain_inverse_mass = inverse_mass(radius[i]);
        const double grain_inverse_inertia = inverse_inertia(grain_inverse_mass, radius[i]);
        if constexpr (Kicks == 2) {
          half_kick(grain_vx, grain_vy, grain_omega, fx[i], fy[i], torque[i], grain_inverse_mass,
                    grain_inverse_inertia, half_dt);
          // Exact sums (virial quantum): any blocks, any order.
          virial += to_virial_quantum(grain_vy * grain_vy / grain_inverse_mass);
        }
        half_kick(grain_vx, grain_vy, grain_omega, fx[i], fy[i], torque[i], grain_inverse_mass,
                  grain_inverse_inertia, half_dt);
        vy[i] = grain_vy;
        omega[i] = grain_omega;
      }
      const double dx = grain_vx * dt;
      const auto [nonaffine_dx, dy] = nonaffine_move(grain_vx, grain_vy, y[i], dt, shear_rate, mid_height);
      const double y_moved = y[i] + dy;
      const double remap_dy = remap * y_moved;
      // The drift as it is stored (rounded to a float): the next step's bound starts from it.
      const float grain_drift_x = static_cast<float>(static_cast<double>(drift_x[i]) + nonaffine_dx);
      const float grain_drift_y = static_cast<float>(static_cast<double>(drift_y[i]) + dy);
      drift_x[i] = grain_drift_x;
      drift_y[i] = grain_drift_y;
      const double drift_dx = grain_drift_x, drift_dy = grain_drift_y;
      max_drift = std::max(max_drift, drift_dx * drift_dx + drift_dy * drift_dy);
      const double moved_x = x[i] + dx, moved_y = y_moved + remap_dy;
      pre_wrap_x[i - run] = moved_x;
      pre_wrap_y[i - run] = moved_y;
      const auto wrapped = cell_box.wrapped(moved_x, moved_y, grain_vx);
      crossed |= static_cast<int>(wrapped.x != moved_x) | static_cast<int>(wrapped.y != moved_y);
      x[i] = wrapped.x;
      y[i] = wrapped.y;
      vx[i] = wrapped.vx;
    }
    if (crossed)
      for (std::size_t i = run; i < run_end; ++i) {
        x_unwrap_offset[i] += pre_wrap_x[i - run] - x[i];
        y_unwrap_offset[i] += pre_wrap_y[i - run] - y[i];
      }
  }
  return {max_drift, virial};
}

// `Applied` half kicks with the forces just completed (2: the step's second and the next step's first,
// 1: the second only, for a whole step; 0: none), and the largest move relative to the affine flow that
// the next drift will give a grain: the same operations as half_step_pass<Pending> on the same operands,
// with Pending = 2 − Applied half kicks left to it (at most 1), so the move is exact. With both kicks
// given the forces are spent, and are zeroed here for the next evaluation while their lines are in
// cache (a separate clear of a tile's forces would fetch them from memory first).
// Grain i's force is at fx[i − begin] (and fy, torque): its place in the grains' arrays or in a ring.
template <int Applied>
KickResult kick_and_predict(Particles& p, std::size_t begin, std::size_t end, const HalfStep& next,
                            double* force_x, double* force_y, double* torque_of) {
  constexpr bool pending_kick = Applied < 2;
  double* vx = p.vx.data();
  double* vy = p.vy.data();
  double* omega = p.omega.data();
  const double* y = p.y.data();
  const double* radius = p.radius.data();
  const double half_dt = next.half_dt, dt = next.dt, shear_rate = next.shear_rate,
               mid_height = next.mid_height;
  double virial = 0.0, max_move = 0.0;
#pragma omp simd reduction(+ : virial) reduction(max : max_move)
  for (std::size_t i = begin; i < end; ++i) {
    const std::size_t f = i - begin;  // the grain's place in the force arrays
    double grain_vx = vx[i], grain_vy = vy[i], grain_omega = omega[i];
    const double grain_inverse_mass = inverse_mass(radius[i]);
    const double grain_inverse_inertia = inverse_inertia(grain_inverse_mass, radius[i]);
    if constexpr (Applied > 0) {
      half_kick(grain_vx, grain_vy, grain_omega, force_x[f], force_y[f], torque_of[f], grain_inverse_mass,
                grain_inverse_inertia, half_dt);
      virial += to_virial_quantum(grain_vy * grain_vy / grain_inverse_mass);  // exact: any blocks, any order
      if constexpr (Applied == 2) {
        half_kick(grain_vx, grain_vy, grain_omega, force_x[f], force_y[f], torque_of[f], grain_inverse_mass,
                  grain_inverse_inertia, half_dt);
        force_x[f] = 0.0;
        force_y[f] = 0.0;
        torque_of[f] = 0.0;
      }
      vx[i] = grain_vx;
      vy[i] = grain_vy;
      omega[i] = grain_omega;
    }
    if constexpr (pending_kick)
      half_kick(grain_vx, grain_vy, grain_omega, force_x[f], force_y[f], torque_of[f], grain_inverse_mass,
                grain_inverse_inertia, half_dt);
    const auto move = nonaffine_move(grain_vx, grain_vy, y[i], dt, shear_rate, mid_height);
    max_move = std::max(max_move, move.nonaffine_dx * move.nonaffine_dx + move.dy * move.dy);
  }
  return {virial, max_move};
}

}  // namespace

double first_half_step(Particles& p, float* drift_x, float* drift_y, const LeesEdwardsBox& box,
                       std::size_t begin, std::size_t end, const HalfStep& c) {
  return half_step_pass<1>(p, drift_x, drift_y, box, begin, end, c).max_drift_sq;
}

double drift_step(Particles& p, float* drift_x, float* drift_y, const LeesEdwardsBox& box, std::size_t begin,
                  std::size_t end, const HalfStep& c) {
  return half_step_pass<0>(p, drift_x, drift_y, box, begin, end, c).max_drift_sq;
}

FirstHalfResult complete_and_first_half_step(Particles& p, float* drift_x, float* drift_y,
                                             const LeesEdwardsBox& box, std::size_t begin, std::size_t end,
                                             const HalfStep& c) {
  return half_step_pass<2>(p, drift_x, drift_y, box, begin, end, c);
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
  const double* radius = p.radius.data();
  double virial = 0.0;
#pragma omp simd reduction(+ : virial)
  for (std::size_t i = begin; i < end; ++i) {
    const double grain_inverse_mass = inverse_mass(radius[i]);
    half_kick(vx[i], vy[i], omega[i], fx[i], fy[i], torque[i], grain_inverse_mass,
              inverse_inertia(grain_inverse_mass, radius[i]), half_dt);
    virial += to_virial_quantum(vy[i] * vy[i] / grain_inverse_mass);  // exact: the same sum for any blocks
  }
  return virial;
}

KickResult kick_and_predict(Particles& p, std::size_t begin, std::size_t end, const HalfStep& next, int kicks,
                            ForceSink forces) {
  // In pieces whose forces are consecutive in `forces` (a ring wraps at its end), so each is one
  // vectorised sweep; the sums are exact (virial quantum), so the pieces do not change them.
  KickResult result;
  for (std::size_t piece = begin; piece < end;) {
    const std::size_t mask = forces.slot_mask;
    const std::size_t piece_end = std::min(end, (piece | mask) + 1);
    const std::size_t at = piece & mask;
    double *fx = forces.fx + at, *fy = forces.fy + at, *torque = forces.torque + at;
    KickResult r;
    switch (kicks) {
      case 0:
        r = kick_and_predict<0>(p, piece, piece_end, next, fx, fy, torque);
        break;
      case 1:
        r = kick_and_predict<1>(p, piece, piece_end, next, fx, fy, torque);
        break;
      default:
        r = kick_and_predict<2>(p, piece, piece_end, next, fx, fy, torque);
    }
    result.kinetic_virial_yy += r.kinetic_virial_yy;
    result.next_max_move_sq = std::max(result.next_max_move_sq, r.next_max_move_sq);
    piece = piece_end;
  }
  return result;
}

}  // namespace granmix::dem
