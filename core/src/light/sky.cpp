#include "ibl/sky.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "ibl/equirect.h"
#include "ibl/error.h"

namespace ibl {

SkyParams default_sky_params() {
  SkyParams p;
  const double elevation = 35.0 * kPi / 180.0;
  const double azimuth = 60.0 * kPi / 180.0;
  p.sun_direction = Vec3(std::cos(elevation) * std::cos(azimuth),
                         std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
  p.sun_half_angle = 1.5 * kPi / 180.0;
  p.sun_irradiance = Rgb(12.0f, 10.5f, 8.5f);
  p.zenith = Rgb(0.35f, 0.55f, 1.0f);
  p.horizon = Rgb(0.9f, 0.95f, 1.0f);
  p.ground = Rgb(0.18f, 0.15f, 0.12f);
  return p;
}

Rgb sky_radiance(const SkyParams& p, const Vec3& dir) {
  const double z = std::clamp(dir.z / dir.length(), -1.0, 1.0);
  const Rgb sky = p.horizon + (p.zenith - p.horizon) * static_cast<float>(std::sqrt(std::max(0.0, z)));
  // Smoothstep over +-0.5 deg of elevation, so the horizon is not a hard texel edge.
  const double band = std::sin(0.5 * kPi / 180.0);
  const double x = std::clamp((z + band) / (2.0 * band), 0.0, 1.0);
  const float w = static_cast<float>(x * x * (3.0 - 2.0 * x));
  return p.ground * (1.0f - w) + sky * w;
}

EnvMap make_sky(int width, int height, const SkyParams& p) {
  if (width <= 0 || height <= 0 || std::int64_t{width} * height > std::int64_t{1} << 28) {
    throw Error(ErrorCode::kBadSize, "sky size must be positive and at most 2^28 texels, got " +
                                         std::to_string(width) + "x" + std::to_string(height));
  }
  if (!(p.sun_half_angle > 0.0) || p.sun_half_angle > kPi / 4 || p.sun_direction.length() == 0.0) {
    throw Error(ErrorCode::kInvalidArgument,
                "sun half-angle must be in (0, 45] degrees and the sun direction non-zero");
  }
  EnvMap map(width, height);
  const Vec3 sun = p.sun_direction.normalized();
  const double cos_alpha = std::cos(p.sun_half_angle);

  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) map.set(x, y, sky_radiance(p, map.texel_direction(x, y)));
  }

  // Coverage of each texel by the sun's disk, as a fraction of the texel's solid angle.
  // Only texels whose centre is within the disk plus a texel diagonal can be touched.
  const double diag = std::hypot(kPi / height, kTwoPi / width);
  const double cos_reach = std::cos(std::min(kPi, p.sun_half_angle + diag));
  constexpr int kSub = 16;
  struct Covered {
    int x, y;
    double weight;  // coverage x solid angle
  };
  std::vector<Covered> covered;
  double total = 0;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      if (map.texel_direction(x, y).dot(sun) < cos_reach) continue;
      double inside = 0, all = 0;
      for (int j = 0; j < kSub; ++j) {
        const double t = (y + (j + 0.5) / kSub) / height;
        const double sin_theta = std::sin(kPi * t);  // solid angle density in (s, t)
        for (int i = 0; i < kSub; ++i) {
          const double s = (x + (i + 0.5) / kSub) / width;
          all += sin_theta;
          if (image_to_direction(map.convention(), s, t).dot(sun) >= cos_alpha) inside += sin_theta;
        }
      }
      if (inside > 0) {
        const double w = inside / all * map.texel_solid_angle(y);
        covered.push_back({x, y, w});
        total += w;
      }
    }
  }
  if (covered.empty()) {
    // A sun smaller than the sub-sample spacing: all of it goes into its own texel.
    const TexelIndex t = direction_to_texel(map.convention(), width, height, sun);
    covered.push_back({t.x, t.y, map.texel_solid_angle(t.y)});
    total = covered.back().weight;
  }
  // L_texel * solid_angle summed over texels = E_sun exactly.
  for (const Covered& c : covered) {
    const float radiance_scale = static_cast<float>(c.weight / total / map.texel_solid_angle(c.y));
    map.set(c.x, c.y, map.at(c.x, c.y) + p.sun_irradiance * radiance_scale);
  }
  return map;
}

}  // namespace ibl
