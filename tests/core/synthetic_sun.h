// Synthetic suns for the accuracy tests and the audit (bench/accuracy_audit.cpp): made in
// memory at any size, never stored. A 0.5-degree (diameter) sun about 20,000 times as bright
// as the sky, at a given elevation, on make_sky's gradient sky (sky.h).
#pragma once

#include <cmath>
#include <cstdlib>
#include <string>

#include "ibl/envmap.h"
#include "ibl/error.h"
#include "ibl/sky.h"
#include "ibl/types.h"

namespace ibl {

// azimuth_deg < -360: put the sun on the seam (between the last and the first column).
inline EnvMap synthetic_sun(int width, double elevation_deg, double azimuth_deg = 60.0) {
  SkyParams p = default_sky_params();
  const double half = 0.25 * kPi / 180.0;
  // Sky luminance ~0.6 (zenith 0.5, horizon 0.94): a disk of radiance ~12,000 carries
  // E = L pi sin^2(half) ~ 0.72.
  p.sun_half_angle = half;
  p.sun_irradiance = Rgb(0.80f, 0.72f, 0.62f);
  const EnvMap probe(width, width / 2);
  double azimuth = azimuth_deg * kPi / 180.0;
  if (azimuth_deg < -360.0) {
    const Vec3 first = probe.texel_direction(0, width / 4);
    azimuth = std::atan2(first.y, first.x) + 0.5 * kTwoPi / width;
  }
  const double e = elevation_deg * kPi / 180.0;
  p.sun_direction = Vec3(std::cos(e) * std::cos(azimuth), std::cos(e) * std::sin(azimuth), std::sin(e));
  return make_sky(width, width / 2, p);
}

// "synthetic:W:ELEV[:AZIM]" (AZIM "seam" for the seam) -> synthetic_sun.
inline EnvMap synthetic_sun_map(const std::string& spec) {
  const std::string body = spec.substr(spec.find(':') + 1);
  const std::size_t a = body.find(':');
  if (a == std::string::npos) throw Error(ErrorCode::kInvalidArgument, "synthetic:W:ELEV[:AZIM]");
  const int w = std::atoi(body.substr(0, a).c_str());
  const std::string rest = body.substr(a + 1);
  const std::size_t b = rest.find(':');
  const double elev = std::atof(rest.substr(0, b).c_str());
  double azim = 60.0;
  if (b != std::string::npos) azim = rest.substr(b + 1) == "seam" ? -1000.0 : std::atof(rest.substr(b + 1).c_str());
  return synthetic_sun(w, elev, azim);
}

}  // namespace ibl
