#pragma once
// Small helpers for DEM tests: hand-built cells of a few grains; an observer shared among the threads
// against the same observer on one.
#include <limits>
#include <memory>
#include <stdexcept>
#include <utility>
#include <vector>

#include "dem/shear_cell.hpp"
#include "dem/shear_run.hpp"

namespace granmix::dem::testing {

struct Grain {
  double x, y, vx, vy, omega, radius;  // the mass and inertia follow from the radius (particles.hpp)
};

inline Particles make_particles(const std::vector<Grain>& grains) {
  Particles p;
  p.resize(grains.size());
  for (std::size_t i = 0; i < grains.size(); ++i) {
    const auto& g = grains[i];
    p.x[i] = g.x;
    p.y[i] = g.y;
    p.vx[i] = g.vx;
    p.vy[i] = g.vy;
    p.omega[i] = g.omega;
    p.radius[i] = g.radius;
  }
  return p;
}

inline LeesEdwardsBox make_box(double length_x, double length_y, double shear_rate = 0.0,
                               double offset = 0.0) {
  LeesEdwardsBox box;
  box.length_x = length_x;
  box.length_y = length_y;
  box.shear_rate = shear_rate;
  box.shear_offset = offset;
  return box;
}

// Runs `params` to its end with two observers made from `settings`, one sharing every sample among the
// cell's threads (min_grains_to_share 0), one never, and returns their summaries: {shared, one thread}.
template <class ObserverType, class Settings>
auto shared_and_one_thread_summaries(const ShearCellParameters& params, Settings settings) {
  ShearRun run(params);
  auto one_thread_settings = settings;
  settings.min_grains_to_share = 0;
  one_thread_settings.min_grains_to_share = std::numeric_limits<std::size_t>::max();
  auto shared_owned = std::make_unique<ObserverType>(params, settings);
  auto one_thread_owned = std::make_unique<ObserverType>(params, one_thread_settings);
  const auto* shared = shared_owned.get();
  const auto* one_thread = one_thread_owned.get();
  run.add_observer(std::move(shared_owned));
  run.add_observer(std::move(one_thread_owned));
  if (!run.advance({})) throw std::logic_error("test run stopped before its end");
  return std::pair{shared->summary(), one_thread->summary()};
}

}  // namespace granmix::dem::testing
