#pragma once
// Red/blue mixing of the paper's Figure 1: when measurement starts, grains below L_y/2 are red. The
// red-fraction profile c(y/L_y) is recorded in bins at a fixed strain interval, with its periodic-erf
// width σ²(t) and the variance mixing index M(t), computed by common/mixing.hpp — the same routine the
// continuum model uses.
#include <cstdint>
#include <vector>

#include "dem/observer.hpp"
#include "dem/parameters.hpp"

namespace granmix::dem {

struct MixingSettings {
  int bins = 20;                   // bins of y/L_y
  std::int64_t sample_every_steps = 1;
  double snapshot_strain = 1e300;  // strain after the start at which the grains are saved once more
};

// bins = max(8, grains_y/2) (about two grain layers per bin); one profile every 0.02 strain; grain
// snapshots at the start and half way (the end is the run's final state), for Figure-1 views.
MixingSettings default_mixing_settings(const ShearCellParameters& params);

struct MixingSeries {
  std::vector<double> strain;           // since measurement start
  std::vector<double> time;             // [t_i] since measurement start
  std::vector<double> sigma2;           // [d²]
  std::vector<double> mixing_index;     // M
  std::vector<double> profiles;         // strain-major, bins per row
  std::vector<double> length_y;         // L_y at each profile [d]
  int bins = 0;
  // Grain positions [d] at the colouring and once more later (x then y, by grain id).
  std::vector<double> snapshot_strain;
  std::vector<std::vector<double>> snapshot_x, snapshot_y;
};

class MixingObserver final : public Observer {
 public:
  explicit MixingObserver(MixingSettings settings);
  std::string name() const override { return "mixing"; }
  std::int64_t sample_every_steps() const override { return settings_.sample_every_steps; }
  void start(const ShearCell& cell) override;
  void sample(const ShearCell& cell) override;
  void save(common::Hdf5File& file, const std::string& group) const override;
  void load(const common::Hdf5File& file, const std::string& group) override;
  void write_results(common::Hdf5File& file) const override;

  const MixingSeries& series() const { return series_; }
  const std::vector<std::uint8_t>& red() const { return red_; }

 private:
  MixingSettings settings_;
  std::vector<std::uint8_t> red_;  // by grain id
  double start_strain_ = 0, start_time_ = 0, initial_variance_ = 0;
  MixingSeries series_;
};

}  // namespace granmix::dem
