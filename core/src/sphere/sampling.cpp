#include "sphere/sampling.h"

#include <algorithm>
#include <cmath>

#include "sphere/frame.h"

namespace ibl {

namespace {

// Direction at polar angle (cos, sin) and azimuth 2pi u around `axis`.
Vec3 around(const Vec3& axis, double cos_theta, double sin_theta, double u) {
  const double phi = kTwoPi * u;
  return make_frame(axis).to_world(
      Vec3(sin_theta * std::cos(phi), sin_theta * std::sin(phi), cos_theta));
}

}  // namespace

Vec3 sample_uniform_sphere(const Vec2& u) {
  const double z = 1.0 - 2.0 * u.x;
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  const double phi = kTwoPi * u.y;
  return Vec3(r * std::cos(phi), r * std::sin(phi), z);
}

Vec3 sample_uniform_cone(const Vec3& axis, double one_minus_cos_max, const Vec2& u) {
  // 1 - cos theta = u2 * extent; sin^2 = (1 - cos)(1 + cos) keeps precision for tiny cones.
  const double one_minus_cos = u.y * one_minus_cos_max;
  const double cos_theta = 1.0 - one_minus_cos;
  const double sin_theta = std::sqrt(std::max(0.0, one_minus_cos * (2.0 - one_minus_cos)));
  return around(axis, cos_theta, sin_theta, u.x);
}

double pdf_uniform_cone(double one_minus_cos_max) {
  return 1.0 / (kTwoPi * one_minus_cos_max);
}

Vec3 sample_cosine_hemisphere(const Vec3& n, const Vec2& u) {
  const double cos_theta = std::sqrt(std::max(0.0, 1.0 - u.y));
  const double sin_theta = std::sqrt(u.y);
  return around(n, cos_theta, sin_theta, u.x);
}

double pdf_cosine_hemisphere(double cos_theta) {
  return cos_theta > 0.0 ? cos_theta / kPi : 0.0;
}

Vec3 sample_phong_lobe(const Vec3& axis, double exponent, const Vec2& u) {
  // cos theta = u2^(1/(n+1)); 1 - cos via expm1 so exponents up to 1e6 and more keep their
  // precision (cos theta is then within 1e-6 of 1).
  const double one_minus_cos =
      u.y > 0.0 ? -std::expm1(std::log(u.y) / (exponent + 1.0)) : 1.0;
  const double cos_theta = 1.0 - one_minus_cos;
  const double sin_theta = std::sqrt(std::max(0.0, one_minus_cos * (2.0 - one_minus_cos)));
  return around(axis, cos_theta, sin_theta, u.x);
}

double pdf_phong_lobe(double cos_theta, double exponent) {
  if (cos_theta <= 0.0) return exponent == 0.0 && cos_theta == 0.0 ? 1.0 / kTwoPi : 0.0;
  return (exponent + 1.0) / kTwoPi * std::pow(cos_theta, exponent);
}

}  // namespace ibl
