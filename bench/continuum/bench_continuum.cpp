// Continuum model speed (issue 12). Run: build/bench/continuum/bench_continuum --benchmark_repetitions=3
//   BM_MixingWidthFit/σ%   the periodic two-interface erf fit of one 256-bin profile (σ in % of L_y)
//   BM_Demo1D/integrator   the demo's continuum run: 1x256 cells, strain 20, a record every 0.1 strain
//                          (201 width fits), D = 0.0241 d²/t_i at I = 0.1 (D_E/(γ̇d²) = 0.241 of the demo)
//   BM_Grid2D/n/integrator n x n cells, strain 1 (records every 0.5), the default linear solver
// Times are per whole run (in process: PETSc is started once, as in the Python package).
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "closure/diffusivity_law.hpp"
#include "common/mixing.hpp"
#include "continuum/mixing_run.hpp"
#include "continuum/petsc_session.hpp"
#include "dem/parameters.hpp"

using namespace granmix;

namespace {

constexpr continuum::IntegratorKind integrators[] = {
    continuum::IntegratorKind::petsc, continuum::IntegratorKind::cvode, continuum::IntegratorKind::arkode};
// The DEM's default 40x40 cell at its typical flowing packing fraction (square, 39.9 d).
const auto demo_cell = dem::steady_cell(dem::ShearCellParameters{}, dem::typical_flowing_packing_fraction);
// The demo's D at I = 0.1, C = 0 (D_E/(γ̇d²) = 0.241, README demo table) [d²/t_i].
constexpr double demo_diffusivity = 0.0241;

void BM_MixingWidthFit(benchmark::State& state) {
  constexpr std::size_t bins = 256;
  constexpr double height = 40.0;
  const double sigma = static_cast<double>(state.range(0)) / 100.0 * height;
  const auto profile = common::periodic_erf_profile(bins, height, sigma, 0.25 * height, 0.75 * height);
  for (auto _ : state) benchmark::DoNotOptimize(common::fit_mixing_width(profile, height).sigma2);
}
BENCHMARK(BM_MixingWidthFit)->Arg(1)->Arg(5)->Arg(20)->Unit(benchmark::kMicrosecond);

void run_case(benchmark::State& state, continuum::MixRunParameters p) {
  const closure::ConstantDiffusivity law(demo_diffusivity);
  continuum::MixRunResult result;
  for (auto _ : state) result = continuum::run_mixing(p, law, MPI_COMM_WORLD);  // PETSc's world
  state.counters["steps"] = static_cast<double>(result.statistics.steps);
  state.counters["records"] = static_cast<double>(result.strain.size());
  state.counters["mass_drift"] = result.mass_relative_drift;
}

void BM_Demo1D(benchmark::State& state) {
  continuum::MixRunParameters p;
  p.grid = {1, 256, demo_cell.length_x, demo_cell.length_y};
  p.inertial_number = 0.1;
  p.strain = 20.0;
  p.record_every_strain = 0.1;
  p.integrator.kind = integrators[state.range(0)];
  state.SetLabel(continuum::to_string(p.integrator.kind));
  run_case(state, p);
}
BENCHMARK(BM_Demo1D)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

void BM_Grid2D(benchmark::State& state) {
  const auto n = static_cast<int>(state.range(0));
  continuum::MixRunParameters p;
  p.grid = {n, n, demo_cell.length_x, demo_cell.length_y};
  p.inertial_number = 0.1;
  p.strain = 1.0;
  p.record_every_strain = 0.5;
  p.integrator.kind = integrators[state.range(1)];
  state.SetLabel(continuum::to_string(p.integrator.kind));
  run_case(state, p);
}
BENCHMARK(BM_Grid2D)->ArgsProduct({{64, 128, 256}, {0, 1, 2}})->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

// PETSc (and MPI) started once for the whole program, as `granmix mix` and the Python package do.
int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  const continuum::PetscSession petsc;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
