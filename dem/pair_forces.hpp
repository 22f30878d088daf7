#pragma once
// The pair traversal, written once (HOOMD evaluator / Cabana neighbor_parallel_for pattern): it walks
// the Verlet list, builds each contact's kinematics in its local frame across the Lees–Edwards
// boundary, asks the contact law for the force, and scatters forces and torques. Threads write into
// private buffers that are reduced in a fixed order, so a given thread count is bit-reproducible.
#include <omp.h>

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

// Per-thread force/torque scratch, reused across steps.
class ForceBuffers {
 public:
  void resize(int threads, std::size_t grains) {
    threads_ = threads;
    grains_ = grains;
    data_.assign(static_cast<std::size_t>(threads) * 3 * grains, 0.0);
  }
  int threads() const { return threads_; }
  double* force_x(int t) { return data_.data() + (static_cast<std::size_t>(t) * 3 + 0) * grains_; }
  double* force_y(int t) { return data_.data() + (static_cast<std::size_t>(t) * 3 + 1) * grains_; }
  double* torque(int t) { return data_.data() + (static_cast<std::size_t>(t) * 3 + 2) * grains_; }

 private:
  int threads_ = 1;
  std::size_t grains_ = 0;
  std::vector<double> data_;
};

namespace detail {

template <class Law>
void pair_range(const Law& law, const Particles& p, const LeesEdwardsBox& box, PairList& pairs, double dt,
                std::size_t begin, std::size_t end, double* force_x, double* force_y, double* torque,
                ContactSums& result) {
  // Sums accumulate in a local (registers), not in `result`: the threads' results sit side by side in
  // memory, and updating them per contact would make the cores fight over one cache line.
  ContactSums sums;
  const double velocity_jump = box.velocity_jump();
  const auto image = box.with_inverses();
  const std::uint32_t* first = pairs.first.data();
  const std::uint32_t* second = pairs.second.data();
  double* stretch = pairs.tangential_stretch.data();
  for (std::size_t k = begin; k < end; ++k) {
    const std::uint32_t i = first[k], j = second[k];
    const auto separation = image.min_image(p.x[j] - p.x[i], p.y[j] - p.y[i]);
    const double distance_sq = separation.dx * separation.dx + separation.dy * separation.dy;
    const double radius_sum = p.radius[i] + p.radius[j];
    if (distance_sq >= radius_sum * radius_sum) {
      stretch[k] = 0.0;  // contact (if any) is broken: history is forgotten
      continue;
    }
    const double distance = std::sqrt(distance_sq);
    const double nx = separation.dx / distance, ny = separation.dy / distance;
    // Velocity of j's image relative to i, and of the contact points (t = (−n_y, n_x)).
    const double dvx = p.vx[j] - p.vx[i] - separation.image_y * velocity_jump;
    const double dvy = p.vy[j] - p.vy[i];
    // Lever arms reach the middle of the overlap, so the pair's torques and the moment of its forces
    // cancel exactly and angular momentum is conserved.
    const double overlap = radius_sum - distance;
    const double arm_i = p.radius[i] - 0.5 * overlap, arm_j = p.radius[j] - 0.5 * overlap;
    const double spin = p.omega[i] * arm_i + p.omega[j] * arm_j;
    ContactKinematics contact;
    contact.overlap = overlap;
    contact.approach_velocity = -(dvx * nx + dvy * ny);
    contact.tangential_velocity = -dvx * ny + dvy * nx - spin;
    contact.effective_mass = 1.0 / (p.inv_mass[i] + p.inv_mass[j]);
    const ContactForce f = contact_force(law, contact, stretch[k], dt);
    const double fx = f.normal * nx - f.tangential * ny;  // on j
    const double fy = f.normal * ny + f.tangential * nx;
    force_x[j] += fx;
    force_y[j] += fy;
    force_x[i] -= fx;
    force_y[i] -= fy;
    torque[i] -= arm_i * f.tangential;
    torque[j] -= arm_j * f.tangential;
    sums.virial_xx += separation.dx * fx;
    sums.virial_xy += separation.dx * fy;
    sums.virial_yx += separation.dy * fx;
    sums.virial_yy += separation.dy * fy;
    ++sums.contacts;
    if (contact.overlap > sums.max_overlap) {
      sums.max_overlap = contact.overlap;
      sums.max_overlap_pair = k;
    }
  }
  result.add(sums);
}

}  // namespace detail

// Replaces p.fx, p.fy, p.torque by the contact forces of the current configuration, updating the
// contact history over dt. Returns the contact sums (virial, overlaps, contact count).
template <class Law>
ContactSums compute_contact_forces(const Law& law, Particles& p, const LeesEdwardsBox& box, PairList& pairs,
                                   double dt, ForceBuffers& buffers) {
  const std::size_t n = p.size();
  const int threads = buffers.threads();
  ContactSums sums;
  if (threads <= 1) {
    std::fill(p.fx.begin(), p.fx.end(), 0.0);
    std::fill(p.fy.begin(), p.fy.end(), 0.0);
    std::fill(p.torque.begin(), p.torque.end(), 0.0);
    detail::pair_range(law, p, box, pairs, dt, 0, pairs.size(), p.fx.data(), p.fy.data(), p.torque.data(), sums);
    return sums;
  }
  std::vector<ContactSums> thread_sums(static_cast<std::size_t>(threads));
#pragma omp parallel num_threads(threads)
  {
    const int t = omp_get_thread_num();
    const std::size_t begin = pairs.size() * static_cast<std::size_t>(t) / static_cast<std::size_t>(threads);
    const std::size_t end = pairs.size() * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(threads);
    double* fx = buffers.force_x(t);
    double* fy = buffers.force_y(t);
    double* tq = buffers.torque(t);
    std::fill(fx, fx + n, 0.0);
    std::fill(fy, fy + n, 0.0);
    std::fill(tq, tq + n, 0.0);
    detail::pair_range(law, p, box, pairs, dt, begin, end, fx, fy, tq, thread_sums[static_cast<std::size_t>(t)]);
#pragma omp barrier
    // Reduce grain by grain, always summing the threads in the same order.
#pragma omp for schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      double sx = 0.0, sy = 0.0, st = 0.0;
      for (int s = 0; s < threads; ++s) {
        sx += buffers.force_x(s)[i];
        sy += buffers.force_y(s)[i];
        st += buffers.torque(s)[i];
      }
      p.fx[i] = sx;
      p.fy[i] = sy;
      p.torque[i] = st;
    }
  }
  for (const auto& s : thread_sums) sums.add(s);
  return sums;
}

}  // namespace granmix::dem
