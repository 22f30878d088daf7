#pragma once
// Random initial packing: diameters uniform on [d_min, d_max], placed without overlap by random
// sequential addition in an L_x × L_y0 cell at a loose packing fraction; the barostat then compresses
// it. Grains are numbered in row-major cell order so neighbours sit close in memory.
#include <cstdint>

#include "dem/box.hpp"
#include "dem/parameters.hpp"
#include "dem/particles.hpp"

namespace granmix::dem {

struct Packing {
  Particles particles;
  LeesEdwardsBox box;
};

// Throws std::runtime_error if the placement cannot reach the requested packing fraction.
Packing random_loose_packing(const ShearCellParameters& params);

}  // namespace granmix::dem
