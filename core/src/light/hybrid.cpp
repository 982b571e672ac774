#include "light/hybrid.h"

#include <algorithm>
#include <cmath>

#include "ibl/error.h"

namespace ibl {

double cap_cosine_integral(double cos_beta, double half_angle) {
  if (!(half_angle >= 0.0 && half_angle < kPi / 2)) {
    throw Error(ErrorCode::kInvalidArgument, "cap_cosine_integral: half-angle must be in [0, pi/2)");
  }
  if (half_angle == 0.0) return 0.0;
  const double sa = std::sin(half_angle), ca = std::cos(half_angle);
  const double cb = std::clamp(cos_beta, -1.0, 1.0);
  // beta <= pi/2 - alpha  <=>  cos(beta) >= sin(alpha): the whole cap is above the horizon,
  // and the integral of the cosine over it is the cap's projected area pi sin^2(alpha)
  // times cos(beta) (the cap's first moment is pi sin^2(alpha) along its axis).
  if (cb >= sa) return kPi * sa * sa * cb;
  if (cb <= -sa) return 0.0;
  // Straddling the horizon: |cos(beta)| < sin(alpha) < 1, so sin(beta) > 0 and
  // |y| = cot(alpha) |cot(beta)| < 1.
  const double sb = std::sqrt(std::max(0.0, 1.0 - cb * cb));
  const double x = ca / sa;
  const double y = std::clamp(-x * cb / sb, -1.0, 1.0);
  const double q = std::sqrt(std::max(0.0, 1.0 - y * y));
  const double value = sa * sa * (cb * std::acos(y) - x * sb * q) + std::atan2(sb * q, x);
  return std::max(0.0, value);
}

Rgb disk_irradiance(const DiskLight& light, const Vec3& normal) {
  const double len_d = light.direction.length(), len_n = normal.length();
  if (!(len_d > 0.0) || !(len_n > 0.0)) {
    throw Error(ErrorCode::kInvalidArgument, "disk_irradiance: zero direction or normal");
  }
  const double cos_beta = light.direction.dot(normal) / (len_d * len_n);
  double factor;  // E(n) / E_sun
  if (light.half_angle < 1e-7) {
    // The point-light limit of L * cap_cosine_integral with L = E / (2 pi extent):
    // pi sin^2(a) / (2 pi (1 - cos a)) = (1 + cos a) / 2 -> 1.
    factor = std::max(0.0, cos_beta);
  } else {
    factor = cap_cosine_integral(cos_beta, light.half_angle) /
             (kTwoPi * extent_of_half_angle(light.half_angle));
  }
  return light.irradiance * static_cast<float>(factor);
}

Rgb HybridIrradiance::at(const Vec3& normal) const {
  Rgb e = residual_diffuse.lookup(normal);
  if (has_sun) e += disk_irradiance(sun, normal) * static_cast<float>(1.0 / kPi);
  return e;
}

EnvMap HybridIrradiance::render(int width, int height) const {
  EnvMap out(width, height, residual_diffuse.convention());
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) out.set(x, y, at(out.texel_direction(x, y)));
  }
  return out;
}

HybridIrradiance make_hybrid_irradiance(const SunAnalysis& analysis, const HybridSettings& settings,
                                        const ProgressFn& progress) {
  if (analysis.residual.empty()) {
    throw Error(ErrorCode::kInvalidArgument, "hybrid irradiance: the analysis has no residual map");
  }
  if (analysis.has_sun && !(analysis.sun.half_angle >= 0.0 && analysis.sun.half_angle < kPi / 2)) {
    throw Error(ErrorCode::kInvalidArgument, "hybrid irradiance: the sun's half-angle must be in [0, pi/2)");
  }
  std::vector<PrefilteredMap> maps =
      prefilter(analysis.residual, {Lobe::diffuse()}, settings.prefilter, progress);
  HybridIrradiance out;
  out.has_sun = analysis.has_sun;
  if (out.has_sun) out.sun = analysis.sun;
  out.residual_diffuse = std::move(maps.front().map);
  out.report = maps.front().report;
  return out;
}

}  // namespace ibl
