#include "ibl/convention.h"

#include <algorithm>
#include <cmath>

#include "ibl/error.h"

namespace ibl {

const char* convention_name(Convention c) {
  switch (c) {
    case Convention::kBlender: return "blender";
    case Convention::kPovRay: return "povray";
    case Convention::kGlsl: return "glsl";
  }
  return "unknown";
}

Convention parse_convention(const std::string& name) {
  if (name == "blender") return Convention::kBlender;
  if (name == "povray" || name == "pov") return Convention::kPovRay;
  if (name == "glsl") return Convention::kGlsl;
  throw Error(ErrorCode::kInvalidArgument,
              "unknown convention '" + name + "' (expected blender, povray or glsl)");
}

namespace {

// Wraps into [0, 1). std::floor keeps it exact for values already in range.
double wrap01(double s) {
  s -= std::floor(s);
  return s >= 1.0 ? 0.0 : s;
}

}  // namespace

Vec2 direction_to_image(Convention c, const Vec3& dir) {
  // Row from the top: the polar angle from +Z over pi. atan2 of the horizontal length needs
  // no normalisation and keeps precision near the poles, where acos(z) is ill-conditioned.
  const double rho = std::hypot(dir.x, dir.y);
  const double theta = std::atan2(rho, dir.z);
  const double t = std::clamp(theta / kPi, 0.0, 1.0);
  const double phi = std::atan2(dir.y, dir.x);  // (-pi, pi], 0 at +X, pi/2 at +Y
  double s = 0;
  switch (c) {
    case Convention::kBlender:
      s = 0.5 - phi / kTwoPi;
      break;
    case Convention::kPovRay:
    case Convention::kGlsl:
      s = phi / kTwoPi;
      break;
  }
  return Vec2(wrap01(s), t);
}

Vec3 image_to_direction(Convention c, double s, double t) {
  double phi = 0;
  switch (c) {
    case Convention::kBlender:
      phi = (0.5 - s) * kTwoPi;
      break;
    case Convention::kPovRay:
    case Convention::kGlsl:
      phi = s * kTwoPi;
      break;
  }
  const double theta = std::clamp(t, 0.0, 1.0) * kPi;
  const double sin_theta = std::sin(theta);
  return Vec3(sin_theta * std::cos(phi), sin_theta * std::sin(phi), std::cos(theta));
}

Vec3 blender_to_povray(const Vec3& v) { return Vec3(v.x, v.z, v.y); }
Vec3 povray_to_blender(const Vec3& v) { return Vec3(v.x, v.z, v.y); }

}  // namespace ibl
