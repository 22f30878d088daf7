// Example 01 — calibrate a closure from a few DEM runs, through the library API.
//
// Runs four tiny sheared cells (I = 0.1, 0.3 at C = 0, 2), measures δv and Ψ in each (paper eqs 4–5)
// with the diffusion observer, fits α(C), β(C) and the law D = d²γ̇ α²β / I^0.75 (eqs 8–10), and writes
// closure.json. Real calibrations use 40x40 grains and 20 strains (`granmix calibrate`); these cells
// are small so the example runs in seconds, and its coefficients are correspondingly rough.
//
// Usage: 01_calibrate_closure [closure.json]
#include <fstream>
#include <iostream>

#include "closure/calibration.hpp"
#include "closure/closure_file.hpp"
#include "dem/diffusion_observer.hpp"
#include "dem/shear_run.hpp"

using namespace granmix;

int main(int argc, char** argv) {
  const std::string output = argc > 1 ? argv[1] : "closure.json";
  std::vector<closure::CaseMeasurement> cases;
  for (double cohesion : {0.0, 2.0}) {
    for (double inertial : {0.1, 0.3}) {
      // 1. Parameters: the paper's contact model by default; a small, short cell here.
      dem::ShearCellParameters params;
      params.grains_x = params.grains_y = 12;
      params.inertial_number = inertial;
      params.cohesion_number = cohesion;
      params.preparation_time = 5.0;
      params.transient_strain = 1.0;
      params.measure_strain = 4.0;
      params.validate();  // throws std::invalid_argument naming any bad key

      // 2. A run with the diffusion observer streaming MSD and VACF from it.
      dem::ShearRun run(params);
      auto observer = std::make_unique<dem::DiffusionObserver>(params, dem::default_diffusion_settings(params));
      const auto* diffusion = observer.get();
      run.add_observer(std::move(observer));
      run.advance({});

      // 3. One calibration case in the paper's units: δv/(γ̇d), Ψ/t_i, D/(γ̇d²).
      const auto d = diffusion->summary();
      const double g = d.shear_rate;
      closure::CaseMeasurement m;
      m.name = "I" + std::to_string(inertial) + "_C" + std::to_string(cohesion);
      m.inertial_number = inertial;
      m.cohesion_number = cohesion;
      m.grains_x = params.grains_x;
      m.grains_y = params.grains_y;
      m.measure_strain = params.measure_strain;
      m.transient_strain = params.transient_strain;
      m.seed = params.seed;
      m.length_y = run.rheology().length_y.mean;
      m.delta_v = d.y.delta_v / g;
      m.delta_v_err = d.y.delta_v_err / g;
      m.psi = d.y.psi;
      m.psi_err = d.y.psi_err;
      m.d_einstein = d.y.D_einstein / g;
      m.d_einstein_err = d.y.D_einstein_err / g;
      m.d_green_kubo = d.y.D_green_kubo / g;
      m.d_green_kubo_err = d.y.D_green_kubo_err / g;
      std::cout << m.name << ": δv/(γ̇d) = " << m.delta_v << ", Ψ/t_i = " << m.psi << ", D/(γ̇d²) = " << m.d_einstein
                << "\n";
      cases.push_back(m);
    }
  }
  // 4. The fits (weighted log-log, errors from the covariance and a bootstrap over cases).
  closure::CalibrationOptions options;
  options.bootstrap_resamples = 200;
  const auto calibration = closure::calibrate(cases, options);
  std::cout << "alpha(C) = " << calibration.alpha.intercept << " + " << calibration.alpha.slope << " C\n"
            << "beta(C)  = " << calibration.beta.intercept << " + " << calibration.beta.slope << " C\n";
  std::ofstream(output) << closure::closure_json_text(calibration);
  std::cout << "closure written to " << output << "\n";
}
