// Example 02 — a continuum mixing simulation with a closure file, through the library API.
//
// Loads a closure (closure.json from `granmix calibrate` or example 01; the shipped
// data/closure_reference.json works too), and solves ∂c/∂t + u·∇c = ∇·(D∇c) in the sheared
// Lees–Edwards cell of the paper's Figure 1 on the x-averaged 1D grid, red below L_y/2 at t = 0,
// reporting the mixing width σ²(t) = 2Dt and the mixing index.
//
// Usage: 02_continuum_mixing closure.json [I] [C]
#include <mpi.h>

#include <iostream>
#include <string>

#include "closure/closure_file.hpp"
#include "continuum/mixing_run.hpp"
#include "continuum/petsc_session.hpp"
#include "dem/parameters.hpp"

using namespace granmix;

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: 02_continuum_mixing closure.json [I] [C]\n";
    return 2;
  }
  try {
    continuum::PetscSession petsc;  // PETSc (and MPI) for the time integrator
    const auto law = closure::load_closure(argv[1]);

    continuum::MixRunParameters params;
    params.inertial_number = argc > 2 ? std::stod(argv[2]) : 0.05;
    params.cohesion_number = argc > 3 ? std::stod(argv[3]) : 2.0;
    params.strain = 20.0;
    params.record_every_strain = 2.0;
    params.grid.nx = 1;    // the x-averaged problem in y
    params.grid.ny = 256;  // cells across L_y
    // The domain: the DEM's default 40x40 cell in steady shear, its height at the packing fraction the
    // closure's rheology gives at (I, C) (the barostat's L_y).
    const auto rheology = closure::load_rheology(argv[1]);
    const auto cell =
        dem::steady_cell(dem::ShearCellParameters{},
                         rheology.packing_fraction(params.inertial_number, params.cohesion_number));
    params.grid.width = cell.length_x;
    params.grid.height = cell.length_y;
    params.validate();

    const auto result = continuum::run_mixing(params, *law, MPI_COMM_WORLD);
    if (continuum::PetscSession::rank() == 0) {
      std::cout << "law: " << result.law_name << "\n"
                << "D = " << result.diffusivity << " d²/t_i = " << result.diffusivity / params.inertial_number
                << " γ̇d²\n"
                << "strain  sigma2 [d²]  2Dt [d²]  mixing index\n";
      for (std::size_t k = 0; k < result.strain.size(); ++k)
        std::cout << result.strain[k] << "  " << result.sigma2[k] << "  "
                  << 2.0 * result.diffusivity * result.strain[k] / params.inertial_number << "  "
                  << result.mixing_index[k] << "\n";
      std::cout << "mass drift " << result.mass_relative_drift << ", " << result.statistics.steps
                << " steps\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "02_continuum_mixing: " << e.what() << "\n";
    return 1;
  }
}
