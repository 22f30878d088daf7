// DEM speed (issue 2): particle-steps per second of the sheared 100x100 cell at I = 0.1 (steady
// state, 1 and 2 threads), and cost per step against N from 10^3 to 10^6 (same preparation for each
// N, so the contact density is comparable). Run: build/bench/bench_dem --benchmark_repetitions=3
#include <benchmark/benchmark.h>

#include <cmath>
#include <fstream>
#include <map>
#include <string>
#include <memory>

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
std::unique_ptr<ShearCell> steady_cell(int threads, double skin) {
  ShearCellParameters params;
  params.grains_x = params.grains_y = 100;
  params.inertial_number = 0.1;
  params.threads = threads;
  params.skin = skin;
  auto cell = std::make_unique<ShearCell>(params);
  cell->run(static_cast<std::int64_t>(params.preparation_time / cell->time_step()));
  cell->start_shearing();
  cell->run(static_cast<std::int64_t>(1.0 / cell->derived().strain_per_step));
  return cell;
}

// Arguments: threads, Verlet skin in hundredths of d (the default skin is ShearCellParameters{}.skin).
void BM_SteadyShear100x100(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  const double skin = static_cast<double>(state.range(1)) / 100.0;
  // Google Benchmark calls this several times (to size the iteration count); prepare each cell once.
  static std::map<std::pair<int, std::int64_t>, std::unique_ptr<ShearCell>> cells;
  const auto key = std::pair{threads, state.range(1)};
  if (!cells.count(key)) cells[key] = steady_cell(threads, skin);
  auto& cell = *cells[key];
  constexpr std::int64_t steps_per_iteration = 1000;
  for (auto _ : state) cell.run(steps_per_iteration);
  const double particle_steps = static_cast<double>(state.iterations()) * steps_per_iteration *
                                static_cast<double>(cell.particles().size());
  state.counters["particle_steps_per_second"] = benchmark::Counter(particle_steps, benchmark::Counter::kIsRate);
  state.counters["pairs_per_grain"] = static_cast<double>(cell.neighbor_list().pairs().size()) /
                                      static_cast<double>(cell.particles().size());
  state.counters["coordination"] = cell.measure().coordination;
  const auto& pairs = cell.neighbor_list().pairs();
  state.counters["crossing_pair_fraction"] =
      static_cast<double>(pairs.segment_end(pairs.blocks()) - pairs.segment_begin(pairs.blocks())) /
      static_cast<double>(pairs.size());
  state.counters["steps_per_list_build"] =
      static_cast<double>(cell.steps()) / static_cast<double>(cell.neighbor_list().builds());
}
const auto default_skin_centi_d = static_cast<std::int64_t>(std::lround(100 * ShearCellParameters{}.skin));
BENCHMARK(BM_SteadyShear100x100)
    ->ArgNames({"threads", "skin_centi_d"})
    ->Args({1, default_skin_centi_d})
    ->Args({2, default_skin_centi_d})
    ->Args({1, 10})
    ->Args({1, 15})
    ->Args({1, 30})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(5.0);

// Scaling: an N-grain square cell compressed for a fixed 4000 steps (fast barostat), then sheared;
// reports the wall time per step and per grain-step.
void BM_CostPerStep(benchmark::State& state) {
  const auto side = static_cast<int>(std::lround(std::sqrt(static_cast<double>(state.range(0)))));
  const double resident_before = resident_bytes();
  ShearCellParameters params;
  params.grains_x = params.grains_y = side;
  params.barostat_time = 4.0;
  ShearCell cell(params);
  cell.run(4000);
  cell.start_shearing();
  cell.run(200);
  constexpr std::int64_t steps_per_iteration = 20;
  for (auto _ : state) cell.run(steps_per_iteration);
  const double grains = static_cast<double>(cell.particles().size());
  state.counters["grains"] = grains;
  state.counters["ns_per_grain_step"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * steps_per_iteration * grains,
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["phi"] = cell.measure().packing_fraction;
  // Memory of the engine (grains, pair list, cells, force buffers): growth of the resident set while
  // the cell was built and run, per grain. Meaningful for large N, where it dominates the process.
  state.counters["resident_bytes_per_grain"] = (resident_bytes() - resident_before) / grains;
}
BENCHMARK(BM_CostPerStep)->Arg(1000)->Arg(10000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond)
    ->UseRealTime()->Iterations(10);

}  // namespace

BENCHMARK_MAIN();
