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

double cap_solid_angle(double half_angle) {
  const double s = std::sin(0.5 * half_angle);
  return 4.0 * kPi * s * s;
}

double lens_solid_angle(const Vec3& axis_a, double a, const Vec3& axis_b, double b) {
  const double g_cos = std::clamp(axis_a.dot(axis_b), -1.0, 1.0);
  // The angle between the axes from the chord: acos loses half the digits near 1, and the
  // caps here (a texel, a pixel's footprint) can be a fraction of a degree.
  const double g = 2.0 * std::asin(std::min(1.0, 0.5 * (axis_a - axis_b).length()));
  if (!(a > 0.0) || !(b > 0.0) || g >= a + b) return 0.0;
  if (g + a <= b) return cap_solid_angle(a);  // A inside B
  if (g + b <= a) return cap_solid_angle(b);  // B inside A
  const double sin_g = std::sin(g);
  const double ca = std::cos(a), sa = std::sin(a), cb = std::cos(b), sb = std::sin(b);
  const double phi0 = std::acos(std::clamp((cb - ca * g_cos) / (sa * sin_g), -1.0, 1.0));
  const double psi0 = std::acos(std::clamp((ca - cb * g_cos) / (sb * sin_g), -1.0, 1.0));
  // 2 (pi - gamma) - 2 phi0 cos a - 2 psi0 cos b = 2 phi0 (1 - cos a) + 2 psi0 (1 - cos b) - 2 E,
  // E = phi0 + psi0 + gamma - pi the spherical excess of the triangle (c_a, c_b, corner) of
  // sides a, b, g: the first form cancels to the lens's size (1e-7 sr for a texel and a
  // pixel: half the digits lost), this one does not, with E by L'Huilier's theorem,
  // tan(E / 4) = sqrt(tan(s/2) tan((s-a)/2) tan((s-b)/2) tan((s-g)/2)), s = (a + b + g) / 2.
  const double s = 0.5 * (a + b + g);
  const double t = std::tan(0.5 * s) * std::tan(0.5 * (s - a)) * std::tan(0.5 * (s - b)) * std::tan(0.5 * (s - g));
  const double excess = 4.0 * std::atan(std::sqrt(std::max(0.0, t)));
  const double ha = std::sin(0.5 * a), hb = std::sin(0.5 * b);
  const double area = 4.0 * phi0 * ha * ha + 4.0 * psi0 * hb * hb - 2.0 * excess;
  return std::clamp(area, 0.0, std::min(cap_solid_angle(a), cap_solid_angle(b)));
}

}  // namespace ibl
