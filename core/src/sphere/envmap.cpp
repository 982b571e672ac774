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

Rgb EnvMap::pole_mean(int y) const {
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
  const Vec2 st = direction_to_image(convention_, dir);
  // Continuous texel coordinates with texel centres at integers.
  const double fx = st.x * width_ - 0.5;
  const double fy = st.y * height_ - 0.5;
  const double x0f = std::floor(fx);
  const double y0f = std::floor(fy);
  const float ax = static_cast<float>(fx - x0f);
  const float ay = static_cast<float>(fy - y0f);
  const int x0 = static_cast<int>(x0f);
  const int y0 = static_cast<int>(y0f);

  auto fetch_row = [this](int x, int y) {
    x %= width_;
    if (x < 0) x += width_;
    return at(x, y);
  };
  auto row_value = [&](int y) { return fetch_row(x0, y) * (1.0f - ax) + fetch_row(x0 + 1, y) * ax; };
  // Between the pole and the centres of the first (or last) row, blend toward the row's
  // mean, which is the value at the pole itself: one value at the pole whatever the
  // meridian, so the lookup is continuous over the whole sphere, for any width.
  // The pole sits half a texel beyond those centres (fy = -0.5 and fy = H - 0.5).
  if (y0 < 0) {
    const float b = std::clamp(2.0f * ay - 1.0f, 0.0f, 1.0f);
    return pole_mean(0) * (1.0f - b) + row_value(0) * b;
  }
  if (y0 >= height_ - 1) {
    const float b = std::clamp(2.0f * ay, 0.0f, 1.0f);
    return row_value(height_ - 1) * (1.0f - b) + pole_mean(height_ - 1) * b;
  }
  return row_value(y0) * (1.0f - ay) + row_value(y0 + 1) * ay;
}

}  // namespace ibl
