// GGX maps from the prefilter driver against exact references: the furnace (a constant map
// stays constant), a single bright texel (the map is the lobe itself), and a uniform upper
// hemisphere (a brute-force double integral of the kernel written out here), by every method.
#include <gtest/gtest.h>

#include <cmath>

#include "ibl/ggx.h"
#include "ibl/prefilter.h"
#include "prefilter/exact.h"

namespace ibl {
namespace {

// D(h) t / 4 normalised by the same rule (ggx.h's D; n.h = sqrt((1 + t) / 2)).
double ggx_unnormalised(double alpha, double t) {
  return t > 0.0 ? ggx_d(alpha, std::sqrt(0.5 * (1.0 + t))) * t / 4.0 : 0.0;
}

PrefilterSettings settings_for(Method m) {
  PrefilterSettings s;
  s.method = m;
  s.samples = 512;
  return s;
}

TEST(GgxPrefilter, FurnaceEveryMethod) {
  EnvMap m(64, 32);
  const Rgb c(0.5f, 1.0f, 2.0f);
  for (int y = 0; y < m.height(); ++y)
    for (int x = 0; x < m.width(); ++x) m.set(x, y, c);
  const std::vector<Lobe> lobes{Lobe::ggx(0.15), Lobe::ggx(0.4), Lobe::ggx(1.0)};
  for (Method method : {Method::kExact, Method::kPyramid, Method::kSh, Method::kSampled, Method::kAuto}) {
    const std::vector<PrefilteredMap> maps = prefilter(m, lobes, settings_for(method));
    for (const PrefilteredMap& pm : maps) {
      for (int y = 0; y < pm.map.height(); ++y)
        for (int x = 0; x < pm.map.width(); ++x)
          for (int k = 0; k < 3; ++k)
            ASSERT_NEAR(pm.map.at(x, y)[k], c[k], 2e-3 * c[k]) << method_name(method) << " " << pm.lobe.name();
    }
  }
}

TEST(GgxPrefilter, OneBrightTexelGivesTheLobe) {
  // A dark map with one texel of radiance L and solid angle omega at direction s: the exact
  // map at r is L omega k(r.s) / (sum of k omega over the texels), and with a sphere's worth of
  // texels the sum is 1 to the quadrature's rounding. Against ggx.h's D normalised here.
  const int w = 256, h = 128;
  EnvMap m(w, h);
  const int sx = 70, sy = 40;
  const float L = 1000.0f;
  m.set(sx, sy, Rgb(L, L, L));
  const Vec3 s = m.texel_direction(sx, sy);
  const double omega = m.texel_solid_angle(sy);
  for (double rough : {0.5, 0.8}) {
    const double alpha = rough * rough;
    double norm = 0;  // 2 pi int D t / 4 dt, midpoint in t
    for (int i = 0; i < 200000; ++i) norm += kTwoPi * ggx_unnormalised(alpha, (i + 0.5) / 200000) / 200000;
    const EnvMap out = convolve_exact(m, Lobe::ggx(rough), 64, 32);
    for (int y = 0; y < out.height(); y += 3) {
      for (int x = 0; x < out.width(); x += 5) {
        const double t = out.texel_direction(x, y).dot(s);
        const double expect = L * omega * ggx_unnormalised(alpha, t) / norm;
        ASSERT_NEAR(out.at(x, y)[1], expect, 3e-3 * L * omega * ggx_unnormalised(alpha, 1.0) / norm)
            << rough << " at " << x << "," << y;
      }
    }
  }
}

TEST(GgxPrefilter, UniformUpperHemisphere) {
  // L = 1 above the equator, 0 below. The map at r is the kernel's weight above the equator:
  // a double integral over the upper hemisphere written out here (midpoint in theta and phi).
  const int w = 512, h = 256;
  EnvMap m(w, h);
  for (int y = 0; y < h / 2; ++y)
    for (int x = 0; x < w; ++x) m.set(x, y, Rgb(1, 1, 1));
  for (double rough : {0.3, 0.6}) {
    const double alpha = rough * rough;
    double norm = 0;
    for (int i = 0; i < 200000; ++i) norm += kTwoPi * ggx_unnormalised(alpha, (i + 0.5) / 200000) / 200000;
    PrefilterSettings st;  // auto with its check
    const std::vector<PrefilteredMap> maps = prefilter(m, {Lobe::ggx(rough)}, st);
    const PrefilteredMap& pm = maps.front();
    EXPECT_TRUE(pm.report.tolerance_met) << pm.report.reason;
    for (double elevation : {80.0, 30.0, 5.0, -5.0, -40.0}) {
      const double e = elevation * kPi / 180.0;
      const Vec3 r(std::cos(e), 0.0, std::sin(e));
      const int nt = 1500, np = 3000;
      double above = 0;
      for (int i = 0; i < nt; ++i) {
        const double theta = 0.5 * kPi * (i + 0.5) / nt;
        for (int j = 0; j < np; ++j) {
          const double phi = kTwoPi * (j + 0.5) / np;
          const Vec3 l(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
          above += ggx_unnormalised(alpha, r.dot(l)) * std::sin(theta);
        }
      }
      above *= (0.5 * kPi / nt) * (kTwoPi / np) / norm;
      EXPECT_NEAR(pm.map.lookup(r)[1], above, 0.005) << rough << " at elevation " << elevation;
    }
  }
}

}  // namespace
}  // namespace ibl
