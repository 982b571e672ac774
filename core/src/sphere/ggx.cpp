#include "ibl/ggx.h"

#include <algorithm>
#include <cmath>

#include "sphere/frame.h"

namespace ibl {

double ggx_alpha(double roughness) {
  const double r = std::clamp(roughness, 0.0, 1.0);
  return r * r;
}

double ggx_d(double alpha, double cos_h) {
  if (!(cos_h > 0.0)) return 0.0;
  const double a2 = alpha * alpha;
  // (alpha^2 - 1) cos^2 + 1 written as alpha^2 cos^2 + sin^2: no cancellation near the peak
  // of a narrow lobe, where cos^2 is within alpha^2 of 1.
  const double c2 = std::min(1.0, cos_h * cos_h);
  const double q = a2 * c2 + (1.0 - c2);
  return a2 / (kPi * q * q);
}

double ggx_lambda(double alpha, double cos_theta) {
  const double c = std::fabs(cos_theta);
  if (c >= 1.0) return 0.0;
  if (c <= 0.0) return 1e300;
  const double tan2 = (1.0 - c * c) / (c * c);
  const double x = alpha * alpha * tan2;
  // (sqrt(1 + x) - 1) / 2 = x / (2 (sqrt(1 + x) + 1)): no cancellation for small x.
  return x / (2.0 * (std::sqrt(1.0 + x) + 1.0));
}

double ggx_g1(double alpha, double cos_theta) { return 1.0 / (1.0 + ggx_lambda(alpha, cos_theta)); }

double ggx_g2(double alpha, double cos_i, double cos_o) {
  return 1.0 / (1.0 + ggx_lambda(alpha, cos_i) + ggx_lambda(alpha, cos_o));
}

double schlick_fresnel(double f0, double cos_vh) {
  const double m = 1.0 - std::clamp(cos_vh, 0.0, 1.0);
  const double m2 = m * m;
  return f0 + (1.0 - f0) * m2 * m2 * m;
}

double ggx_brdf_no_fresnel(double alpha, const Vec3& n, const Vec3& i, const Vec3& o) {
  const double ni = n.dot(i), no = n.dot(o);
  if (!(ni > 0.0) || !(no > 0.0)) return 0.0;
  const Vec3 sum = i + o;
  const double len = sum.length();
  if (!(len > 0.0)) return 0.0;
  const Vec3 h = sum / len;
  return ggx_d(alpha, n.dot(h)) * ggx_g2(alpha, ni, no) / (4.0 * ni * no);
}

Vec3 sample_ggx_reflection(double alpha, const Vec3& n, const Vec3& o, const Vec2& u) {
  // tan^2 theta_h = alpha^2 u2 / (1 - u2), the same as eq. 35's cos^2 but exact where
  // theta_h is a fraction of a degree (alpha ~ 1e-3).
  const double v = std::min(u.y, 1.0 - 1e-16);
  const double tan2 = alpha * alpha * v / (1.0 - v);
  const double cos_h = 1.0 / std::sqrt(1.0 + tan2);
  const double sin_h = std::sqrt(tan2) * cos_h;
  const double phi = kTwoPi * u.x;
  const Vec3 h = make_frame(n).to_world(Vec3(sin_h * std::cos(phi), sin_h * std::sin(phi), cos_h));
  return h * (2.0 * o.dot(h)) - o;
}

double pdf_ggx_reflection(double alpha, const Vec3& n, const Vec3& o, const Vec3& l) {
  const Vec3 sum = o + l;
  const double len = sum.length();
  if (!(len > 0.0)) return 0.0;
  // The sampled normal is in n's hemisphere, but o.h may be negative there (grazing o, wide
  // lobes), and then o + l points along -h: take the half vector on n's side.
  Vec3 h = sum / len;
  if (n.dot(h) < 0.0) h = -h;
  const double oh = std::fabs(o.dot(h));
  if (!(oh > 0.0)) return 0.0;
  return ggx_d(alpha, n.dot(h)) * n.dot(h) / (4.0 * oh);
}

}  // namespace ibl
