#pragma once
// Mixing of coloured grains (the paper's Figure 1, and the stripes of issue 10), averaged over many
// colourings within one run. Every `recolour_strain` of the measurement the grains are coloured
// afresh and followed for that strain, so the colourings are back to back and independent:
//  - red/blue: grains below L_y/2 are red; the red-fraction profile c(y/L_y) in bins, its periodic-erf
//    width σ²(t) and variance mixing index M(t), by common/mixing.hpp (the routine the continuum uses).
//    The same grains are coloured in `phases` shifted ways at once (phase k red in [s_k, s_k + ½) L_y,
//    s_k = k/(2·phases)); each phase's interfaces lie elsewhere and so measure the width with other
//    grains: `phases` nearly independent estimates per colouring instead of one;
//  - stripes: grains starting in one of `stripes` bands (centres y/L_y = k/stripes, width
//    `stripe_width` L_y) carry that band's colour; per stripe the profile of its grains over the bins,
//    the mean displacement of its grains and the variance of their heights (unwrapped, about the
//    stripe's centre), which the continuum propagator from the same band predicts.
// Results are per colouring (σ², stripe variance and drift) and averaged over the colourings at equal
// strain since colouring, with the spread over colourings as the error.
#include <cstdint>
#include <vector>

#include "dem/observer.hpp"
#include "dem/parameters.hpp"

namespace granmix::dem {

struct MixingSettings {
  int bins = 20;                        // bins of y/L_y
  std::int64_t sample_every_steps = 1;  // records within a colouring
  int records_per_colouring = 1;        // samples in one colouring, the colouring time included
  int colourings = 1;                   // back to back over the measurement
  int phases = 4;                       // red/blue colourings shifted by L_y/(2·phases) from one another
  int stripes = 4;                      // bands coloured by starting height
  double stripe_width = 0.125;          // [L_y]
  double snapshot_strain = 1e300;       // strain into the measurement of the second Figure-1 snapshot
};

// bins = max(8, grains_y/2) (about two grain layers per bin); a record every 0.02 strain; a colouring
// every 4 strains, or one over the whole measurement when it is shorter than 8 (each long enough for
// Fickian mixing to dominate after the
// ballistic start, strain 0.6–1.9 in docs/mixing-validation.md); 4 red/blue phases (interfaces L_y/8
// apart: mixing zones of width σ ≲ 2 d by strain 4 do not reach the neighbouring phase's); 4 stripes of
// width L_y/8.
MixingSettings default_mixing_settings(const ShearCellParameters& params);

// Averages over the colourings at each recorded strain since colouring, and their standard errors.
struct MixingAverages {
  std::vector<double> strain;              // since colouring
  std::vector<double> sigma2, sigma2_err;  // red/blue width [d²]
  std::vector<double> mixing_index, mixing_index_err;
  std::vector<double> profiles;  // red fraction of phase 0, strain-major, bins per row
  // Stripes: [record][stripe] (profiles [record][stripe][bin]).
  std::vector<double> stripe_variance, stripe_variance_err;  // [d²]
  std::vector<double> stripe_drift, stripe_drift_err;        // mean displacement [d]
  std::vector<double> stripe_profiles;                       // fraction of the stripe's grains per bin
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

  const MixingSettings& settings() const { return settings_; }
  int finished_colourings() const;
  MixingAverages averages() const;  // over the finished colourings (throws if none)
  // Per finished colouring and phase, σ²(t) at the recorded strains [d²]: [colouring × phases][record].
  std::vector<std::vector<double>> colouring_sigma2() const;
  // Fits of the periodic-erf width that did not converge (common::MixingWidthFit::converged).
  std::int64_t unconverged_fits() const { return unconverged_fits_; }
  double stripe_centre(int stripe) const { return static_cast<double>(stripe) / settings_.stripes; }  // [L_y]
  // Phase k is red in [s_k, s_k + ½) L_y, s_k = k/(2·phases) [L_y].
  double red_phase_start(int phase) const { return 0.5 * static_cast<double>(phase) / settings_.phases; }

 private:
  void colour(const ShearCell& cell);
  std::size_t record_index(int colouring, int record) const {
    return static_cast<std::size_t>(colouring) * static_cast<std::size_t>(settings_.records_per_colouring) +
           static_cast<std::size_t>(record);
  }

  MixingSettings settings_;
  // The colouring being followed (by grain id): red flags (bit k: phase k), stripe (−1: none), height at
  // colouring relative to the stripe's centre (minimum image) and unwrapped height then.
  std::vector<std::uint8_t> red_;
  std::vector<std::int8_t> stripe_;
  std::vector<double> start_offset_, start_y_unwrapped_;
  int colouring_ = 0;  // index of the colouring being followed
  double colouring_start_strain_ = 0.0, measurement_start_strain_ = 0.0;
  int record_ = 0;                        // records taken in it
  std::vector<double> initial_variance_;  // per phase, of the colouring's first profile
  std::int64_t unconverged_fits_ = 0;
  // Per colouring, record and phase: σ², M; per colouring, record and stripe: variance, drift; summed
  // over colourings per record: red (phase 0) and stripe profiles.
  std::vector<double> sigma2_, mixing_index_, stripe_variance_, stripe_drift_;
  std::vector<double> profile_sum_, stripe_profile_sum_;
  std::vector<double> record_strain_;  // strain since colouring, per record (the same for every colouring)
  // The first colouring's red flags and the grains at its start and half way, for Figure-1 views.
  std::vector<std::uint8_t> first_red_;
  std::vector<double> snapshot_strain_, snapshot_length_y_;
  std::vector<std::vector<double>> snapshot_x_, snapshot_y_;
};

}  // namespace granmix::dem
