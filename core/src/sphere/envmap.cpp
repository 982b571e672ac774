#include "ibl/envmap.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "ibl/equirect.h"
#include "ibl/error.h"

namespace ibl {

EnvMap::EnvMap(int width, int height, Convention convention)
    : width_(width), height_(height), convention_(convention) {
  if (width <= 0 || height <= 0) {
    throw Error(ErrorCode::kBadSize, "environment map size must be positive, got " +
                                         std::to_string(width) + "x" + std::to_string(height));
  }
  pixels_.assign(3 * static_cast<std::size_t>(width) * height, 0.0f);
}

Vec3 EnvMap::texel_direction(int x, int y) const {
  return ibl::texel_direction(convention_, width_, height_, x, y);
}

double EnvMap::texel_solid_angle(int y) const {
  return ibl::texel_solid_angle(width_, height_, y);
}

Rgb EnvMap::lookup_nearest(const Vec3& dir) const {
  const TexelIndex t = direction_to_texel(convention_, width_, height_, dir);
  return at(t.x, t.y);
}

Rgb EnvMap::row_mean(int y) const {
  double acc[3] = {0, 0, 0};
  for (int x = 0; x < width_; ++x) {
    const Rgb c = at(x, y);
    for (int k = 0; k < 3; ++k) acc[k] += c[k];
  }
  const double inv = 1.0 / width_;
  return Rgb(static_cast<float>(acc[0] * inv), static_cast<float>(acc[1] * inv),
             static_cast<float>(acc[2] * inv));
}

Rgb EnvMap::lookup(const Vec3& dir) const {
  const LookupFootprint f = lookup_footprint(convention_, width_, height_, dir);
  auto row = [&](int y, bool pole) {
    return pole ? row_mean(y) : at(f.x0, y) * (1.0f - f.ax) + at(f.x1, y) * f.ax;
  };
  return row(f.row_a, f.pole_a) * (1.0f - f.b) + row(f.row_b, f.pole_b) * f.b;
}

}  // namespace ibl
