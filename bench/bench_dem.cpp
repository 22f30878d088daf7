// DEM speed (issues 2, 14): particle-steps per second of the sheared 100x100 cell at I = 0.1 (steady
// state, 1 and 2 threads), 1 against 2 threads for cell sides 40, 100, 200, cost per step against N
// from 10^3 to 10^6 (same preparation for each N: the same contact density, not the same state) and, paired
// in one process, against the 10^4-grain cell's in the same steady state (BM_CostRatioTo10k: the steady
// 100x100 cell and its replicas), the tiled step against the untiled
// one on one cell (BM_TiledToUntiled), a Verlet skin against the default one on one cell
// (BM_SkinToDefault), one Verlet-list
// rebuild, two threads sweeping two blocks of the same grain arrays or of their own (BM_BlockEdgeStreams),
// and what an OpenMP barrier, fork/join and one cache line moved between the two cores cost on the
// machine. Run: build/bench/bench_dem
// --benchmark_repetitions=3
#include <benchmark/benchmark.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "dem/grain_storage.hpp"
#include "dem/integrator.hpp"
#include "dem/shear_cell.hpp"

using namespace granmix::dem;

namespace {

// Resident memory of this process [bytes], from /proc/self/status.
double resident_bytes() {
  std::ifstream status("/proc/self/status");
  std::string key;
  while (status >> key) {
    if (key == "VmRSS:") {
      double kilobytes = 0;
      status >> kilobytes;
      return kilobytes * 1024.0;
    }
    status.ignore(1 << 12, '\n');
  }
  return 0.0;
}

// Steady sheared 100x100 cell at I = 0.1: compressed for 30 t_i, then sheared for 1 strain.
std::unique_ptr<ShearCell> steady_cell(int threads, double skin, int side = 100) {
  ShearCellParameters params;
  params.grains_x = params.grains_y = side;
  params.inertial_number = 0.1;
  params.threads = threads;
  params.skin = skin;
  auto cell = std::make_unique<ShearCell>(params);
  cell->run(static_cast<std::int64_t>(params.preparation_time / cell->time_step()));
  cell->start_shearing();
  cell->run(static_cast<std::int64_t>(1.0 / cell->derived().strain_per_step));
  return cell;
}

// A steady cell per (threads, skin in hundredths of d, side), prepared once: Google Benchmark calls a
// benchmark several times to size its iteration count.
ShearCell& cached_steady_cell(int threads, std::int64_t skin_centi_d, int side) {
  static std::map<std::tuple<int, std::int64_t, int>, std::unique_ptr<ShearCell>> cells;
  auto& cell = cells[{threads, skin_centi_d, side}];
  if (!cell) cell = steady_cell(threads, static_cast<double>(skin_centi_d) / 100.0, side);
  return *cell;
}

// Runs the cell steps_per_iteration steps per iteration; reports particle-steps per second and the
// share of listed pairs that cross the threads' blocks.
void run_steady(benchmark::State& state, ShearCell& cell, std::int64_t steps_per_iteration) {
  for (auto _ : state) cell.run(steps_per_iteration);
  const double particle_steps = static_cast<double>(state.iterations()) * steps_per_iteration *
                                static_cast<double>(cell.particles().size());
  state.counters["particle_steps_per_second"] =
      benchmark::Counter(particle_steps, benchmark::Counter::kIsRate);
  const auto& pairs = cell.neighbor_list().pairs();
  state.counters["crossing_pair_fraction"] =
      static_cast<double>(pairs.segment_end(pairs.blocks()) - pairs.segment_begin(pairs.blocks())) /
      static_cast<double>(pairs.size());
}

const auto default_skin_centi_d = static_cast<std::int64_t>(std::lround(100 * ShearCellParameters{}.skin));

// A steady sheared cell of k x k copies of a steady cell, for costs per grain at 10⁵-10⁶ grains in the
// state the 10⁴-grain cell is in. Preparing such a cell from a loose packing takes hundreds of strains'
// worth of transient (a cell sheared 1000 steps after 4000 of compression, the scaling cells below, is
// still compacting, and at 10⁶ grains carries 60x the fluctuation energy of the 10⁴-grain one and
// rebuilds its list every ~30 steps instead of ~170). Copy (a, b) sits on the small cell's Lees–Edwards
// image lattice, at (x + a L_x + b Δx, y + b L_y) with v_x + (b − (k − 1)/2) γ̇ L_y, so the large cell's
// own images (offset k Δx, the same γ̇) continue it; each grain's velocity then gets Gaussian noise of
// replica_velocity_noise times the fluctuation speed (a fixed seed), so the copies decorrelate
// (otherwise every copy would move alike and its largest drift be the small cell's), and the cell runs
// replica_settle_steps before it is timed. The 10⁶-grain replica of the steady 100x100 cell keeps its
// φ (0.7823 → 0.781), σ_yy (1.00 ± 0.01 P), σ_xy and fluctuation energy (0.0134 → 0.0140) and rebuilds
// every 170-250 steps like the 10⁴-grain cell (a throwaway check, 2026-12-21; docs/dem-validation.md).
constexpr double replica_velocity_noise = 0.2;
constexpr std::int64_t replica_settle_steps = 2000;
std::unique_ptr<ShearCell> replicated_cell(const ShearCell& cell, int copies) {
  const Particles& p = cell.particles();
  const LeesEdwardsBox& box = cell.box();
  const std::size_t n = p.size();
  const auto k = static_cast<std::size_t>(copies);
  Particles big;
  big.resize(n * k * k);
  LeesEdwardsBox big_box = box;
  big_box.length_x = copies * box.length_x;
  big_box.length_y = copies * box.length_y;
  big_box.shear_offset = std::fmod(copies * box.shear_offset, big_box.length_x);
  // Fluctuation speed [d/t_i] from the kinetic energy per grain relative to the streaming flow.
  double mass = 0.0;
  for (std::size_t i = 0; i < n; ++i) mass += disc_mass(p.radius[i]);
  const double fluctuation_speed =
      std::sqrt(2.0 * cell.measure().kinetic_energy * static_cast<double>(n) / mass);
  std::mt19937_64 random(20261221);
  std::normal_distribution<double> gauss(0.0, replica_velocity_noise * fluctuation_speed);
  std::size_t slot = 0;
  for (int b = 0; b < copies; ++b)
    for (int a = 0; a < copies; ++a)
      for (std::size_t i = 0; i < n; ++i, ++slot) {
        big.x[slot] = std::fmod(p.x[i] + a * box.length_x + b * box.shear_offset, big_box.length_x);
        big.y[slot] = p.y[i] + b * box.length_y;
        big.vx[slot] = p.vx[i] + (b - 0.5 * (copies - 1)) * box.shear_rate * box.length_y + gauss(random);
        big.vy[slot] = p.vy[i] + gauss(random);
        big.omega[slot] = p.omega[i];
        big.radius[slot] = p.radius[i];
      }
  ShearCellParameters params = cell.parameters();
  params.grains_x *= copies;
  params.grains_y *= copies;
  auto replica = std::make_unique<ShearCell>(params, std::move(big), big_box);
  replica->run(replica_settle_steps);
  return replica;
}

// The steady cell of about `grains` grains: the steady 100x100 cell (10⁴ grains) or its k x k replica
// (k² 10⁴ grains; `grains` must be one of those).
constexpr int replica_side = 100;
ShearCell& steady_cell_of(std::int64_t grains) {
  static std::map<std::int64_t, std::unique_ptr<ShearCell>> replicas;
  const auto copies = static_cast<int>(std::lround(std::sqrt(static_cast<double>(grains)) / replica_side));
  if (copies < 1 || std::int64_t{copies} * copies * replica_side * replica_side != grains)
    throw std::invalid_argument("steady_cell_of: grains must be k² × 10⁴");
  ShearCell& steady = cached_steady_cell(1, default_skin_centi_d, replica_side);
  if (copies == 1) return steady;
  auto& replica = replicas[grains];
  if (!replica) replica = replicated_cell(steady, copies);
  return *replica;
}

// Arguments: threads, Verlet skin in hundredths of d (the default skin is ShearCellParameters{}.skin).
void BM_SteadyShear100x100(benchmark::State& state) {
  auto& cell = cached_steady_cell(static_cast<int>(state.range(0)), state.range(1), 100);
  run_steady(state, cell, 1000);
  // On a team, each block's grains as the last rebuild sized them by its thread's measured speed
  // (balanced_block_starts): unequal blocks mean that one block's grains cost its thread more than the
  // other's (BM_BlockEdgeStreams).
  const auto& pairs = cell.neighbor_list().pairs();
  if (pairs.blocks() > 1)
    for (int b = 0; b < pairs.blocks(); ++b)
      state.counters["block_grains_" + std::to_string(b)] =
          static_cast<double>(pairs.block_end(b) - pairs.block_begin(b));
  state.counters["pairs_per_grain"] =
      static_cast<double>(cell.neighbor_list().pairs().size()) / static_cast<double>(cell.particles().size());
  state.counters["coordination"] = cell.measure().coordination;
  state.counters["steps_per_list_build"] =
      static_cast<double>(cell.steps()) / static_cast<double>(cell.neighbor_list().builds());
}
// Thread scaling against the cell side (threads, side in grains) at the default skin: how the 2-thread
// gain depends on the share of pairs that cross the threads' blocks (which shrinks as 1/side).
void BM_SteadyShearThreads(benchmark::State& state) {
  const int side = static_cast<int>(state.range(1));
  auto& cell = cached_steady_cell(static_cast<int>(state.range(0)), default_skin_centi_d, side);
  run_steady(state, cell, std::max<std::int64_t>(10, 10'000'000 / (side * side)));
}
BENCHMARK(BM_SteadyShearThreads)
    ->ArgNames({"threads", "side"})
    ->ArgsProduct({{1, 2}, {40, 100, 200}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(2.0);

// What sharing a step between 2 threads costs on this machine, whatever the work: an OpenMP barrier
// inside one parallel region, and an empty parallel region (fork and join), per iteration.
void BM_OpenMPBarrier(benchmark::State& state) {
  constexpr int barriers = 1000;
  for (auto _ : state) {
#pragma omp parallel num_threads(2)
    for (int b = 0; b < barriers; ++b) {
#pragma omp barrier
    }
  }
  state.counters["seconds_per_barrier"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * barriers,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_OpenMPBarrier)->UseRealTime()->Unit(benchmark::kMillisecond);

void BM_OpenMPForkJoin(benchmark::State& state) {
  constexpr int regions = 1000;
  int sink = 0;
  for (auto _ : state) {
    for (int r = 0; r < regions; ++r) {
#pragma omp parallel num_threads(2)
      {
        if (omp_get_thread_num() == 0) ++sink;
      }
    }
  }
  benchmark::DoNotOptimize(sink);
  state.counters["seconds_per_region"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * regions,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_OpenMPForkJoin)->UseRealTime()->Unit(benchmark::kMillisecond);

// What one cache line takes to go from one core to the other, the unit of what a team pays for sharing
// a cell (the flags that end a step, the block edges' grains, the crossing pairs' forces): two threads
// of one region hand a flag back and forth, each waiting until the other has written it, so every
// hand-over is one line moved between the cores and nothing else. Reports the one-way time. The host's
// fast and slow modes for a team (docs/dem-validation.md) are told apart by it.
void BM_CacheLineTransfer(benchmark::State& state) {
  if (omp_get_num_procs() < 2) {  // two spinning threads on one core would wait out scheduler slices
    state.SkipWithError("needs 2 cores");
    return;
  }
  constexpr int round_trips = 100000;
  alignas(64) std::atomic<std::int64_t> flag{0};
  for (auto _ : state) {
    flag.store(0, std::memory_order_relaxed);
#pragma omp parallel num_threads(2)
    {
      // Thread 0 writes the odd values, thread 1 the even ones, each after seeing the other's.
      const std::int64_t parity = omp_get_thread_num();
      for (std::int64_t k = parity; k < 2 * round_trips; k += 2) {
        while (flag.load(std::memory_order_acquire) != k) {
        }
        flag.store(k + 1, std::memory_order_release);
      }
    }
  }
  state.counters["seconds_per_transfer"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * 2 * round_trips,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_CacheLineTransfer)->UseRealTime()->Unit(benchmark::kMillisecond);

// What one core can stream from memory on this machine, for reading the 10⁶-grain cost (issue 14):
// `streams` arrays of 2^22 doubles (32 MiB each, far beyond the caches) read and written in one sweep,
// element i of each in turn, as a step's pass does with the grains' arrays. With `grain_storage` the
// arrays are placed as the grains' are (allocate_grain_storage: staggered within a page, on huge pages),
// else each page-aligned at the same offset, where element i of every array maps to the same cache set.
// Reports bytes moved (read + write) per second.
void BM_MemoryStreams(benchmark::State& state) {
  const auto streams = static_cast<std::size_t>(state.range(0));
  const bool grain_storage = state.range(1) != 0;
  constexpr std::size_t n = std::size_t{1} << 22, bytes = n * sizeof(double), page = 4096;
  std::vector<double> plain(grain_storage ? 0
                                          : streams * (n + page / sizeof(double)) + page / sizeof(double));
  std::vector<double*> data;
  for (std::size_t k = 0; k < streams; ++k) {
    if (grain_storage) {
      data.push_back(static_cast<double*>(allocate_grain_storage(bytes)));
    } else {
      const auto first_page =
          (reinterpret_cast<std::uintptr_t>(plain.data()) + page - 1) & ~std::uintptr_t{page - 1};
      data.push_back(reinterpret_cast<double*>(first_page) + k * (n + page / sizeof(double)));
    }
    std::fill(data.back(), data.back() + n, 1.0);
  }
  for (auto _ : state) {
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t k = 0; k < streams; ++k) data[k][i] = 1.0000001 * data[k][i] + 1e-9;
    benchmark::ClobberMemory();
  }
  if (grain_storage)
    for (double* d : data) release_grain_storage(d);
  state.counters["bytes_per_second"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * static_cast<double>(streams * n) * 2.0 * sizeof(double),
      benchmark::Counter::kIsRate);
}
// Two threads each giving the half-step pass (complete_and_first_half_step, with no kick and no drift
// so that the state stays as it is) to one grain block of the steady 100x100 cell on 2 threads, at the same
// time (a barrier before each sweep), as a team's step does (issue 14). Layout 0: the blocks in the same
// arrays (the cell's, copied); 1: each block's grains in arrays of their own, as two cells would be. Reports
// each block's µs per sweep. On this project's host the upper block's pass takes ~1.3x the lower one's
// in the same arrays and about as long in arrays of their own (docs/dem-validation.md, 2026-12-22,
// afternoon): a core's sweep runs up against the lines of the other block that the other core has just
// written.
Particles copy_of_slots(const ShearCell& cell, std::size_t begin, std::size_t end) {
  auto& from = const_cast<Particles&>(cell.particles());  // only read
  Particles copy;
  copy.resize(end - begin);
  std::vector<GrainArray*> source, target;
  from.for_each_array([&](GrainArray& a) { source.push_back(&a); });
  copy.for_each_array([&](GrainArray& a) { target.push_back(&a); });
  for (std::size_t k = 0; k < source.size(); ++k)
    std::copy(source[k]->begin() + static_cast<std::ptrdiff_t>(begin),
              source[k]->begin() + static_cast<std::ptrdiff_t>(end), target[k]->begin());
  return copy;
}
void BM_BlockEdgeStreams(benchmark::State& state) {
  const bool own_arrays = state.range(0) == 1;
  const ShearCell& cell = cached_steady_cell(2, default_skin_centi_d, replica_side);
  const std::size_t grains = cell.particles().size(), split = cell.neighbor_list().pairs().block_end(0);
  // Per block: the grains, the drift arrays and the slot range the pass sweeps.
  std::vector<Particles> storage;
  std::vector<DriftArray> drift;
  if (own_arrays) {
    storage.push_back(copy_of_slots(cell, 0, split));
    storage.push_back(copy_of_slots(cell, split, grains));
  } else {
    storage.push_back(copy_of_slots(cell, 0, grains));
  }
  for (const auto& block : storage) {
    drift.emplace_back(block.size(), 0.0);
    drift.emplace_back(block.size(), 0.0);
  }
  const HalfStep no_move{0.0, 0.0, 0.0, 0.5 * cell.box().length_y, 1.0};  // no kick, no drift
  constexpr int sweeps = 1000;
  double seconds[2] = {0.0, 0.0};
  for (auto _ : state) {
#pragma omp parallel num_threads(2)
    {
      const auto block = static_cast<std::size_t>(omp_get_thread_num());
      const std::size_t s = own_arrays ? block : 0;
      const std::size_t begin = own_arrays || block == 0 ? 0 : split;
      const std::size_t end = own_arrays ? storage[s].size() : (block == 0 ? split : grains);
      double elapsed = 0.0;
      for (int sweep = 0; sweep < sweeps; ++sweep) {
#pragma omp barrier
        const auto start = std::chrono::steady_clock::now();
        complete_and_first_half_step(storage[s], drift[2 * s].data(), drift[2 * s + 1].data(), cell.box(),
                                     begin, end, no_move);
        elapsed += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      }
      seconds[block] += elapsed;
    }
  }
  const double sweeps_run = static_cast<double>(state.iterations()) * sweeps;
  state.counters["lower_grains"] = static_cast<double>(split);
  state.counters["upper_grains"] = static_cast<double>(grains - split);
  state.counters["lower_us_per_sweep"] = 1e6 * seconds[0] / sweeps_run;
  state.counters["upper_us_per_sweep"] = 1e6 * seconds[1] / sweeps_run;
}
BENCHMARK(BM_BlockEdgeStreams)
    ->ArgName("own_arrays")
    ->DenseRange(0, 1)
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

BENCHMARK(BM_MemoryStreams)
    ->ArgNames({"streams", "grain_storage"})
    ->ArgsProduct({{1, 4, 8, 16}, {0, 1}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

BENCHMARK(BM_SteadyShear100x100)
    ->ArgNames({"threads", "skin_centi_d"})
    ->Args({1, default_skin_centi_d})
    ->Args({2, default_skin_centi_d})
    ->Args({1, 10})
    ->Args({1, 20})
    ->Args({1, 30})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(5.0);

// The scaling cells: a side x side cell compressed for a fixed 4000 steps (fast barostat, the same
// preparation for every N, so the contact density is comparable), then sheared for `sheared_steps`;
// still compacting, and the larger the cell the further from steady shear (steady_cell_of).
std::unique_ptr<ShearCell> scaling_cell(int side, std::int64_t sheared_steps, int threads = 1) {
  ShearCellParameters params;
  params.grains_x = params.grains_y = side;
  params.barostat_time = 4.0;
  params.threads = threads;
  auto cell = std::make_unique<ShearCell>(params);
  cell->run(4000);
  cell->start_shearing();
  cell->run(sheared_steps);
  return cell;
}

// One Verlet-list rebuild (cell search, key sort, history carry, block grouping) on `threads` threads
// (NeighborList::build_threads: from 2048 grains per thread the build is shared): of the steady
// 100x100 cell, or (side > 100) of a side x side scaling cell, 4000 compression and 200 sheared steps.
// Until the build was shared, one thread ran it while the other waited (ShearCell::rebuild_list), so
// its cost bounded the 2-thread gain. Reports the time per build and per grain.
void BM_NeighborListBuild(benchmark::State& state) {
  const int side = static_cast<int>(state.range(1));
  static std::map<int, std::unique_ptr<ShearCell>> large;
  if (side > 100 && !large[side]) large[side] = scaling_cell(side, 200);
  const ShearCell& cell = side > 100 ? *large[side] : cached_steady_cell(1, default_skin_centi_d, 100);
  NeighborList list(cell.parameters().skin, static_cast<int>(state.range(0)));
  list.build(cell.particles(), cell.box());  // the history to carry is the list's own, as in a run
  for (auto _ : state) list.build(cell.particles(), cell.box());
  const double grains = static_cast<double>(cell.particles().size());
  state.counters["ns_per_grain"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * grains,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["pairs_per_grain"] = static_cast<double>(list.pairs().size()) / grains;
}
BENCHMARK(BM_NeighborListBuild)
    ->ArgNames({"threads", "side"})
    ->ArgsProduct({{1, 2}, {100, 400}})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime()
    ->MinTime(1.0);

// Scaling: the wall time per step and per grain-step of an N-grain scaling cell.
void BM_CostPerStep(benchmark::State& state) {
  const auto side = static_cast<int>(std::lround(std::sqrt(static_cast<double>(state.range(0)))));
  const double resident_before = resident_bytes();
  const auto owned = scaling_cell(side, 200);
  ShearCell& cell = *owned;
  constexpr std::int64_t steps_per_iteration = 20;
  for (auto _ : state) cell.run(steps_per_iteration);
  const double grains = static_cast<double>(cell.particles().size());
  state.counters["grains"] = grains;
  state.counters["ns_per_grain_step"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * steps_per_iteration * grains,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["phi"] = cell.measure().packing_fraction;
  // Memory of the engine (grains, pair list, cells, force buffers): growth of the resident set while
  // the cell was built and run, per grain. Meaningful for large N, where it dominates the process.
  state.counters["resident_bytes_per_grain"] = (resident_bytes() - resident_before) / grains;
}
BENCHMARK(BM_CostPerStep)
    ->Arg(1000)
    ->Arg(10000)
    ->Arg(100000)
    ->Arg(1000000)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(10);

// The cost per grain-step of an N-grain cell against the 10⁴-grain cell (issue 14: no loss at 10⁵-10⁶),
// paired in one process so the host's minute-to-minute noise (±25% on shared machines) cancels: each
// iteration runs the 10⁴-grain cell, the N-grain cell and the 10⁴-grain cell again for about the same
// grain-steps, and the ratio is the N-grain cost over the mean of the two around it. The cells are the
// steady 100x100 cell and its replicas (steady_cell_of: the same local state, so the ratio is the
// engine's and not the state's), kept across calls. Reports the median ratio over the iterations, each
// cell's median cost, and the steps per list rebuild of each over the timed windows.
double ns_per_grain_step(ShearCell& cell, std::int64_t steps) {
  const auto start = std::chrono::steady_clock::now();
  cell.run(steps);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return 1e9 * seconds / static_cast<double>(steps) / static_cast<double>(cell.particles().size());
}
double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}
// One paired measurement: a reference window, the variant's, the reference again (the costs the two
// callables return), and the variant's cost over the mean of the two around it, so that the host's
// drift between windows cancels.
struct SandwichedCost {
  double ratio, reference, variant;
};
template <class Reference, class Variant>
SandwichedCost sandwiched(const Reference& reference, const Variant& variant) {
  const double before = reference();
  const double cost = variant();
  const double after = reference();
  const double around = 0.5 * (before + after);
  return {cost / around, around, cost};
}

void BM_CostRatioTo10k(benchmark::State& state) {
  constexpr std::int64_t reference_steps = 3000;  // per window; two windows per iteration
  ShearCell& reference = steady_cell_of(replica_side * replica_side);
  ShearCell& cell = steady_cell_of(state.range(0));
  const auto grains = static_cast<std::int64_t>(cell.particles().size());
  // About the two reference windows' grain-steps, and at least ~one list rebuild's worth of steps.
  const std::int64_t steps =
      std::max<std::int64_t>(200, 2 * reference_steps * replica_side * replica_side / grains);
  std::vector<double> ratios, reference_costs, costs;
  std::int64_t steps_run = 0, reference_steps_run = 0, builds = 0, reference_builds = 0;
  const auto timed = [](ShearCell& c, std::int64_t n, std::int64_t& steps_total, std::int64_t& builds_total) {
    const auto builds_before = c.neighbor_list().builds();
    const double cost = ns_per_grain_step(c, n);
    steps_total += n;
    builds_total += c.neighbor_list().builds() - builds_before;
    return cost;
  };
  for (auto _ : state) {
    const auto measured =
        sandwiched([&] { return timed(reference, reference_steps, reference_steps_run, reference_builds); },
                   [&] { return timed(cell, steps, steps_run, builds); });
    ratios.push_back(measured.ratio);
    reference_costs.push_back(measured.reference);
    costs.push_back(measured.variant);
  }
  state.counters["grains"] = static_cast<double>(grains);
  state.counters["force_ring_grains"] = static_cast<double>(cell.force_ring_grains());  // 0: untiled
  state.counters["cost_ratio_to_10k"] = median(ratios);
  state.counters["ns_per_grain_step"] = median(costs);
  state.counters["ns_per_grain_step_10k"] = median(reference_costs);
  state.counters["steps_per_build"] =
      static_cast<double>(steps_run) / static_cast<double>(std::max<std::int64_t>(1, builds));
  state.counters["steps_per_build_10k"] = static_cast<double>(reference_steps_run) /
                                          static_cast<double>(std::max<std::int64_t>(1, reference_builds));
}
BENCHMARK(BM_CostRatioTo10k)
    ->Arg(90000)
    ->Arg(1000000)
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(5);

// The tiled step against the untiled one (shear_cell.hpp, ShearCellParameters::tile_grains) on one
// N-grain scaling cell, switched between windows of about 10⁶ grain-steps (set_tile_grains: the same
// trajectory either way): each iteration runs untiled, tiled (tiles of auto_tile_grains) and untiled
// again, and the ratio is the tiled cost over the mean of the two around it. Reports the median ratio,
// which sets where the default (tile_grains -1) tiles.
void BM_TiledToUntiled(benchmark::State& state) {
  const auto side = static_cast<int>(std::lround(std::sqrt(static_cast<double>(state.range(0)))));
  const auto threads = static_cast<int>(state.range(1));
  const auto cell = scaling_cell(side, 200, threads);
  const std::int64_t steps = std::max<std::int64_t>(30, 1'000'000 / (std::int64_t{side} * side));
  const auto cost = [&](int tile_grains) {
    cell->set_tile_grains(tile_grains);
    cell->run(10);  // the switch's list check and cache state are not timed
    return ns_per_grain_step(*cell, steps);
  };
  std::vector<double> ratios;
  for (auto _ : state)
    ratios.push_back(
        sandwiched([&] { return cost(0); }, [&] { return cost(static_cast<int>(auto_tile_grains)); }).ratio);
  state.counters["grains"] = static_cast<double>(cell->particles().size());
  state.counters["tiled_to_untiled"] = median(ratios);
}
BENCHMARK(BM_TiledToUntiled)
    ->ArgsProduct({{10000, 200000, 1000000}, {1, 2}})
    ->ArgNames({"grains", "threads"})
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(7);

// The tiled step's forces summed in its force rings against in the grains' own arrays, on the steady
// 10⁶-grain replica (steady_cell_of; set_force_rings: the same trajectory either way), switched between
// windows: each iteration runs without rings, with them and without again, and the ratio is the cost
// with rings over the mean of the two around it (below 1: the rings are faster). Reports the median
// ratio and the ring's size.
void BM_RingsToGrainArrays(benchmark::State& state) {
  ShearCell& cell = steady_cell_of(state.range(0));
  const auto grains = static_cast<std::int64_t>(cell.particles().size());
  const std::int64_t steps = std::max<std::int64_t>(200, 200'000'000 / grains);
  const auto cost = [&](bool rings) {
    cell.set_force_rings(rings);
    return ns_per_grain_step(cell, steps);
  };
  std::vector<double> ratios;
  for (auto _ : state)
    ratios.push_back(sandwiched([&] { return cost(false); }, [&] { return cost(true); }).ratio);
  cell.set_force_rings(true);
  state.counters["grains"] = static_cast<double>(grains);
  state.counters["force_ring_grains"] = static_cast<double>(cell.force_ring_grains());
  state.counters["rings_to_grain_arrays"] = median(ratios);
}
BENCHMARK(BM_RingsToGrainArrays)->Arg(1000000)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(5);

// A Verlet skin against the default one on one steady cell (issue 14: the skin tuned for the time step),
// switched between windows (set_skin: the same trajectory with any skin, so both windows run the same
// state; each switch rebuilds the list, outside the timed window): each iteration runs the default skin,
// skin s and the default again, and the ratio is the cost with s over the mean of the two around it.
// Arguments: skin in hundredths of d, grains (the steady 100x100 cell or a replica, steady_cell_of),
// threads (2: the 10⁴-grain cell prepared on 2 threads). Reports the median ratio (below 1: s is faster)
// and the steps per list build with each skin.
void BM_SkinToDefault(benchmark::State& state) {
  const double skin = static_cast<double>(state.range(0)) / 100.0;
  const double default_skin = ShearCellParameters{}.skin;
  const auto threads = static_cast<int>(state.range(2));
  ShearCell& cell = threads == 1 ? steady_cell_of(state.range(1))
                                 : cached_steady_cell(threads, default_skin_centi_d, replica_side);
  const auto grains = static_cast<std::int64_t>(cell.particles().size());
  // About 3×10⁷ grain-steps a window at 10⁴ grains (~13 list builds at the default skin), 4×10⁸ at 10⁶.
  const std::int64_t steps = grains > 100'000 ? 400 : 3000;
  std::int64_t builds_default = 0, builds_skin = 0, steps_default = 0, steps_skin = 0;
  const auto cost = [&](double s, std::int64_t& builds, std::int64_t& steps_run) {
    cell.set_skin(s);
    cell.run(10);  // the switch's rebuild and cache state are not timed
    const auto builds_before = cell.neighbor_list().builds();
    const double ns = ns_per_grain_step(cell, steps);
    builds += cell.neighbor_list().builds() - builds_before;
    steps_run += steps;
    return ns;
  };
  std::vector<double> ratios;
  for (auto _ : state)
    ratios.push_back(sandwiched([&] { return cost(default_skin, builds_default, steps_default); },
                                [&] { return cost(skin, builds_skin, steps_skin); })
                         .ratio);
  cell.set_skin(default_skin);  // the cached cell as the other benchmarks expect it
  state.counters["grains"] = static_cast<double>(grains);
  state.counters["skin_to_default"] = median(ratios);
  state.counters["steps_per_build"] =
      static_cast<double>(steps_skin) / static_cast<double>(std::max<std::int64_t>(1, builds_skin));
  state.counters["steps_per_build_default"] =
      static_cast<double>(steps_default) / static_cast<double>(std::max<std::int64_t>(1, builds_default));
}
BENCHMARK(BM_SkinToDefault)
    ->ArgsProduct({{5, 10, 20, 30, 40}, {10000}, {1, 2}})
    ->ArgsProduct({{10, 20}, {1000000}, {1}})
    ->ArgNames({"skin_centi_d", "grains", "threads"})
    ->Unit(benchmark::kSecond)
    ->UseRealTime()
    ->Iterations(5);

}  // namespace

BENCHMARK_MAIN();
