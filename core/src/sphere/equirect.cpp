#include "ibl/equirect.h"

#include <algorithm>
#include <cmath>

namespace ibl {

double texel_solid_angle(int width, int height, int y) {
  const double theta_top = kPi * y / height;
  const double theta_bottom = kPi * (y + 1) / height;
  // cos a - cos b = 2 sin((a+b)/2) sin((b-a)/2): no cancellation near the poles.
  const double dcos = 2.0 * std::sin(0.5 * (theta_top + theta_bottom)) *
                      std::sin(0.5 * (theta_bottom - theta_top));
  return (kTwoPi / width) * dcos;
}

Vec3 texel_direction(Convention c, int width, int height, int x, int y) {
  return image_to_direction(c, (x + 0.5) / width, (y + 0.5) / height);
}

TexelIndex direction_to_texel(Convention c, int width, int height, const Vec3& dir) {
  const Vec2 st = direction_to_image(c, dir);
  int x = static_cast<int>(st.x * width);
  int y = static_cast<int>(st.y * height);
  x = std::clamp(x, 0, width - 1);
  y = std::clamp(y, 0, height - 1);
  return {x, y};
}

LookupFootprint lookup_footprint(Convention c, int width, int height, const Vec3& dir) {
  const Vec2 st = direction_to_image(c, dir);
  // Continuous texel coordinates with texel centres at integers.
  const double fx = st.x * width - 0.5;
  const double fy = st.y * height - 0.5;
  const double x0f = std::floor(fx);
  const double y0f = std::floor(fy);
  LookupFootprint f;
  f.ax = static_cast<float>(fx - x0f);
  const float ay = static_cast<float>(fy - y0f);
  int x0 = static_cast<int>(x0f) % width;
  if (x0 < 0) x0 += width;
  f.x0 = x0;
  f.x1 = x0 + 1 == width ? 0 : x0 + 1;
  const int y0 = static_cast<int>(y0f);
  // Between the pole and the centres of the first (or last) row, blend toward the row's
  // mean, which is the value at the pole itself: one value at the pole whatever the
  // meridian, so the lookup is continuous over the whole sphere, for any width. The pole
  // sits half a texel beyond those centres (fy = -0.5 and fy = H - 0.5).
  if (y0 < 0) {
    f.row_a = f.row_b = 0;
    f.pole_a = true;
    f.b = std::clamp(2.0f * ay - 1.0f, 0.0f, 1.0f);
  } else if (y0 >= height - 1) {
    f.row_a = f.row_b = height - 1;
    f.pole_b = true;
    f.b = std::clamp(2.0f * ay, 0.0f, 1.0f);
  } else {
    f.row_a = y0;
    f.row_b = y0 + 1;
    f.b = ay;
  }
  return f;
}

}  // namespace ibl
