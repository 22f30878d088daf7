#pragma once
// The simulated shear cell: grains, Lees–Edwards box, pair list and barostat, advanced by velocity
// Verlet. Measurements (rheology here, diffusion in observers) read it between steps.
//
// One step (dt):  v += F/m dt/2, ω += τ/I dt/2;  r += v dt (wrapped through the box);  Δx += γ̇L_y dt;
//                 barostat: L_y ← L_y (1 + dt (σ_yy − P)/(P τ_p)) with y remapped affinely (σ_yy: the
//                 last contact virial and the kinetic Σ m v_y² of the step before, see barostat_scale);
//                 rebuild the list if needed;  F, τ from the contact law;  v += F/m dt/2, ω += τ/I dt/2.
// At list rebuilds the grains are re-sorted into cell order (row-major cells of the list range), so a
// grain's neighbours sit near it in memory; measurements follow grains by id, never by storage slot.
//
// The tiled step (ShearCellParameters::tile_grains; by default in cells of at least
// auto_tiled_grains_per_thread grains per thread, never with a body force) does the same arithmetic in
// another order: each
// thread sweeps its grain block in tiles (tile_plan.hpp), drifting a tile's grains just ahead of its
// pairs, evaluating them and giving the tile's grains both half kicks (this step's second, the next
// step's first) while they are in cache; the grains of crossing pairs are kicked once those are added.
// Such a step sums its forces in a small ring per thread (ForceRing) rather than in the grains' arrays,
// which then only the last step of an advance() call fills (the state observers and checkpoints read).
// The list is therefore checked before the drift rather than after it: the kicks also compute exactly
// the largest move the next drift will make (kick_and_predict), and a list that the largest drift so
// far plus that move could outgrow is rebuilt first. The sums are exact, so the trajectory is bit for bit
// that of the untiled step (tests/dem/test_shear_cell.cpp).
#include <atomic>
#include <cmath>
#include <cstdint>
#include <string>

#include "dem/box.hpp"
#include "dem/contact_law.hpp"
#include "dem/integrator.hpp"
#include "dem/neighbor_list.hpp"
#include "dem/pair_forces.hpp"
#include "dem/parameters.hpp"
#include "dem/particles.hpp"
#include "dem/thread_balance.hpp"
#include "dem/tile_plan.hpp"

namespace granmix::common {
class Hdf5File;
}

namespace granmix::dem {

// Cauchy stress, positive in compression [P]: σ_ab = (1/A) [Σ_contacts r_a f_b + Σ_grains m v'_a v'_b],
// v' the velocity relative to the mean streaming flow. The shear stress resisting the flow is −σ_xy.
struct StressTensor {
  double xx = 0.0, xy = 0.0, yx = 0.0, yy = 0.0;
};

// Instantaneous state measures, taken between steps.
struct CellMeasures {
  double time = 0.0;            // [t_i] since the start
  double strain = 0.0;          // γ̇ t accumulated while shearing
  StressTensor stress;          // contact + kinetic [P]
  StressTensor kinetic_stress;  // kinetic part only [P]
  double packing_fraction = 0.0;
  double coordination = 0.0;       // 2 × contacts / grains
  double length_y = 0.0;           // [d]
  double kinetic_energy = 0.0;     // of velocities relative to the streaming flow, per grain [Pd³]
  double rotational_energy = 0.0;  // per grain [Pd³]
  double elastic_energy = 0.0;     // in contact springs, per grain [Pd³]
  double max_overlap = 0.0;        // [d]
};

// The tiled step chosen by the cell's size (tile_grains -1): it pays where the step's state no longer
// stays in the last-level cache between passes (~170 B per grain; 32 MB on the AVX2 host), and costs a
// few per cent below that, where its separate kick loop is extra work. Tiled against untiled, paired in
// one cell (bench_dem BM_TiledToUntiled; docs/dem-validation.md, 2026-12-21): 1 thread 10⁴ grains
// ×1.03-1.05, 2×10⁵ ×0.96, 10⁶ ×0.85-0.91; 2 threads (noisier) 10⁴ ×1.05-1.09, 2×10⁵ ×0.89-1.04,
// 4×10⁵ ×0.91, 10⁶ ×0.83-1.03.
inline constexpr std::size_t auto_tiled_grains_per_thread = 200'000;
// Its tiles: at 10⁶ grains on 1 thread, tiles of 1024 grains ×0.90, 2048 ×0.85, 4096 ×0.86, 8192 ×0.88.
inline constexpr std::size_t auto_tile_grains = 2048;

class ShearCell {
 public:
  // A new cell: random loose packing from params.seed, not yet compressed, not shearing.
  explicit ShearCell(const ShearCellParameters& params);
  // A cell from given grains and box (tests, restarts); the pair list is built here.
  ShearCell(const ShearCellParameters& params, Particles particles, LeesEdwardsBox box);

  // Advances `steps` whole steps. Between two steps of one call the second half kick of the first is
  // fused into the first pass of the next (one sweep over the state instead of two; the tiled step gives
  // both right after the forces instead); the trajectory is bit for bit the same however the steps are
  // split into calls, and between calls the state is always that of a whole step (what observers and
  // checkpoints read). A failure inside a tiled call leaves the velocities half a kick ahead.
  void advance(std::int64_t steps);
  void step() { advance(1); }
  void run(std::int64_t steps) { advance(steps); }

  // Start shearing at the imposed γ̇: the grains are given the mean streaming velocity profile.
  void start_shearing();
  bool shearing() const { return box_.shear_rate != 0.0; }
  // Turns the barostat off (tests of conservation laws at fixed volume).
  void set_barostat(bool on) { barostat_on_ = on; }
  // Switches between the tiled and the untiled step (ShearCellParameters::tile_grains) between advance()
  // calls; the trajectory is the same either way (benchmarks compare the two on one cell).
  void set_tile_grains(int tile_grains);
  // Switches the tiled step's force rings (ForceRing) on or off between advance() calls; the trajectory
  // is the same either way (benchmarks compare the two on one cell). On by default.
  void set_force_rings(bool on) { force_rings_on_ = on; }
  // The grains each thread's force ring holds in the tiled step (0 untiled or before one was planned).
  std::size_t force_ring_grains() const {
    return tiled() && !force_rings_.empty() ? force_rings_.front().grains() : 0;
  }
  // Changes the Verlet skin (ShearCellParameters::skin) between advance() calls; the list is rebuilt
  // with it before the next force evaluation. The trajectory does not depend on the skin (the list
  // always holds every touching pair, and the force sums are exact in any order), so benchmarks compare
  // skins on one cell.
  void set_skin(double skin);

  CellMeasures measure() const;
  StressTensor stress() const;

  const Particles& particles() const { return particles_; }
  // A grain's continuous trajectory, by storage slot [d]: its lab-frame displacement since the start,
  // never wrapped (so crossing the Lees–Edwards boundary takes the shift automatically), and its x
  // displacement relative to the mean streaming flow (particles.hpp).
  double unwrapped_x(std::size_t slot) const { return particles_.x[slot] + particles_.x_unwrap_offset[slot]; }
  double unwrapped_y(std::size_t slot) const { return particles_.y[slot] + particles_.y_unwrap_offset[slot]; }
  double nonaffine_x(std::size_t slot) const { return particles_.x_nonaffine[slot] + drift_x_[slot]; }
  // Writable grains (tests, restarts): the next step recomputes what it predicted from them.
  Particles& particles() {
    prediction_valid_ = false;
    return particles_;
  }
  const LeesEdwardsBox& box() const { return box_; }
  const NeighborList& neighbor_list() const { return neighbor_list_; }
  const ShearCellParameters& parameters() const { return params_; }
  const DerivedQuantities& derived() const { return derived_; }
  const LinearSpringDashpot& contact_law() const { return law_; }
  double time() const { return time_; }
  double strain() const { return strain_; }
  std::int64_t steps() const { return steps_; }
  double time_step() const { return derived_.time_step; }
  double grain_area() const { return grain_area_; }

  // Checkpoint: every bit of dynamic state, so a restored cell continues exactly as this one would.
  void save(common::Hdf5File& file, const std::string& group) const;
  void load(const common::Hdf5File& file, const std::string& group);

  // Physical sanity after a step (third error tier): throws PhysicalBreakdown naming the grain.
  void check_sanity() const;

  // The modulated body force (body_force.hpp): G [d/t_i²] (0 without modulation) and the force on the
  // grain in `slot` at the last force evaluation [Pd²].
  double body_force_per_mass() const { return body_force_per_mass_; }
  double body_force_x(std::size_t slot) const;

  // Calls f(first_slot, second_slot, fx, fy) for every contact of the last force evaluation, with the
  // force on the second grain [Pd²] (the first feels −f). Only the last step of an advance() call records
  // them, which is the step a caller sees.
  // In (first, second) slot order, the same for any thread blocks, so sums over contacts are too.
  template <typename F>
  void for_each_contact(F&& f) const {
    const auto& pairs = neighbor_list_.pairs();
    merge_sorted_streams(
        contact_groups(), [&](int e) { return pair_scratch_.touching(e).indices.size(); },
        [&](int e, std::size_t c) { return pairs.key(pair_scratch_.touching(e).indices[c]); },
        [&](int e, std::size_t c) {
          const auto& touching = pair_scratch_.touching(e);
          const auto k = touching.indices[c];
          f(pairs.first[k], pairs.second[k], touching.force_x[c], touching.force_y[c]);
        });
  }
  // The same contacts in groups (2T for T threads: each block's own, then each thread's share of those
  // that cross blocks), which threads can visit apart; within a group in slot order, but which group a
  // contact is in depends on the thread blocks, so sums over groups must be exact (split_for_exact_sum).
  int contact_groups() const { return pair_scratch_.entries(); }
  template <typename F>
  void for_each_contact_in_group(int group, F&& f) const {
    const auto& pairs = neighbor_list_.pairs();
    const auto& touching = pair_scratch_.touching(group);
    for (std::size_t c = 0; c < touching.indices.size(); ++c) {
      const auto k = touching.indices[c];
      f(pairs.first[k], pairs.second[k], touching.force_x[c], touching.force_y[c]);
    }
  }

 private:
  void compute_forces();
  // The scalar state a step changes, as one value: inside a team's region each thread steps its own
  // copy (untiled_steps), and the cell takes thread 0's when the region ends.
  struct StepState {
    LeesEdwardsBox box;
    ContactSums last_contacts;
    double kinetic_virial_yy;
    double barostat_kinetic_virial_yy;
    bool kick_pending;
    bool crossing_pending;
    double max_drift_sq;
    double strain_since_build;
    double time;
    double strain;
    std::int64_t steps;
  };
  StepState step_state() const;
  void set_step_state(const StepState& state);
  // The untiled steps of an advance() with `remaining` steps to go, as many as one parallel region
  // runs (up to a list rebuild, which it then does, and the step's forces); returns how many it ran.
  // Every step but the last of advance() leaves its second half kick to the next step's first pass.
  std::int64_t untiled_steps(std::int64_t remaining);
  // One tiled step; without `complete` its second half kick is left to the next step's kicks.
  void tiled_step(bool complete);
  // Throws PhysicalBreakdown when the last force evaluation found an overlap beyond the model's range.
  void check_last_contacts() const;
  // The tile size of the tiled step for these parameters and this cell, 0 for the untiled step.
  std::size_t tiled_step_tile_grains() const;
  bool tiled() const { return tiled_step_tile_grains() > 0; }
  // The tiled step's plan for the current list (after a build, a restore or a change of tile size).
  void plan_tiles_for_list();
  // The barostat's L_y(new)/L_y(old) for the next step, from the last contact virial, the kinetic
  // Σ m v_y² of the step before [Pd³] and the cell area [d²]; without arguments, the cell's.
  double barostat_scale(double contact_virial_yy, double kinetic_virial_yy, double area) const;
  double barostat_scale() const;
  // The tiled step's prediction from the state as it is (a whole step): kick_and_predict without kicks.
  void predict_next_drift();
  void complete_pending_kick();
  template <typename Cell, typename F>
  static void for_each_grain_array(Cell& cell, F&& f);
  template <typename Cell, typename F>
  static void for_each_state_value(Cell& cell, F&& f);
  // When the list must be rebuilt: once 2·sqrt(largest squared drift since the build) + affine > skin.
  struct RebuildCriterion {
    double affine = 0.0;  // the affine change of a listed pair's separation since the build [d]
    double skin = 0.0;    // [d]
    bool forced = false;  // the list was built for another skin (set_skin)
    bool due(double max_drift_sq) const { return forced || 2.0 * std::sqrt(max_drift_sq) + affine > skin; }
  };
  // With the cell height `length_y` [d] at the check.
  RebuildCriterion rebuild_criterion(double strain_since_build, double length_y) const;
  void rebuild_list();
  void reorder_grains();
  void add_body_force(double length_y);  // in a cell of height length_y [d]
  void restore_contacts(const common::Hdf5File& file, const std::string& group);

  ShearCellParameters params_;
  DerivedQuantities derived_;
  LinearSpringDashpot law_;
  Particles particles_;
  LeesEdwardsBox box_;
  NeighborList neighbor_list_;
  PairLoopScratch pair_scratch_;
  ContactSums last_contacts_;
  double kinetic_virial_yy_ = 0.0;           // Σ m v_y² after the last step [Pd³]
  double barostat_kinetic_virial_yy_ = 0.0;  // ... after the step before: the next step's barostat reads it
  bool kick_pending_ = false;                // inside advance(): the last step awaits its second half kick
  bool crossing_pending_ = false;            // ... and its crossing pairs' forces (added by the next pass)
  // Inside advance(), tiled step: the velocities are half a step ahead (both half kicks given).
  bool velocities_ahead_ = false;
  // The tiled step's prediction of the next drift (kick_and_predict), valid until the state is changed
  // from outside a step: the largest squared move it will give a grain [d²].
  bool prediction_valid_ = false;
  double predicted_move_sq_ = 0.0;
  TilePlan tile_plan_;
  // A thread's force sums in a tiled step that kicks twice (ForceSink): grain i's at [i mod size], the
  // size a power of two no smaller than the tile plan's window, so that they stay in cache (at 10⁶
  // grains, 3 × 8 B a grain each step that the grains' own arrays would read from memory and write back).
  // A grain's kick, or its set-aside for the crossing pairs, zeroes its entry.
  struct ForceRing {
    GrainArray fx, fy, torque;
    void resize(std::size_t grains) {
      for (auto* v : {&fx, &fy, &torque}) v->assign(grains, 0.0);
    }
    void clear() { resize(fx.size()); }
    // Its size, or 0 if its arrays differ (a resize that failed half-way), so that it is resized again.
    std::size_t grains() const {
      return fx.size() == fy.size() && fx.size() == torque.size() ? fx.size() : 0;
    }
    ForceSink sink() {
      return {fx.data(), fy.data(), torque.data(), static_cast<std::uint32_t>(fx.size() - 1)};
    }
  };
  std::vector<ForceRing> force_rings_;
  bool force_rings_on_ = true;
  bool barostat_on_ = true;
  double grain_area_ = 0.0;
  double time_ = 0.0;
  double strain_ = 0.0;
  std::int64_t steps_ = 0;
  // Neighbour-list rebuild bookkeeping (displacements relative to the affine flow since the build).
  DriftArray drift_x_, drift_y_;
  double strain_since_build_ = 0.0;
  double length_y_at_build_ = 0.0;
  double max_drift_sq_ = 0.0;
  std::int64_t builds_since_reorder_ = 0;
  std::vector<std::uint32_t> reorder_scratch_, cell_of_slot_, reorder_counts_, reorder_cell_start_;
  GrainArray permute_scratch_;
  // What each grain block's thread hands the others in a step, a cache line each (the other threads
  // read them after a barrier or after its pass_arrival_ flag; in one line, the cores would trade it
  // back and forth every step). Each is written by its thread in every step that reads it, so nothing
  // is reset between steps. The untiled step uses two sets, alternating with the step's parity (T each:
  // a thread may begin the next step while another still reads this one's).
  struct alignas(cache_line_bytes) BlockResults {
    double kinetic_virial_yy = 0.0;            // Σ m v_y² after this step's second half kick [Pd³]
    double completed_kinetic_virial_yy = 0.0;  // ... after the last step's, when it is fused into this one
    double max_drift_sq = 0.0;                 // largest drift² since the list build [d²]
    double next_max_move_sq = 0.0;             // tiled step: largest squared move of the next drift [d²]
  };
  std::vector<BlockResults> block_results_;
  // Each thread's parts of a force evaluation (its own pairs', then its crossing share's: 2T), in two
  // sets by the step's parity like block_results_.
  std::vector<ContactSums> contact_sums_of_;
  // Each thread's time at work in the steps since the last rebuild (its pass, forces and kicks, not its
  // waits) [s]. A cache line each: the threads add to them every step.
  struct alignas(cache_line_bytes) ThreadBusy {
    double seconds = 0.0;
  };
  std::vector<ThreadBusy> thread_busy_;
  // Step generation up to which each block's thread has done a part of the step (untiled_steps), a
  // cache line each: its pass (a thread waits for the others' only after its own pairs, so this is a
  // flag, not a barrier), and its forces (the end of a step: a barrier of flags, one cache line from each
  // thread to the other instead of an OpenMP barrier's ~1.1–1.4 µs on this project's machine).
  struct alignas(cache_line_bytes) ArrivalFlag {
    std::atomic<std::uint64_t> generation{0};
    ArrivalFlag() = default;
    ArrivalFlag(const ArrivalFlag& other) : generation(other.generation.load()) {}
    ArrivalFlag& operator=(const ArrivalFlag& other) {
      generation.store(other.generation.load());
      return *this;
    }
  };
  std::vector<ArrivalFlag> pass_arrival_, forces_arrival_;
  std::uint64_t pass_generation_ = 0;  // never reset (a restored step count may repeat)
  double body_force_per_mass_ = 0.0;   // G [d/t_i²]
  double mean_body_sine_ = 0.0;        // s̄ of the last force evaluation
  std::vector<double> body_sine_;      // sin(2πy/L_y) per slot, scratch
};

}  // namespace granmix::dem
