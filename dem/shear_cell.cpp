#include "dem/shear_cell.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string_view>
#include <type_traits>
#include <utility>

#include "common/hdf5_file.hpp"
#include "dem/body_force.hpp"
#include "dem/breakdown.hpp"
#include "dem/counting_sort.hpp"
#include "dem/exact_sum.hpp"
#include "dem/integrator.hpp"
#include "dem/packing.hpp"

namespace granmix::dem {

namespace {
// Imposed normal stress in the unit system (P = 1); named so no bare 1.0 stands for it.
constexpr double imposed_pressure = 1.0;
// Overlap beyond which the Hookean contact model is no longer meaningful (DESIGN.md §4) [d].
constexpr double max_physical_overlap = 0.1;
}  // namespace

ShearCell::ShearCell(const ShearCellParameters& params) : ShearCell(params, {}, {}) {}

ShearCell::ShearCell(const ShearCellParameters& params, Particles particles, LeesEdwardsBox box)
    : params_(params),
      derived_(derive(params)),
      law_(make_contact_law(params)),
      neighbor_list_(params.skin, params.threads, interaction_reach(law_)) {
  params_.validate();
  if (particles.size() == 0) {
    auto packing = random_loose_packing(params_);
    particles_ = std::move(packing.particles);
    box_ = packing.box;
  } else {
    particles_ = std::move(particles);
    box_ = box;
  }
  for (double r : particles_.radius) grain_area_ += std::numbers::pi * r * r;
  body_force_per_mass_ = dem::body_force_per_mass(params_.modulation, box_.length_x, grain_area_);
  body_sine_.assign(particles_.size(), 0.0);
  pair_scratch_.resize(params_.threads);
  thread_busy_.resize(static_cast<std::size_t>(params_.threads));
  drift_x_.assign(particles_.size(), 0.0);
  drift_y_.assign(particles_.size(), 0.0);
  // Displacements count from here (particles.hpp): offsets −x, −y, as if x_unwrapped had started at 0.
  for (std::size_t i = 0; i < particles_.size(); ++i) {
    particles_.x_unwrap_offset[i] = -particles_.x[i];
    particles_.y_unwrap_offset[i] = -particles_.y[i];
  }
  rebuild_list();
  compute_forces();
}

void ShearCell::start_shearing() {
  box_.shear_rate = derived_.shear_rate;
  prediction_valid_ = false;
  // With a modulated body force the steady profile is not linear: start from the local-rheology
  // estimate γ̇(y) ≈ γ̇ + (A/b) cos(2πy/L_y) (body_force.hpp), v_x = γ̇(y − L_y/2) + (A/b) sin(2πy/L_y)/k,
  // so the transient does not have to build it by momentum diffusion over the whole height (a time
  // ~ (L_y/2π)²/ν, 6 strains at L_y = 100 d).
  const double wavenumber = 2.0 * std::numbers::pi / box_.length_y;
  const double extra_rate = params_.modulation / rheology_estimate_friction_slope;  // [1/t_i], t_i = 1
  for (std::size_t i = 0; i < particles_.size(); ++i)
    particles_.vx[i] += box_.streaming_velocity(particles_.y[i]) +
                        extra_rate * std::sin(wavenumber * particles_.y[i]) / wavenumber;
}

ShearCell::RebuildCriterion ShearCell::rebuild_criterion(double strain_since_build, double length_y) const {
  // A pair's separation changes by at most the two grains' drifts relative to the affine flow plus the
  // affine change itself, γ̇t·r_y + (L_y/L_y0 − 1)·r_y, with |r_y| below the list range for any pair that
  // can come into contact. Rebuild before the sum can exceed the skin.
  const double affine =
      (strain_since_build + std::abs(length_y / length_y_at_build_ - 1.0)) * neighbor_list_.list_range();
  return {affine, neighbor_list_.skin(), !neighbor_list_.built_for_skin()};
}

void ShearCell::reorder_grains() {
  // Counting sort by cell of the list range, row-major; stable, so a cell keeps its grains' order and
  // the same state always gives the same order (bit-reproducible restarts).
  auto& p = particles_;
  const std::size_t n = p.size();
  const double range = neighbor_list_.list_range() > 0.0 ? neighbor_list_.list_range() : 1.0;
  const int cells_x = std::max(1, static_cast<int>(box_.length_x / range));
  const int cells_y = std::max(1, static_cast<int>(box_.length_y / range));
  const double per_x = cells_x / box_.length_x, per_y = cells_y / box_.length_y;
  const auto cell_count = static_cast<std::size_t>(cells_x) * static_cast<std::size_t>(cells_y);
  const int threads = neighbor_list_.build_threads(n);  // the rebuild's threads
  cell_of_slot_.resize(n);
  for_each_on_threads(n, threads, [&](std::size_t i) {
    const int cx = std::min(static_cast<int>(p.x[i] * per_x), cells_x - 1);
    const int cy = std::min(static_cast<int>(p.y[i] * per_y), cells_y - 1);
    cell_of_slot_[i] = static_cast<std::uint32_t>(cy * cells_x + cx);
  });
  auto& order = reorder_scratch_;  // order[new slot] = old slot
  order.resize(n);
  std::vector<std::uint32_t> new_slot_of_old(n);
  stable_counting_sort(
      n, cell_count, threads, reorder_counts_, reorder_cell_start_,
      [&](std::size_t i) { return cell_of_slot_[i]; },
      [&](std::size_t i, std::uint32_t slot) {
        order[slot] = static_cast<std::uint32_t>(i);
        new_slot_of_old[i] = slot;
      });
  p.permute(order, permute_scratch_, threads);
  neighbor_list_.renumber(new_slot_of_old);
  builds_since_reorder_ = 0;
}

void ShearCell::rebuild_list() {
  // The drift since the last build goes into the non-affine displacement before it is reset (and
  // before the grains move to new slots, which the drift arrays do not follow).
  for (std::size_t i = 0; i < particles_.size(); ++i) particles_.x_nonaffine[i] += drift_x_[i];
  if (params_.reorder_interval > 0 && ++builds_since_reorder_ >= params_.reorder_interval) reorder_grains();
  if (params_.threads > 1) {
    std::vector<double> busy;
    for (auto& thread : thread_busy_) busy.push_back(std::exchange(thread.seconds, 0.0));
    neighbor_list_.set_block_starts(
        balanced_block_starts(neighbor_list_.pairs().block_start, busy, particles_.size()));
  }
  neighbor_list_.build(particles_, box_);
  plan_tiles_for_list();
  std::fill(drift_x_.begin(), drift_x_.end(), 0.0);
  std::fill(drift_y_.begin(), drift_y_.end(), 0.0);
  max_drift_sq_ = 0.0;
  strain_since_build_ = 0.0;
  length_y_at_build_ = box_.length_y;
}

void ShearCell::compute_forces() {
  last_contacts_ = compute_contact_forces(law_, particles_, box_, neighbor_list_.pairs(), derived_.time_step,
                                          pair_scratch_);
  if (body_force_per_mass_ != 0.0) add_body_force(box_.length_y);
}

void ShearCell::add_body_force(double length_y) {
  // f_x = m G [sin(2πy/L_y) − s̄] (body_force.hpp); the mass-weighted mean s̄ makes the net force zero.
  auto& p = particles_;
  const std::size_t n = p.size();
  const double* y = p.y.data();
  const double* radius = p.radius.data();
  double* sine = body_sine_.data();
  const double wavenumber = 2.0 * std::numbers::pi / length_y;
  // Exact sums (split_for_exact_sum): the mean, and so the trajectory, does not depend on the order the
  // grains are stored in (which follows the list's cells, and so the skin).
  double mass_sine_high = 0.0, mass_sine_low = 0.0, mass_high = 0.0, mass_low = 0.0;
#pragma omp simd reduction(+ : mass_sine_high, mass_sine_low, mass_high, mass_low)
  for (std::size_t i = 0; i < n; ++i) {
    sine[i] = periodic_sine(wavenumber * y[i]);
    const double grain_inverse_mass = inverse_mass(radius[i]);
    const auto mass_sine = split_for_exact_sum(sine[i] / grain_inverse_mass);
    const auto mass = split_for_exact_sum(1.0 / grain_inverse_mass);
    mass_sine_high += mass_sine.high;
    mass_sine_low += mass_sine.low;
    mass_high += mass.high;
    mass_low += mass.low;
  }
  mean_body_sine_ = (mass_sine_high + mass_sine_low) / (mass_high + mass_low);
  const double g = body_force_per_mass_, mean = mean_body_sine_;
  double* fx = p.fx.data();
#pragma omp simd
  for (std::size_t i = 0; i < n; ++i) fx[i] += g * (sine[i] - mean) / inverse_mass(radius[i]);
}

double ShearCell::body_force_x(std::size_t slot) const {
  if (body_force_per_mass_ == 0.0) return 0.0;
  const double wavenumber = 2.0 * std::numbers::pi / box_.length_y;
  return body_force_per_mass_ * (periodic_sine(wavenumber * particles_.y[slot]) - mean_body_sine_) /
         inverse_mass(particles_.radius[slot]);
}

namespace {

// Seconds since `since`, which moves to now: a thread's time at work between its waits.
double lap(std::chrono::steady_clock::time_point& since) {
  const auto now = std::chrono::steady_clock::now();
  const double seconds = std::chrono::duration<double>(now - since).count();
  since = now;
  return seconds;
}

}  // namespace

void ShearCell::advance(std::int64_t steps) {
  try {
    // Every step but the last leaves its second half kick to the next one's first pass (fused).
    if (tiled()) {
      for (std::int64_t s = 0; s < steps; ++s) tiled_step(/*complete=*/s + 1 == steps);
    } else {
      for (std::int64_t done = 0; done < steps;) done += untiled_steps(steps - done);
    }
  } catch (...) {
    complete_pending_kick();  // the state a caller sees is always a whole step
    throw;
  }
}

void ShearCell::complete_pending_kick() {
  // A failure inside a tiled advance() leaves the velocities half a kick ahead of the positions (the
  // forces that gave it are spent): the failed state as it is, for its diagnosis, with no forces (a
  // step summed in the force rings leaves older ones in the grains' arrays).
  if (velocities_ahead_) zero_forces(particles_, 0, particles_.size());
  velocities_ahead_ = false;
  for (auto& ring : force_rings_) ring.clear();  // the next tiled step starts from zero sums
  if (crossing_pending_) add_crossing_forces(particles_, pair_scratch_, 0, particles_.size());
  crossing_pending_ = false;
  if (!kick_pending_) return;
  kinetic_virial_yy_ = second_half_kick(particles_, 0.5 * derived_.time_step, 0, particles_.size());
  kick_pending_ = false;
}

std::size_t ShearCell::tiled_step_tile_grains() const {
  if (body_force_per_mass_ != 0.0) return 0;  // its mass-weighted mean needs every grain's drift first
  if (params_.tile_grains >= 0) return static_cast<std::size_t>(params_.tile_grains);
  const bool large =
      particles_.size() >= auto_tiled_grains_per_thread * static_cast<std::size_t>(params_.threads);
  return large ? auto_tile_grains : 0;
}

void ShearCell::plan_tiles_for_list() {
  if (!tiled()) return;
  tile_plan_ = plan_tiles(neighbor_list_.pairs(), tiled_step_tile_grains());
  // Each thread's ring holds every grain from its tile's first to the last its drift has reached.
  const std::size_t ring_grains = std::bit_ceil(std::max<std::size_t>(tile_plan_.window, 1));
  force_rings_.resize(static_cast<std::size_t>(params_.threads));
  for (auto& ring : force_rings_)
    if (ring.grains() != ring_grains) ring.resize(ring_grains);  // zeroed
}

void ShearCell::set_tile_grains(int tile_grains) {
  auto params = params_;
  params.tile_grains = tile_grains;
  params.validate();
  params_ = params;
  prediction_valid_ = false;
  plan_tiles_for_list();
}

void ShearCell::set_skin(double skin) {
  auto params = params_;
  params.skin = skin;
  params.validate();
  params_ = params;
  neighbor_list_.set_skin(skin);  // the list, built for the old skin, is rebuilt at the next check
}

double ShearCell::barostat_scale(double contact_virial_yy, double kinetic_virial_yy, double area) const {
  // Barostat (first order): the cell height follows the normal-stress error, its contact part from the
  // last force evaluation and its kinetic part Σ m v_y² from the step before (one step older, so the
  // last step's second half kick can run in this step's first pass, which must already know the new
  // height; the kinetic part is a few per cent of σ_yy and the barostat's time τ_p ~10⁴ steps).
  if (!barostat_on_) return 1.0;
  const double sigma_yy = (contact_virial_yy + kinetic_virial_yy) / area;
  return 1.0 +
         derived_.time_step * (sigma_yy - imposed_pressure) / (imposed_pressure * params_.barostat_time);
}

double ShearCell::barostat_scale() const {
  return barostat_scale(last_contacts_.virial_yy, barostat_kinetic_virial_yy_, box_.area());
}

ShearCell::StepState ShearCell::step_state() const {
  return {box_,
          last_contacts_,
          kinetic_virial_yy_,
          barostat_kinetic_virial_yy_,
          kick_pending_,
          crossing_pending_,
          max_drift_sq_,
          strain_since_build_,
          time_,
          strain_,
          steps_};
}

void ShearCell::set_step_state(const StepState& s) {
  box_ = s.box;
  last_contacts_ = s.last_contacts;
  kinetic_virial_yy_ = s.kinetic_virial_yy;
  barostat_kinetic_virial_yy_ = s.barostat_kinetic_virial_yy;
  kick_pending_ = s.kick_pending;
  crossing_pending_ = s.crossing_pending;
  max_drift_sq_ = s.max_drift_sq;
  strain_since_build_ = s.strain_since_build;
  time_ = s.time;
  strain_ = s.strain;
  steps_ = s.steps;
}

namespace {
bool contacts_broken(const ContactSums& contacts) {
  return contacts.max_overlap > max_physical_overlap || !std::isfinite(contacts.virial_yy);
}
}  // namespace

std::int64_t ShearCell::untiled_steps(std::int64_t remaining) {
  const double dt = derived_.time_step;
  const double half_dt = 0.5 * dt;
  auto& p = particles_;

  // One parallel region for many steps (a fork and join costs ~2.2–2.9 µs on this project's machine, an
  // OpenMP barrier ~1.1–1.4 µs, on a ~75 µs 10⁴-grain step on 2 threads, docs/dem-validation.md). Each
  // thread steps its own copy of the cell's scalar state (StepState): every thread computes the same
  // barostat scale, box and sums from what all threads published, so the only wait between two steps is
  // the end of a step, where each thread publishes that its forces are done (forces_arrival_) and waits
  // for the others' flags, and nothing the threads share is written between steps. What they
  // hand each other in a step (block results, contact sums) alternates between two sets by the step's
  // parity, so a thread that starts the next step cannot overwrite what a slower one still reads, and the
  // pairs' tangential stretch alternates between the list's array and a spare one (each thread counts
  // which of the two holds the current values). The region ends at a rebuild, which runs between two
  // regions on all the threads (its sorts and its cell search are split among them, NeighborList::build;
  // inside a region it would run on one while the others wait), followed by a region of its step's forces.
  //
  // In a step, thread t owns grain block t (the pair list's blocks): it adds the last step's crossing
  // forces onto its grains if that step left them, gives them the first half kick and drift (the pass),
  // and publishes its largest drift; then it evaluates the pairs inside its block, which need no other
  // thread's grains, before it knows whether the list is still valid: only then does it wait for the
  // other threads' drifts (by the time it has done its pairs they have long been published), and when a
  // rebuild is due the evaluation is thrown away (its stretch went to the array not holding the current
  // one). Otherwise it evaluates its share of the pairs that cross blocks, and for a complete step (the
  // last of advance()) adds every share onto its grains after a barrier and gives them the second half
  // kick. Each thread times its work (thread_busy_), by which the next rebuild sizes the blocks
  // (balanced_block_starts). The sums are exact (to_force_quantum), so the result does not depend on the
  // blocks: any thread count gives the same trajectory bit for bit.
  const int threads = params_.threads;
  const auto team_size = static_cast<std::size_t>(threads);
  const bool team = threads > 1;
  block_results_.resize(2 * team_size);
  contact_sums_of_.resize(4 * team_size);
  pass_arrival_.resize(team_size);
  forces_arrival_.resize(team_size);
  PairList& pairs = neighbor_list_.pairs();
  PairArray<double>& list_stretch = pairs.tangential_stretch;
  PairArray<double>& spare_stretch = pair_scratch_.spare_stretch(pairs);
  // On one thread the list is checked right after the pass (nothing to wait for), and the pairs are
  // evaluated in place.
  const auto stretch_of = [&](bool in_spare) -> StretchBuffers {
    if (!team) return stretch_in_place(pairs);
    if (in_spare) return {spare_stretch.data(), list_stretch.data()};
    return {list_stretch.data(), spare_stretch.data()};
  };
  // Only a team needs the timing (rebuild_list balances its blocks by it); one thread skips the clock.
  const bool timed = team;
  using Clock = std::chrono::steady_clock;
  struct ThreadClock {  // a thread's time at work, between its waits [s]
    bool timed;
    Clock::time_point since = timed ? Clock::now() : Clock::time_point{};
    double busy = 0.0;
    void worked() {
      if (timed) busy += lap(since);
    }
    void waited() {
      if (timed) lap(since);
    }
  };
  // What a step is, the same on every thread.
  struct StepPlan {
    bool complete;        // the last step of advance(): its second half kick is not left to the next
    bool fused;           // the last step's second half kick is given in this step's pass
    bool defer_crossing;  // this step leaves its crossing pairs' forces to the next pass (see below)
    BlockResults* results;
    ContactSums* sums;  // 2T: the own pairs' of each thread, then their crossing shares'
    StretchBuffers stretch;
  };
  // Thread t's pairs inside its block, onto its grains (zeroed first).
  auto own_forces = [&](int t, const LeesEdwardsBox& box, const StepPlan& plan) {
    zero_forces(p, pairs.block_begin(t), pairs.block_end(t));
    clear_recorded_contacts(pair_scratch_, t);
    ContactSums own_sums;
    // Only a whole step's contacts can be read (between advance() calls): a fused one skips the record.
    own_pair_forces(law_, p, box, pairs, dt, pair_scratch_, plan.stretch, t, pairs.segment_begin(t),
                    pairs.segment_end(t), own_sums, plan.complete, own_force_arrays(p));
    plan.sums[t] = own_sums;
  };
  // The rest of thread t's force evaluation: its share of the crossing pairs and, unless they are left
  // to the next pass, every share's forces onto its grains, then the body force and, for a complete
  // step, the second half kick.
  auto rest_of_forces = [&](int t, const LeesEdwardsBox& box, const StepPlan& plan, ThreadClock& clock) {
    ContactSums crossing_sums;
    const bool crossing = has_crossing_pairs(pairs);  // (none on one thread)
    if (crossing)
      crossing_share_forces(law_, p, box, pairs, dt, pair_scratch_, plan.stretch, t, crossing_sums);
    plan.sums[threads + t] = crossing_sums;
    if (crossing && !plan.defer_crossing) {
      clock.worked();
#pragma omp barrier
      clock.waited();
      add_crossing_forces(p, pairs, pair_scratch_, t);
    }
    if (body_force_per_mass_ != 0.0) {
      clock.worked();
#pragma omp barrier
#pragma omp single
      add_body_force(box.length_y);
      clock.waited();
    }
    // Over the force block, whose forces this thread has just completed (no wait needed).
    if (plan.complete)
      plan.results[t].kinetic_virial_yy =
          second_half_kick(p, half_dt, pairs.block_begin(t), pairs.block_end(t));
    clock.worked();
  };
  const auto sum = [&](const BlockResults* results, double BlockResults::*member) {
    double total = 0.0;  // exact sums: any block order gives the same
    for (std::size_t b = 0; b < team_size; ++b) total += results[b].*member;
    return total;
  };
  // The state after a step whose forces are complete: its sums, flags and clock.
  const auto finish_step = [&](StepState& s, const StepPlan& plan, double shear_rate) {
    s.last_contacts = combine_contact_sums({plan.sums, 2 * team_size});
    s.barostat_kinetic_virial_yy = s.kinetic_virial_yy;  // what the next step's barostat reads
    if (plan.complete) s.kinetic_virial_yy = sum(plan.results, &BlockResults::kinetic_virial_yy);
    s.kick_pending = !plan.complete;
    s.crossing_pending = plan.defer_crossing && has_crossing_pairs(pairs);
    s.time += dt;
    ++s.steps;
    if (shear_rate != 0.0) s.strain += shear_rate * dt;
  };

  const StepState start = step_state();
  const std::uint64_t first_generation = pass_generation_ + 1;
  // Thread 0's account of the region: the state it ended in, how many steps it ran, and how it ended.
  StepState end_state = start;
  std::int64_t ran = 0;
  bool rebuild_due = false;
  bool end_in_spare = false;
  StepPlan due_plan{};
  on_threads(threads, [&](int t) {
    StepState s = start;
    bool stretch_in_spare = false;
    ThreadClock clock{timed};
    for (std::int64_t k = 0; k < remaining; ++k) {
      const std::uint64_t generation = first_generation + static_cast<std::uint64_t>(k);
      const std::size_t parity = generation & 1U;
      const bool complete = k + 1 == remaining;
      // A step that leaves its second half kick to the next one (not `complete`) leaves it the crossing
      // pairs' forces too: the next pass adds them onto its grains just before it kicks them, after the
      // wait that ends this step (every share is evaluated by then). Not with a body force, which is
      // added onto the complete contact forces.
      const StepPlan plan{complete,
                          s.kick_pending,
                          !complete && body_force_per_mass_ == 0.0,
                          &block_results_[parity * team_size],
                          &contact_sums_of_[parity * 2 * team_size],
                          stretch_of(stretch_in_spare)};
      const double scale =
          barostat_scale(s.last_contacts.virial_yy, s.barostat_kinetic_virial_yy, s.box.area());
      const double shear_rate = s.box.shear_rate;
      const double mid_height = 0.5 * s.box.length_y;
      s.box.advance_offset(dt);
      s.box.length_y *= scale;
      const LeesEdwardsBox box = s.box;
      const double strain_since_build = s.strain_since_build + std::abs(shear_rate) * dt;
      const RebuildCriterion rebuild = rebuild_criterion(strain_since_build, box.length_y);

      // The pass over block t, whose largest drift it then publishes.
      {
        const HalfStep half_step{half_dt, dt, shear_rate, mid_height, scale};
        const std::size_t begin = pairs.block_begin(t), end = pairs.block_end(t);
        if (s.crossing_pending) add_crossing_forces(p, pair_scratch_, begin, end);
        if (plan.fused) {
          const auto first =
              complete_and_first_half_step(p, drift_x_.data(), drift_y_.data(), box, begin, end, half_step);
          plan.results[t].max_drift_sq = first.max_drift_sq;
          plan.results[t].completed_kinetic_virial_yy = first.kinetic_virial_yy;
        } else {
          plan.results[t].max_drift_sq =
              first_half_step(p, drift_x_.data(), drift_y_.data(), box, begin, end, half_step);
        }
        pass_arrival_[static_cast<std::size_t>(t)].generation.store(generation, std::memory_order_release);
      }
      clock.worked();
      // Once every block's drift is published: whether the list must be rebuilt (the same on every thread).
      double drift = s.max_drift_sq;
      const auto due = [&] {
        for (const auto& arrival : pass_arrival_) wait_for_generation(arrival.generation, generation);
        for (std::size_t b = 0; b < team_size; ++b) drift = std::max(drift, plan.results[b].max_drift_sq);
        return rebuild.due(drift);
      };
      bool rebuild_now = !team && due();
      if (!rebuild_now) {
        own_forces(t, box, plan);
        clock.worked();
        rebuild_now = team && due();
        clock.waited();
      }
      // The last step, completed in this step's pass.
      if (plan.fused) s.kinetic_virial_yy = sum(plan.results, &BlockResults::completed_kinetic_virial_yy);
      s.kick_pending = false;
      s.crossing_pending = false;
      if (rebuild_now) {  // the same on every thread: the region ends here, before this step's forces
        if (t == 0) {
          end_state = s;
          ran = k + 1;
          rebuild_due = true;
          end_in_spare = stretch_in_spare;
          due_plan = plan;
        }
        break;
      }
      rest_of_forces(t, box, plan, clock);
      if (team) {  // every thread's forces of this step are done after it
        forces_arrival_[static_cast<std::size_t>(t)].generation.store(generation, std::memory_order_release);
        for (const auto& arrival : forces_arrival_) wait_for_generation(arrival.generation, generation);
        clock.waited();
      }
      finish_step(s, plan, shear_rate);
      s.max_drift_sq = drift;
      s.strain_since_build = strain_since_build;
      stretch_in_spare = team && !stretch_in_spare;  // the array written is now the current one
      const bool broken = contacts_broken(s.last_contacts);
      if (t == 0 && (k + 1 == remaining || broken)) {
        end_state = s;
        ran = k + 1;
        end_in_spare = stretch_in_spare;
      }
      if (broken) break;  // (the same on every thread)
    }
    if (timed) thread_busy_[static_cast<std::size_t>(t)].seconds += clock.busy;
  });
  set_step_state(end_state);
  pass_generation_ = first_generation + static_cast<std::uint64_t>(ran) - 1;
  if (end_in_spare) list_stretch.swap(spare_stretch);  // the list's array holds its current stretch
  if (rebuild_due) {
    rebuild_list();  // resets the drifts and the strain since the build
    StepPlan plan = due_plan;
    plan.stretch = stretch_in_place(pairs);  // the rebuilt list (the same object, resized)
    const double shear_rate = box_.shear_rate;
    on_threads(threads, [&](int t) {
      ThreadClock clock{timed};
      own_forces(t, box_, plan);
      rest_of_forces(t, box_, plan, clock);
      if (timed) thread_busy_[static_cast<std::size_t>(t)].seconds += clock.busy;
    });
    StepState s = step_state();
    finish_step(s, plan, shear_rate);
    set_step_state(s);
  }
  check_last_contacts();
  return ran;
}

void ShearCell::check_last_contacts() const {
  const auto& p = particles_;
  if (contacts_broken(last_contacts_)) {
    const auto k = last_contacts_.max_overlap_pair;
    const auto i = neighbor_list_.pairs().first[k];
    throw PhysicalBreakdown(
        fmt::format("overlap {:.4g} d (limit {}) between grains {} at ({:.4g}, {:.4g}) and {} at strain "
                    "{:.4g}, time {:.6g} t_i",
                    last_contacts_.max_overlap, max_physical_overlap, p.id[i], p.x[i], p.y[i],
                    p.id[neighbor_list_.pairs().second[k]], strain_, time_));
  }
}

void ShearCell::predict_next_drift() {
  const double half_dt = 0.5 * derived_.time_step;
  const HalfStep next{half_dt, derived_.time_step, box_.shear_rate, 0.5 * box_.length_y, 1.0};
  predicted_move_sq_ = kick_and_predict(particles_, 0, particles_.size(), next, /*kicks=*/0).next_max_move_sq;
  prediction_valid_ = true;
}

void ShearCell::tiled_step(bool complete) {
  const double dt = derived_.time_step;
  const double half_dt = 0.5 * dt;
  auto& p = particles_;
  const double scale = barostat_scale();
  const double shear_rate = box_.shear_rate;

  // The list, checked before the drift it must cover: no grain's drift since the build can exceed the
  // largest drift so far plus the largest move of this step, which the last step's kicks computed
  // exactly (or, after the state was set from outside, a pass that only reads it), against the
  // criterion with this step's affine change (a hair wider than the sum: the drift is stored as a float,
  // DriftArray, whose rounding of the new sum may lengthen it by 2^-24 of itself). When due, the list is
  // rebuilt from the grains as they are, and then covers this step's move alone.
  if (!prediction_valid_) predict_next_drift();
  constexpr double bound_rounding = 1e-6;
  const double move = std::sqrt(predicted_move_sq_);
  const double bound = (std::sqrt(max_drift_sq_) + move) * (1.0 + bound_rounding);
  double strain_since_build = strain_since_build_ + std::abs(shear_rate) * dt;
  RebuildCriterion rebuild = rebuild_criterion(strain_since_build, box_.length_y * scale);
  const bool rebuilt = rebuild.due(bound * bound);
  if (rebuilt) {
    rebuild_list();
    strain_since_build = std::abs(shear_rate) * dt;
    rebuild = rebuild_criterion(strain_since_build, box_.length_y * scale);
  }
  prediction_valid_ = false;  // until this step's kicks have made the next one

  const double mid_height = 0.5 * box_.length_y;
  box_.advance_offset(dt);
  box_.length_y *= scale;
  const LeesEdwardsBox box = box_;
  const HalfStep half_step{half_dt, dt, shear_rate, mid_height, scale};
  const HalfStep next_step{half_dt, dt, shear_rate, 0.5 * box_.length_y, 1.0};  // what the next pass will use
  const bool ahead = velocities_ahead_;  // the drift only, or the first half kick and the drift
  const int kicks = complete ? 1 : 2;    // a whole step, or half a step ahead
  const int threads = params_.threads;
  block_results_.resize(static_cast<std::size_t>(threads));
  contact_sums_of_.resize(2 * static_cast<std::size_t>(threads));
  const bool timed = threads > 1;

  // A step that kicks twice sums its forces in each thread's ring (ForceRing), a whole step in the
  // grains' arrays, where the state between advance() calls keeps them.
  // Every ring entry is zero here: each grain's kick or set-aside clears its own, and a step that
  // fails half-way has the rings cleared by complete_pending_kick.
  const bool in_rings = !complete && force_rings_on_;

  // Thread t: the tiles of its block, then (after every thread's drift is done) its share of the
  // crossing pairs, and (after every share is) their forces on its grains and those grains' kicks.
  auto team_step = [&](int t) {
    auto since = timed ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point{};
    const auto tb = static_cast<std::size_t>(t);
    PairList& pairs = neighbor_list_.pairs();
    const auto& tiles = tile_plan_.tiles[tb];
    const auto& deferred = tile_plan_.deferred[tb];
    clear_recorded_contacts(pair_scratch_, t);
    ContactSums own_sums, crossing_sums;
    double max_drift_sq = 0.0;
    KickResult kicked;
    const ForceSink sink = in_rings ? force_rings_[tb].sink() : own_force_arrays(p);
    const auto kick = [&](std::size_t begin, std::size_t end, ForceSink forces) {
      if (begin >= end) return;
      const auto r = kick_and_predict(p, begin, end, next_step, kicks, forces);
      kicked.kinetic_virial_yy += r.kinetic_virial_yy;  // exact sums (virial quantum): any grouping
      kicked.next_max_move_sq = std::max(kicked.next_max_move_sq, r.next_max_move_sq);
    };
    // The forces of grains in crossing pairs wait for those pairs in the grains' arrays (TilePlan's
    // deferred runs), where the crossing forces are added onto them.
    const auto set_aside = [&](std::size_t begin, std::size_t end) {
      if (!in_rings) return;  // (they are there already)
      for (std::size_t i = begin; i < end; ++i) {
        const std::size_t r = i & sink.slot_mask;
        p.fx[i] = std::exchange(sink.fx[r], 0.0);
        p.fy[i] = std::exchange(sink.fy[r], 0.0);
        p.torque[i] = std::exchange(sink.torque[r], 0.0);
      }
    };
    std::size_t drifted = pairs.block_begin(t), next_deferred = 0, deferred_until = 0;
    for (const GrainTile& tile : tiles) {
      if (tile.drift_until > drifted) {
        const double drift =
            ahead ? drift_step(p, drift_x_.data(), drift_y_.data(), box, drifted, tile.drift_until, half_step)
                  : first_half_step(p, drift_x_.data(), drift_y_.data(), box, drifted, tile.drift_until,
                                    half_step);
        max_drift_sq = std::max(max_drift_sq, drift);
        // A ring's entries are zero (each grain's kick or set-aside cleared its own); the grains' arrays
        // hold the last whole step's forces, or older ones after a ring step.
        if (!in_rings) zero_forces(p, drifted, tile.drift_until);
        drifted = tile.drift_until;
      }
      own_pair_forces(law_, p, box, pairs, dt, pair_scratch_, stretch_in_place(pairs), t, tile.pair_begin,
                      tile.pair_end, own_sums, complete, sink);
      // The tile's grains are complete now, but for those in crossing pairs (kicked after them; in runs
      // of consecutive slots, TilePlan, which may reach from one tile into the next).
      std::size_t from = tile.grain_begin;
      if (deferred_until > from) {  // the rest of a run that began in an earlier tile
        from = std::min(deferred_until, tile.grain_end);
        set_aside(tile.grain_begin, from);
      }
      for (; next_deferred < deferred.size() && deferred[next_deferred].begin < tile.grain_end;
           ++next_deferred) {
        const SlotRun& run = deferred[next_deferred];
        kick(from, run.begin, sink);
        from = std::min(run.end, tile.grain_end);
        set_aside(run.begin, from);
        deferred_until = run.end;
      }
      kick(from, tile.grain_end, sink);
    }
    // One block split for the whole sweep, balanced on each thread's time at work (not waiting).
    double busy = 0.0;
    const auto wait_for_team = [&] {
      if (threads <= 1) return;
      busy += lap(since);
#pragma omp barrier
      lap(since);
    };
    wait_for_team();  // every drift done
    crossing_share_forces(law_, p, box, pairs, dt, pair_scratch_, stretch_in_place(pairs), t, crossing_sums);
    wait_for_team();  // every share evaluated
    add_crossing_forces(p, pairs, pair_scratch_, t);
    for (const auto& run : deferred) kick(run.begin, run.end, own_force_arrays(p));
    block_results_[tb].kinetic_virial_yy = kicked.kinetic_virial_yy;
    block_results_[tb].max_drift_sq = max_drift_sq;
    block_results_[tb].next_max_move_sq = kicked.next_max_move_sq;
    contact_sums_of_[tb] = own_sums;
    contact_sums_of_[static_cast<std::size_t>(threads) + tb] = crossing_sums;
    if (timed) thread_busy_[tb].seconds += busy + lap(since);
  };
  on_threads(threads, team_step);

  double max_drift_sq = 0.0, kinetic_virial_yy = 0.0;
  predicted_move_sq_ = 0.0;
  for (const auto& block : block_results_) {
    max_drift_sq = std::max(max_drift_sq, block.max_drift_sq);
    kinetic_virial_yy += block.kinetic_virial_yy;
    predicted_move_sq_ = std::max(predicted_move_sq_, block.next_max_move_sq);
  }
  prediction_valid_ = true;
  velocities_ahead_ = !complete;
  // The drift the list was checked for bounds the one that happened. Past a rebuild it is this step's
  // move alone, and a move the fresh list cannot cover is a breakdown.
  if (rebuild.due(max_drift_sq)) {
    if (rebuilt)
      throw PhysicalBreakdown(
          fmt::format("a grain moved {:.4g} d in one step, more than the list's skin "
                      "allows ({} d), at strain {:.4g}, time {:.6g} t_i",
                      std::sqrt(max_drift_sq), neighbor_list_.skin(), strain_, time_));
    throw std::logic_error(
        fmt::format("granmix internal error: the tiled step's list check predicted a "
                    "drift it did not get (largest drift² {} d²)",
                    max_drift_sq));
  }
  max_drift_sq_ = max_drift_sq;
  strain_since_build_ = strain_since_build;
  last_contacts_ = combine_contact_sums(contact_sums_of_);
  barostat_kinetic_virial_yy_ = kinetic_virial_yy_;  // what the next step's barostat reads (one step older)
  kinetic_virial_yy_ = kinetic_virial_yy;            // Σ m v_y² of this whole step
  time_ += dt;
  ++steps_;
  if (shearing()) strain_ += shear_rate * dt;
  check_last_contacts();
}

void ShearCell::check_sanity() const {
  const auto& p = particles_;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const bool finite = std::isfinite(p.x[i]) && std::isfinite(p.y[i]) && std::isfinite(p.vx[i]) &&
                        std::isfinite(p.vy[i]) && std::isfinite(p.omega[i]);
    const bool inside = p.x[i] >= 0.0 && p.x[i] < box_.length_x && p.y[i] >= 0.0 && p.y[i] < box_.length_y;
    if (!finite || !inside)
      throw PhysicalBreakdown(
          fmt::format("grain {} {} at ({:.6g}, {:.6g}) with velocity ({:.6g}, {:.6g}) at strain {:.4g}",
                      p.id[i], finite ? "lost from the cell" : "has a non-finite state", p.x[i], p.y[i],
                      p.vx[i], p.vy[i], strain_));
  }
  if (!std::isfinite(box_.length_y) || box_.length_y <= 0.0)
    throw PhysicalBreakdown(fmt::format("cell height became {} at strain {:.4g}", box_.length_y, strain_));
}

StressTensor ShearCell::stress() const {
  return measure().stress;
}

CellMeasures ShearCell::measure() const {
  const auto& p = particles_;
  const std::size_t n = p.size();
  CellMeasures m;
  m.time = time_;
  m.strain = strain_;
  m.length_y = box_.length_y;
  const double area = box_.area();
  double kxx = 0.0, kxy = 0.0, kyy = 0.0, kinetic = 0.0, rotational = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double grain_inverse_mass = inverse_mass(p.radius[i]);
    const double mass = 1.0 / grain_inverse_mass;
    const double ux = p.vx[i] - box_.streaming_velocity(p.y[i]);
    const double uy = p.vy[i];
    kxx += mass * ux * ux;
    kxy += mass * ux * uy;
    kyy += mass * uy * uy;
    kinetic += 0.5 * mass * (ux * ux + uy * uy);
    rotational += 0.5 * p.omega[i] * p.omega[i] / inverse_inertia(grain_inverse_mass, p.radius[i]);
  }
  m.kinetic_stress = {kxx / area, kxy / area, kxy / area, kyy / area};
  m.stress = {(last_contacts_.virial_xx + kxx) / area, (last_contacts_.virial_xy + kxy) / area,
              (last_contacts_.virial_yx + kxy) / area, (last_contacts_.virial_yy + kyy) / area};
  m.packing_fraction = grain_area_ / area;
  m.kinetic_energy = kinetic / static_cast<double>(n);
  m.rotational_energy = rotational / static_cast<double>(n);
  m.max_overlap = last_contacts_.max_overlap;

  // Contacts and stored elastic energy from the current list (no history update), in the list's order.
  // Each energy is split for an exact sum (split_for_exact_sum, ~4e-19 Pd² per term), so neither the
  // list's grouping by thread blocks nor the SIMD width changes the total, and the loop vectorises: a
  // merge of the segments into key order, with a plain sum, took ~0.3 ms of a 10⁴-grain sample, the
  // largest single-threaded part of a two-thread run (docs/dem-validation.md, 2026-12-25).
  const auto& pairs = neighbor_list_.pairs();
  const auto image = box_.with_inverses();
  const std::uint32_t* first = pairs.first.data();
  const std::uint32_t* second = pairs.second.data();
  const double* stretch = pairs.tangential_stretch.data();
  const double *x = p.x.data(), *y = p.y.data(), *radius = p.radius.data();
  std::size_t contacts = 0;
  double elastic_high = 0.0, elastic_low = 0.0;
#pragma omp simd reduction(+ : contacts, elastic_high, elastic_low)
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const auto i = first[k], j = second[k];
    const auto s = image.min_image(x[j] - x[i], y[j] - y[i]);
    const double overlap = radius[i] + radius[j] - std::sqrt(s.dx * s.dx + s.dy * s.dy);
    const bool touching = overlap > 0.0;
    const double pair_energy = contact_elastic_energy(law_, overlap, stretch[k]);  // a select, not a branch
    const auto energy = split_for_exact_sum(touching ? pair_energy : 0.0);
    contacts += touching ? 1 : 0;
    elastic_high += energy.high;
    elastic_low += energy.low;
  }
  const double elastic = elastic_high + elastic_low;
  m.coordination = 2.0 * static_cast<double>(contacts) / static_cast<double>(n);
  m.elastic_energy = elastic / static_cast<double>(n);
  return m;
}

// The per-grain arrays of the dynamic state under their checkpoint names: one list for save and load.
template <typename Cell, typename F>
void ShearCell::for_each_grain_array(Cell& cell, F&& f) {
  auto& p = cell.particles_;
  f("x", p.x);
  f("y", p.y);
  f("vx", p.vx);
  f("vy", p.vy);
  f("omega", p.omega);
  f("radius", p.radius);
  f("fx", p.fx);
  f("fy", p.fy);
  f("torque", p.torque);
  f("x_unwrap_offset", p.x_unwrap_offset);
  f("y_unwrap_offset", p.y_unwrap_offset);
  f("x_nonaffine", p.x_nonaffine);  // up to the last list build; drift_x holds the rest
  f("drift_x", cell.drift_x_);
  f("drift_y", cell.drift_y_);
}

// The scalar dynamic state under its checkpoint names: one table for save and load.
template <typename Cell, typename F>
void ShearCell::for_each_state_value(Cell& cell, F&& f) {
  f("length_x", cell.box_.length_x);
  f("length_y", cell.box_.length_y);
  f("shear_rate", cell.box_.shear_rate);
  f("shear_offset", cell.box_.shear_offset);
  f("time", cell.time_);
  f("strain", cell.strain_);
  f("steps", cell.steps_);
  f("kinetic_virial_yy", cell.kinetic_virial_yy_);
  f("barostat_kinetic_virial_yy", cell.barostat_kinetic_virial_yy_);
  f("contact_virial_xx", cell.last_contacts_.virial_xx);
  f("contact_virial_xy", cell.last_contacts_.virial_xy);
  f("contact_virial_yx", cell.last_contacts_.virial_yx);
  f("contact_virial_yy", cell.last_contacts_.virial_yy);
  f("max_overlap", cell.last_contacts_.max_overlap);
  f("max_overlap_pair", cell.last_contacts_.max_overlap_pair);
  f("contacts", cell.last_contacts_.contacts);
  f("strain_since_build", cell.strain_since_build_);
  f("length_y_at_build", cell.length_y_at_build_);
  f("max_drift_sq", cell.max_drift_sq_);
  f("builds_since_reorder", cell.builds_since_reorder_);
  f("barostat_on", cell.barostat_on_);
  // Summed when the cell was made; saved rather than summed again in the (re-sorted) storage order,
  // whose different round-off would change φ in its last digit after a restart.
  f("grain_area", cell.grain_area_);
  f("mean_body_sine", cell.mean_body_sine_);
}

void ShearCell::save(common::Hdf5File& file, const std::string& group) const {
  const auto& p = particles_;
  auto put = [&](const char* name, const auto& v) {
    if constexpr (std::is_same_v<std::remove_cvref_t<decltype(v)>, GrainArray>)
      file.write(group + "/" + name, v);
    else  // the drift counters (floats), as doubles: exact both ways
      file.write(group + "/" + name, std::vector<double>(v.begin(), v.end()));
  };
  file.write(group + "/id", p.id);
  for_each_grain_array(*this, put);
  const auto& pairs = neighbor_list_.pairs();
  file.write(group + "/pairs/first", std::vector<std::int64_t>(pairs.first.begin(), pairs.first.end()));
  file.write(group + "/pairs/second", std::vector<std::int64_t>(pairs.second.begin(), pairs.second.end()));
  file.write(group + "/pairs/tangential_stretch", pairs.tangential_stretch);
  for_each_state_value(*this, [&](const char* name, const auto& value) {
    using T = std::remove_cvref_t<decltype(value)>;
    if constexpr (std::is_same_v<T, double>)
      file.set_attribute(group, name, value);
    else
      file.set_attribute(group, name, static_cast<std::int64_t>(value));
  });
  file.set_attribute(group, "list_range", neighbor_list_.list_range());
  file.set_attribute(group, "list_builds", neighbor_list_.builds());
  // The contacts of the last force evaluation, which observers read between steps (a sample taken at
  // once after a restart, at a phase boundary, needs them): as grain-slot pairs with the force on the
  // second grain, so they survive a restart with another thread count.
  std::vector<std::int64_t> contact_first, contact_second;
  std::vector<double> contact_fx, contact_fy;
  for_each_contact([&](std::uint32_t i, std::uint32_t j, double fx, double fy) {
    contact_first.push_back(i);
    contact_second.push_back(j);
    contact_fx.push_back(fx);
    contact_fy.push_back(fy);
  });
  file.write(group + "/contacts/first", contact_first);
  file.write(group + "/contacts/second", contact_second);
  file.write(group + "/contacts/force_x", contact_fx);
  file.write(group + "/contacts/force_y", contact_fy);
}

void ShearCell::restore_contacts(const common::Hdf5File& file, const std::string& group) {
  const auto first = file.read_int64(group + "/contacts/first");
  const auto second = file.read_int64(group + "/contacts/second");
  const auto fx = file.read_doubles(group + "/contacts/force_x");
  const auto fy = file.read_doubles(group + "/contacts/force_y");
  if (second.size() != first.size() || fx.size() != first.size() || fy.size() != first.size())
    throw std::runtime_error("checkpoint " + file.path().string() +
                             " is damaged: contact arrays differ in length");
  // Each contact's pair in the restored list: segments are sorted by (first, second).
  const auto& pairs = neighbor_list_.pairs();
  const int segments = pairs.blocks() + 1;
  std::vector<std::vector<std::pair<std::uint32_t, std::size_t>>> found(static_cast<std::size_t>(segments));
  for (std::size_t c = 0; c < first.size(); ++c) {
    const auto key = std::pair{static_cast<std::uint32_t>(first[c]), static_cast<std::uint32_t>(second[c])};
    bool located = false;
    for (int s = 0; s < segments && !located; ++s) {
      std::size_t lo = pairs.segment_begin(s), hi = pairs.segment_end(s);
      while (lo < hi) {
        const std::size_t mid = lo + (hi - lo) / 2;
        if (std::pair{pairs.first[mid], pairs.second[mid]} < key)
          lo = mid + 1;
        else
          hi = mid;
      }
      if (lo < pairs.segment_end(s) && pairs.first[lo] == key.first && pairs.second[lo] == key.second) {
        found[static_cast<std::size_t>(s)].emplace_back(static_cast<std::uint32_t>(lo), c);
        located = true;
      }
    }
    if (!located)
      throw std::runtime_error("checkpoint " + file.path().string() +
                               " is damaged: a contact is not in the pair list");
  }
  for (int s = 0; s < segments; ++s) {
    auto& list = found[static_cast<std::size_t>(s)];
    std::sort(list.begin(), list.end());  // pair order, as the pair loop produces it
    auto& touching = pair_scratch_.touching(s);
    touching.indices.clear();
    touching.force_x.clear();
    touching.force_y.clear();
    for (const auto& [k, c] : list) {
      touching.indices.push_back(k);
      touching.force_x.push_back(fx[c]);
      touching.force_y.push_back(fy[c]);
    }
  }
  // The crossing segment went whole into the first crossing share (entry `blocks`); the others are empty.
  for (int entry = segments; entry < pair_scratch_.entries(); ++entry) {
    auto& touching = pair_scratch_.touching(entry);
    touching.indices.clear();
    touching.force_x.clear();
    touching.force_y.clear();
  }
}

void ShearCell::load(const common::Hdf5File& file, const std::string& group) {
  auto get = [&](const char* name, auto& v, std::size_t expected) {  // a grain or a pair array
    const auto values = file.read_doubles(group + "/" + name);
    if (values.size() != expected)
      throw std::runtime_error("checkpoint " + file.path().string() + ": " + group + "/" + name + " has " +
                               std::to_string(values.size()) + " values, expected " +
                               std::to_string(expected));
    v.assign(values.begin(), values.end());
  };
  auto& p = particles_;
  const auto ids = file.read_int64(group + "/id");
  const std::size_t n = ids.size();
  if (n != static_cast<std::size_t>(derived_.grain_count))
    throw std::runtime_error("checkpoint " + file.path().string() + " holds " + std::to_string(n) +
                             " grains, the parameters give " + std::to_string(derived_.grain_count));
  // Observers and outputs index by id, so the ids must be exactly 0..n−1 in some order.
  std::vector<bool> seen(n, false);
  for (const std::int64_t id : ids) {
    if (id < 0 || static_cast<std::size_t>(id) >= n || seen[static_cast<std::size_t>(id)])
      throw std::runtime_error("checkpoint " + file.path().string() + " is damaged: grain ids are not 0.." +
                               std::to_string(n - 1));
    seen[static_cast<std::size_t>(id)] = true;
  }
  p.resize(n);
  p.id = ids;
  // Checkpoints from before the unwrap offsets (2026-12-22) hold the integrated displacements
  // x_unwrapped, y_unwrapped: the offsets are those minus the positions.
  const bool integrated_unwrapped =
      !file.exists(group + "/x_unwrap_offset") && file.exists(group + "/x_unwrapped");
  for_each_grain_array(*this, [&](const char* name, auto& v) {
    const std::string_view array = name;
    if (integrated_unwrapped && (array == "x_unwrap_offset" || array == "y_unwrap_offset"))
      get(array == "x_unwrap_offset" ? "x_unwrapped" : "y_unwrapped", v, n);
    else
      get(name, v, n);
  });
  if (integrated_unwrapped)
    for (std::size_t i = 0; i < n; ++i) {
      p.x_unwrap_offset[i] -= p.x[i];
      p.y_unwrap_offset[i] -= p.y[i];
    }
  PairList pairs;
  const auto first = file.read_int64(group + "/pairs/first");
  const auto second = file.read_int64(group + "/pairs/second");
  get("pairs/tangential_stretch", pairs.tangential_stretch, first.size());
  if (second.size() != first.size())
    throw std::runtime_error("checkpoint " + file.path().string() + ": pair arrays differ in length");
  for (std::size_t k = 0; k < first.size(); ++k) {
    if (first[k] < 0 || second[k] < 0 || static_cast<std::size_t>(first[k]) >= n ||
        static_cast<std::size_t>(second[k]) >= n)
      throw std::runtime_error("checkpoint " + file.path().string() + ": pair " + std::to_string(k) +
                               " names a missing grain");
    pairs.first.push_back(static_cast<std::uint32_t>(first[k]));
    pairs.second.push_back(static_cast<std::uint32_t>(second[k]));
  }
  bool all_finite = true;
  // Checkpoints from before the fused half kicks (2026-12-18) lack the barostat's one-step-older
  // kinetic virial: such a resume reads the last one in its first step, as those binaries did.
  const bool has_barostat_kinetic = file.has_attribute(group, "barostat_kinetic_virial_yy");
  for_each_state_value(*this, [&](const char* name, auto& value) {
    using T = std::remove_cvref_t<decltype(value)>;
    if (!has_barostat_kinetic && std::string_view(name) == "barostat_kinetic_virial_yy") return;
    if constexpr (std::is_same_v<T, double>) {
      value = file.read_double_attribute(group, name);
      all_finite = all_finite && std::isfinite(value);
    } else if constexpr (std::is_same_v<T, bool>) {
      value = file.read_int64_attribute(group, name) != 0;
    } else {
      const std::int64_t stored = file.read_int64_attribute(group, name);
      if (stored < 0)
        throw std::runtime_error("checkpoint " + file.path().string() + " is damaged: " + name + " = " +
                                 std::to_string(stored));
      value = static_cast<T>(stored);
    }
  });
  if (!has_barostat_kinetic) barostat_kinetic_virial_yy_ = kinetic_virial_yy_;
  kick_pending_ = false;
  crossing_pending_ = false;
  velocities_ahead_ = false;
  prediction_valid_ = false;
  const double list_range = file.read_double_attribute(group, "list_range");
  all_finite = all_finite && std::isfinite(list_range);
  // A damaged checkpoint (a flipped bit HDF5 cannot detect) must be refused here, not crash the
  // neighbour list: grain sizes within the parameters' range, the cell's width as derived, finite
  // scalars, the Lees–Edwards offset within one period.
  constexpr double checkpoint_relative_tolerance = 1e-12;
  auto refuse = [&](const std::string& what) {
    throw std::runtime_error("checkpoint " + file.path().string() + " is damaged: " + what);
  };
  if (!all_finite) refuse("a non-finite cell scalar");
  if (last_contacts_.max_overlap_pair >= std::max<std::size_t>(pairs.size(), 1)) refuse("max_overlap_pair");
  const double tolerance = checkpoint_relative_tolerance * params_.diameter_max;
  for (std::size_t i = 0; i < n; ++i)
    if (!(p.radius[i] >= 0.5 * params_.diameter_min - tolerance &&
          p.radius[i] <= 0.5 * params_.diameter_max + tolerance))
      refuse("grain " + std::to_string(p.id[i]) + " has radius " + std::to_string(p.radius[i]));
  if (std::abs(box_.length_x - derived_.length_x) > checkpoint_relative_tolerance * derived_.length_x)
    refuse("cell width " + std::to_string(box_.length_x) + ", the parameters give " +
           std::to_string(derived_.length_x));
  if (!(std::abs(box_.shear_offset) <= box_.length_x) || !(box_.length_y > 0.0))
    refuse("cell offset or height");
  neighbor_list_.restore(std::move(pairs), list_range, file.read_int64_attribute(group, "list_builds"), n);
  body_force_per_mass_ = dem::body_force_per_mass(params_.modulation, box_.length_x, grain_area_);
  plan_tiles_for_list();
  body_sine_.assign(n, 0.0);
  pair_scratch_.resize(params_.threads);
  restore_contacts(file, group);
  check_sanity();
}

}  // namespace granmix::dem
