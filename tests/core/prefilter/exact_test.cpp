#include "prefilter/exact.h"

#include <gtest/gtest.h>

#include <cmath>

#include "ibl/error.h"
#include "sphere/rng.h"
#include "sphere/sampling.h"

namespace ibl {
namespace {

EnvMap constant_map(int w, int h, Rgb c) {
  EnvMap m(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) m.set(x, y, c);
  return m;
}

EnvMap half_sky(int w, int h) {
  EnvMap m(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) m.set(x, y, y < h / 2 ? Rgb(1, 1, 1) : Rgb(0, 0, 0));
  return m;
}

EnvMap random_map(int w, int h, std::uint64_t seed) {
  EnvMap m(w, h);
  Pcg32 rng(seed);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      m.set(x, y, Rgb(rng.next_float(), rng.next_float(), 4.0f * rng.next_float()));
  return m;
}

TEST(Exact, FurnaceEveryLobeAndSize) {
  const Rgb c(0.25f, 1.0f, 3.0f);
  for (int w : {8, 16, 64, 128}) {
    const EnvMap m = constant_map(w, w / 2, c);
    for (const Lobe& lobe : {Lobe::diffuse(), Lobe::phong(0), Lobe::phong(1), Lobe::phong(10),
                             Lobe::phong(1000), Lobe::phong(1e6)}) {
      for (int wo : {w, w / 2, 12}) {
        const EnvMap out = convolve_exact(m, lobe, wo, std::max(1, wo / 2));
        for (int y = 0; y < out.height(); ++y)
          for (int x = 0; x < out.width(); ++x)
            for (int k = 0; k < 3; ++k)
              ASSERT_NEAR(out.at(x, y)[k], c[k], 1e-4 * c[k])
                  << lobe.name() << " map " << w << " out " << wo << " texel " << x << "," << y;
      }
    }
  }
}

// The accuracy check's luminance-only sum against the three-channel texel sum it replaces:
// every lobe kind (whole and fractional exponents, narrow lobes that fall back), both
// conventions, the poles and the seam.
TEST(Exact, LuminanceTableMatchesTheFullSum) {
  for (const Convention conv : {Convention::kBlender, Convention::kGlsl}) {
    const EnvMap r = random_map(256, 128, 11);
    EnvMap m(256, 128, conv);
    for (int y = 0; y < 128; ++y)
      for (int x = 0; x < 256; ++x) m.set(x, y, r.at(x, y));
    const LuminanceTable table(m);
    // Reading RGB instead of the stored luminance (large sources) gives the same sums.
    const LuminanceTable direct(m, kDefaultNeglect, support_fraction(m), false);
    Pcg32 rng(5);
    std::vector<Vec3> dirs = {Vec3(0, 0, 1), Vec3(0, 0, -1), Vec3(-1, 0, 0), Vec3(-1, 1e-9, 0), Vec3(1, 0, 0)};
    for (int i = 0; i < 24; ++i) dirs.push_back(sample_uniform_sphere(Vec2(rng.next_double(), rng.next_double())));
    for (const Lobe& lobe : {Lobe::diffuse(), Lobe::phong(0), Lobe::phong(1), Lobe::phong(6.35), Lobe::phong(64),
                             Lobe::phong(203.1), Lobe::phong(4096), Lobe::phong(1e6)}) {
      for (const Vec3& d : dirs) {
        const double want = luminance(convolve_exact_at(m, lobe, d));
        const double got = convolve_exact_luminance_at(table, lobe, d);
        ASSERT_NEAR(got, want, 2e-6 * std::max(1.0, std::fabs(want)))
            << lobe.name() << " at " << d.x << "," << d.y << "," << d.z;
        ASSERT_EQ(convolve_exact_luminance_at(direct, lobe, d), got) << lobe.name();
      }
    }
  }
}

TEST(Exact, HalfSkyDiffuseClosedForm) {
  // L = 1 above the horizon: E(n)/pi = (1 + n_z) / 2.
  const EnvMap m = half_sky(512, 256);
  const EnvMap out = convolve_exact(m, Lobe::diffuse(), 64, 32);
  double worst = 0;
  for (int y = 0; y < out.height(); ++y)
    for (int x = 0; x < out.width(); ++x) {
      const double expected = 0.5 * (1.0 + out.texel_direction(x, y).z);
      worst = std::max(worst, std::fabs(out.at(x, y).x - expected));
    }
  // The horizon is a texel edge of the source, so the only error is quadrature (~1/H).
  EXPECT_LT(worst, 2e-3);
}

TEST(Exact, HalfSkyPhongClosedForm) {
  // Phong n around r with L = 1 for z > 0: the lobe's weight above the horizon. For r at
  // polar angle 0 (zenith) it is 1; at the horizon r_z = 0 exactly half.
  const EnvMap m = half_sky(1024, 512);
  for (double n : {1.0, 8.0, 64.0}) {
    EXPECT_NEAR(convolve_exact_at(m, Lobe::phong(n), Vec3(0, 0, 1)).x, 1.0, 1e-3) << n;
    EXPECT_NEAR(convolve_exact_at(m, Lobe::phong(n), Vec3(1, 0, 0)).x, 0.5, 2e-3) << n;
    EXPECT_NEAR(convolve_exact_at(m, Lobe::phong(n), Vec3(0, 0, -1)).x, 0.0, 1e-6) << n;
  }
}

TEST(Exact, FastPathMatchesPointwise) {
  const EnvMap m = random_map(96, 48, 7);
  for (const Lobe& lobe : {Lobe::diffuse(), Lobe::phong(5), Lobe::phong(60)}) {
    for (int wo : {96, 48, 24, 144, 192, 40}) {
      const EnvMap out = convolve_exact(m, lobe, wo, wo / 2);
      for (int y = 0; y < out.height(); ++y)
        for (int x = 0; x < out.width(); ++x) {
          const Rgb ref = convolve_exact_at(m, lobe, out.texel_direction(x, y));
          for (int k = 0; k < 3; ++k)
            ASSERT_NEAR(out.at(x, y)[k], ref[k], 2e-5 * (1 + ref[k])) << lobe.name() << " " << wo;
        }
    }
  }
}

TEST(Exact, MatchesIndependentBruteForce) {
  // A plain double loop over every texel with the kernel written out again.
  const EnvMap m = random_map(64, 32, 11);
  // Texel centres are the whole rule for lobes of 4 texels per radius or more: n = 6 has a
  // 29-degree radius on 5.6-degree texels (narrower lobes are sub-sampled, texel_kernel.h).
  const double n = 6.0;
  Pcg32 rng(3);
  for (int i = 0; i < 20; ++i) {
    const Vec3 r = sample_uniform_sphere(Vec2(rng.next_double(), rng.next_double()));
    double acc[3] = {0, 0, 0}, wsum = 0;
    for (int y = 0; y < m.height(); ++y) {
      const double t0 = kPi * y / m.height(), t1 = kPi * (y + 1) / m.height();
      const double omega = (kTwoPi / m.width()) * (std::cos(t0) - std::cos(t1));
      for (int x = 0; x < m.width(); ++x) {
        const double phi = (0.5 - (x + 0.5) / m.width()) * kTwoPi;
        const double th = kPi * (y + 0.5) / m.height();
        const Vec3 w(std::sin(th) * std::cos(phi), std::sin(th) * std::sin(phi), std::cos(th));
        const double c = std::max(0.0, r.dot(w));
        const double k = (n + 1) / kTwoPi * std::pow(c, n) * omega;
        wsum += k;
        for (int ch = 0; ch < 3; ++ch) acc[ch] += k * m.at(x, y)[ch];
      }
    }
    const Rgb got = convolve_exact_at(m, Lobe::phong(n), r);
    for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(got[ch], acc[ch] / wsum, 1e-4 * (1 + acc[ch] / wsum));
  }
}

TEST(Exact, DiskLightClosedForm) {
  // A uniform disk of radiance 1 and half-angle alpha at the zenith, on a black sky. The
  // irradiance at a normal at angle beta from the disk's axis, for beta + alpha <= pi/2
  // (disk fully above the horizon) is pi sin^2(alpha) cos(beta); the map stores E / pi.
  const double alpha = 10.0 * kPi / 180.0;
  EnvMap m(2048, 1024);
  const Vec3 axis(0, 0, 1);
  for (int y = 0; y < m.height(); ++y)
    for (int x = 0; x < m.width(); ++x)
      if (m.texel_direction(x, y).dot(axis) >= std::cos(alpha)) m.set(x, y, Rgb(1, 1, 1));
  for (double beta_deg : {0.0, 30.0, 60.0, 79.0}) {
    const double beta = beta_deg * kPi / 180.0;
    const Vec3 n(std::sin(beta), 0, std::cos(beta));
    const double expected = std::sin(alpha) * std::sin(alpha) * std::cos(beta);
    // Texel-boundary staircase of the disk edge: ~0.5% at this resolution.
    EXPECT_NEAR(convolve_exact_at(m, Lobe::diffuse(), n).x, expected, 6e-3 * expected) << beta_deg;
  }
}

TEST(Exact, RejectsMirrorAndBadSizes) {
  const EnvMap m = constant_map(8, 4, Rgb(1, 1, 1));
  EXPECT_THROW(convolve_exact(m, Lobe::mirror(), 8, 4), Error);
  EXPECT_THROW(convolve_exact(m, Lobe::diffuse(), 0, 4), Error);
  EXPECT_THROW(Lobe::phong(-1), Error);
  EXPECT_THROW(Lobe::phong(std::nan("")), Error);
}

TEST(Exact, CancelStops) {
  const EnvMap m = constant_map(64, 32, Rgb(1, 1, 1));
  const ProgressFn cancel = [](double) { return false; };
  try {
    convolve_exact(m, Lobe::diffuse(), 64, 32, cancel);
    FAIL() << "expected a cancel";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kCancelled);
  }
}

}  // namespace
}  // namespace ibl
