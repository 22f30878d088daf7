#include "continuum/mixing_run.hpp"

#include "common/number_format.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "common/hdf5_file.hpp"
#include "common/mixing.hpp"
#include "common/output_dir.hpp"

namespace granmix::continuum {

namespace {
std::string number(double value) { return common::format_number(value, 17); }
// var(c0) of the half-red initial step: c is 1 on half the cells and 0 on the other half.
constexpr double half_red_initial_variance = 0.25;
// Strains closer than this fraction of a record interval are the same record time.
constexpr double strain_merge_fraction = 1e-9;
}  // namespace

void MixRunParameters::validate() const {
  grid.validate();
  integrator.validate();
  if (!(inertial_number > 0.0 && inertial_number <= 1.0))
    throw std::invalid_argument("-I = " + number(inertial_number) + " is invalid; valid range: (0, 1]");
  if (!(cohesion_number >= 0.0) || !std::isfinite(cohesion_number))
    throw std::invalid_argument("-C = " + number(cohesion_number) + " is invalid; valid range: >= 0");
  if (!(strain > 0.0) || !std::isfinite(strain))
    throw std::invalid_argument("--strain = " + number(strain) + " is invalid; valid range: > 0");
  if (!(record_every_strain > 0.0 && record_every_strain <= strain))
    throw std::invalid_argument("--record-every = " + number(record_every_strain) +
                                " is invalid; valid range: (0, strain = " + number(strain) + "]");
  for (double s : field_strains)
    if (!(s >= 0.0 && s <= strain))
      throw std::invalid_argument("--fields-at strain " + number(s) + " is invalid; valid range: [0, " +
                                  number(strain) + "]");
  if (!(anisotropy > 0.0) || !std::isfinite(anisotropy))
    throw std::invalid_argument("--anisotropy = " + number(anisotropy) + " is invalid; valid range: > 0");
  if (grid.ny % 2 != 0)
    throw std::invalid_argument("--grid ny = " + std::to_string(grid.ny) +
                                " is invalid; valid: even, so that y = L_y/2 is a cell face");
}

MixRunResult run_mixing(const MixRunParameters& parameters, const closure::DiffusivityLaw& law,
                        MPI_Comm communicator, const std::function<void(double)>& progress) {
  parameters.validate();
  closure::LocalFlowState state;
  state.shear_rate = parameters.inertial_number;  // γ̇ = I / t_i with t_i = 1
  state.cohesion_number = parameters.cohesion_number;
  const double diffusivity = law.diffusivity(state);
  const std::vector<double> profile(parameters.grid.ny, diffusivity);
  auto result = run_mixing(parameters, profile, communicator, progress);
  result.diffusivity = diffusivity;
  result.law_name = law.name();
  return result;
}

MixRunResult run_mixing(const MixRunParameters& parameters, std::span<const double> diffusivity_profile,
                        MPI_Comm communicator, const std::function<void(double)>& progress) {
  parameters.validate();
  const auto start = std::chrono::steady_clock::now();
  const auto& grid = parameters.grid;
  const double shear_rate = parameters.inertial_number;  // γ̇ = I / t_i with t_i = 1
  TransportProblem problem;
  problem.grid = grid;
  problem.shear_rate = shear_rate;
  problem.diffusivity_yy.assign(diffusivity_profile.begin(), diffusivity_profile.end());
  problem.diffusivity_xx = problem.diffusivity_yy;
  for (auto& d : problem.diffusivity_xx) d *= parameters.anisotropy;
  problem.y_boundary = parameters.y_boundary;
  problem.reconstruction = parameters.reconstruction;
  problem.validate();  // one D per row, each > 0, before any solver starts
  MixRunResult result;
  double inverse_sum = 0.0;
  for (double d : problem.diffusivity_yy) inverse_sum += 1.0 / d;
  result.diffusivity = grid.ny / inverse_sum;
  result.law_name = "D_yy profile over y (" + std::to_string(grid.ny) + " rows, harmonic mean " +
                    number(result.diffusivity) + " d^2/t_i)";

  std::vector<double> initial(grid.cells());
  for (int j = 0; j < grid.ny; ++j)
    for (int i = 0; i < grid.nx; ++i) initial[j * grid.nx + i] = j < grid.ny / 2 ? 1.0 : 0.0;
  const double mass0 = total_mass(grid, initial);

  // Record strains: every record_every_strain, the requested field strains, and the end.
  std::vector<double> strains;
  const long records = static_cast<long>(std::floor(parameters.strain / parameters.record_every_strain + 1e-9));
  for (long k = 0; k <= records; ++k) strains.push_back(k * parameters.record_every_strain);
  strains.push_back(parameters.strain);
  strains.insert(strains.end(), parameters.field_strains.begin(), parameters.field_strains.end());
  std::sort(strains.begin(), strains.end());
  const double merge = strain_merge_fraction * parameters.record_every_strain;
  strains.erase(std::unique(strains.begin(), strains.end(), [&](double a, double b) { return b - a < merge; }),
                strains.end());
  const auto is_field_strain = [&](double s) {
    if (s == 0.0 || std::abs(s - parameters.strain) < merge) return true;
    return std::any_of(parameters.field_strains.begin(), parameters.field_strains.end(),
                       [&](double f) { return std::abs(f - s) < merge; });
  };

  auto integrator = make_time_integrator(problem, parameters.integrator, initial, communicator);
  result.integrator_description = integrator->description();
  for (double s : strains) {
    integrator->advance_to(s / shear_rate);
    const auto field = integrator->gather_field();
    std::vector<double> profile(grid.ny, 0.0);
    for (int j = 0; j < grid.ny; ++j) {
      for (int i = 0; i < grid.nx; ++i) profile[j] += field[j * grid.nx + i];
      profile[j] /= grid.nx;
    }
    const auto [low, high] = std::minmax_element(field.begin(), field.end());
    result.c_min = std::min(result.c_min, *low);
    result.c_max = std::max(result.c_max, *high);
    result.mass_relative_drift =
        std::max(result.mass_relative_drift, std::abs(total_mass(grid, field) - mass0) / mass0);
    // The fit rejects values outside [0, 1] by more than round-off; limited schemes stay inside.
    for (auto& value : profile) value = std::clamp(value, 0.0, 1.0);
    result.strain.push_back(s);
    result.sigma2.push_back(common::fit_mixing_width(profile, grid.height).sigma2);
    result.mixing_index.push_back(common::variance_mixing_index(profile, half_red_initial_variance));
    result.profiles.push_back(std::move(profile));
    if (is_field_strain(s)) result.snapshots.push_back({s, field});
    if (progress) progress(s);
  }
  result.statistics = integrator->statistics();
  result.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

void write_fields(const std::filesystem::path& directory, const MixRunParameters& parameters,
                  const MixRunResult& result) {
  const auto& grid = parameters.grid;
  common::write_file_atomically(directory / "fields.h5", [&](const std::filesystem::path& path) {
    common::Hdf5File file(path, common::Hdf5File::Mode::create_truncate);
    file.set_attribute("/", "nx", static_cast<std::int64_t>(grid.nx));
    file.set_attribute("/", "ny", static_cast<std::int64_t>(grid.ny));
    file.set_attribute("/", "width", grid.width);
    file.set_attribute("/", "height", grid.height);
    file.set_attribute("/", "length_unit", std::string("d"));
    file.set_attribute("/", "shear_rate", parameters.inertial_number);
    file.set_attribute("/", "diffusivity", result.diffusivity);
    file.set_attribute("/", "law", result.law_name);
    std::vector<double> x(grid.nx), y(grid.ny);
    for (int i = 0; i < grid.nx; ++i) x[i] = grid.x_center(i);
    for (int j = 0; j < grid.ny; ++j) y[j] = grid.y_center(j);
    file.write("grid/x_centers", x);
    file.write("grid/y_centers", y);
    std::vector<double> snapshot_strains;
    for (std::size_t k = 0; k < result.snapshots.size(); ++k) {
      const auto& snapshot = result.snapshots[k];
      const std::string name = "fields/c_" + std::to_string(k);
      file.write_2d(name, snapshot.concentration, grid.ny, grid.nx);
      file.set_attribute(name, "strain", snapshot.strain);
      file.set_attribute(name, "time", snapshot.strain / parameters.inertial_number);
      snapshot_strains.push_back(snapshot.strain);
    }
    file.write("fields/strain", snapshot_strains);
    file.write("mixing/strain", result.strain);
    file.write("mixing/sigma2", result.sigma2);
    file.write("mixing/mixing_index", result.mixing_index);
    std::vector<double> profiles;
    for (const auto& p : result.profiles) profiles.insert(profiles.end(), p.begin(), p.end());
    file.write_2d("mixing/profiles", profiles, result.profiles.size(), grid.ny);
  });
  // XDMF: a temporal collection of 2D co-rectilinear meshes with cell-centred c (ParaView reads it).
  std::ostringstream xmf;
  xmf << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n <Domain>\n"
      << "  <Grid Name=\"concentration\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (std::size_t k = 0; k < result.snapshots.size(); ++k) {
    xmf << "   <Grid Name=\"c_" << k << "\" GridType=\"Uniform\">\n"
        << "    <Time Value=\"" << number(result.snapshots[k].strain) << "\"/>\n"
        << "    <Topology TopologyType=\"2DCoRectMesh\" Dimensions=\"" << grid.ny + 1 << " " << grid.nx + 1 << "\"/>\n"
        << "    <Geometry GeometryType=\"ORIGIN_DXDY\">\n"
        << "     <DataItem Dimensions=\"2\" Format=\"XML\">0 0</DataItem>\n"
        << "     <DataItem Dimensions=\"2\" Format=\"XML\">" << number(grid.dy()) << " " << number(grid.dx())
        << "</DataItem>\n    </Geometry>\n"
        << "    <Attribute Name=\"c\" AttributeType=\"Scalar\" Center=\"Cell\">\n"
        << "     <DataItem Dimensions=\"" << grid.ny << " " << grid.nx
        << "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">fields.h5:/fields/c_" << k << "</DataItem>\n"
        << "    </Attribute>\n   </Grid>\n";
  }
  xmf << "  </Grid>\n </Domain>\n</Xdmf>\n";
  common::write_text_atomically(directory / "fields.xmf", xmf.str());
}

}  // namespace granmix::continuum
