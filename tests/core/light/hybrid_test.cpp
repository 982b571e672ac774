#include "light/hybrid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "ibl/error.h"
#include "prefilter/exact.h"
#include "sphere/frame.h"
#include "sphere/rng.h"
#include "ibl/sky.h"
#include "light/hybrid_accuracy.h"
#include "test_helpers.h"

namespace ibl {
namespace {

using test::Accuracy;
using test::kDeg;
using test::measure;

// The cap integral by quadrature, independent of the closed form: in polar coordinates
// (t, psi) around the cap's centre, n . w = cos t cos b + sin t sin b cos psi = A + B cos psi,
// and the integral over psi of max(0, A + B cos psi) is 2 pi A (A >= B), 0 (A <= -B), else
// 2 (A psi0 + B sin psi0) with cos psi0 = -A / B. The outer integral over t in [0, alpha]
// (weight sin t) is smooth except where A = +-B, i.e. t = |pi/2 - b|: split there, and
// composite Simpson on each piece.
double cap_integral_quadrature(double beta, double alpha) {
  const auto inner = [&](double t) {
    const double a = std::cos(t) * std::cos(beta), b = std::sin(t) * std::sin(beta);
    double v;
    if (a >= b) {
      v = kTwoPi * a;
    } else if (a <= -b) {
      v = 0.0;
    } else {
      const double psi0 = std::acos(std::clamp(-a / b, -1.0, 1.0));
      v = 2.0 * (a * psi0 + b * std::sin(psi0));
    }
    return v * std::sin(t);
  };
  const auto simpson = [&](double lo, double hi) {
    const int n = 4000;
    const double h = (hi - lo) / n;
    double s = inner(lo) + inner(hi);
    for (int i = 1; i < n; ++i) s += (i % 2 ? 4.0 : 2.0) * inner(lo + i * h);
    return s * h / 3.0;
  };
  const double kink = std::abs(kPi / 2 - beta);
  if (kink > 0.0 && kink < alpha) return simpson(0.0, kink) + simpson(kink, alpha);
  return simpson(0.0, alpha);
}

TEST(Hybrid, CapIntegralClosedFormAgainstQuadrature) {
  for (double alpha_deg : {0.25, 1.0, 5.0, 15.0, 40.0, 80.0}) {
    const double alpha = alpha_deg * kDeg;
    const double scale = kPi * std::sin(alpha) * std::sin(alpha);  // the value at beta = 0
    for (int i = 0; i <= 180; ++i) {
      // Uniform in beta, plus a dense band across the horizon where the cap straddles it.
      for (double beta : {i * kPi / 180.0, kPi / 2 + (i - 90) / 90.0 * alpha}) {
        const double got = cap_cosine_integral(std::cos(beta), alpha);
        const double want = cap_integral_quadrature(beta, alpha);
        ASSERT_NEAR(got, want, 1e-9 * scale) << "alpha " << alpha_deg << " beta " << beta / kDeg;
      }
    }
  }
}

TEST(Hybrid, CapIntegralLimitsAndContinuity) {
  const double alpha = 3.0 * kDeg;
  const double sa = std::sin(alpha);
  // Fully above: pi sin^2(alpha) cos(beta); fully below: 0.
  EXPECT_NEAR(cap_cosine_integral(1.0, alpha), kPi * sa * sa, 1e-15);
  EXPECT_NEAR(cap_cosine_integral(std::cos(kPi / 3), alpha), kPi * sa * sa * 0.5, 1e-15);
  EXPECT_EQ(cap_cosine_integral(-0.5, alpha), 0.0);
  // Centred on the horizon: half the cap, alpha - sin(alpha) cos(alpha).
  EXPECT_NEAR(cap_cosine_integral(0.0, alpha), alpha - std::sin(alpha) * std::cos(alpha), 1e-15);
  // Continuous where the cap touches the horizon from either side: across 2e-9 rad the
  // value moves by its slope (at most pi sin^2(alpha)) times 2e-9, and no more.
  for (double edge : {kPi / 2 - alpha, kPi / 2 + alpha}) {
    const double lo = cap_cosine_integral(std::cos(edge - 1e-9), alpha);
    const double hi = cap_cosine_integral(std::cos(edge + 1e-9), alpha);
    EXPECT_NEAR(lo, hi, kPi * sa * sa * 2e-9 + 1e-15);
  }
  // Monotone in beta.
  double last = cap_cosine_integral(1.0, alpha);
  for (int i = 1; i <= 1000; ++i) {
    const double v = cap_cosine_integral(std::cos(i * kPi / 1000), alpha);
    EXPECT_LE(v, last + 1e-18);
    last = v;
  }
  EXPECT_EQ(cap_cosine_integral(0.3, 0.0), 0.0);
  EXPECT_THROW(cap_cosine_integral(0.3, kPi / 2), Error);
  EXPECT_THROW(cap_cosine_integral(0.3, -0.1), Error);
}

TEST(Hybrid, DiskIrradianceLimitsAndUnits) {
  DiskLight sun;
  sun.direction = Vec3(0, 0, 1);
  sun.irradiance = Rgb(2, 4, 8);
  sun.half_angle = 0;
  sun.extent = 0;
  // A point light: E max(0, n . d).
  const Rgb e = disk_irradiance(sun, Vec3(0, 0.6, 0.8));
  EXPECT_NEAR(e.x, 1.6, 1e-6);
  EXPECT_NEAR(e.z, 6.4, 1e-6);
  EXPECT_EQ(disk_irradiance(sun, Vec3(0, 0, -1)).y, 0.0f);
  // A disk facing the normal delivers E (1 + cos alpha) / 2: its first moment.
  sun.half_angle = 10 * kDeg;
  sun.extent = extent_of_half_angle(sun.half_angle);
  EXPECT_NEAR(disk_irradiance(sun, Vec3(0, 0, 3)).y, 4.0 * (1.0 + std::cos(sun.half_angle)) / 2.0, 1e-5);
  // Half a disk above the horizon still lights a little; a normal facing away sees nothing.
  EXPECT_GT(disk_irradiance(sun, Vec3(1, 0, 0)).x, 0.0f);
  EXPECT_EQ(disk_irradiance(sun, Vec3(0, 0, -1)).x, 0.0f);
  EXPECT_THROW(disk_irradiance(sun, Vec3(0, 0, 0)), Error);
}

// A uniform disk on a black sky: the exact texel sum of the diffuse lobe against the closed
// form, over normals all around the sun, the terminator included.
TEST(Hybrid, DiskIrradianceAgainstTheTexelSum) {
  for (double alpha_deg : {1.0, 8.0}) {
    SkyParams p;
    p.sun_direction = Vec3(0.3, -0.5, 0.6).normalized();
    p.sun_half_angle = alpha_deg * kDeg;
    p.sun_irradiance = Rgb(10, 10, 10);
    p.zenith = p.horizon = p.ground = Rgb(0, 0, 0);
    const EnvMap map = make_sky(1024, 512, p);
    DiskLight sun;
    sun.direction = p.sun_direction;
    sun.half_angle = p.sun_half_angle;
    sun.extent = extent_of_half_angle(sun.half_angle);
    sun.irradiance = p.sun_irradiance;
    const Frame f = make_frame(sun.direction);
    double worst = 0;
    for (int i = 0; i <= 60; ++i) {
      const double beta = i * kPi / 60;
      const double beta2 = kPi / 2 + (i - 30) / 30.0 * 1.2 * sun.half_angle;
      for (double b : {beta, beta2}) {
        const Vec3 n = f.to_world(Vec3(std::sin(b), 0, std::cos(b)));
        const double want = kPi * convolve_exact_at(map, Lobe::diffuse(), n, 0).x;
        const double got = disk_irradiance(sun, n).x;
        worst = std::max(worst, std::abs(got - want));
      }
    }
    // The texel sum samples the kernel at texel centres: 1e-3 of E_sun is its own error.
    EXPECT_LT(worst, 1e-3 * 10.0) << "alpha " << alpha_deg;
  }
}

TEST(Hybrid, SyntheticSkies) {
  for (double alpha_deg : {0.5, 3.0, 10.0}) {
    SkyParams p = default_sky_params();
    p.sun_half_angle = alpha_deg * kDeg;
    p.sun_direction = Vec3(-0.4, 0.7, 0.1).normalized();  // low: the terminator crosses the sky
    p.sun_irradiance = Rgb(30, 25, 20);
    const EnvMap map = make_sky(512, 256, p);
    const SunAnalysis a = analyze_sun(map);
    ASSERT_TRUE(a.has_sun);
    const HybridIrradiance h = make_hybrid_irradiance(a);
    EXPECT_TRUE(h.has_sun);
    const Accuracy acc = measure(map, a, h, 200);
    EXPECT_LT(acc.mean, 0.002) << alpha_deg;
    EXPECT_LT(acc.max, 0.005) << alpha_deg;
  }
}

TEST(Hybrid, WithoutASunItIsTheDiffuseMap) {
  EnvMap map(128, 64);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 128; ++x) map.set(x, y, Rgb(1.0f + 0.01f * static_cast<float>(x), 0.5f, 0.25f + 0.002f * static_cast<float>(y)));
  const SunAnalysis a = analyze_sun(map);
  ASSERT_FALSE(a.has_sun);
  const HybridIrradiance h = make_hybrid_irradiance(a);
  EXPECT_FALSE(h.has_sun);
  const Vec3 n = Vec3(0.2, 0.3, 0.9).normalized();
  const Rgb want = h.residual_diffuse.lookup(n);
  const Rgb got = h.at(n);
  EXPECT_EQ(got.x, want.x);
  EXPECT_EQ(got.z, want.z);
  const EnvMap r = h.render(16, 8);
  EXPECT_EQ(r.width(), 16);
  EXPECT_EQ(r.at(3, 2).y, h.at(r.texel_direction(3, 2)).y);
  EXPECT_THROW(make_hybrid_irradiance(SunAnalysis()), Error);
}

}  // namespace
}  // namespace ibl
