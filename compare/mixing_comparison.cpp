#include "compare/mixing_comparison.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "common/hdf5_file.hpp"
#include "common/output_dir.hpp"
#include "common/shear_summary.hpp"
#include "compare/mixing_growth.hpp"

namespace granmix::compare {

using common::Hdf5File;
using common::read_text_file;

namespace fs = std::filesystem;

namespace {

// The fit window starts at the Fickian onset but never before this strain: the first profiles are
// still resolving the sharp initial step within one bin.
constexpr double min_window_start_strain = 0.5;

std::vector<std::vector<double>> split_rows(const std::vector<double>& flat, std::size_t rows,
                                            std::size_t cols) {
  std::vector<std::vector<double>> out(rows);
  for (std::size_t r = 0; r < rows; ++r)
    out[r].assign(flat.begin() + r * cols, flat.begin() + (r + 1) * cols);
  return out;
}

MixingRecord read_record(const Hdf5File& file, const fs::path& dir) {
  MixingRecord r;
  for (const char* name : {"mixing/strain", "mixing/sigma2", "mixing/mixing_index", "mixing/profiles"})
    if (!file.exists(name))
      throw std::invalid_argument(dir.string() + ": " + file.path().filename().string() + " has no " + name);
  r.strain = file.read_doubles("mixing/strain");
  r.sigma2 = file.read_doubles("mixing/sigma2");
  r.mixing_index = file.read_doubles("mixing/mixing_index");
  const auto shape = file.shape("mixing/profiles");
  if (shape.size() != 2 || shape[0] != r.strain.size() || r.sigma2.size() != r.strain.size())
    throw std::invalid_argument(dir.string() + ": mixing records of inconsistent lengths");
  r.profiles = split_rows(file.read_doubles("mixing/profiles"), shape[0], shape[1]);
  if (r.strain.size() < 4) throw std::invalid_argument(dir.string() + ": fewer than 4 mixing records");
  if (file.exists("mixing/colourings/sigma2")) {
    const auto colourings = file.shape("mixing/colourings/sigma2");
    if (colourings.size() != 2 || colourings[1] != r.strain.size())
      throw std::invalid_argument(dir.string() + ": mixing/colourings/sigma2 does not match mixing/strain");
    if (colourings[0] > 1)
      r.colouring_sigma2 =
          split_rows(file.read_doubles("mixing/colourings/sigma2"), colourings[0], colourings[1]);
  }
  return r;
}

double interpolate(const std::vector<double>& x, const std::vector<double>& y, double at) {
  if (at <= x.front()) return y.front();
  if (at >= x.back()) return y.back();
  const auto k = static_cast<std::size_t>(std::upper_bound(x.begin(), x.end(), at) - x.begin());
  const double f = (at - x[k - 1]) / (x[k] - x[k - 1]);
  return (1 - f) * y[k - 1] + f * y[k];
}

}  // namespace

DemMixing load_dem_mixing(const fs::path& dir) {
  if (!fs::is_regular_file(dir / "summary.json") || !fs::is_regular_file(dir / "run.h5"))
    throw std::invalid_argument("--dem: '" + dir.string() +
                                "' is not a finished granmix shear run (summary.json, run.h5)");
  DemMixing dem;
  try {
    const auto summary = granmix::common::read_shear_summary(dir / "summary.json", /*require_results=*/false);
    dem.inertial_number = summary.inertial_number;
    dem.cohesion_number = summary.cohesion_number;
    dem.grains_x = summary.grains_x;
    dem.grains_y = summary.grains_y;
    dem.record.height = summary.length_y;
    if (summary.has_diffusion) {
      dem.D_einstein = summary.d_einstein;
      dem.D_einstein_err = summary.d_einstein_err;
    }
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--dem: ") + e.what());
  }
  Hdf5File file(dir / "run.h5", Hdf5File::Mode::read_only);
  dem.record = [&] {
    auto r = read_record(file, dir);
    r.height = dem.record.height;
    return r;
  }();
  dem.record.shear_rate = dem.inertial_number;  // t_i = 1
  if (!file.exists("msd/lag"))
    throw std::invalid_argument("--dem: " + dir.string() + " has no MSD (msd/lag)");
  dem.msd_lag = file.read_doubles("msd/lag");
  dem.msd = file.read_doubles("msd/value");
  return dem;
}

ContinuumMixing load_continuum_mixing(const fs::path& dir) {
  if (!fs::is_regular_file(dir / "fields.h5"))
    throw std::invalid_argument("--continuum: '" + dir.string() +
                                "' is not a finished granmix mix run (fields.h5)");
  Hdf5File file(dir / "fields.h5", Hdf5File::Mode::read_only);
  ContinuumMixing c;
  c.record = read_record(file, dir);
  c.record.shear_rate = file.read_double_attribute("/", "shear_rate");
  c.record.height = file.read_double_attribute("/", "height");
  c.diffusivity = file.read_double_attribute("/", "diffusivity");
  c.law = file.read_string_attribute("/", "law");
  return c;
}

std::vector<double> rebin_profile(const std::vector<double>& cells, std::size_t bins) {
  std::vector<double> out(bins, 0.0);
  const double cell_width = 1.0 / static_cast<double>(cells.size());
  const double bin_width = 1.0 / static_cast<double>(bins);
  for (std::size_t b = 0; b < bins; ++b) {
    const double lo = b * bin_width, hi = (b + 1) * bin_width;
    const auto first = static_cast<std::size_t>(std::floor(lo / cell_width));
    for (std::size_t k = first; k < cells.size() && k * cell_width < hi; ++k) {
      const double overlap = std::min(hi, (k + 1) * cell_width) - std::max(lo, k * cell_width);
      if (overlap > 0) out[b] += cells[k] * overlap / bin_width;
    }
  }
  return out;
}

MixingComparison compare_mixing(const DemMixing& dem, const ContinuumMixing& continuum,
                                double fitted_bagnold_b) {
  const double g = dem.record.shear_rate;
  if (std::abs(continuum.record.shear_rate - g) > 1e-9 * g)
    throw std::invalid_argument("the DEM run has I = " + std::to_string(g) + ", the continuum run γ̇ = " +
                                std::to_string(continuum.record.shear_rate) + ": compare runs of the same I");
  MixingComparison out;
  out.fickian_from_strain = fickian_onset(dem.msd_lag, dem.msd) * g;
  out.window_start_strain = std::max(out.fickian_from_strain, min_window_start_strain);
  out.window_end_strain = std::min(dem.record.strain.back(), continuum.record.strain.back());
  if (out.window_end_strain < 2.0 * out.window_start_strain)
    throw std::invalid_argument("the runs are too short: Fickian growth starts at strain " +
                                std::to_string(out.window_start_strain) + " but the common record ends at " +
                                std::to_string(out.window_end_strain));
  auto times = [&](const std::vector<double>& strain) {
    std::vector<double> t(strain);
    for (auto& v : t) v /= g;
    return t;
  };
  const double t0 = out.window_start_strain / g, t1 = out.window_end_strain / g;
  const auto dem_fit = fit_mixing_growth(times(dem.record.strain), dem.record.sigma2, t0, t1);
  const auto continuum_fit =
      fit_mixing_growth(times(continuum.record.strain), continuum.record.sigma2, t0, t1);
  out.D_mix_dem = dem_fit.diffusivity / g;
  out.D_mix_dem_err = dem_fit.diffusivity_err / g;
  if (!dem.record.colouring_sigma2.empty()) {
    // Independent colourings: the spread of their slopes is the error of the mean slope.
    std::vector<double> d;
    for (const auto& sigma2 : dem.record.colouring_sigma2)
      d.push_back(fit_mixing_growth(times(dem.record.strain), sigma2, t0, t1).diffusivity / g);
    double mean = 0.0, spread = 0.0;
    for (double v : d) mean += v;
    mean /= static_cast<double>(d.size());
    for (double v : d) spread += (v - mean) * (v - mean);
    out.D_mix_dem = mean;
    out.D_mix_dem_err = std::sqrt(spread / static_cast<double>(d.size() - 1) / static_cast<double>(d.size()));
    out.dem_colourings = static_cast<int>(d.size());
  }
  out.D_mix_continuum = continuum_fit.diffusivity / g;
  out.relative_error = out.D_mix_continuum / out.D_mix_dem - 1.0;
  if (dem.D_einstein > 0) {
    out.D_einstein_dem = dem.D_einstein;
    out.D_einstein_dem_err = dem.D_einstein_err;
    out.relative_error_vs_einstein = out.D_mix_continuum / dem.D_einstein - 1.0;
  }
  out.D_law = continuum.diffusivity / g;
  out.bagnold_relative_error = out.bagnold_b / out.D_mix_dem - 1.0;
  if (fitted_bagnold_b > 0) {
    out.bagnold_fitted_b = fitted_bagnold_b;
    out.bagnold_fitted_relative_error = fitted_bagnold_b / out.D_mix_dem - 1.0;
  }
  // Profiles: the continuum's, rebinned to the DEM bins and interpolated in strain.
  const std::size_t bins = dem.record.profiles.front().size();
  std::vector<std::vector<double>> continuum_binned;
  for (const auto& p : continuum.record.profiles) continuum_binned.push_back(rebin_profile(p, bins));
  double ballistic_sum = 0, fickian_sum = 0;
  int ballistic_n = 0, fickian_n = 0;
  for (std::size_t k = 0; k < dem.record.strain.size(); ++k) {
    const double s = dem.record.strain[k];
    if (s > continuum.record.strain.back()) break;
    double sum = 0;
    for (std::size_t b = 0; b < bins; ++b) {
      std::vector<double> column(continuum_binned.size());
      for (std::size_t r = 0; r < column.size(); ++r) column[r] = continuum_binned[r][b];
      const double diff = dem.record.profiles[k][b] - interpolate(continuum.record.strain, column, s);
      sum += diff * diff;
    }
    const double l2 = std::sqrt(sum / static_cast<double>(bins));
    out.profile_strain.push_back(s);
    out.profile_l2_error.push_back(l2);
    if (s < out.fickian_from_strain) {
      ballistic_sum += l2;
      ++ballistic_n;
    } else {
      fickian_sum += l2;
      ++fickian_n;
    }
  }
  out.profile_l2_error_ballistic = ballistic_n ? ballistic_sum / ballistic_n : 0.0;
  out.profile_l2_error_fickian = fickian_n ? fickian_sum / fickian_n : 0.0;
  out.dem_sigma2_intercept = dem_fit.intercept;
  out.ballistic_delay_strain = -dem_fit.intercept / (2.0 * dem_fit.diffusivity) * g;
  return out;
}

}  // namespace granmix::compare
