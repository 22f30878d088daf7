#pragma once
// The continuum problem of DESIGN.md §3: ∂c/∂t + u·∇c = ∇·(D∇c) for the red concentration c(x, y, t)
// on the rectangle [0, L_x) × [0, L_y), u = (γ̇(y − L_y/2), 0). The grid is cell-centred with
// nx × ny cells (nx = 1 is the x-averaged 1D problem in y). Lengths in d, times in t_i, D in d²/t_i.
#include <functional>
#include <string>
#include <vector>

namespace granmix::continuum {

// Cell-centred structured grid. Cell (i, j) spans [i dx, (i+1) dx) × [j dy, (j+1) dy); fields are stored
// row-major, index j * nx + i (rows of constant y are contiguous, which is what the y-decomposition
// over MPI ranks splits).
struct CellGrid {
  int nx = 1;            // cells along x (1: the 1D problem in y)
  int ny = 64;           // cells along y
  double width = 1.0;    // L_x [d]
  double height = 1.0;   // L_y [d]

  double dx() const { return width / nx; }
  double dy() const { return height / ny; }
  double x_center(int i) const { return (i + 0.5) * dx(); }
  double y_center(int j) const { return (j + 0.5) * dy(); }
  long cells() const { return static_cast<long>(nx) * ny; }
  // Throws std::invalid_argument naming the key, its value and the valid range.
  void validate() const;
};

// Reconstruction of face values for advection (along x) and for the Lees–Edwards remap (along x).
// upwind: piecewise constant (first order); the others: MUSCL piecewise-linear with a TVD limiter.
enum class Reconstruction { upwind, minmod, van_leer, monotonized_central };
Reconstruction parse_reconstruction(const std::string& name);  // "upwind", "minmod", "vanleer", "mc"
std::string to_string(Reconstruction scheme);

// Boundaries in y (x is always periodic).
//  lees_edwards: periodic with the image above shifted by Δx(t) = γ̇ L_y t (mod L_x), the sheared
//                cell of the paper; with γ̇ = 0 it is plain periodic.
//  walls:        no-flux walls at y = 0 and y = L_y.
enum class YBoundary { lees_edwards, walls };
YBoundary parse_y_boundary(const std::string& name);  // "lees-edwards", "walls"
std::string to_string(YBoundary boundary);

// A source term s(x, y, t) [1/t_i] added to the right-hand side; used by manufactured solutions.
using SourceTerm = std::function<double(double x, double y, double t)>;

struct TransportProblem {
  CellGrid grid;
  double shear_rate = 0.0;  // γ̇ [1/t_i]; u = γ̇ (y − L_y/2)
  // Diffusivities per row of cells (a profile in y) [d²/t_i]: D_yy drives the y-flux, D_xx the x-flux.
  // Face values of D_yy are harmonic means of the two adjacent cells.
  std::vector<double> diffusivity_yy;
  std::vector<double> diffusivity_xx;
  YBoundary y_boundary = YBoundary::lees_edwards;
  Reconstruction reconstruction = Reconstruction::monotonized_central;
  SourceTerm source;  // empty: no source

  // Uniform isotropic D on the given grid.
  static TransportProblem uniform(const CellGrid& grid, double shear_rate, double diffusivity);
  // Lees–Edwards image offset Δx(t) = γ̇ L_y t reduced to [0, L_x) [d].
  double lees_edwards_offset(double time) const;
  // Throws std::invalid_argument naming the key, its value and the valid range.
  void validate() const;
};

}  // namespace granmix::continuum
