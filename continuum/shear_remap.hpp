#pragma once
// Conservative, bounded remap of one periodic row of cells by a shift along x, for the Lees–Edwards
// ghost rows: the image of the cell above is the cell shifted by Δx(t) = γ̇ L_y t, so a ghost row holds
// the averages of the source row over the shifted cells [x_i − Δx − dx/2, x_i − Δx + dx/2].
//
// The source row is reconstructed piecewise linearly with the chosen limiter and integrated exactly
// over each shifted cell. The shifted cells tile the row, so the row sum is preserved to round-off
// (conservation of the flux across the sheared boundary); with a TVD limiter every remapped value lies
// within the range of the two source cells it overlaps and their neighbours (bounded); an integer shift
// is a pure permutation (exact); for smooth rows with van Leer or MC slopes the remap error is O(dx³),
// so the boundary flux stays second order.
#include <span>

#include "continuum/transport_problem.hpp"

namespace granmix::continuum {

// Shifted cell i covers the part of source cell k−1 = i−m−1 of length f (its right end) and the part of
// source cell k = i−m of length 1−f (its left end), where shift/dx = m + f, 0 ≤ f < 1.
struct RemapStencil {
  int whole_cells = 0;     // m (reduced to [0, nx))
  double fraction = 0.0;   // f in [0, 1)
};
RemapStencil remap_stencil(double shift, double cell_width, int cells);

// target[i] = mean of the reconstruction of `source` over [x_i − shift − dx/2, x_i − shift + dx/2].
// `shift` in length units, any sign; source and target must not alias and must have the same size.
void remap_row(std::span<const double> source, double shift, double cell_width, Reconstruction scheme,
               std::span<double> target);

}  // namespace granmix::continuum
