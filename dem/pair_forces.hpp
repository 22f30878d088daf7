#pragma once
// The pair traversal, written once (HOOMD evaluator / Cabana neighbor_parallel_for pattern): it walks
// the Verlet list in two passes (which pairs touch, vectorised; then the contact law on those), builds
// each contact's kinematics in its local frame across the Lees–Edwards boundary, asks the contact law
// for the force, and scatters forces and torques. Threads own blocks of grains (PairList). Every force,
// torque and virial term is rounded to a fixed quantum before it is summed (to_force_quantum), so the
// sums are exact and do not depend on their order: a trajectory is the same bit for bit whatever the
// blocks and the thread count.
#include <omp.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <memory>
#include <new>
#include <span>
#include <type_traits>
#include <utility>
#include <vector>

#include "dem/box.hpp"
#include "dem/contact_law.hpp"
#include "dem/exact_sum.hpp"
#include "dem/neighbor_list.hpp"
#include "dem/particles.hpp"

namespace granmix::dem {

// Sums over all contacts of one force evaluation. A cache line each: the threads of a team write theirs
// side by side (sums_of) in every step, and the main thread reads them all.
struct alignas(cache_line_bytes) ContactSums {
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

// std::vector's allocator for scratch whose every element is written before it is read: resize() leaves
// the new elements of a trivial type uninitialised instead of zero-filling them. The chunk buffers grow
// back to a chunk's length after each shorter touching list, and with std::allocator those refills were
// 2.2% of a two-thread 10⁴-grain run as `memset` (perf, docs/dem-validation.md, 2026-12-25).
template <class T>
struct UninitialisedAllocator : std::allocator<T> {
  template <class U>
  struct rebind {
    using other = UninitialisedAllocator<U>;
  };
  UninitialisedAllocator() = default;
  template <class U>
  UninitialisedAllocator(const UninitialisedAllocator<U>&) noexcept {}
  template <class U>
  void construct(U* where) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(where)) U;  // default-initialised: no value for a trivial type
  }
  template <class U, class... Args>
  void construct(U* where, Args&&... args) {
    ::new (static_cast<void*>(where)) U(std::forward<Args>(args)...);
  }
};
template <class T>
using ScratchVector = std::vector<T, UninitialisedAllocator<T>>;

// Which listed pairs of one thread's range touch (a flag per pair, then their indices), and what the
// contact law gave each of them, before it is scattered onto the grains. Cache-line aligned: each
// thread resizes its own buffers for every chunk, and two threads' vector headers in one line would make
// the cores trade it.
struct alignas(cache_line_bytes) TouchingPairs {
  // 32-bit like the pair slots: with 8-bit flags GCC vectorised the search 32 pairs at a time, spilling
  // the gathered indices to the stack, and the search ran 1.6x as long on AVX2 (docs/dem-validation.md).
  ScratchVector<std::uint32_t> flags;
  ScratchVector<std::uint32_t> indices;
  ScratchVector<double> force_x, force_y;             // on the second grain [Pd²]
  ScratchVector<double> torque_first, torque_second;  // [Pd³]
  ScratchVector<double> overlap;                      // [d]
  // The touching pairs' grain slots and tangential stretch, gathered into contiguous arrays for the law
  // (evaluate_pairs): its loop then loads grains through one index, not two, and writes the stretch in
  // place instead of through the pair index (AVX2 has no indexed store); with either, GCC 12 left the
  // loop scalar on AVX2 hosts (docs/dem-validation.md, 2026-12-21).
  ScratchVector<std::uint32_t> first_slot, second_slot;
  ScratchVector<double> stretch;  // [d]
};

// Where the pair loop reads each listed pair's tangential stretch and writes its new value: the list's
// own array for both (in place), or one array as the input and another as the output (the list's and
// PairLoopScratch::spare_stretch), so that an evaluation made before it is known to be needed can be
// thrown away and the input stays the current stretch (ShearCell::untiled_steps).
struct StretchBuffers {
  const double* in;
  double* out;
};
inline StretchBuffers stretch_in_place(PairList& pairs) {
  return {pairs.tangential_stretch.data(), pairs.tangential_stretch.data()};
}

// Per-thread pair scratch, reused across steps: one TouchingPairs per grain block (thread), and one per
// thread for its share of the pairs that cross blocks. After a force evaluation it holds every contact's
// pair and force (indices, force_x, force_y; a block's entry keeps no torques or overlaps, which stay in
// its chunk); entries 0..2T−1 in that order list the contacts in pair-list order.
class PairLoopScratch {
 public:
  void resize(int threads) {
    touching_.resize(2 * static_cast<std::size_t>(threads));
    chunks_.resize(static_cast<std::size_t>(threads));
  }
  int threads() const { return static_cast<int>(touching_.size()) / 2; }
  // Block segments are entries 0..T−1, crossing shares T..2T−1.
  int entries() const { return static_cast<int>(touching_.size()); }
  TouchingPairs& touching(int entry) { return touching_[static_cast<std::size_t>(entry)]; }
  const TouchingPairs& touching(int entry) const { return touching_[static_cast<std::size_t>(entry)]; }
  TouchingPairs& crossing(int share) { return touching(threads() + share); }
  const TouchingPairs& crossing(int share) const { return touching(threads() + share); }
  // Thread t's buffers for one chunk of its block's pairs (contact_forces_of_block).
  TouchingPairs& chunk(int t) { return chunks_[static_cast<std::size_t>(t)]; }

  // A second array of the list's size for the pairs' tangential stretch (StretchBuffers); its values
  // are what the last evaluation into it wrote. Called outside parallel regions.
  PairArray<double>& spare_stretch(const PairList& pairs) {
    spare_stretch_.resize(pairs.tangential_stretch.size());
    return spare_stretch_;
  }

 private:
  std::vector<TouchingPairs> touching_;
  std::vector<TouchingPairs> chunks_;  // one per thread
  PairArray<double> spare_stretch_;
};

namespace detail {

// Listed pairs per chunk of a block's own pairs (about a tile's at 10⁶ grains: auto_tile_grains,
// 2048, x 2.2 listed pairs a grain). The chunk's flags, indices and law outputs (4096 x 45 bytes =
// 184 KB) sit in L2 between the law and the scatter; each pass over them is then a long loop, which
// costs less per pair than L1-sized chunks of 512 did: on the Zen 5 host, one thread, steady shear,
// 12.76 → 12.17 ns per grain-step at 10⁴ grains and 15.08 → 14.05–14.28 at 10⁶ (256: +7% at 10⁴; 1024
// and 2048 between; 8192 as 4096; docs/dem-validation.md, 2026-12-25). Chunks never change a result
// (the sums are exact).
inline constexpr std::size_t pair_chunk = 4096;

// Writes first_index + k for each k < n with flags[k] ≠ 0 (each flag 0 or 1) to indices[0, count), in
// order, and returns count; `indices` has room for n. Vectorised (pair_forces.cpp), since the loop's
// running count keeps the compiler from it.
std::size_t compact_flagged(const std::uint32_t* flags, std::size_t n, std::uint32_t first_index,
                            std::uint32_t* indices);

// Pass 1, geometry only: flags the pairs of [begin, end) whose discs overlap, or are apart by less
// than `reach` (the law's interaction range beyond contact, 0 for the paper's law), and forgets the
// history of those that do not. Branch-free, so the compiler vectorises it (gathers of x, y, R).
inline void find_touching_pairs(const Particles& p, const LeesEdwardsBox& box, const PairList& pairs,
                                StretchBuffers stretch, std::size_t begin, std::size_t end,
                                TouchingPairs& touching, double reach) {
  const auto image = box.with_inverses();
  const std::uint32_t* first = pairs.first.data();
  const std::uint32_t* second = pairs.second.data();
  const double* x = p.x.data();
  const double* y = p.y.data();
  const double* radius = p.radius.data();
  const double* stretch_in = stretch.in;
  double* stretch_out = stretch.out;
  touching.flags.resize(end - begin);
  std::uint32_t* flags = touching.flags.data();
#pragma omp simd
  for (std::size_t k = begin; k < end; ++k) {
    const std::uint32_t i = first[k], j = second[k];
    const auto separation = image.min_image(x[j] - x[i], y[j] - y[i]);
    const double radius_sum = radius[i] + radius[j] + reach;
    const bool touches =
        separation.dx * separation.dx + separation.dy * separation.dy < radius_sum * radius_sum;
    flags[k - begin] = touches;
    stretch_out[k] = touches ? stretch_in[k] : 0.0;  // contact (if any) is broken: history is forgotten
  }
  touching.indices.resize(end - begin);
  touching.indices.resize(
      compact_flagged(flags, end - begin, static_cast<std::uint32_t>(begin), touching.indices.data()));
}

// Pass 2: the contact law on the touching pairs of [begin, end), many at once (SIMD; the law is a pure
// function and each pair's history is its own), into `touching`; their virial, count and largest
// overlap into `result`. Nothing is written onto the grains yet (scatter_pairs).
template <class Law>
void evaluate_pairs(const Law& law, const Particles& p, const LeesEdwardsBox& box, const PairList& pairs,
                    StretchBuffers stretch, double dt, std::size_t begin, std::size_t end,
                    TouchingPairs& touching, ContactSums& result) {
  find_touching_pairs(p, box, pairs, stretch, begin, end, touching, interaction_reach(law));
  const std::size_t count = touching.indices.size();
  for (auto* v : {&touching.force_x, &touching.force_y, &touching.torque_first, &touching.torque_second,
                  &touching.overlap, &touching.stretch})
    v->resize(count);
  touching.first_slot.resize(count);
  touching.second_slot.resize(count);
  const double velocity_jump = box.velocity_jump();
  const auto image = box.with_inverses();
  const std::uint32_t* indices = touching.indices.data();
  const std::uint32_t* first = pairs.first.data();
  const std::uint32_t* second = pairs.second.data();
  const double *x = p.x.data(), *y = p.y.data(), *vx = p.vx.data(), *vy = p.vy.data();
  const double *omega = p.omega.data(), *radius = p.radius.data();
  double* out_fx = touching.force_x.data();
  double* out_fy = touching.force_y.data();
  double* out_torque_first = touching.torque_first.data();
  double* out_torque_second = touching.torque_second.data();
  double* out_overlap = touching.overlap.data();
  std::uint32_t* first_slot = touching.first_slot.data();
  std::uint32_t* second_slot = touching.second_slot.data();
  double* pair_stretch = touching.stretch.data();
  for (std::size_t c = 0; c < count; ++c) {
    const std::uint32_t k = indices[c];
    first_slot[c] = first[k];
    second_slot[c] = second[k];
    pair_stretch[c] = stretch.in[k];
  }
  double virial_xx = 0.0, virial_xy = 0.0, virial_yx = 0.0, virial_yy = 0.0, max_overlap = 0.0;
#pragma omp simd reduction(+ : virial_xx, virial_xy, virial_yx, virial_yy) reduction(max : max_overlap)
  for (std::size_t c = 0; c < count; ++c) {
    const std::uint32_t i = first_slot[c], j = second_slot[c];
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
    contact.effective_mass = 1.0 / (inverse_mass(radius[i]) + inverse_mass(radius[j]));
    double tangential_stretch = pair_stretch[c];
    const ContactForce f = contact_force(law, contact, tangential_stretch, dt);
    pair_stretch[c] = tangential_stretch;
    const double fx = to_force_quantum(f.normal * nx - f.tangential * ny);  // on j
    const double fy = to_force_quantum(f.normal * ny + f.tangential * nx);
    out_fx[c] = fx;
    out_fy[c] = fy;
    out_torque_first[c] = to_force_quantum(-arm_i * f.tangential);
    out_torque_second[c] = to_force_quantum(-arm_j * f.tangential);
    out_overlap[c] = overlap;
    max_overlap = std::max(max_overlap, overlap);
    virial_xx += to_virial_quantum(separation.dx * fx);
    virial_xy += to_virial_quantum(separation.dx * fy);
    virial_yx += to_virial_quantum(separation.dy * fx);
    virial_yy += to_virial_quantum(separation.dy * fy);
  }
  for (std::size_t c = 0; c < count; ++c) stretch.out[indices[c]] = pair_stretch[c];
  // Sums accumulate in locals (registers), not in `result`: the threads' results sit side by side in
  // memory, and updating them per contact would make the cores fight over one cache line.
  ContactSums sums;
  sums.virial_xx = virial_xx;
  sums.virial_xy = virial_xy;
  sums.virial_yx = virial_yx;
  sums.virial_yy = virial_yy;
  sums.contacts = count;
  // The first pair with the largest overlap, looked up only when it beats the running largest (a chunk
  // is in cache, and the largest overlap changes rarely).
  if (max_overlap > result.max_overlap)
    for (std::size_t c = 0; c < count; ++c)
      if (out_overlap[c] == max_overlap) {
        sums.max_overlap = max_overlap;
        sums.max_overlap_pair = indices[c];
        break;
      }
  result.add(sums);
}

// scatter_pairs' loop, with the slots masked into a force ring or (Masked false) not.
template <bool Masked, class Onto>
void scatter_pairs_masked(const TouchingPairs& touching, const Onto& onto, ForceSink sink) {
  double* force_x = sink.fx;
  double* force_y = sink.fy;
  double* torque = sink.torque;
  const std::uint32_t mask = Masked ? sink.slot_mask : ~std::uint32_t{0};
  for (std::size_t c = 0; c < touching.indices.size(); ++c) {
    const std::uint32_t i = touching.first_slot[c], j = touching.second_slot[c];
    if (onto(j)) {
      force_x[j & mask] += touching.force_x[c];
      force_y[j & mask] += touching.force_y[c];
      torque[j & mask] += touching.torque_second[c];
    }
    if (onto(i)) {
      force_x[i & mask] -= touching.force_x[c];
      force_y[i & mask] -= touching.force_y[c];
      torque[i & mask] += touching.torque_first[c];
    }
  }
}

// Adds the forces and torques of `touching` onto the grains for which onto(slot) holds, in pair order
// (a scalar loop, since two pairs may share a grain), grain i's at [i & sink.slot_mask] (ForceSink). A
// block's own segment touches only its grains (onto_all); the pairs that cross blocks are added by each
// block's thread onto its own (onto_block). The grains are those evaluate_pairs gathered into `touching`
// (first_slot, second_slot).
template <class Onto>
void scatter_pairs(const TouchingPairs& touching, const Onto& onto, ForceSink sink) {
  if (sink.slot_mask == ~std::uint32_t{0})
    scatter_pairs_masked<false>(touching, onto, sink);
  else
    scatter_pairs_masked<true>(touching, onto, sink);
}
inline constexpr auto onto_all = [](std::uint32_t) { return true; };

}  // namespace detail

// Thread t's part of a force evaluation on a team of T = scratch.threads() threads, in two halves with
// a barrier between them (contact_forces_of_block): own_block_forces zeroes and fills the forces of its
// own grain block from the pairs inside it (no two threads write the same grain) and evaluates the law
// on its share of the pairs that cross blocks; add_crossing_forces then adds the crossing pairs'
// forces onto its own grains, from every share. Nothing runs on one thread alone. sums_of[t] and
// sums_of[T + t] receive the thread's sums; combine them with combine_contact_sums.
// `record_contacts`: keep each own pair's contact (pair, force) in the block's entry for the observers
// and checkpoints (ShearCell::for_each_contact); a force evaluation nobody will look at skips it (at 10⁶
// grains the copy is ~40 MB of stores per evaluation).
// The pieces of own_block_forces, which the tiled step (ShearCell) also calls one tile of grains at a
// time. Zeroes the forces and torques of grains [begin, end).
inline void zero_forces(Particles& p, std::size_t begin, std::size_t end) {
  std::fill(p.fx.begin() + begin, p.fx.begin() + end, 0.0);
  std::fill(p.fy.begin() + begin, p.fy.begin() + end, 0.0);
  std::fill(p.torque.begin() + begin, p.torque.begin() + end, 0.0);
}

// Forgets thread t's recorded contacts, before its block's pairs are evaluated again.
inline void clear_recorded_contacts(PairLoopScratch& scratch, int t) {
  auto& block = scratch.touching(t);
  block.indices.clear();
  block.force_x.clear();
  block.force_y.clear();
}

// The pairs [begin, end) of block t's own segment, chunk by chunk, each evaluated and scattered onto
// the grains while its buffers sit in cache (L2, pair_chunk): one pass over the pair list instead of five
// (flags, indices, the law's outputs, the largest overlap, the scatter), which at 10^6 grains is most of the
// memory traffic of a step. Each chunk's contacts (pair, force) are kept in the block's entry when recorded.
// The sums build up in `sums` (the caller's locals: the threads' entries of sums_of share cache lines,
// and adding to them chunk by chunk made the two cores trade those lines), the forces in `sink`.
template <class Law>
void own_pair_forces(const Law& law, Particles& p, const LeesEdwardsBox& box, const PairList& pairs,
                     double dt, PairLoopScratch& scratch, StretchBuffers stretch, int t, std::size_t begin,
                     std::size_t end, ContactSums& sums, bool record_contacts, ForceSink sink) {
  auto& block = scratch.touching(t);
  auto& chunk_pairs = scratch.chunk(t);
  for (std::size_t chunk = begin; chunk < end; chunk += detail::pair_chunk) {
    detail::evaluate_pairs(law, p, box, pairs, stretch, dt, chunk, std::min(chunk + detail::pair_chunk, end),
                           chunk_pairs, sums);
    detail::scatter_pairs(chunk_pairs, detail::onto_all, sink);
    if (!record_contacts) continue;
    block.indices.insert(block.indices.end(), chunk_pairs.indices.begin(), chunk_pairs.indices.end());
    block.force_x.insert(block.force_x.end(), chunk_pairs.force_x.begin(), chunk_pairs.force_x.end());
    block.force_y.insert(block.force_y.end(), chunk_pairs.force_y.begin(), chunk_pairs.force_y.end());
  }
}

// Thread t's share of the pairs that cross blocks (PairList::crossing_share: the pairs across one block
// edge, share_crossing_pairs), evaluated into its crossing entry (added onto the grains by
// add_crossing_forces once every share is done).
template <class Law>
void crossing_share_forces(const Law& law, Particles& p, const LeesEdwardsBox& box, const PairList& pairs,
                           double dt, PairLoopScratch& scratch, StretchBuffers stretch, int t,
                           ContactSums& sums) {
  assert(pairs.blocks() == scratch.threads());
  detail::evaluate_pairs(law, p, box, pairs, stretch, dt, pairs.crossing_share_begin(t),
                         pairs.crossing_share_end(t), scratch.crossing(t), sums);
}

// Thread t's part of a force evaluation on a team of T = scratch.threads() threads, in two halves with
// a barrier between them (contact_forces_of_block): own_block_forces zeroes and fills the forces of its
// own grain block from the pairs inside it (no two threads write the same grain) and evaluates the law
// on its share of the pairs that cross blocks; add_crossing_forces then adds the crossing pairs'
// forces onto its own grains, from every share. Nothing runs on one thread alone. sums_of[t] and
// sums_of[T + t] receive the thread's sums; combine them with combine_contact_sums.
// `record_contacts`: keep each own pair's contact (pair, force) in the block's entry for the observers
// and checkpoints (ShearCell::for_each_contact); a force evaluation nobody will look at skips it (at 10⁶
// grains the copy is ~40 MB of stores per evaluation).
template <class Law>
void own_block_forces(const Law& law, Particles& p, const LeesEdwardsBox& box, PairList& pairs, double dt,
                      PairLoopScratch& scratch, StretchBuffers stretch, int t,
                      std::vector<ContactSums>& sums_of, bool record_contacts = true) {
  assert(pairs.blocks() == scratch.threads());
  zero_forces(p, pairs.block_begin(t), pairs.block_end(t));
  clear_recorded_contacts(scratch, t);
  ContactSums own_sums, crossing_sums;
  own_pair_forces(law, p, box, pairs, dt, scratch, stretch, t, pairs.segment_begin(t), pairs.segment_end(t),
                  own_sums, record_contacts, own_force_arrays(p));
  crossing_share_forces(law, p, box, pairs, dt, scratch, stretch, t, crossing_sums);
  sums_of[static_cast<std::size_t>(t)] = own_sums;
  sums_of[static_cast<std::size_t>(scratch.threads() + t)] = crossing_sums;
}

// Whether a force evaluation has pairs that cross blocks (the same answer on every thread of the team):
// only then do the threads need to wait for each other before add_crossing_forces.
inline bool has_crossing_pairs(const PairList& pairs) {
  return pairs.segment_end(pairs.blocks()) > pairs.segment_begin(pairs.blocks());
}

// Once every share of the crossing pairs is evaluated, adds them onto grains [first_grain, last_grain)
// (any range: the sums are exact, so when and by whom a grain's crossing forces are added never changes
// them; each grain must be in one thread's range only).
inline void add_crossing_forces(Particles& p, const PairLoopScratch& scratch, std::size_t first_grain,
                                std::size_t last_grain) {
  const auto onto_range = [&](std::uint32_t slot) { return slot >= first_grain && slot < last_grain; };
  for (int s = 0; s < scratch.threads(); ++s)
    detail::scatter_pairs(scratch.crossing(s), onto_range, own_force_arrays(p));
}
// The second half of thread t's part (own_block_forces): the crossing forces onto the grains of block t.
inline void add_crossing_forces(Particles& p, const PairList& pairs, const PairLoopScratch& scratch, int t) {
  add_crossing_forces(p, scratch, pairs.block_begin(t), pairs.block_end(t));
}

// Thread t's whole part of a force evaluation: call it from every thread of the team (inside a parallel
// region), or with T = 1 outside one.
template <class Law>
void contact_forces_of_block(const Law& law, Particles& p, const LeesEdwardsBox& box, PairList& pairs,
                             double dt, PairLoopScratch& scratch, StretchBuffers stretch, int t,
                             std::vector<ContactSums>& sums_of) {
  own_block_forces(law, p, box, pairs, dt, scratch, stretch, t, sums_of);
  if (!has_crossing_pairs(pairs)) return;
#pragma omp barrier
  add_crossing_forces(p, pairs, scratch, t);
}

// The contact sums of a force evaluation from its threads' parts, in a fixed order (bit-reproducible).
inline ContactSums combine_contact_sums(std::span<const ContactSums> sums_of) {
  ContactSums sums;
  for (const auto& s : sums_of) sums.add(s);
  return sums;
}

// Replaces p.fx, p.fy, p.torque by the contact forces of the current configuration, updating the
// contact history over dt, on scratch.threads() threads (contact_forces_of_block). Returns the contact
// sums (virial, overlaps, contact count), the same bit for bit for any blocks and thread count. The
// pairs' tangential stretch is read from and written to `stretch` (in the list's array without it).
template <class Law>
ContactSums compute_contact_forces(const Law& law, Particles& p, const LeesEdwardsBox& box, PairList& pairs,
                                   double dt, PairLoopScratch& scratch, StretchBuffers stretch) {
  const int threads = scratch.threads();
  std::vector<ContactSums> sums_of(2 * static_cast<std::size_t>(threads));
  if (threads <= 1) {
    contact_forces_of_block(law, p, box, pairs, dt, scratch, stretch, 0, sums_of);
  } else {
#pragma omp parallel num_threads(threads)
    contact_forces_of_block(law, p, box, pairs, dt, scratch, stretch, omp_get_thread_num(), sums_of);
  }
  return combine_contact_sums(sums_of);
}
template <class Law>
ContactSums compute_contact_forces(const Law& law, Particles& p, const LeesEdwardsBox& box, PairList& pairs,
                                   double dt, PairLoopScratch& scratch) {
  return compute_contact_forces(law, p, box, pairs, dt, scratch, stretch_in_place(pairs));
}

}  // namespace granmix::dem
