#pragma once
// The periodic shear cell with Lees–Edwards boundaries in y (DESIGN.md §1). This is the only place
// that knows about the boundary: minimum images, wrapping, the image offset and the velocity jump.
//
// Convention: the periodic image of the cell lying one height L_y above is displaced by +Δx in x and
// moves with +γ̇ L_y in x. Δx(t) = ∫ γ̇ L_y dt, kept in [0, L_x). Lengths in d, times in t_i.
#include <cassert>
#include <cmath>

namespace granmix::dem {

struct LeesEdwardsBox {
  double length_x = 0.0;      // L_x [d]
  double length_y = 0.0;      // L_y [d], changed by the barostat
  double shear_rate = 0.0;    // γ̇ [1/t_i]
  double shear_offset = 0.0;  // Δx of the upper image, in [0, L_x) [d]

  // Relative separation r_j − r_i reduced to the nearest image, plus which image in y was used
  // (image_y = n means r_j was replaced by its image n heights below, with x shifted by −nΔx and
  // v_x by −nγ̇L_y).
  struct Separation {
    double dx;
    double dy;
    double image_y;
  };

  Separation min_image(double dx, double dy) const { return with_inverses().min_image(dx, dy); }

  // The box with its inverse lengths precomputed, for hot loops (a multiply instead of a divide).
  struct WithInverses {
    double length_x, length_y, shear_offset, inverse_length_x, inverse_length_y;
    Separation min_image(double dx, double dy) const {
      const double image_y = std::nearbyint(dy * inverse_length_y);
      dy -= image_y * length_y;
      dx -= image_y * shear_offset;
      dx -= std::nearbyint(dx * inverse_length_x) * length_x;
      return {dx, dy, image_y};
    }
  };
  WithInverses with_inverses() const {
    return {length_x, length_y, shear_offset, 1.0 / length_x, 1.0 / length_y};
  }

  // The x-velocity difference across one image height: v_x(image above) − v_x = γ̇ L_y [d/t_i].
  double velocity_jump() const { return shear_rate * length_y; }

  // Mean streaming velocity at height y (zero at mid-height, so total momentum stays zero).
  double streaming_velocity(double y) const { return shear_rate * (y - 0.5 * length_y); }

  // Bring a grain back into [0, L_x) × [0, L_y); a grain leaving through the top re-enters at the
  // bottom with x shifted by −Δx and v_x by −γ̇L_y (and the reverse through the bottom). Written with
  // selects instead of branches, and on values rather than references, so the integrator's grain
  // loops vectorise.
  struct WrappedGrain {
    double x, y, vx;
  };
  WrappedGrain wrapped(double x, double y, double vx) const {
    // A grain moves far less than L_y per step: it crossed at most one image, up (+1) or down (−1).
    const double crossed = (y >= length_y ? 1.0 : 0.0) - (y < 0.0 ? 1.0 : 0.0);
    y -= crossed * length_y;
    x -= crossed * shear_offset;
    vx -= crossed * velocity_jump();
    // The shift Δx ∈ [0, L_x) can carry x by up to one period. floor() can round x/L_x to exactly 1 for
    // x just below L_x (leaving x just below 0), and x + L_x can round to L_x for x just below 0: the two
    // selects bring both back into [0, L_x).
    x -= std::floor(x / length_x) * length_x;
    x = x < 0.0 ? x + length_x : x;
    x = x >= length_x ? x - length_x : x;
    return {x, y, vx};
  }
  void wrap(double& x, double& y, double& vx) const {
    const auto w = wrapped(x, y, vx);
    x = w.x;
    y = w.y;
    vx = w.vx;
    assert(y >= 0.0 && y < length_y);
  }

  // Advance the image offset over a time step at the current height.
  void advance_offset(double dt) {
    shear_offset += velocity_jump() * dt;
    shear_offset -= std::floor(shear_offset / length_x) * length_x;
    if (shear_offset >= length_x) shear_offset -= length_x;
  }

  double area() const { return length_x * length_y; }
};

}  // namespace granmix::dem
