#include "sphere/cap_moment.h"

#include <algorithm>
#include <cmath>

namespace ibl {

Vec3 cap_moment(const Vec3& axis, double half_angle) {
  const double s = std::sin(half_angle);
  return axis * (kPi * s * s);
}

Vec3 lens_moment(const Vec3& axis_a, double a, const Vec3& axis_b, double b) {
  const double g_cos = std::clamp(axis_a.dot(axis_b), -1.0, 1.0);
  const double g = std::acos(g_cos);
  if (!(a > 0.0) || !(b > 0.0) || g >= a + b) return Vec3(0, 0, 0);
  if (g + a <= b) return cap_moment(axis_a, a);  // A inside B
  if (g + b <= a) return cap_moment(axis_b, b);  // B inside A
  const double sin_g = std::sin(g);               // > 0 here: the axes are apart
  const Vec3 e_a = (axis_b - axis_a * g_cos) * (1.0 / sin_g);
  const Vec3 e_b = (axis_a - axis_b * g_cos) * (1.0 / sin_g);
  const double ca = std::cos(a), sa = std::sin(a), cb = std::cos(b), sb = std::sin(b);
  const double phi0 = std::acos(std::clamp((cb - ca * g_cos) / (sa * sin_g), -1.0, 1.0));
  const double psi0 = std::acos(std::clamp((ca - cb * g_cos) / (sb * sin_g), -1.0, 1.0));
  return axis_a * (sa * sa * phi0) - e_a * (ca * sa * std::sin(phi0)) + axis_b * (sb * sb * psi0) -
         e_b * (cb * sb * std::sin(psi0));
}

}  // namespace ibl
