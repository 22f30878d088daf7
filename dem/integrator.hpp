#pragma once
// The velocity-Verlet half steps of the shear cell (shear_cell.hpp), over a block of grains: plain
// loops the compiler vectorises. Compiled, like the pair loop, without fused multiply-adds
// (dem/CMakeLists.txt): GCC contracts the vector body of these loops and their scalar remainder
// differently, and a grain would then move by another last bit depending on where the thread blocks
// put it in the loop. Without contraction each grain's update rounds the same anywhere, which the
// thread-count-independent trajectories need (pair_forces.hpp, thread_balance.hpp).
#include <cstddef>
#include <vector>

#include "dem/box.hpp"
#include "dem/particles.hpp"

namespace granmix::dem {

// A grain's drift since the neighbour list was built, relative to the affine flow [d], one component per
// array. Single precision: each step's sum rounds by at most 2^-24 of a drift that stays below skin/2
// (4.5e-9 d at the default 0.15 d skin), and the drift is folded into the double non-affine x
// displacement at each build (ShearCell::rebuild_list), so a displacement over n steps carries at most
// n times that (test ShearCell.ListCheckMissesNoContact bounds it); the 24x24 reference's D_xx moved by
// 6e-9 of itself, every other number of its summary not at all. Half the bytes of doubles, which at 10⁶
// grains every step streams from memory and back: −3.8% per grain-step there (docs/dem-validation.md,
// 2026-12-25). When the list is rebuilt never changes a trajectory (the sums are exact, exact_sum.hpp).
using DriftArray = std::vector<float, GrainStorageAllocator<float>>;

struct HalfStep {
  double half_dt, dt;  // [t_i]
  double shear_rate;   // γ̇ [1/t_i]
  double mid_height;   // L_y/2 before the barostat's change [d]
  double scale;        // L_y(new)/L_y(old) of the barostat
};

// v += F/m dt/2, ω += τ/I dt/2, r += v dt (remapped by the barostat, wrapped through the box) for
// grains [begin, end); returns their largest squared drift since the list was built.
double first_half_step(Particles& p, float* drift_x, float* drift_y, const LeesEdwardsBox& box,
                       std::size_t begin, std::size_t end, const HalfStep& c);

struct FirstHalfResult {
  double max_drift_sq = 0.0;       // largest squared drift since the list was built [d²]
  double kinetic_virial_yy = 0.0;  // Σ m v_y² at the end of the completed step [Pd³] (0 if none)
};

// The last step's second half kick and this step's first half step in one pass (the forces are the
// same: those at the current positions), for grains [begin, end): bit for bit second_half_kick then
// first_half_step, with one sweep over the state instead of two. Returns the largest squared drift and
// the completed step's Σ m v_y² (exact sum, as second_half_kick).
FirstHalfResult complete_and_first_half_step(Particles& p, float* drift_x, float* drift_y,
                                             const LeesEdwardsBox& box, std::size_t begin, std::size_t end,
                                             const HalfStep& c);

// r += v dt only (remapped, wrapped, drift tracked as first_half_step): the step's drift when the
// kicks were already given right after the last forces (kick_and_predict). Returns the largest squared
// drift since the list was built.
double drift_step(Particles& p, float* drift_x, float* drift_y, const LeesEdwardsBox& box, std::size_t begin,
                  std::size_t end, const HalfStep& c);

struct KickResult {
  double kinetic_virial_yy = 0.0;  // Σ m v_y² after the completing half kick [Pd³] (0 with no kick)
  double next_max_move_sq = 0.0;  // largest squared move of the next drift, relative to the affine flow [d²]
};

// Right after the forces of grains [begin, end) are complete: `kicks` half kicks with them (2: this
// step's second and the next step's first, leaving the next pass a drift_step, and the forces zeroed for
// the next evaluation; 1: the second only, a whole step, for a first_half_step next; 0: none, the state
// as it is, whole), and the largest move the next step's drift will give a grain, computed exactly as
// that pass will (`next`: its dt, γ̇ and mid-height), so a list rebuild can be decided before that pass
// instead of after it (the drift since the build grows by at most this move).
// The forces are read from `forces` (and zeroed there after two kicks).
KickResult kick_and_predict(Particles& p, std::size_t begin, std::size_t end, const HalfStep& next, int kicks,
                            ForceSink forces);
inline KickResult kick_and_predict(Particles& p, std::size_t begin, std::size_t end, const HalfStep& next,
                                   int kicks) {
  return kick_and_predict(p, begin, end, next, kicks, own_force_arrays(p));
}

// v += F/m dt/2, ω += τ/I dt/2 for grains [begin, end); returns their Σ m v_y² [Pd³] (the barostat's
// kinetic part of σ_yy), each term rounded to the virial quantum so the sum is exact in any grouping.
double second_half_kick(Particles& p, double half_dt, std::size_t begin, std::size_t end);

}  // namespace granmix::dem
