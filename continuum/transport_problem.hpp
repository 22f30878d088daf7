#pragma once
// The continuum problem of DESIGN.md §3 for the red (tagged) fraction c(x, y, t) of the grains, in a
// steady flow of packing fraction φ(y) and velocity u = (u_x(y), 0):
//   ∂(φc)/∂t + ∇·(φ c u) = ∇·(φ D ∇c)
// (docs/verification-continuum.md derives it: φc is the tagged grains' area density, and their flux
// relative to the mean flow is −φD∇c). With φ and u independent of x and t this is
//   ∂c/∂t = −u_x ∂c/∂x + (1/φ) ∂/∂y(φ D_yy ∂c/∂y) + D_xx ∂²c/∂x²,
// which for uniform φ (the default) is ∂c/∂t + u·∇c = ∇·(D∇c). Default u_x = γ̇(y − L_y/2). The domain
// is the rectangle [0, L_x) × [0, L_y); the grid is cell-centred with nx × ny cells (nx = 1 is the
// x-averaged 1D problem in y). Lengths in d, times in t_i, D in d²/t_i.
#include <functional>
#include <string>
#include <vector>

#include "common/enum_names.hpp"

namespace granmix::continuum {

// Cell-centred structured grid. Cell (i, j) spans [i dx, (i+1) dx) × [j dy, (j+1) dy); fields are stored
// row-major, index j * nx + i (rows of constant y are contiguous, which is what the y-decomposition
// over MPI ranks splits).
struct CellGrid {
  int nx = 1;           // cells along x (1: the 1D problem in y)
  int ny = 64;          // cells along y
  double width = 1.0;   // L_x [d]
  double height = 1.0;  // L_y [d]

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
inline constexpr common::EnumName<Reconstruction> reconstruction_names[] = {
    {Reconstruction::upwind, "upwind"},
    {Reconstruction::minmod, "minmod"},
    {Reconstruction::van_leer, "vanleer"},
    {Reconstruction::monotonized_central, "mc"}};
Reconstruction parse_reconstruction(const std::string& name);
std::string to_string(Reconstruction scheme);

// Boundaries in y (x is always periodic).
//  lees_edwards: periodic with the image above shifted by Δx(t) = γ̇ L_y t (mod L_x), the sheared
//                cell of the paper; with γ̇ = 0 it is plain periodic.
//  walls:        no-flux walls at y = 0 and y = L_y.
enum class YBoundary { lees_edwards, walls };
inline constexpr common::EnumName<YBoundary> y_boundary_names[] = {{YBoundary::lees_edwards, "lees-edwards"},
                                                                   {YBoundary::walls, "walls"}};
YBoundary parse_y_boundary(const std::string& name);
std::string to_string(YBoundary boundary);

// A source term s(x, y, t) [1/t_i] added to the right-hand side dc/dt as it is (a source S of the
// conservative equation enters as s = S/φ); used by manufactured solutions.
using SourceTerm = std::function<double(double x, double y, double t)>;

struct TransportProblem {
  CellGrid grid;
  // γ̇ [1/t_i]: the mean shear rate. It sets the Lees–Edwards image offset γ̇ L_y t and, when
  // velocity_x is empty, the velocity u_x = γ̇ (y − L_y/2).
  double shear_rate = 0.0;
  // Diffusivities per row of cells (a profile in y) [d²/t_i]: D_yy drives the y-flux, D_xx the x-flux.
  // Face values of the y-flux coefficient φ D_yy are harmonic means of the two adjacent cells.
  std::vector<double> diffusivity_yy;
  std::vector<double> diffusivity_xx;
  // Packing fraction φ per row of cells, each in (0, 1]; empty: uniform φ = 1 (the equation for c
  // then is exactly the uniform-density one, arithmetic included).
  std::vector<double> packing_fraction;
  // Velocity u_x per row of cells [d/t_i]; empty: u_x = γ̇ (y_j − L_y/2). With Lees–Edwards boundaries
  // a given profile must be consistent with the image offset γ̇ L_y t: u_x(y + L_y) = u_x(y) + γ̇ L_y,
  // i.e. u_x(y) − γ̇ y is periodic (its mean slope across the cell is γ̇). This is not checked (only
  // cell-centre values are given); an inconsistent profile shears the images at the wrong rate.
  std::vector<double> velocity_x;
  YBoundary y_boundary = YBoundary::lees_edwards;
  Reconstruction reconstruction = Reconstruction::monotonized_central;
  SourceTerm source;  // empty: no source

  // Uniform isotropic D on the given grid.
  static TransportProblem uniform(const CellGrid& grid, double shear_rate, double diffusivity);
  // Lees–Edwards image offset Δx(t) = γ̇ L_y t reduced to [0, L_x) [d].
  double lees_edwards_offset(double time) const;
  // φ of row j (1 when packing_fraction is empty).
  double packing(int row) const { return packing_fraction.empty() ? 1.0 : packing_fraction[row]; }
  // u_x of row j [d/t_i]: velocity_x[j], or γ̇ (y_j − L_y/2) when it is empty.
  double velocity(int row) const;
  // Throws std::invalid_argument naming the key, its value and the valid range.
  void validate() const;
};

}  // namespace granmix::continuum
