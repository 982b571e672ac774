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

}  // namespace ibl
