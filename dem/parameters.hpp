#pragma once
// Parameters of a shear-cell run, as a validated value struct (DESIGN.md §4). Defaults are the
// paper's values (§2). Units: d = ρ = P = 1, so t_i = d√(ρ/P) = 1 and γ̇ = I.
#include <cstdint>
#include <string>

#include "dem/contact_law.hpp"

namespace granmix::dem {

struct ShearCellParameters {
  // Cell and grains.
  int grains_x = 40;          // grains across (paper: 100)
  int grains_y = 40;          // grains high (paper: 100)
  double diameter_min = 0.8;  // [d], uniform distribution
  double diameter_max = 1.2;  // [d]
  // Control numbers (paper eq 2).
  double inertial_number = 0.1;  // I = γ̇ t_i
  double cohesion_number = 0.0;  // C = f0/(Pd²)
  // Heterogeneous cell (body_force.hpp): stress modulation A in τ(y)/P = μ0 + A cos(2πy/L_y) from the
  // body force f_x = m G sin(2πy/L_y); 0 is the homogeneous cell of the paper.
  double modulation = 0.0;
  int allow_plug = 0;  // 1: run a modulation predicted to stop the flow somewhere (and report the plug)
  // Contact law.
  double normal_stiffness = 1e4;  // k_n/(Pd)
  double stiffness_ratio = 0.5;   // k_t/k_n
  double restitution = 0.5;       // e of a binary collision without adhesion
  double friction = 0.5;          // μ_contact
  FrictionCap friction_cap = FrictionCap::elastic;
  // Adhesion also acts between surfaces apart by less than this [d] (a sensitivity option of issue 11;
  // 0, the paper's law: adhesion in contact only).
  double adhesion_range = 0.0;
  // Numerics.
  double steps_per_contact_time = 25;  // dt = t_c(0.8d pair)/n; see docs/dem-validation.md (time-step study)
  double skin = 0.15;                  // Verlet skin [d] (the fastest of bench_dem's BM_SkinToDefault)
  int reorder_interval = 1;            // grains re-sorted along space every this many list builds (0: never)
  // Grains per tile of the tiled step (shear_cell.hpp: drift, forces and kicks a tile at a time, in
  // cache); 0: the untiled step (one pass over all grains, then all pairs), which a body force also uses;
  // -1: chosen by the cell's size (ShearCell::tiled_step_tile_grains). The trajectory is the same.
  int tile_grains = -1;
  double barostat_time = 10.0;  // τ_p [t_i] in L̇_y/L_y = (σ_yy − P)/(P τ_p)
  // Preparation and run lengths.
  double initial_packing_fraction = 0.45;  // random loose placement before compression
  double preparation_time = 30.0;          // compression at γ̇ = 0 [t_i]
  double transient_strain = 5.0;           // sheared, discarded
  double measure_strain = 20.0;            // sheared and measured
  double sample_strain = 0.01;             // strain between samples of the time series
  double checkpoint_strain = 5.0;          // strain between checkpoints
  std::uint64_t seed = 1;
  int threads = 1;

  // Throws std::invalid_argument naming the key, the value and the valid range.
  void validate() const;
};

// Everything derived from the parameters, computed in one place and logged with every output.
struct DerivedQuantities {
  double shear_rate;        // γ̇ = I / t_i [1/t_i]
  double adhesion_force;    // f0 = C P d² [Pd²]
  double damping_ratio;     // ζ(e)
  double contact_time_min;  // t_c of the smallest pair (two d_min grains) [t_i]
  double time_step;         // dt [t_i]
  double strain_per_step;   // γ̇ dt
  std::int64_t grain_count;
  double length_x;  // L_x [d], fixed; chosen so the cell is about square at φ ≈ 0.80
};

DerivedQuantities derive(const ShearCellParameters& params);

// Packing fraction used only to size L_x so the sheared cell comes out roughly square; the barostat
// sets the real L_y. 2D frictional polydisperse discs flow near 0.78–0.82.
inline constexpr double typical_flowing_packing_fraction = 0.80;

// ⟨πd²/4⟩ of the diameter distribution [d²].
double mean_grain_area(const ShearCellParameters& params);

// The cell of `params` in steady shear at packing fraction φ: L_x as derive() fixes it, L_y = N⟨A⟩/(φ L_x)
// as the barostat sets it (within the measured φ's error; e.g. φ(I, C) of a calibrated rheology). [d]
struct SteadyCell {
  double length_x = 0.0;
  double length_y = 0.0;
};
SteadyCell steady_cell(const ShearCellParameters& params, double packing_fraction);

LinearSpringDashpot make_contact_law(const ShearCellParameters& params);

const char* to_string(FrictionCap cap);
FrictionCap friction_cap_from_string(const std::string& name);  // throws std::invalid_argument

}  // namespace granmix::dem
