#pragma once
// The continuum counterpart of the DEM mixing experiment (paper Figure 1, DESIGN.md §3): red below
// L_y/2 at strain 0 (or red bands), sheared at γ̇ = I (units d, t_i, so strain = γ̇ t), D from a closure
// law at the cell's uniform state or a D_yy(y) profile, optionally in a flow of non-uniform packing
// fraction φ(y) and velocity u_x(y) (the conservative equation of transport_problem.hpp). Records the
// mixing width σ² and index M with the routine the DEM uses, the drift and variance of red bands, the
// field at requested strains, and conservation and cost figures. What `granmix mix` runs.
#include <mpi.h>

#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "closure/diffusivity_law.hpp"
#include "common/enum_names.hpp"
#include "continuum/time_integrator.hpp"
#include "continuum/transport_problem.hpp"

namespace granmix::continuum {

// Initial red distribution.
//  half:    red (c = 1) for y < L_y/2, blue above (the DEM colouring of the paper);
//  stripes: red in the bands [y_b − w/2, y_b + w/2) around each centre y_b, blue elsewhere;
//  band:    one such band (a thin one approximates the propagator of a grain starting at y_b).
// Band cells hold the exact overlap fraction of the band (periodic across y = 0 with Lees–Edwards).
enum class InitialCondition { half, stripes, band };
inline constexpr common::EnumName<InitialCondition> initial_condition_names[] = {
    {InitialCondition::half, "half"},
    {InitialCondition::stripes, "stripes"},
    {InitialCondition::band, "band"}};
InitialCondition parse_initial_condition(const std::string& name);  // "half", "stripes", "band"
std::string to_string(InitialCondition condition);

struct MixRunParameters {
  // L_x, L_y [d] must be given: the continuum model does not know the DEM's cells (the front ends take
  // them from a DEM run, or from dem::steady_cell for the DEM's default cell).
  CellGrid grid{1, 256, 0.0, 0.0};
  double inertial_number = 0.1;       // I; γ̇ = I [1/t_i]
  double cohesion_number = 0.0;       // C
  double strain = 20.0;               // γ̇ t at the end
  double record_every_strain = 0.5;   // mixing width/index recorded every this much strain
  std::vector<double> field_strains;  // fields saved at these strains (0 and the end are always saved)
  double anisotropy = 1.0;            // D_xx / D_yy
  YBoundary y_boundary = YBoundary::lees_edwards;
  Reconstruction reconstruction = Reconstruction::monotonized_central;
  IntegratorSettings integrator;
  // Flow profiles per row of cells (row j centred at y = (j + ½) L_y/ny), as TransportProblem:
  // φ in (0, 1] (empty: uniform 1) and u_x [d/t_i] (empty: γ̇ (y − L_y/2)). The Lees–Edwards offset is
  // always γ̇ L_y t with γ̇ = I, so with lees-edwards u_x(y) − I y must be periodic (mean shear rate I).
  std::vector<double> packing_fraction;
  std::vector<double> velocity_x;
  InitialCondition initial_condition = InitialCondition::half;
  std::vector<double> band_centres;  // y_b [d] in [0, L_y), increasing (stripes: >= 1, band: exactly 1)
  double band_width = 0.0;           // w [d]; 0: stripes L_y/(2K) for K centres, band 2 L_y/ny (two cells)
  double resolved_band_width() const;
  void validate() const;  // std::invalid_argument naming key, value, range
};

// The initial field (ny × nx, row-major) of `parameters` (validated first).
std::vector<double> initial_concentration(const MixRunParameters& parameters);

// Drift and variance of the red grains of one band about its initial centre y_b, from an x-averaged
// profile c(y) weighted by φ (φc is the tagged grains' density): over the cells closer to y_b than to
// any other band centre, with displacements Δ = y_j − y_b (wrapped into (−L_y/2, L_y/2] with
// Lees–Edwards; plain with walls) and c piecewise constant in each cell:
//   drift = Σ φ_j c_j Δ_j / Σ φ_j c_j,  variance = Σ φ_j c_j (Δ_j² + dy²/12) / Σ φ_j c_j − drift².
// Valid while each band's spread is small against the band spacing (L_y for one band): red that
// travels further is counted with the wrong displacement or in another band's window.
struct BandMoments {
  double drift = 0.0;     // ⟨Δy⟩ [d]
  double variance = 0.0;  // ⟨Δy²⟩ − ⟨Δy⟩² [d²]
};
std::vector<BandMoments> band_moments(const CellGrid& grid, YBoundary boundary,
                                      std::span<const double> profile,
                                      std::span<const double> packing_fraction,
                                      std::span<const double> centres);

struct FieldSnapshot {
  double strain = 0.0;
  std::vector<double> concentration;  // row-major ny × nx
};

struct MixRunResult {
  double diffusivity = 0.0;  // D_yy [d²/t_i] from the law
  std::string law_name;
  std::string integrator_description;
  // σ² [d²]: for half, the fitted erf width; for stripes/band, the mean over bands of
  // variance − variance at strain 0 (2Dt for Fickian spreading, like the fit's σ²).
  std::vector<double> strain, sigma2, mixing_index;
  std::vector<std::vector<double>> profiles;  // x-averaged c(y) at each recorded strain
  // stripes/band: per record, per band (band_moments); empty for half.
  std::vector<std::vector<double>> band_drift;     // [d]
  std::vector<std::vector<double>> band_variance;  // [d²]
  std::vector<double> diffusivity_yy;              // D_yy per row used [d²/t_i]
  std::vector<FieldSnapshot> snapshots;
  double mass_relative_drift = 0.0;  // max over records of |m − m0|/m0, m = ∫φc dA
  double c_min = 1.0, c_max = 0.0;   // over all records
  double wall_seconds = 0.0;
  IntegratorStatistics statistics;
};

// Collective over `communicator`. `progress(strain)` is called after each record (may be empty).
MixRunResult run_mixing(const MixRunParameters& parameters, const closure::DiffusivityLaw& law,
                        MPI_Comm communicator, const std::function<void(double)>& progress = {});

// As above with D_yy given per row of cells instead of by a law at the uniform state (φ and u_x
// profiles, when given, are parameters.packing_fraction and parameters.velocity_x): ny values
// [d²/t_i], row j centred at y = (j + ½) L_y/ny; D_xx = anisotropy · D_yy. result.diffusivity is their
// harmonic mean (the effective D of the rows in series across y), result.law_name says it is a profile.
// Throws std::invalid_argument unless there is one value per row, each > 0 and finite.
MixRunResult run_mixing(const MixRunParameters& parameters, std::span<const double> diffusivity_profile,
                        MPI_Comm communicator, const std::function<void(double)>& progress = {});

// What a calibrated closure says about its use here (`granmix mix` prints them, the Python package
// raises them as granmix.ClosureRangeWarning): (I, C) outside the calibrated range; a cell height
// outside the calibration cell's L_y range by more than calibration_cell_tolerance (in 2D Ψ and D grow
// with the cell size), unless the law is carried to the cell by its cell-size law, which is then
// flagged when used beyond what it was measured for. Empty for other laws.
inline constexpr double calibration_cell_tolerance = 0.1;
std::vector<std::string> closure_warnings(const closure::DiffusivityLaw& law,
                                          const MixRunParameters& parameters);

// Writes DIR/fields.h5 (layout: docs/continuum-output.md) and DIR/fields.xmf (XDMF for ParaView), each
// atomically.
void write_fields(const std::filesystem::path& directory, const MixRunParameters& parameters,
                  const MixRunResult& result);

}  // namespace granmix::continuum
