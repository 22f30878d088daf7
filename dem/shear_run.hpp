#pragma once
// A complete shear-cell run (DESIGN.md §1, "run"): compress the random loose packing at γ̇ = 0, shear
// through a discarded transient, then measure over a set strain; time series sampled at a fixed
// strain interval, rheology averages with block-averaged errors, checkpoints that resume bit for bit.
#include <atomic>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <vector>

#include "common/enum_names.hpp"
#include "common/statistics.hpp"
#include "dem/observer.hpp"
#include "dem/shear_cell.hpp"

namespace granmix::dem {

enum class RunPhase { preparation = 0, transient = 1, measurement = 2, finished = 3 };
inline constexpr common::EnumName<RunPhase> run_phase_names[] = {{RunPhase::preparation, "preparation"},
                                                                 {RunPhase::transient, "transient"},
                                                                 {RunPhase::measurement, "measurement"},
                                                                 {RunPhase::finished, "finished"}};
const char* to_string(RunPhase phase);  // its name in run_phase_names

// Samples of the cell's measures, one entry per sample (all phases; `phase` tells which).
struct TimeSeries {
  std::vector<double> time, strain, phase, sigma_xx, sigma_xy, sigma_yx, sigma_yy, packing_fraction, length_y,
      coordination, kinetic_energy, rotational_energy, elastic_energy;
  void append(const CellMeasures& m, RunPhase phase);
  std::size_t size() const { return time.size(); }
};

// Means over the measurement phase with block-averaged standard errors.
struct RheologySummary {
  common::MeanWithError friction;          // μ = −σ_xy/σ_yy (macroscopic friction coefficient)
  common::MeanWithError packing_fraction;  // φ
  common::MeanWithError coordination;      // Z
  common::MeanWithError sigma_yy_over_p;   // ⟨σ_yy⟩/P
  common::MeanWithError stress_asymmetry;  // (σ_xy − σ_yx)/P, zero on average
  common::MeanWithError length_y;          // [d]
  // Mean x-velocity profile over the measurement in velocity_profile_bins bins of y/L_y, in units of
  // γ̇L_y (homogeneous shear: y/L_y − ½), and the local shear rate between neighbouring bins relative
  // to γ̇. A shear band shows as local rates far from 1; the diffusion analysis assumes homogeneity.
  std::vector<double> velocity_profile;
  double local_shear_rate_min = 0.0, local_shear_rate_max = 0.0;
  bool homogeneous = true;
};

// Bins of the mean velocity profile, and the band of local shear rates (relative to γ̇) accepted as
// homogeneous: outside it part of the cell shears at less than half or more than twice the mean.
inline constexpr int velocity_profile_bins = 8;
inline constexpr double homogeneous_shear_rate_min = 0.5;
inline constexpr double homogeneous_shear_rate_max = 2.0;

// Progress of a run, for a progress bar: strain done / total in the sheared phases.
struct RunProgress {
  RunPhase phase;
  double strain;                // γ̇ t since shearing started
  double total_strain;          // transient + measurement
  double time;                  // [t_i]
  double preparation_fraction;  // 0..1 during preparation
};

class ShearRun {
 public:
  explicit ShearRun(const ShearCellParameters& params);
  // Continue from a checkpoint written by save_checkpoint (the parameters must be those of the run).
  ShearRun(const ShearCellParameters& params, const std::filesystem::path& checkpoint);

  // Observers added to a resumed run get their saved state back from the checkpoint.
  void add_observer(std::unique_ptr<Observer> observer);

  // Advances until the run is finished, `stop` becomes true, or `max_steps` more steps are done.
  // Calls `checkpoint` every checkpoint_strain of shear (and never inside a step), `progress` about
  // every 1% of the run. Returns true when the run has finished.
  struct Callbacks {
    std::function<void(const RunProgress&)> progress;
    std::function<void()> checkpoint;
  };
  bool advance(const Callbacks& callbacks, const std::atomic<bool>* stop = nullptr,
               std::int64_t max_steps = std::numeric_limits<std::int64_t>::max());

  void save_checkpoint(const std::filesystem::path& path) const;
  void write_results(const std::filesystem::path& path) const;  // run.h5
  RheologySummary rheology() const;

  const ShearCell& cell() const { return cell_; }
  const TimeSeries& series() const { return series_; }
  RunPhase phase() const { return phase_; }
  const ShearCellParameters& parameters() const { return cell_.parameters(); }
  std::int64_t sample_every_steps() const { return sample_every_steps_; }
  double wall_seconds() const { return wall_seconds_; }
  std::int64_t steps_in_this_process() const { return steps_in_this_process_; }

 private:
  void enter_next_phase();
  void take_samples();
  double phase_end() const;
  RunProgress progress() const;

  ShearCell cell_;
  RunPhase phase_ = RunPhase::preparation;
  std::int64_t phase_start_step_ = 0;
  std::int64_t sample_every_steps_ = 1;
  std::int64_t checkpoint_every_steps_ = 1;
  TimeSeries series_;
  // Σ over measurement samples of the bin-mean v_x/(γ̇L_y), and the sample count.
  std::vector<double> velocity_profile_sum_ = std::vector<double>(velocity_profile_bins, 0.0);
  std::int64_t velocity_profile_samples_ = 0;
  std::vector<std::unique_ptr<Observer>> observers_;
  std::filesystem::path resumed_from_;  // empty for a fresh run
  double wall_seconds_ = 0.0;           // accumulated over all processes that ran this run
  std::int64_t steps_in_this_process_ = 0;
};

// XDMF sidecar so ParaView shows the grains of `h5_name` (group "final"), as points with diameter
// and velocity attributes.
void write_grains_xdmf(const std::filesystem::path& xdmf_path, const std::string& h5_name, std::size_t grains,
                       double time);

}  // namespace granmix::dem
