// Geometry of an equirectangular grid: texel directions and exact texel solid angles.
#pragma once

#include "ibl/convention.h"
#include "ibl/types.h"

namespace ibl {

// Solid angle of any texel in row y (from the top) of a W x H grid:
//   dphi * (cos theta_top - cos theta_bottom),  dphi = 2pi / W, theta = pi * row / H.
// All W * H texels sum to 4pi exactly (up to rounding). Texels are never weighted by 1.
double texel_solid_angle(int width, int height, int y);

// Direction through the centre of texel (x, y).
Vec3 texel_direction(Convention c, int width, int height, int x, int y);

struct TexelIndex {
  int x;
  int y;
};
// The texel a direction falls in (x wraps, y clamps to the grid).
TexelIndex direction_to_texel(Convention c, int width, int height, const Vec3& dir);

// Where EnvMap::lookup reads a direction: the blend (1 - b) A + b B of two rows, where a
// row is either its texels x0 and x1 = x0 + 1 (wrapped) blended by ax, or, when its `pole`
// flag is set, the row's mean, which is the value at the pole (between a pole and the
// centres of the row next to it). Shared with the error model, which must read a map as
// the lookup does.
struct LookupFootprint {
  int x0 = 0, x1 = 0;     // columns, already wrapped into [0, width)
  float ax = 0;           // weight of x1
  int row_a = 0, row_b = 0;
  bool pole_a = false, pole_b = false;
  float b = 0;            // weight of row B
};
LookupFootprint lookup_footprint(Convention c, int width, int height, const Vec3& dir);

}  // namespace ibl
