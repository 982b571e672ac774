// Small helpers that several core tests share: angles in degrees, directions by azimuth and
// elevation, per-channel solid-angle sums written out independently of the library's, the
// error code a call throws, and a fresh scratch folder under the build tree.
#pragma once

#include <array>
#include <cmath>
#include <filesystem>
#include <functional>
#include <string>

#include "ibl/error.h"

#include "ibl/envmap.h"
#include "ibl/equirect.h"
#include "ibl/types.h"

namespace ibl::test {

constexpr double kDeg = kPi / 180.0;

// World direction (Z up) at azimuth az (from +X toward +Y) and elevation el, in degrees.
inline Vec3 from_az_el(double az_deg, double el_deg) {
  const double az = az_deg * kDeg, el = el_deg * kDeg;
  return Vec3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
}

// Angle between two vectors in degrees, accurate for small angles.
inline double angle_deg(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).length(), a.dot(b)) / kDeg;
}

// Solid-angle sum of a map per channel, in double.
inline std::array<double, 3> power(const EnvMap& m) {
  std::array<double, 3> p{0, 0, 0};
  for (int y = 0; y < m.height(); ++y) {
    const double om = texel_solid_angle(m.width(), m.height(), y);
    for (int x = 0; x < m.width(); ++x) {
      for (int k = 0; k < 3; ++k) p[k] += m.at(x, y)[k] * om;
    }
  }
  return p;
}

// The code of the ibl::Error that f throws, kOk if it returns.
inline ErrorCode code_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.code();
  }
  return ErrorCode::kOk;
}

// IBL_TEST_OUTPUT_DIR/suite/name, emptied (tests write under the build folder only).
inline std::string fresh_dir(const std::string& suite, const std::string& name) {
  const std::filesystem::path p = std::filesystem::path(IBL_TEST_OUTPUT_DIR) / suite / name;
  std::filesystem::remove_all(p);
  return p.string();
}

}  // namespace ibl::test
