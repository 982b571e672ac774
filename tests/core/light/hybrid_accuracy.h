// How close a hybrid irradiance (sun disk + SH of the residual) comes to the exact texel sum
// of the original map: shared by the hybrid unit tests and the blender-data tests.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "ibl/sun.h"
#include "light/hybrid.h"
#include "prefilter/exact.h"
#include "sphere/frame.h"
#include "sphere/rng.h"

namespace ibl::test {

struct Accuracy {
  double mean = 0, max = 0;  // |error| / peak, worst channel
  int probes = 0;
};

// Hybrid against the exact texel sum of the original map at `count` uniform directions,
// 60 directions across the sun's terminator and the sun's own direction. Errors per channel
// relative to that channel's largest reference value.
inline Accuracy measure(const EnvMap& map, const SunAnalysis& a, const HybridIrradiance& h, int count) {
  std::vector<Vec3> dirs;
  Pcg32 rng(2024);
  for (int i = 0; i < count; ++i) {
    const double z = 2.0 * rng.next_double() - 1.0, phi = kTwoPi * rng.next_double();
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    dirs.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
  }
  for (const BrightRegion& r : a.regions) dirs.push_back(r.light.direction);
  if (a.has_sun) {
    const Frame f = make_frame(a.sun.direction);
    for (int i = 0; i < 60; ++i) {
      const double beta = kPi / 2 + ((i % 10) - 4.5) * 0.4 * std::max(a.sun.half_angle, 0.5 * kPi / 180.0);
      const double psi = (i / 10) * kTwoPi / 6 + 0.3;
      dirs.push_back(f.to_world(Vec3(std::sin(beta) * std::cos(psi), std::sin(beta) * std::sin(psi), std::cos(beta))));
    }
  }
  std::vector<Rgb> ref, got;
  double peak[3] = {0, 0, 0};
  for (const Vec3& d : dirs) {
    ref.push_back(convolve_exact_at(map, Lobe::diffuse(), d));
    got.push_back(h.at(d));
    for (int k = 0; k < 3; ++k) peak[k] = std::max(peak[k], static_cast<double>(ref.back()[k]));
  }
  Accuracy acc;
  acc.probes = static_cast<int>(dirs.size());
  for (int k = 0; k < 3; ++k) {
    double sum = 0, worst = 0;
    for (std::size_t i = 0; i < dirs.size(); ++i) {
      const double e = std::abs(static_cast<double>(got[i][k]) - ref[i][k]) / peak[k];
      sum += e;
      worst = std::max(worst, e);
    }
    acc.mean = std::max(acc.mean, sum / static_cast<double>(dirs.size()));
    acc.max = std::max(acc.max, worst);
  }
  return acc;
}

}  // namespace ibl::test
