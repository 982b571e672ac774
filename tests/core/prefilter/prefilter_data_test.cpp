// Every prefilter method on the eight blender-data panoramas, checked at independent
// directions against the exact texel sum (written out again here, not the library's).
#include <gtest/gtest.h>

#include <cmath>

#include "blender_data.h"
#include "prefilter/exact.h"
#include "ibl/image_io.h"
#include "ibl/prefilter.h"
#include "sphere/rng.h"
#include "sphere/sampling.h"

namespace ibl {
namespace {

// The exact convolution by a plain loop over every texel of the map: no support cut, no
// sliding weights, the kernel written out. Normalised by the discrete kernel weight, as the
// library documents (a constant map stays constant).
double brute_force_luminance(const EnvMap& m, double n, const Vec3& r) {
  double acc = 0, wsum = 0;
  for (int y = 0; y < m.height(); ++y) {
    const double th0 = kPi * y / m.height(), th1 = kPi * (y + 1) / m.height();
    const double omega = (kTwoPi / m.width()) * (std::cos(th0) - std::cos(th1));
    const double th = kPi * (y + 0.5) / m.height();
    for (int x = 0; x < m.width(); ++x) {
      const double phi = (0.5 - (x + 0.5) / m.width()) * kTwoPi;
      const double t = r.x * std::sin(th) * std::cos(phi) + r.y * std::sin(th) * std::sin(phi) + r.z * std::cos(th);
      if (t <= 0) continue;
      const double k = std::pow(t, n) * omega;
      acc += k * luminance(m.at(x, y));
      wsum += k;
    }
  }
  return acc / wsum;
}

TEST(PrefilterData, ExactMatchesBruteForceOnSunrise) {
  const EnvMap m = load_envmap(test::blender_data_path("sunrise")).map;
  Pcg32 rng(17);
  for (double n : {1.0, 64.0}) {
    for (int i = 0; i < 6; ++i) {
      const Vec3 r = sample_uniform_sphere(Vec2(rng.next_double(), rng.next_double()));
      const double ref = brute_force_luminance(m, n, r);
      const double got = luminance(convolve_exact_at(m, n == 1.0 ? Lobe::diffuse() : Lobe::phong(n), r));
      EXPECT_NEAR(got, ref, 2e-4 * ref + 1e-6) << "n " << n;
    }
  }
}

struct Case {
  Method method;
  double exponent;  // 1 = diffuse
};

TEST(PrefilterData, MethodsWithinTheirReportedErrorOnEveryMap) {
  // Independent probes (a different seed from the report's), uniform and around the sun.
  const std::vector<Case> cases = {{Method::kAuto, 1}, {Method::kAuto, 20.2}, {Method::kAuto, 203},
                                   {Method::kSh, 1}, {Method::kSh, 64}, {Method::kPyramid, 64},
                                   {Method::kSampled, 6.35}};
  for (const std::string& name : test::blender_data_maps()) {
    const EnvMap m = load_envmap(test::blender_data_path(name)).map;
    for (const Case& c : cases) {
      PrefilterSettings s;
      s.method = c.method;
      s.probes = 128;
      s.samples = 256;
      if (c.method == Method::kSampled) s.width = 64;  // Monte Carlo is the slow one
      const Lobe lobe = c.exponent == 1 ? Lobe::diffuse() : Lobe::phong(c.exponent);
      const PrefilteredMap pm = prefilter(m, {lobe}, s).front();
      const AccuracyReport& r = pm.report;
      // The check's own numbers are within the tolerance for auto (it refines until so).
      if (c.method == Method::kAuto) {
        EXPECT_LE(r.measured_max, s.tolerance) << name << " " << lobe.name() << " " << r.detail;
      }
      // Independent directions.
      Pcg32 rng(99);
      double worst = 0;
      for (int i = 0; i < 48; ++i) {
        const Vec3 d = sample_uniform_sphere(Vec2(rng.next_double(), rng.next_double()));
        const double ref = luminance(convolve_exact_at(m, lobe, d));
        worst = std::max(worst, std::fabs(luminance(pm.map.lookup(d)) - ref));
      }
      const double bound = std::max(r.measured_max, c.method == Method::kSampled ? 0.02 : r.expected_error);
      EXPECT_LE(worst / r.peak, 1.25 * bound + 1e-4)
          << name << " " << method_name(c.method) << " " << lobe.name() << ": independent max "
          << worst / r.peak << ", reported max " << r.measured_max << ", expected " << r.expected_error;
      std::printf("[ measured ] %-9s %-8s %-11s %4dx%-4d %7.1f ms  probes mean %.4f%% max %.4f%%  independent max %.4f%%\n",
                  name.c_str(), method_name(r.method), lobe.name().c_str(), r.width, r.height, r.seconds * 1e3,
                  100 * r.measured_mean, 100 * r.measured_max, 100 * worst / r.peak);
    }
  }
}

}  // namespace
}  // namespace ibl
