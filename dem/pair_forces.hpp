#pragma once
// The pair traversal, written once (HOOMD evaluator / Cabana neighbor_parallel_for pattern): it walks
// the Verlet list in two passes (which pairs touch, vectorised; then the contact law on those), builds
// each contact's kinematics in its local frame across the Lees–Edwards boundary, asks the contact law
// for the force, and scatters forces and torques. Threads own blocks of grains (PairList), so a given
// thread count is bit-reproducible.
#include <omp.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <vector>

#include "dem/box.hpp"
#include "dem/neighbor_list.hpp"
#include "dem/particles.hpp"

namespace granmix::dem {

// Sums over all contacts of one force evaluation.
struct ContactSums {
  // Contact part of Σ r_a f_b (r = r_j − r_i, f = force on j) [Pd³ per depth d]; σ = this / area.
  double virial_xx = 0.0, virial_xy = 0.0, virial_yx = 0.0, virial_yy = 0.0;
  double max_overlap = 0.0;  // [d]
  std::size_t max_overlap_pair = 0;
  std::size_t contacts = 0;

  void add(const ContactSums& other) {
    virial_xx += other.virial_xx;
    virial_xy += other.virial_xy;
    virial_yx += other.virial_yx;
    virial_yy += other.virial_yy;
    if (other.max_overlap > max_overlap) {
      max_overlap = other.max_overlap;
      max_overlap_pair = other.max_overlap_pair;
    }
    contacts += other.contacts;
  }
};

// Which listed pairs of one thread's range touch (a flag per pair, then their indices), and what the
// contact law gave each of them, before it is scattered onto the grains.
struct TouchingPairs {
  std::vector<std::uint8_t> flags;
  std::vector<std::uint32_t> indices;
  std::vector<double> force_x, force_y;             // on the second grain [Pd²]
  std::vector<double> torque_first, torque_second;  // [Pd³]
  std::vector<double> overlap;                      // [d]
};

// Per-thread pair scratch, reused across steps: one TouchingPairs per grain block (thread), and one
// more for the pairs that cross blocks. After a force evaluation it holds every contact's force.
class PairLoopScratch {
 public:
  void resize(int threads) { touching_.resize(static_cast<std::size_t>(threads) + 1); }
  int threads() const { return static_cast<int>(touching_.size()) - 1; }
  TouchingPairs& touching(int segment) { return touching_[static_cast<std::size_t>(segment)]; }
  const TouchingPairs& touching(int segment) const { return touching_[static_cast<std::size_t>(segment)]; }

 private:
  std::vector<TouchingPairs> touching_;
};

namespace detail {

// Pass 1, geometry only: flags the pairs of [begin, end) whose discs overlap, or are apart by less
// than `reach` (the law's interaction range beyond contact, 0 for the paper's law), and forgets the
// history of those that do not. Branch-free, so the compiler vectorises it (gathers of x, y, R).
inline void find_touching_pairs(const Particles& p, const LeesEdwardsBox& box, PairList& pairs,
                                std::size_t begin, std::size_t end, TouchingPairs& touching, double reach) {
  const auto image = box.with_inverses();
  const std::uint32_t* first = pairs.first.data();
  const std::uint32_t* second = pairs.second.data();
  const double* x = p.x.data();
  const double* y = p.y.data();
  const double* radius = p.radius.data();
  double* stretch = pairs.tangential_stretch.data();
  touching.flags.resize(end - begin);
  std::uint8_t* flags = touching.flags.data();
#pragma omp simd
  for (std::size_t k = begin; k < end; ++k) {
    const std::uint32_t i = first[k], j = second[k];
    const auto separation = image.min_image(x[j] - x[i], y[j] - y[i]);
    const double radius_sum = radius[i] + radius[j] + reach;
    const bool touches =
        separation.dx * separation.dx + separation.dy * separation.dy < radius_sum * radius_sum;
    flags[k - begin] = touches;
    stretch[k] = touches ? stretch[k] : 0.0;  // contact (if any) is broken: history is forgotten
  }
  touching.indices.resize(end - begin);
  std::uint32_t* indices = touching.indices.data();
  std::size_t count = 0;
  for (std::size_t k = begin; k < end; ++k) {
    indices[count] = static_cast<std::uint32_t>(k);
    count += flags[k - begin];
  }
  touching.indices.resize(count);
}

// Pass 2: the contact law on the touching pairs, many at once (SIMD; the law is a pure function and
// each pair's history is its own), then the forces and torques scattered onto both grains in pair
// order (a scalar loop, since two pairs may share a grain).
template <class Law>
void pair_range(const Law& law, const Particles& p, const LeesEdwardsBox& box, PairList& pairs, double dt,
                std::size_t begin, std::size_t end, TouchingPairs& touching, double* force_x, double* force_y,
                double* torque, ContactSums& result) {
  find_touching_pairs(p, box, pairs, begin, end, touching, interaction_reach(law));
  const std::size_t count = touching.indices.size();
  for (auto* v : {&touching.force_x, &touching.force_y, &touching.torque_first, &touching.torque_second,
                  &touching.overlap})
    v->resize(count);
  const double velocity_jump = box.velocity_jump();
  const auto image = box.with_inverses();
  const std::uint32_t* indices = touching.indices.data();
  const std::uint32_t* first = pairs.first.data();
  const std::uint32_t* second = pairs.second.data();
  double* stretch = pairs.tangential_stretch.data();
  const double *x = p.x.data(), *y = p.y.data(), *vx = p.vx.data(), *vy = p.vy.data();
  const double *omega = p.omega.data(), *radius = p.radius.data(), *inv_mass = p.inv_mass.data();
  double* out_fx = touching.force_x.data();
  double* out_fy = touching.force_y.data();
  double* out_torque_first = touching.torque_first.data();
  double* out_torque_second = touching.torque_second.data();
  double* out_overlap = touching.overlap.data();
  double virial_xx = 0.0, virial_xy = 0.0, virial_yx = 0.0, virial_yy = 0.0;
#pragma omp simd reduction(+ : virial_xx, virial_xy, virial_yx, virial_yy)
  for (std::size_t c = 0; c < count; ++c) {
    const std::uint32_t k = indices[c];
    const std::uint32_t i = first[k], j = second[k];
    const auto separation = image.min_image(x[j] - x[i], y[j] - y[i]);
    const double distance = std::sqrt(separation.dx * separation.dx + separation.dy * separation.dy);
    const double nx = separation.dx / distance, ny = separation.dy / distance;
    // Velocity of j's image relative to i, and of the contact points (t = (−n_y, n_x)).
    const double dvx = vx[j] - vx[i] - separation.image_y * velocity_jump;
    const double dvy = vy[j] - vy[i];
    // Lever arms reach the middle of the overlap, so the pair's torques and the moment of its forces
    // cancel exactly and angular momentum is conserved.
    const double overlap = radius[i] + radius[j] - distance;
    const double arm_i = radius[i] - 0.5 * overlap, arm_j = radius[j] - 0.5 * overlap;
    const double spin = omega[i] * arm_i + omega[j] * arm_j;
    ContactKinematics contact;
    contact.overlap = overlap;
    contact.approach_velocity = -(dvx * nx + dvy * ny);
    contact.tangential_velocity = -dvx * ny + dvy * nx - spin;
    contact.effective_mass = 1.0 / (inv_mass[i] + inv_mass[j]);
    double tangential_stretch = stretch[k];
    const ContactForce f = contact_force(law, contact, tangential_stretch, dt);
    stretch[k] = tangential_stretch;
    const double fx = f.normal * nx - f.tangential * ny;  // on j
    const double fy = f.normal * ny + f.tangential * nx;
    out_fx[c] = fx;
    out_fy[c] = fy;
    out_torque_first[c] = -arm_i * f.tangential;
    out_torque_second[c] = -arm_j * f.tangential;
    out_overlap[c] = overlap;
    virial_xx += separation.dx * fx;
    virial_xy += separation.dx * fy;
    virial_yx += separation.dy * fx;
    virial_yy += separation.dy * fy;
  }
  // Sums accumulate in locals (registers), not in `result`: the threads' results sit side by side in
  // memory, and updating them per contact would make the cores fight over one cache line.
  ContactSums sums;
  sums.virial_xx = virial_xx;
  sums.virial_xy = virial_xy;
  sums.virial_yx = virial_yx;
  sums.virial_yy = virial_yy;
  sums.contacts = count;
  for (std::size_t c = 0; c < count; ++c) {
    const std::uint32_t k = indices[c];
    const std::uint32_t i = first[k], j = second[k];
    force_x[j] += out_fx[c];
    force_y[j] += out_fy[c];
    force_x[i] -= out_fx[c];
    force_y[i] -= out_fy[c];
    torque[i] += out_torque_first[c];
    torque[j] += out_torque_second[c];
    if (out_overlap[c] > sums.max_overlap) {
      sums.max_overlap = out_overlap[c];
      sums.max_overlap_pair = k;
    }
  }
  result.add(sums);
}

}  // namespace detail

// Replaces p.fx, p.fy, p.torque by the contact forces of the current configuration, updating the
// contact history over dt. Returns the contact sums (virial, overlaps, contact count). With several
// threads, thread b zeroes and fills the forces of its own grain block from the pairs inside it (no
// two threads write the same grain), then one thread adds the pairs that cross blocks; sums are
// combined in block order, so a given thread count is bit-reproducible.
template <class Law>
ContactSums compute_contact_forces(const Law& law, Particles& p, const LeesEdwardsBox& box, PairList& pairs,
                                   double dt, PairLoopScratch& scratch) {
  const std::size_t n = p.size();
  const int blocks = pairs.blocks();
  const int threads = scratch.threads();
  assert(blocks == threads);
  ContactSums sums;
  std::vector<ContactSums> block_sums(static_cast<std::size_t>(blocks) + 1);
  auto block_pairs = [&](int t) {
    const std::size_t first_grain = grain_block_start(n, blocks, t),
                      last_grain = grain_block_start(n, blocks, t + 1);
    std::fill(p.fx.begin() + first_grain, p.fx.begin() + last_grain, 0.0);
    std::fill(p.fy.begin() + first_grain, p.fy.begin() + last_grain, 0.0);
    std::fill(p.torque.begin() + first_grain, p.torque.begin() + last_grain, 0.0);
    detail::pair_range(law, p, box, pairs, dt, pairs.segment_begin(t), pairs.segment_end(t),
                       scratch.touching(t), p.fx.data(), p.fy.data(), p.torque.data(),
                       block_sums[static_cast<std::size_t>(t)]);
  };
  if (threads <= 1) {
    block_pairs(0);
  } else {
#pragma omp parallel num_threads(threads)
    block_pairs(omp_get_thread_num());
  }
  detail::pair_range(law, p, box, pairs, dt, pairs.segment_begin(blocks), pairs.segment_end(blocks),
                     scratch.touching(blocks), p.fx.data(), p.fy.data(), p.torque.data(), block_sums.back());
  for (const auto& s : block_sums) sums.add(s);
  return sums;
}

}  // namespace granmix::dem
