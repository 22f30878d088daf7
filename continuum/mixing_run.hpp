#pragma once
// The continuum counterpart of the DEM mixing experiment (paper Figure 1, DESIGN.md §3): red below
// L_y/2 at strain 0, sheared at γ̇ = I (units d, t_i, so strain = γ̇ t), D from a closure law at the
// cell's uniform state. Records the mixing width σ² and index M with the routine the DEM uses, the
// field at requested strains, and conservation and cost figures. What `granmix mix` runs.
#include <mpi.h>

#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "closure/diffusivity_law.hpp"
#include "continuum/time_integrator.hpp"
#include "continuum/transport_problem.hpp"

namespace granmix::continuum {

// Side of the square DEM cell of 40x40 grains [d]: N = 1600 discs with d uniform in [0.8, 1.2]
// (mean area π⟨d²⟩/4 = 0.7959 d²) at packing fraction ≈ 0.80, so L = 40 sqrt(0.7959/0.80).
inline constexpr double dem_40x40_cell_side = 39.897;

struct MixRunParameters {
  CellGrid grid{1, 256, dem_40x40_cell_side, dem_40x40_cell_side};
  double inertial_number = 0.1;      // I; γ̇ = I [1/t_i]
  double cohesion_number = 0.0;      // C
  double strain = 20.0;              // γ̇ t at the end
  double record_every_strain = 0.5;  // mixing width/index recorded every this much strain
  std::vector<double> field_strains; // fields saved at these strains (0 and the end are always saved)
  double anisotropy = 1.0;           // D_xx / D_yy
  YBoundary y_boundary = YBoundary::lees_edwards;
  Reconstruction reconstruction = Reconstruction::monotonized_central;
  IntegratorSettings integrator;
  void validate() const;  // std::invalid_argument naming key, value, range
};

struct FieldSnapshot {
  double strain = 0.0;
  std::vector<double> concentration;  // row-major ny × nx
};

struct MixRunResult {
  double diffusivity = 0.0;  // D_yy [d²/t_i] from the law
  std::string law_name;
  std::string integrator_description;
  std::vector<double> strain, sigma2, mixing_index;  // σ² [d²]
  std::vector<std::vector<double>> profiles;          // x-averaged c(y) at each recorded strain
  std::vector<FieldSnapshot> snapshots;
  double mass_relative_drift = 0.0;  // max over records of |m − m0|/m0
  double c_min = 1.0, c_max = 0.0;   // over all records
  double wall_seconds = 0.0;
  IntegratorStatistics statistics;
};

// Collective over `communicator`. `progress(strain)` is called after each record (may be empty).
MixRunResult run_mixing(const MixRunParameters& parameters, const closure::DiffusivityLaw& law,
                        MPI_Comm communicator, const std::function<void(double)>& progress = {});

// As above with D_yy given per row of cells instead of by a law at the uniform state: ny values
// [d²/t_i], row j centred at y = (j + ½) L_y/ny; D_xx = anisotropy · D_yy. result.diffusivity is their
// harmonic mean (the effective D of the rows in series across y), result.law_name says it is a profile.
// Throws std::invalid_argument unless there is one value per row, each > 0 and finite.
MixRunResult run_mixing(const MixRunParameters& parameters, std::span<const double> diffusivity_profile,
                        MPI_Comm communicator, const std::function<void(double)>& progress = {});

// Writes DIR/fields.h5 (layout: docs/continuum-output.md) and DIR/fields.xmf (XDMF for ParaView), each
// atomically.
void write_fields(const std::filesystem::path& directory, const MixRunParameters& parameters,
                  const MixRunResult& result);

}  // namespace granmix::continuum
