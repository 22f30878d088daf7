// Invariants of the assembled shear cell: force balance, momentum, angular momentum, determinism,
// checkpoint restarts, and the steady sheared state of a small cell.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <string>
#include <tuple>

#include "common/hdf5_file.hpp"
#include "dem/diffusion_observer.hpp"
#include "dem/shear_run.hpp"
#include "test_support.hpp"

using namespace granmix::dem;
using granmix::dem::testing::shared_and_one_thread_summaries;

namespace {

ShearCellParameters small_cell(int grains = 12) {
  ShearCellParameters params;
  params.grains_x = grains;
  params.grains_y = grains;
  params.inertial_number = 0.1;
  params.preparation_time = 20.0;
  params.transient_strain = 1.0;
  params.measure_strain = 1.0;
  return params;
}

double momentum(const GrainArray& velocity, const Particles& p) {
  double sum = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) sum += velocity[i] * disc_mass(p.radius[i]);
  return sum;
}

}  // namespace

// Newton's third law in the pair loop: total force and total torque-plus-moment vanish to round-off.
// Round-off of a sum of ~500 forces of size ~1 is ~1e-13; 1e-10 of the force scale fails on any
// missing reaction force.
TEST(ShearCell, ForcesAreAntisymmetricAndConserveAngularMomentum) {
  constexpr double tolerance_relative = 1e-10;
  auto params = small_cell();
  params.cohesion_number = 2.0;  // adhesion and friction both active
  ShearCell cell(params);
  cell.run(5000);  // into compression: many contacts
  cell.start_shearing();
  cell.run(2000);
  const auto& p = cell.particles();
  double sum_fx = 0, sum_fy = 0, scale = 0, sum_torque = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    sum_fx += p.fx[i];
    sum_fy += p.fy[i];
    sum_torque += p.torque[i];
    scale += std::abs(p.fx[i]) + std::abs(p.fy[i]);
  }
  ASSERT_GT(scale, 1.0);
  EXPECT_NEAR(sum_fx, 0.0, tolerance_relative * scale);
  EXPECT_NEAR(sum_fy, 0.0, tolerance_relative * scale);
  // Σ τ_i + Σ_pairs r × F = 0, and the pair moments are the contact stress asymmetry times the area.
  const auto m = cell.measure();
  const double moment_of_forces = (m.stress.xy - m.stress.yx) * cell.box().area();
  EXPECT_NEAR(sum_torque + moment_of_forces, 0.0, tolerance_relative * scale * cell.box().length_y);
}

// Without shear the lab frame is inertial: total momentum is conserved (the barostat remaps
// positions only). Relative to Σ m|v| the drift is round-off.
TEST(ShearCell, MomentumConservedWithoutShear) {
  constexpr double tolerance_relative = 1e-10;
  auto params = small_cell();
  ShearCell cell(params);
  cell.run(3000);
  const auto& p = cell.particles();
  const double px = momentum(p.vx, p), py = momentum(p.vy, p);
  double scale = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i)
    scale += (std::abs(p.vx[i]) + std::abs(p.vy[i])) * disc_mass(p.radius[i]);
  ASSERT_GT(scale, 0.0);
  cell.run(3000);
  EXPECT_NEAR(momentum(p.vx, p), px, tolerance_relative * scale);
  EXPECT_NEAR(momentum(p.vy, p), py, tolerance_relative * scale);
}

TEST(ShearCell, SameSeedAndThreadsGiveIdenticalTrajectories) {
  for (int threads : {1, 2}) {
    auto params = small_cell();
    params.threads = threads;
    ShearCell a(params), b(params);
    a.run(3000);
    b.run(3000);
    a.start_shearing();
    b.start_shearing();
    a.run(2000);
    b.run(2000);
    EXPECT_EQ(a.particles().x, b.particles().x) << threads << " threads";
    EXPECT_EQ(a.particles().vy, b.particles().vy) << threads << " threads";
    EXPECT_EQ(a.box().length_y, b.box().length_y);
  }
}

namespace {

// Largest |difference| of a per-grain quantity between two cells, matching grains by id: value(cell, k)
// is the quantity of the grain in storage slot k.
template <class ValueOfSlot>
double largest_value_difference_by_id(const ShearCell& a, const ShearCell& b, const ValueOfSlot& value) {
  std::vector<double> va, vb;
  to_id_order(
      a.particles(), [&](std::size_t k) { return value(a, k); }, va);
  to_id_order(
      b.particles(), [&](std::size_t k) { return value(b, k); }, vb);
  double largest = 0.0;
  for (std::size_t i = 0; i < va.size(); ++i) largest = std::max(largest, std::abs(va[i] - vb[i]));
  return largest;
}
double largest_difference_by_id(const ShearCell& a, const ShearCell& b, const GrainArray Particles::*field) {
  return largest_value_difference_by_id(
      a, b, [field](const ShearCell& cell, std::size_t k) { return (cell.particles().*field)[k]; });
}

// Two cells that differ only in the last bit of some pair forces drift apart by round-off amplified
// by the chaos of the packing. After 3000 steps of compression and 1000 of shear (16x16 grains), seeds
// 1–5 gave at most 6.7e-12 d (re-sorting); a change of the physics moves grains by ~1e-4 d per step.
// 1e-9 d leaves a factor 150 for the amplification to vary.
constexpr double reordered_sum_tolerance = 1e-9;

// Compresses and then shears a cell for the round-off comparisons.
// The contacts of the last force evaluation (for_each_contact) by grain id, the smaller id first with
// the force on the other grain, sorted: comparable between cells whose storage slots differ.
std::vector<std::tuple<std::int64_t, std::int64_t, double, double>> contacts_by_id(const ShearCell& cell) {
  std::vector<std::tuple<std::int64_t, std::int64_t, double, double>> list;
  const auto& id = cell.particles().id;
  cell.for_each_contact([&](std::uint32_t i, std::uint32_t j, double fx, double fy) {
    if (id[i] < id[j])
      list.emplace_back(id[i], id[j], fx, fy);
    else
      list.emplace_back(id[j], id[i], -fx, -fy);  // the force on the other grain
  });
  std::sort(list.begin(), list.end());
  return list;
}

void compress_and_shear(ShearCell& cell, std::int64_t sheared_steps = 1000) {
  cell.run(3000);
  cell.start_shearing();
  cell.run(sheared_steps);
}

// A small cell compressed and sheared for 1500 steps, saved into `path` (group "cell").
void shear_and_save(ShearCell& cell, const std::filesystem::path& path) {
  compress_and_shear(cell, 1500);
  granmix::common::Hdf5File file(path, granmix::common::Hdf5File::Mode::create_truncate);
  cell.save(file, "cell");
}

}  // namespace

// Re-sorting the grains in memory moves storage slots only: a cell that re-sorts at every list build
// follows the same trajectory, grain by grain, as one that never does: to round-off, since a pair's
// grains may swap places (the smaller slot comes first), and the law's arithmetic is antisymmetric in
// them only to the last bit.
TEST(ShearCell, SpatialReorderingChangesOnlyTheStorageOrder) {
  auto params = small_cell(16);
  params.skin = 0.02;  // many list builds (each one re-sorts) within the short comparison
  params.reorder_interval = 0;
  ShearCell fixed_order(params);
  params.reorder_interval = 1;
  ShearCell reordered(params);
  compress_and_shear(fixed_order);
  compress_and_shear(reordered);
  ASSERT_GT(reordered.neighbor_list().builds(), 20);
  std::size_t moved = 0;
  for (std::size_t k = 0; k < reordered.particles().size(); ++k)
    moved += reordered.particles().id[k] != static_cast<std::int64_t>(k);
  EXPECT_GT(moved, 0u) << "no grain changed slot: the test does not exercise the re-sort";
  EXPECT_LT(largest_difference_by_id(fixed_order, reordered, &Particles::x_unwrap_offset),
            reordered_sum_tolerance);
  EXPECT_LT(largest_difference_by_id(fixed_order, reordered, &Particles::y_unwrap_offset),
            reordered_sum_tolerance);
  EXPECT_LT(largest_difference_by_id(fixed_order, reordered, &Particles::omega), reordered_sum_tolerance);
}

// Threads own grain blocks, which move at every list build to balance the threads' measured speed
// (thread_balance.hpp), and the pairs across blocks are added afterwards: the same forces summed in
// another order. The terms are rounded to a fixed quantum first, so the sums are exact and 1, 2 and 3
// threads follow the same trajectory bit for bit (with the modulating body force too).
TEST(ShearCell, ThreadCountsGiveIdenticalTrajectories) {
  for (double modulation : {0.0, 0.05}) {
    auto params = small_cell(16);
    params.modulation = modulation;
    ShearCell one(params);
    compress_and_shear(one);
    for (int threads : {2, 3, 4}) {
      params.threads = threads;
      ShearCell several(params);
      compress_and_shear(several);
      EXPECT_EQ(largest_difference_by_id(one, several, &Particles::x_unwrap_offset), 0.0) << threads;
      EXPECT_EQ(largest_difference_by_id(one, several, &Particles::y_unwrap_offset), 0.0) << threads;
      EXPECT_EQ(largest_difference_by_id(one, several, &Particles::omega), 0.0) << threads;
      EXPECT_EQ(one.box().length_y, several.box().length_y) << threads;
      EXPECT_EQ(one.stress().xy, several.stress().xy) << threads;
    }
  }
}

// From default_min_grains_per_build_thread grains per thread the list rebuild and the grains' re-sorting
// are shared among the threads (between the step's two parallel regions): a 64x64 cell on 2 threads
// must still follow the 1-thread trajectory bit for bit, with the same list, through the compression's
// many rebuilds and some shear.
TEST(ShearCell, SharedRebuildGivesTheSerialTrajectory) {
  auto params = small_cell(64);
  params.reorder_interval = 1;  // (the default) re-sorted at every build: the shared permutation runs too
  ShearCell one(params);
  params.threads = 2;
  ShearCell two(params);
  params.tile_grains = 512;  // and the tiled step (it rebuilds outside its region, and at other steps:
                             // its check runs before the drift, from a prediction)
  ShearCell tiled(params);
  ASSERT_EQ(two.neighbor_list().build_threads(two.particles().size()), 2);
  // The listed pairs with their history, by grain id, sorted.
  const auto listed = [](const ShearCell& cell) {
    std::vector<std::tuple<std::int64_t, std::int64_t, double>> by_id;
    const auto& pairs = cell.neighbor_list().pairs();
    const auto& id = cell.particles().id;
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const auto a = id[pairs.first[k]], b = id[pairs.second[k]];
      by_id.emplace_back(std::min(a, b), std::max(a, b), pairs.tangential_stretch[k]);
    }
    std::sort(by_id.begin(), by_id.end());
    return by_id;
  };
  compress_and_shear(one);
  compress_and_shear(two);
  compress_and_shear(tiled);
  ASSERT_GT(two.neighbor_list().builds(), 10);
  EXPECT_EQ(one.neighbor_list().builds(), two.neighbor_list().builds());
  EXPECT_EQ(one.particles().id, two.particles().id);  // the same re-sorting
  EXPECT_EQ(one.particles().x_unwrap_offset, two.particles().x_unwrap_offset);
  EXPECT_EQ(one.particles().omega, two.particles().omega);
  EXPECT_EQ(listed(one), listed(two));
  ASSERT_GT(tiled.neighbor_list().builds(), 10);
  EXPECT_EQ(largest_difference_by_id(one, tiled, &Particles::x_unwrap_offset), 0.0);
  EXPECT_EQ(largest_difference_by_id(one, tiled, &Particles::omega), 0.0);
}

// advance(n) fuses each step's second half kick into the next step's first pass; one step at a time it
// runs them apart. Both must give the same trajectory bit for bit (the same arithmetic per grain, and the
// barostat reads the same one-step-older kinetic virial either way), through compression, list
// rebuilds and shear, with and without the modulating body force, on one and two threads. Chunks of
// uneven lengths put the unfused steps at arbitrary places.
TEST(ShearCell, FusedHalfKicksDoNotChangeTheTrajectory) {
  for (double modulation : {0.0, 0.05}) {
    for (int threads : {1, 2}) {
      auto params = small_cell(16);
      params.modulation = modulation;
      params.threads = threads;
      ShearCell fused(params), stepped(params);
      fused.advance(3000);
      for (int s = 0; s < 3000; ++s) stepped.step();
      fused.start_shearing();
      stepped.start_shearing();
      for (std::int64_t chunk : {1, 7, 250, 2, 740}) fused.advance(chunk);
      for (int s = 0; s < 1000; ++s) stepped.step();
      ASSERT_EQ(fused.steps(), stepped.steps());
      EXPECT_EQ(largest_difference_by_id(fused, stepped, &Particles::x_unwrap_offset), 0.0) << threads;
      EXPECT_EQ(largest_difference_by_id(fused, stepped, &Particles::vx), 0.0) << threads;
      EXPECT_EQ(largest_difference_by_id(fused, stepped, &Particles::vy), 0.0) << threads;
      EXPECT_EQ(largest_difference_by_id(fused, stepped, &Particles::omega), 0.0) << threads;
      EXPECT_EQ(fused.box().length_y, stepped.box().length_y) << threads;
      EXPECT_EQ(fused.stress().yy, stepped.stress().yy) << threads;
      // The contacts the observers read: the fused steps do not record them, the last one must.
      const auto fused_contacts = contacts_by_id(fused);
      EXPECT_GT(fused_contacts.size(), 50u);  // 71–77 here: enough to compare
      EXPECT_EQ(fused_contacts, contacts_by_id(stepped)) << threads;
    }
  }
}

// The tiled step (tile_grains > 0) drifts, evaluates and kicks tile by tile and decides list rebuilds
// before the drift from an exact prediction; the untiled step (tile_grains 0) runs one pass, then all
// pairs, and decides after the drift. The same arithmetic per grain and per pair, and exact sums: the
// same trajectory bit for bit, through compression, list rebuilds and shear, in advance() calls of
// uneven lengths, on 1, 2 and 3 threads, with tiles small enough that each block has several.
TEST(ShearCell, TiledStepGivesTheUntiledTrajectory) {
  for (int threads : {1, 2, 3}) {
    auto params = small_cell(16);
    params.threads = threads;
    params.skin = 0.02;  // many list builds within the comparison
    auto untiled_params = params;
    untiled_params.tile_grains = 0;
    params.tile_grains = 40;  // 256 grains: 2-7 tiles per block
    ShearCell tiled(params), untiled(untiled_params);
    for (ShearCell* cell : {&tiled, &untiled}) {
      cell->advance(3000);
      cell->start_shearing();
      for (std::int64_t chunk : {1, 7, 250, 2, 740}) cell->advance(chunk);
    }
    EXPECT_GT(tiled.neighbor_list().builds(), 40) << threads;  // the rebuild decision was exercised
    // The force rings are smaller than the cell: on one thread grains a ring apart share an entry in
    // turn within a step, and on three a block's slots wrap around its ring.
    EXPECT_GT(tiled.force_ring_grains(), 0u) << threads;
    EXPECT_LT(tiled.force_ring_grains(), tiled.particles().size()) << threads;
    EXPECT_EQ(largest_difference_by_id(tiled, untiled, &Particles::x_unwrap_offset), 0.0) << threads;
    EXPECT_EQ(largest_difference_by_id(tiled, untiled, &Particles::y_unwrap_offset), 0.0) << threads;
    EXPECT_EQ(largest_difference_by_id(tiled, untiled, &Particles::vx), 0.0) << threads;
    EXPECT_EQ(largest_difference_by_id(tiled, untiled, &Particles::omega), 0.0) << threads;
    EXPECT_EQ(tiled.box().length_y, untiled.box().length_y) << threads;
    EXPECT_EQ(tiled.stress().xy, untiled.stress().xy) << threads;
    EXPECT_EQ(tiled.measure().coordination, untiled.measure().coordination) << threads;
    // The contacts the observers read, by grain id (the two steps re-sort the grains at different
    // moments, so their slots differ): the same pairs and forces.
    const auto tiled_contacts = contacts_by_id(tiled);
    EXPECT_GT(tiled_contacts.size(), 50u) << threads;
    EXPECT_EQ(tiled_contacts, contacts_by_id(untiled)) << threads;
  }
}

namespace {

// A cell with skin 0.03 d (a rebuild every few steps) and one with 0.5 d (rarely rebuilt, its list holding
// every pair with a wide margin), both from `params`, compressed 3000 steps and sheared 2000: they must
// follow each other bit for bit, since pairs out of contact add nothing and the sums are exact.
void expect_tight_and_wide_skins_agree(ShearCellParameters params, const std::string& label) {
  params.skin = 0.03;
  auto wide = params;
  wide.skin = 0.5;
  ShearCell tight_cell(params), wide_cell(wide);
  for (ShearCell* cell : {&tight_cell, &wide_cell}) {
    cell->advance(3000);
    cell->start_shearing();
    cell->advance(2000);
  }
  EXPECT_GT(tight_cell.neighbor_list().builds(), 4 * wide_cell.neighbor_list().builds()) << label;
  EXPECT_EQ(largest_difference_by_id(tight_cell, wide_cell, &Particles::x_unwrap_offset), 0.0) << label;
  EXPECT_EQ(largest_difference_by_id(tight_cell, wide_cell, &Particles::omega), 0.0) << label;
  EXPECT_EQ(tight_cell.box().length_y, wide_cell.box().length_y) << label;
  // The non-affine x displacements, folded in at every build from the single-precision drift counters
  // (DriftArray), differ only by those counters' rounding: at most 2^-24 of a drift, which stays below
  // skin/2, per step and cell (measured: 1.6e-6 d of this bound's 7.9e-5 d). A drift lost at a build
  // shows as 5.6e-2 d; folding in 0.999 of each drift already fails the modulated case.
  const double counter_rounding_per_step = 0.5 * (params.skin + wide.skin) * 0x1p-24;  // [d]
  const double steps = static_cast<double>(tight_cell.steps());
  const auto nonaffine_x = [](const ShearCell& cell, std::size_t k) { return cell.nonaffine_x(k); };
  EXPECT_LE(largest_value_difference_by_id(tight_cell, wide_cell, nonaffine_x),
            counter_rounding_per_step * steps)
      << label;
}

}  // namespace

// The list check may only postpone a rebuild while no pair that could meet is missing from the list:
// the tight and the wide skin agree (a missed contact would show). Both steps, 1 and 2 threads.
TEST(ShearCell, ListCheckMissesNoContact) {
  for (int tile_grains : {0, 40}) {
    for (int threads : {1, 2}) {
      auto params = small_cell(20);
      params.threads = threads;
      params.tile_grains = tile_grains;
      expect_tight_and_wide_skins_agree(params, std::to_string(tile_grains) + " " + std::to_string(threads));
    }
  }
}

// The same with a body force (the modulated cell, whose step is never tiled): its mass-weighted mean is
// an exact sum, so the trajectory does not depend on the order the grains are stored in, which follows
// the list's cells and so the skin (a plain sum in storage order made the 0.03 d and 0.5 d cells differ
// from the first re-sort on).
TEST(ShearCell, ModulatedCellDoesNotDependOnTheSkin) {
  auto params = small_cell(20);
  params.modulation = 0.07;
  expect_tight_and_wide_skins_agree(params, "modulated");
}

// set_skin (benchmarks compare skins on one cell) rebuilds the list for the new skin before the next
// force evaluation: a cell whose skin is switched between 0.5 d and 0.03 d every 250 steps follows a cell
// that keeps the default skin bit for bit, tiled and untiled. Without that rebuild a list built for
// 0.03 d would be checked against 0.5 d and miss the contacts that form meanwhile.
TEST(ShearCell, SetSkinRebuildsForTheNewSkin) {
  for (int tile_grains : {0, 40}) {
    auto params = small_cell(20);
    params.tile_grains = tile_grains;
    ShearCell fixed(params), switched(params);
    for (ShearCell* cell : {&fixed, &switched}) {
      cell->advance(3000);
      cell->start_shearing();
    }
    fixed.advance(2000);
    const auto builds_before = switched.neighbor_list().builds();
    for (int window = 0; window < 8; ++window) {
      switched.set_skin(window % 2 ? 0.03 : 0.5);
      switched.advance(250);
    }
    EXPECT_GE(switched.neighbor_list().builds() - builds_before, 8);  // at least the 8 switches
    EXPECT_EQ(switched.parameters().skin, 0.03);
    EXPECT_EQ(largest_difference_by_id(fixed, switched, &Particles::x_unwrap_offset), 0.0) << tile_grains;
    EXPECT_EQ(largest_difference_by_id(fixed, switched, &Particles::omega), 0.0) << tile_grains;
    EXPECT_EQ(fixed.box().length_y, switched.box().length_y) << tile_grains;
    EXPECT_THROW(switched.set_skin(0.0), std::invalid_argument);
    EXPECT_EQ(switched.parameters().skin, 0.03);  // a rejected skin changes nothing
  }
}

// ShearRun advances the cell in chunks that end at the next sample, check, checkpoint or report, so how
// a run is driven (callbacks present or not, a caller's step limit, as a resumable batch uses it) moves
// the chunks' ends; none of it may change the run. The same short run, in one call and in calls of 37
// steps with both callbacks set, gives the same series and final state bit for bit.
TEST(ShearRun, HowTheRunIsDrivenDoesNotChangeIt) {
  auto params = small_cell(16);
  params.transient_strain = 0.5;
  params.measure_strain = 1.0;
  params.checkpoint_strain = 0.25;
  ShearRun whole(params), driven(params);
  ASSERT_TRUE(whole.advance({}));
  int reports = 0, checkpoints = 0;
  const ShearRun::Callbacks callbacks{[&](const RunProgress&) { ++reports; }, [&] { ++checkpoints; }};
  while (!driven.advance(callbacks, nullptr, 37)) {
  }
  EXPECT_GT(reports, 0);
  EXPECT_GT(checkpoints, 0);
  ASSERT_EQ(whole.cell().steps(), driven.cell().steps());
  EXPECT_EQ(whole.series().sigma_xy, driven.series().sigma_xy);
  EXPECT_EQ(whole.series().length_y, driven.series().length_y);
  EXPECT_EQ(largest_difference_by_id(whole.cell(), driven.cell(), &Particles::vx), 0.0);
  EXPECT_EQ(largest_difference_by_id(whole.cell(), driven.cell(), &Particles::y_unwrap_offset), 0.0);
}

// The force evaluation on its own: the same configuration, its pairs grouped into blocks as uneven as
// the balancing may make them, on 1, 2 and 3 threads, gives the same forces, torques and virial bit for
// bit (each pair's terms are rounded to a quantum, so their sums are exact in any order). The 2-block
// splits step through every aligned slot, so each pair passes through the vectorised body and the
// scalar remainder of the law's loop, which must round alike (the law is compiled with contractions).
TEST(PairForces, BlocksAndThreadsDoNotChangeTheForces) {
  auto params = small_cell(24);
  ShearCell compressed(params);
  compressed.run(static_cast<std::int64_t>(params.preparation_time / compressed.time_step()));
  const auto law = make_contact_law(params);
  auto forces_with = [&](std::vector<std::size_t> starts) {
    const int threads = static_cast<int>(starts.size()) - 1;
    Particles p = compressed.particles();
    NeighborList list(params.skin, threads, interaction_reach(law));
    list.set_block_starts(std::move(starts));
    list.build(p, compressed.box());
    PairLoopScratch scratch;
    scratch.resize(threads);
    const auto sums =
        compute_contact_forces(law, p, compressed.box(), list.pairs(), compressed.time_step(), scratch);
    return std::pair{std::vector<GrainArray>{p.fx, p.fy, p.torque}, sums};
  };
  const std::size_t n = compressed.particles().size();
  const auto [one, one_sums] = forces_with({0, n});
  ASSERT_GT(one_sums.contacts, n / 2) << "too few contacts for the test to mean anything";
  std::vector<std::vector<std::size_t>> splits = {{0, 40, 200, n}, {0, n / 3, 2 * n / 3, n}};
  for (std::size_t slot = block_alignment; slot < n; slot += block_alignment) splits.push_back({0, slot, n});
  for (const auto& starts : splits) {
    const auto [several, sums] = forces_with(starts);
    std::size_t differ = 0;
    for (std::size_t a = 0; a < one.size(); ++a)
      for (std::size_t i = 0; i < n; ++i) differ += several[a][i] != one[a][i];
    const auto blocks = starts.size() - 1;
    EXPECT_EQ(differ, 0u) << "force components differ, " << blocks << " blocks from slot " << starts[1];
    EXPECT_EQ(sums.virial_xx, one_sums.virial_xx) << blocks << " blocks from slot " << starts[1];
    EXPECT_EQ(sums.virial_xy, one_sums.virial_xy) << blocks << " blocks from slot " << starts[1];
    EXPECT_EQ(sums.virial_yy, one_sums.virial_yy) << blocks << " blocks from slot " << starts[1];
    EXPECT_EQ(sums.contacts, one_sums.contacts);
  }
}

// On a team, ShearCell::untiled_steps evaluates a block's own pairs before it knows whether the list is
// still valid, and throws the evaluation away when a rebuild is due: the pairs' new tangential stretch
// goes to the array that does not hold the current one (the list's or the spare, alternating step by
// step). Written aside, it must be the in-place evaluation bit for bit and leave its input as it was
// (else a rebuild step would carry a history one step ahead, and its contacts would slide differently);
// the next step, reading the spare and writing the list's array, must again be the in-place one.
TEST(PairForces, StretchWrittenAsideLeavesItsInputAndAlternates) {
  auto params = small_cell(24);
  ShearCell compressed(params);
  compressed.run(static_cast<std::int64_t>(params.preparation_time / compressed.time_step()));
  const auto law = make_contact_law(params);
  const int threads = 2;
  Particles p = compressed.particles();
  NeighborList list(params.skin, threads, interaction_reach(law));
  list.build(p, compressed.box());
  PairLoopScratch scratch;
  scratch.resize(threads);
  auto& stretch = list.pairs().tangential_stretch;
  const auto evaluate = [&](StretchBuffers buffers) {
    compute_contact_forces(law, p, compressed.box(), list.pairs(), compressed.time_step(), scratch, buffers);
    return std::vector<GrainArray>{p.fx, p.fy, p.torque};
  };
  evaluate(stretch_in_place(list.pairs()));  // a history: the stretch of the contacts' first step
  const PairArray<double> before = stretch;
  ASSERT_GT(std::count_if(before.begin(), before.end(), [](double s) { return s != 0.0; }), 100)
      << "too few contacts with a history for the test to mean anything";
  const auto in_place_forces = evaluate(stretch_in_place(list.pairs()));
  const PairArray<double> in_place = stretch;
  const auto second_in_place_forces = evaluate(stretch_in_place(list.pairs()));
  const PairArray<double> second_in_place = stretch;
  ASSERT_NE(in_place, before);
  ASSERT_NE(second_in_place, in_place);
  ASSERT_NE(second_in_place_forces, in_place_forces);

  stretch = before;
  auto& spare = scratch.spare_stretch(list.pairs());
  EXPECT_EQ(evaluate({stretch.data(), spare.data()}), in_place_forces);
  EXPECT_EQ(stretch, before) << "an evaluation written aside changed its input";
  EXPECT_EQ(spare, in_place) << "an evaluation written aside differs from the in-place one";
  EXPECT_EQ(evaluate({stretch.data(), spare.data()}), in_place_forces) << "thrown away, then again";
  EXPECT_EQ(evaluate({spare.data(), stretch.data()}), second_in_place_forces);
  EXPECT_EQ(stretch, second_in_place) << "the next step, from the spare, differs from the in-place one";
}

// A run's wall time is its cost (the studies report it per case): a run killed after a checkpoint and
// resumed from it must count the time before the checkpoint, so each checkpoint carries the wall time up
// to itself, not the time at the start of the advance() call that wrote it.
TEST(ShearRun, CheckpointCarriesTheWallTimeUpToIt) {
  const auto path = std::filesystem::temp_directory_path() / "granmix_test_wall_checkpoint.h5";
  auto params = small_cell(16);
  params.transient_strain = 0.5;
  params.measure_strain = 0.5;
  params.checkpoint_strain = 0.25;
  ShearRun run(params);
  double wall_at_checkpoint = -1.0;
  const ShearRun::Callbacks callbacks{{}, [&] {
                                        if (wall_at_checkpoint >= 0.0) return;  // the first one
                                        wall_at_checkpoint = run.wall_seconds();
                                        run.save_checkpoint(path);
                                      }};
  ASSERT_TRUE(run.advance(callbacks));  // one call: the whole run, preparation included
  EXPECT_GT(wall_at_checkpoint, 0.0);   // the preparation alone is thousands of steps
  EXPECT_LT(wall_at_checkpoint, run.wall_seconds());
  const ShearRun resumed(params, path);
  EXPECT_EQ(resumed.wall_seconds(), wall_at_checkpoint);
  std::filesystem::remove(path);
}

// A checkpoint taken mid-run and restored into a fresh cell continues bit for bit.
TEST(ShearCell, CheckpointRestartIsBitIdentical) {
  const auto path = std::filesystem::temp_directory_path() / "granmix_test_checkpoint.h5";
  auto params = small_cell();
  ShearCell reference(params);
  shear_and_save(reference, path);
  // Observers read the last force evaluation's contacts between steps: a restored cell has them too.
  using Contact = std::tuple<std::uint32_t, std::uint32_t, double, double>;
  std::vector<Contact> contacts_at_save;
  reference.for_each_contact([&](std::uint32_t i, std::uint32_t j, double fx, double fy) {
    contacts_at_save.emplace_back(i, j, fx, fy);
  });
  ASSERT_GT(contacts_at_save.size(), 10u);
  reference.run(1500);

  ShearCell restored(params);
  {
    granmix::common::Hdf5File file(path, granmix::common::Hdf5File::Mode::read_only);
    restored.load(file, "cell");
  }
  std::vector<Contact> contacts_restored;
  restored.for_each_contact([&](std::uint32_t i, std::uint32_t j, double fx, double fy) {
    contacts_restored.emplace_back(i, j, fx, fy);
  });
  EXPECT_EQ(contacts_restored, contacts_at_save);
  restored.run(1500);
  EXPECT_EQ(restored.particles().x, reference.particles().x);
  EXPECT_EQ(restored.particles().y, reference.particles().y);
  EXPECT_EQ(restored.particles().omega, reference.particles().omega);
  EXPECT_EQ(restored.particles().y_unwrap_offset, reference.particles().y_unwrap_offset);
  EXPECT_EQ(restored.box().shear_offset, reference.box().shear_offset);
  EXPECT_EQ(restored.steps(), reference.steps());
  std::filesystem::remove(path);
}

// Checkpoints written before 2026-12-22 hold the integrated displacements x_unwrapped, y_unwrapped
// where today's hold the unwrap offsets (particles.hpp): a cell restored from one has the displacements
// the old file carried (to round-off: offset = displacement − position, then position + offset).
TEST(ShearCell, CheckpointWithIntegratedDisplacementsIsRead) {
  const auto path = std::filesystem::temp_directory_path() / "granmix_test_old_checkpoint.h5";
  auto params = small_cell();
  ShearCell reference(params);
  shear_and_save(reference, path);
  const std::size_t n = reference.particles().size();
  {  // into the old layout: the displacements by slot in place of the offsets
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(file, 0);
    for (const char* axis : {"x", "y"}) {
      std::vector<double> displacement(n);
      for (std::size_t k = 0; k < n; ++k)
        displacement[k] = axis[0] == 'x' ? reference.unwrapped_x(k) : reference.unwrapped_y(k);
      ASSERT_GE(H5Ldelete(file, (std::string("cell/") + axis + "_unwrap_offset").c_str(), H5P_DEFAULT), 0);
      const hsize_t size = n;
      const hid_t space = H5Screate_simple(1, &size, nullptr);
      const hid_t set = H5Dcreate2(file, (std::string("cell/") + axis + "_unwrapped").c_str(),
                                   H5T_NATIVE_DOUBLE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      ASSERT_GE(set, 0);
      H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, displacement.data());
      H5Dclose(set);
      H5Sclose(space);
    }
    H5Fclose(file);
  }
  ShearCell restored(params);
  {
    granmix::common::Hdf5File file(path, granmix::common::Hdf5File::Mode::read_only);
    restored.load(file, "cell");
  }
  constexpr double round_off = 1e-12;  // [d]: displacements and positions are O(10 d)
  double largest = 0.0;
  for (std::size_t k = 0; k < n; ++k)
    largest = std::max({largest, std::abs(restored.unwrapped_x(k) - reference.unwrapped_x(k)),
                        std::abs(restored.unwrapped_y(k) - reference.unwrapped_y(k))});
  EXPECT_LT(largest, round_off);
  std::filesystem::remove(path);
}

// The steady sheared state of a 256-grain cell at I = 0.1: homogeneous linear velocity profile,
// imposed normal stress, symmetric stress, dense-flow friction and packing fraction.
TEST(ShearCell, SmallShearedCellReachesDenseSteadyFlow) {
  auto params = small_cell(16);
  params.transient_strain = 2.0;
  params.measure_strain = 4.0;
  ShearRun run(params);
  ASSERT_TRUE(run.advance({}));
  const auto rheology = run.rheology();
  // Barostat: ⟨σ_yy⟩ = P within 1% (DESIGN.md §1), and within 3 standard errors of it.
  EXPECT_NEAR(rheology.sigma_yy_over_p.mean, 1.0, 0.01);
  // Stress symmetry: the mean antisymmetric part is zero within 4 standard errors.
  EXPECT_LT(std::abs(rheology.stress_asymmetry.mean), 4.0 * rheology.stress_asymmetry.error + 1e-3);
  // 2D frictional discs at I = 0.1: μ ≈ 0.3–0.45 and φ ≈ 0.76–0.81 in published plane-shear data
  // (da Cruz et al. 2005); the bands below are wider to allow for a 256-grain cell.
  EXPECT_GT(rheology.friction.mean, 0.2);
  EXPECT_LT(rheology.friction.mean, 0.6);
  EXPECT_GT(rheology.packing_fraction.mean, 0.72);
  EXPECT_LT(rheology.packing_fraction.mean, 0.84);
  // The measured mean velocity profile shears homogeneously (no band): local rates within [0.5, 2] γ̇.
  EXPECT_TRUE(rheology.homogeneous) << rheology.local_shear_rate_min << " .. "
                                    << rheology.local_shear_rate_max;
  ASSERT_EQ(rheology.velocity_profile.size(), static_cast<std::size_t>(velocity_profile_bins));

  // Mean velocity profile: bin v_x by height, fit the slope; it must be γ̇ within 15% (a 16-grain-high
  // cell over 4 strains carries ≈5% noise in the slope).
  const auto& cell = run.cell();
  const auto& p = cell.particles();
  constexpr int bins = 8;
  std::vector<double> sum(bins, 0.0), count(bins, 0.0);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const int b = std::min(bins - 1, static_cast<int>(p.y[i] / cell.box().length_y * bins));
    sum[b] += p.vx[i];
    count[b] += 1.0;
  }
  double sy = 0, sv = 0, syy = 0, syv = 0, n = 0;
  for (int b = 0; b < bins; ++b) {
    const double y = (b + 0.5) / bins * cell.box().length_y, v = sum[b] / count[b];
    sy += y;
    sv += v;
    syy += y * y;
    syv += y * v;
    n += 1;
  }
  const double slope = (n * syv - sy * sv) / (n * syy - sy * sy);
  EXPECT_NEAR(slope, cell.box().shear_rate, 0.15 * cell.box().shear_rate);
}

// Green–Kubo (δv²Ψ, eq 7) and Einstein (eq 6) diffusivities of one short run agree within their
// combined standard errors. Each error is the spread of 10 time blocks, so the normalised difference
// follows a Student t with about 9 degrees of freedom, not a normal law: its two-sided 1e-3 quantile is
// 4.78, where 3 "sigmas" is exceeded by 1.5% of realisations (seen: 3.4 under ASan, whose code
// generation gives another trajectory). A 256-grain cell at I = 0.2 over 10 strains, seeds 1–6 of
// `granmix shear --grains 16x16 -I 0.2 --transient-strain 2 --strain 10`: differences of −0.26, 0.48,
// −1.26, −0.61, 1.33, −2.7 combined errors, D ≈ 0.09–0.12 ± 0.005–0.011 γ̇d². A wrong factor in δv² or
// Ψ (a factor 1.5) puts them about 5 errors apart.
TEST(ShearCell, EinsteinAndGreenKuboDiffusivitiesAgree) {
  constexpr double allowed_sigmas = 4.78;
  auto params = small_cell(16);
  params.inertial_number = 0.2;
  params.transient_strain = 2.0;
  params.measure_strain = 10.0;
  ShearRun run(params);
  auto observer = std::make_unique<DiffusionObserver>(params, default_diffusion_settings(params));
  const auto* diffusion = observer.get();
  run.add_observer(std::move(observer));
  ASSERT_TRUE(run.advance({}));
  const auto d = diffusion->summary().y;
  ASSERT_GT(d.D_einstein, 0.0);
  ASSERT_GT(d.D_einstein_err, 0.0);
  ASSERT_GT(d.D_green_kubo_err, 0.0);
  const double combined = std::hypot(d.D_einstein_err, d.D_green_kubo_err);
  EXPECT_LT(std::abs(d.D_einstein - d.D_green_kubo), allowed_sigmas * combined)
      << "D_einstein " << d.D_einstein << " ± " << d.D_einstein_err << ", D_green_kubo " << d.D_green_kubo
      << " ± " << d.D_green_kubo_err;
}

// From min_grains_to_share grains the diffusion observer gathers the grains on the cell's threads and
// feeds each correlator from one of them: the sums must be those of the same observer on one thread, bit
// for bit, for any team (the velocity sums run over id order, the correlators' with one thread's
// arithmetic). Two observers of one run, one sharing every sample (threshold 0), one never.
TEST(DiffusionObserver, SharedSampleGivesTheOneThreadSums) {
  for (int threads : {2, 3}) {
    auto params = small_cell(16);
    params.inertial_number = 0.2;
    params.threads = threads;
    const auto [a, b] =
        shared_and_one_thread_summaries<DiffusionObserver>(params, default_diffusion_settings(params));
    for (const auto& [da, db] : {std::pair{a.y, b.y}, std::pair{a.x, b.x}}) {
      ASSERT_GT(da.msd.size(), 4u);
      EXPECT_EQ(da.msd, db.msd) << threads;
      EXPECT_EQ(da.vacf, db.vacf) << threads;
      EXPECT_EQ(da.delta_v, db.delta_v) << threads;
      EXPECT_EQ(da.delta_v_err, db.delta_v_err) << threads;
      EXPECT_EQ(da.D_einstein, db.D_einstein) << threads;
    }
  }
}
