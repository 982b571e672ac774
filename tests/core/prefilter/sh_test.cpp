#include "prefilter/sh.h"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "prefilter/fft.h"  // internal: which φ method a size takes
#include "ibl/error.h"
#include "prefilter/zonal.h"

namespace ibl {
namespace {

Vec3 random_direction(std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  Vec3 v;
  do {
    v = Vec3(g(rng), g(rng), g(rng));
  } while (v.length() < 1e-6);
  return v.normalized();
}

ShCoeffs random_coeffs(int band, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ShCoeffs c(band);
  for (auto& v : c.c) v = ShRgb(u(rng), u(rng), u(rng));
  return c;
}

// ∫_texel Y_lm dω of texel (tx, ty) for every coefficient to band lmax, by a 24x24-point
// Gauss–Legendre product rule over the texel in (θ, φ). The texel's φ range comes from its
// centre's direction (any convention).
std::vector<double> texel_integral_reference(const EnvMap& map, int tx, int ty, int lmax) {
  const Vec3 centre = map.texel_direction(tx, ty);
  const double phi_c = std::atan2(centre.y, centre.x);
  const double dphi = kTwoPi / map.width();
  const GaussLegendreRule rt = gauss_legendre(24, kPi * ty / map.height(), kPi * (ty + 1) / map.height());
  const GaussLegendreRule rp = gauss_legendre(24, phi_c - dphi / 2, phi_c + dphi / 2);
  std::vector<double> ref(static_cast<std::size_t>(sh_count(lmax)), 0.0);
  std::vector<double> y(ref.size());
  for (std::size_t i = 0; i < 24; ++i)
    for (std::size_t j = 0; j < 24; ++j) {
      const double t = rt.nodes[i], p = rp.nodes[j];
      sh_basis(lmax, Vec3(std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)), y.data());
      for (std::size_t k = 0; k < ref.size(); ++k) ref[k] += rt.weights[i] * rp.weights[j] * std::sin(t) * y[k];
    }
  return ref;
}

double max_abs(const ShCoeffs& c) {
  double m = 0.0;
  for (const auto& v : c.c) m = std::max({m, std::fabs(v.x), std::fabs(v.y), std::fabs(v.z)});
  return m;
}

// Largest |a - b| over all coefficients and channels, bands 0..band.
double max_diff(const ShCoeffs& a, const ShCoeffs& b, int band) {
  double m = 0.0;
  for (int i = 0; i < sh_count(band); ++i) {
    const ShRgb d = a.c[static_cast<std::size_t>(i)] - b.c[static_cast<std::size_t>(i)];
    m = std::max({m, std::fabs(d.x), std::fabs(d.y), std::fabs(d.z)});
  }
  return m;
}

EnvMap constant_map(int w, int h, const Rgb& c) {
  EnvMap m(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) m.set(x, y, c);
  return m;
}

// Orthonormality by quadrature: Gauss–Legendre in z = cos θ (exact for polynomials of degree
// 2·32 - 1 in z) times the uniform rule in φ (exact for cos kφ, |k| < 64). Products of two
// Y_lm with l <= 12 are polynomials of degree <= 24 in (x, y, z), so the rule is exact up to
// rounding and the 1e-6 demanded is met with a wide margin (1e-13 asserted).
TEST(ShBasis, OrthonormalUpToBand12) {
  const int lmax = 12;
  const int n = sh_count(lmax);
  const GaussLegendreRule rule = gauss_legendre(32, -1.0, 1.0);
  const int nphi = 64;
  std::vector<double> gram(static_cast<std::size_t>(n * n), 0.0);
  std::vector<double> y(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < rule.nodes.size(); ++i) {
    const double z = rule.nodes[i];
    const double s = std::sqrt(1.0 - z * z);
    for (int j = 0; j < nphi; ++j) {
      const double phi = kTwoPi * (j + 0.5) / nphi;
      sh_basis(lmax, Vec3(s * std::cos(phi), s * std::sin(phi), z), y.data());
      const double w = rule.weights[i] * kTwoPi / nphi;
      for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) gram[static_cast<std::size_t>(a * n + b)] += w * y[a] * y[b];
    }
  }
  double worst = 0.0;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b)
      worst = std::max(worst, std::fabs(gram[static_cast<std::size_t>(a * n + b)] - (a == b ? 1.0 : 0.0)));
  EXPECT_LT(worst, 1e-13);
}

// The closed-form l <= 2 polynomials (R&H 2001 eq. 3, no Condon–Shortley phase).
TEST(ShBasis, MatchesClosedFormPolynomials) {
  std::mt19937 rng(7);
  for (int i = 0; i < 200; ++i) {
    const Vec3 d = i == 0 ? Vec3(0, 0, 1) : i == 1 ? Vec3(0, 0, -1) : random_direction(rng);
    const double x = d.x, y = d.y, z = d.z;
    const std::vector<double> v = sh_basis(2, d * 3.0);  // any length
    const double c0 = 0.5 * std::sqrt(1.0 / kPi);
    const double c1 = 0.5 * std::sqrt(3.0 / kPi);
    const double c2 = 0.5 * std::sqrt(15.0 / kPi);
    const double c20 = 0.25 * std::sqrt(5.0 / kPi);
    const double c22 = 0.25 * std::sqrt(15.0 / kPi);
    EXPECT_NEAR(v[sh_index(0, 0)], c0, 1e-14);
    EXPECT_NEAR(v[sh_index(1, -1)], c1 * y, 1e-14);
    EXPECT_NEAR(v[sh_index(1, 0)], c1 * z, 1e-14);
    EXPECT_NEAR(v[sh_index(1, 1)], c1 * x, 1e-14);
    EXPECT_NEAR(v[sh_index(2, -2)], c2 * x * y, 1e-14);
    EXPECT_NEAR(v[sh_index(2, -1)], c2 * y * z, 1e-14);
    EXPECT_NEAR(v[sh_index(2, 0)], c20 * (3 * z * z - 1), 1e-14);
    EXPECT_NEAR(v[sh_index(2, 1)], c2 * x * z, 1e-14);
    EXPECT_NEAR(v[sh_index(2, 2)], c22 * (x * x - y * y), 1e-14);
  }
  // The printed R&H values.
  const std::vector<double> v = sh_basis(2, Vec3(1, 0, 0));
  EXPECT_NEAR(v[sh_index(1, 1)], 0.488603, 1e-6);
  EXPECT_NEAR(v[sh_index(2, 2)], 0.546274, 1e-6);
  EXPECT_THROW(sh_basis(2, Vec3(0, 0, 0)), Error);
  EXPECT_THROW(sh_basis(-1, Vec3(0, 0, 1)), Error);
  EXPECT_THROW(sh_basis(kShMaxBand + 1, Vec3(0, 0, 1)), Error);
}

// High bands: no overflow, no loss. The addition theorem Σ_m Y_lm² = (2l+1)/4π holds for every
// l and direction; Y_l0 = √((2l+1)/4π) P_l(z); |Y_ll| = √2 √((2l+1)/4π (2l)!) / (2^l l!) sin^l θ.
TEST(ShBasis, HighBandsAreAccurate) {
  const int lmax = 200;
  std::mt19937 rng(11);
  for (int i = 0; i < 20; ++i) {
    Vec3 d = random_direction(rng);
    if (i == 0) d = Vec3(1e-9, 0, 1).normalized();  // next to a pole
    if (i == 1) d = Vec3(1, 0, 0);
    const std::vector<double> v = sh_basis(lmax, d);
    for (int l = 0; l <= lmax; ++l) {
      double sum = 0.0;
      for (int m = -l; m <= l; ++m) sum += v[sh_index(l, m)] * v[sh_index(l, m)];
      const double expected = (2.0 * l + 1.0) / (4.0 * kPi);
      EXPECT_NEAR(sum / expected, 1.0, 1e-11) << "l=" << l;
    }
    for (int l : {64, 200}) {
      // Bonnet's recurrence for P_l, independent of the normalised one.
      double p0 = 1.0, p1 = d.z;
      for (int k = 1; k < l; ++k) {
        const double p2 = ((2.0 * k + 1.0) * d.z * p1 - k * p0) / (k + 1.0);
        p0 = p1;
        p1 = p2;
      }
      EXPECT_NEAR(v[sh_index(l, 0)], std::sqrt((2.0 * l + 1.0) / (4.0 * kPi)) * p1, 1e-12);
      const double s = std::hypot(d.x, d.y);
      const double log_mag = 0.5 * std::log(2.0 * (2.0 * l + 1.0) / (4.0 * kPi)) +
                             0.5 * std::lgamma(2.0 * l + 1.0) - l * std::log(2.0) -
                             std::lgamma(l + 1.0) + l * std::log(s);
      const double mag = std::hypot(v[sh_index(l, l)], v[sh_index(l, -l)]);
      if (log_mag > -600) {
        EXPECT_NEAR(std::log(mag), log_mag, 1e-11) << "l=" << l;
      }
    }
  }
}

// L = 64 norms and some cross products by the exact quadrature (GL 80 in z, 160 in φ).
TEST(ShBasis, Band64NormsByQuadrature) {
  const int lmax = 64;
  const GaussLegendreRule rule = gauss_legendre(80, -1.0, 1.0);
  const int nphi = 160;
  const int pairs[][2] = {{sh_index(64, 0), sh_index(64, 0)},  {sh_index(64, 64), sh_index(64, 64)},
                          {sh_index(64, -33), sh_index(64, -33)}, {sh_index(64, 7), sh_index(62, 7)},
                          {sh_index(63, -5), sh_index(64, 5)},    {sh_index(50, 50), sh_index(64, 50)}};
  double acc[6] = {0, 0, 0, 0, 0, 0};
  std::vector<double> y(static_cast<std::size_t>(sh_count(lmax)));
  for (std::size_t i = 0; i < rule.nodes.size(); ++i) {
    const double z = rule.nodes[i];
    const double s = std::sqrt(1.0 - z * z);
    for (int j = 0; j < nphi; ++j) {
      const double phi = kTwoPi * j / nphi;
      sh_basis(lmax, Vec3(s * std::cos(phi), s * std::sin(phi), z), y.data());
      const double w = rule.weights[i] * kTwoPi / nphi;
      for (int k = 0; k < 6; ++k) acc[k] += w * y[pairs[k][0]] * y[pairs[k][1]];
    }
  }
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(acc[k], pairs[k][0] == pairs[k][1] ? 1.0 : 0.0, 1e-12) << k;
}

// A band-limited function rendered at the texel centres of a W x H map and projected back.
// Neither quadrature is exact for point samples, both err by O(h²), h = π/H:
// - texel centre (midpoint rule with exact solid angles): measured 3.8e-4 of max|c| at
//   256x128, asserted below the 1e-3 asked for;
// - texel integral: it reads the map as piecewise constant, and a texel's average of Y_lm is
//   about (1 - l(l+1)h²/24) times its centre value, so band 8 comes back low by ~1.8e-3
//   (predicted) / 1.57e-3 (measured) of max|c|; asserted below 2e-3.
// Doubling the resolution must cut both errors by ~4 (the O(h²) signature of quadrature
// error rather than of a wrong basis or weight, which would not shrink).
TEST(ShProject, BandLimitedRoundTrip) {
  const int lmax = 8;
  const ShCoeffs truth = random_coeffs(lmax, 42);
  const double scale = max_abs(truth);
  for (ShQuadrature q : {ShQuadrature::kTexelIntegral, ShQuadrature::kTexelCentre}) {
    const bool integral = q == ShQuadrature::kTexelIntegral;
    const double coarse = max_diff(sh_project(sh_render(truth, 256, 128), lmax, {}, q), truth, lmax) / scale;
    const double fine = max_diff(sh_project(sh_render(truth, 512, 256), lmax, {}, q), truth, lmax) / scale;
    std::printf("[ measured ] round trip L=8, %s: max |dc| / max|c| = %.3g at 256x128, %.3g at 512x256\n",
                integral ? "texel integral" : "texel centre", coarse, fine);
    EXPECT_LT(coarse, integral ? 2e-3 : 1e-3);
    EXPECT_GT(coarse / fine, 3.5);
    EXPECT_LT(coarse / fine, 4.5);
  }
}

// The texel-integral projection of a map with one lit texel is ∫_texel Y_lm dω, checked
// against a 24x24-point Gauss–Legendre product rule over the texel in (θ, φ).
TEST(ShProject, TexelIntegralIsExactPerTexel) {
  const int w = 64, h = 32, lmax = 20;
  for (int ty : {0, 5, 16}) {
    const int tx = 37;
    EnvMap map(w, h);
    map.set(tx, ty, Rgb(1.0f, 2.0f, 0.5f));
    const ShCoeffs c = sh_project(map, lmax);
    const std::vector<double> ref = texel_integral_reference(map, tx, ty, lmax);
    for (std::size_t k = 0; k < ref.size(); ++k) {
      EXPECT_NEAR(c.c[k].x, ref[k], 1e-14) << k;
      EXPECT_NEAR(c.c[k].y, 2.0 * ref[k], 2e-14) << k;
    }
    // Band 0 carries exactly the texel's solid angle (the project's energy convention).
    EXPECT_NEAR(c.at(0, 0).x / std::sqrt(1.0 / (4.0 * kPi)), map.texel_solid_angle(ty), 1e-15);
  }
}

// The same function rendered in another convention projects to the same coefficients.
TEST(ShProject, IndependentOfConvention) {
  const ShCoeffs truth = random_coeffs(6, 5);
  const ShCoeffs a = sh_project(sh_render(truth, 128, 64, {}, Convention::kBlender), 6);
  const ShCoeffs b = sh_project(sh_render(truth, 128, 64, {}, Convention::kPovRay), 6);
  EXPECT_LT(max_diff(a, b, 6), 1e-6);
  // The O(h²) texel-average loss at 128x64: about 42 h²/24 = 4.2e-3 of max|c| at l = 6.
  EXPECT_LT(max_diff(a, truth, 6), 5e-3 * max_abs(truth));
}

TEST(ShProject, DeterministicAcrossThreadCounts) {
  const EnvMap map = sh_render(random_coeffs(10, 9), 200, 100);
  ShCoeffs one;
  tbb::task_arena arena(1);
  arena.execute([&] { one = sh_project(map, 16); });
  const ShCoeffs many = sh_project(map, 16);
  ASSERT_EQ(one.c.size(), many.c.size());
  for (std::size_t i = 0; i < one.c.size(); ++i) {
    EXPECT_EQ(one.c[i].x, many.c[i].x);
    EXPECT_EQ(one.c[i].y, many.c[i].y);
    EXPECT_EQ(one.c[i].z, many.c[i].z);
  }
}

// Furnace: a constant map stays that constant through projection, any kernel, any window.
TEST(ShProject, FurnaceWithEveryKernel) {
  const Rgb c(0.7f, 1.3f, 2.0f);
  const EnvMap map = constant_map(128, 64, c);
  for (int lmax : {2, 8, 30}) {
    const ShCoeffs coeffs = sh_project(map, lmax);
    std::vector<ShFilter> filters(1);
    filters.push_back({irradiance_factors(lmax), ShWindow::kNone, 0.0});
    for (double n : {0.0, 1.0, 10.0, 100.0, 1e4}) filters.push_back({phong_factors(n, lmax), ShWindow::kNone, 0.0});
    filters.push_back({irradiance_factors(lmax), ShWindow::kHanning, 0.0});
    filters.push_back({{}, ShWindow::kLanczos, 0.0});
    filters.push_back({phong_factors(3.0, lmax), ShWindow::kLanczos, 4.5});
    for (const ShFilter& f : filters) {
      const EnvMap out = sh_render(coeffs, 64, 32, f);
      double worst = 0.0;
      for (int y = 0; y < out.height(); ++y)
        for (int x = 0; x < out.width(); ++x) {
          const Rgb v = out.at(x, y);
          for (int k = 0; k < 3; ++k) worst = std::max(worst, std::fabs(v[k] / c[k] - 1.0));
        }
      EXPECT_LT(worst, 1e-6) << "L=" << lmax;
    }
  }
}

// Half-sky (DESIGN.md §6): L = 1 for z > 0. The diffuse value E/π at normal n is exactly
// (1 + n_z)/2. In SH the step has only l = 0 and odd-l zonal terms, and A_l vanishes for odd
// l > 1, so every band from 2 to 30 must cancel to zero in the diffuse series: the L = 30
// reconstruction is exact but for quadrature and float rounding. The horizon is a row
// boundary of the even-height map, so the texel-integral projection of the step is exact:
// measured max error 3.0e-8 (float output), asserted below 1e-7. The midpoint rule gives
// 1.25e-5 (its O(h²) error at 512x256), asserted below 3e-5.
TEST(ShProject, HalfSkyDiffuse) {
  const int w = 512, h = 256;
  EnvMap sky(w, h);
  for (int y = 0; y < h / 2; ++y)
    for (int x = 0; x < w; ++x) sky.set(x, y, Rgb(1.0f, 1.0f, 1.0f));
  const int lmax = 30;
  const ShFilter diffuse{irradiance_factors(lmax), ShWindow::kNone, 0.0};
  for (ShQuadrature q : {ShQuadrature::kTexelIntegral, ShQuadrature::kTexelCentre}) {
    const ShCoeffs coeffs = sh_project(sky, lmax, {}, q);
    const EnvMap out = sh_render(coeffs, 128, 64, diffuse);
    double worst = 0.0, mean = 0.0;
    for (int y = 0; y < out.height(); ++y)
      for (int x = 0; x < out.width(); ++x) {
        const double exact = 0.5 * (1.0 + out.texel_direction(x, y).z);
        const double e = std::fabs(out.at(x, y).x - exact);
        worst = std::max(worst, e);
        mean += e / (out.width() * out.height());
      }
    // Also exactly at the horizon, the worst place for the truncated series.
    const double horizon = std::fabs(sh_evaluate(coeffs, Vec3(1, 0, 0), diffuse).x - 0.5);
    std::printf("[ measured ] half-sky L=30 %s: max %.3g mean %.3g, at the horizon %.3g\n",
                q == ShQuadrature::kTexelIntegral ? "texel integral" : "texel centre", worst, mean,
                horizon);
    const bool integral = q == ShQuadrature::kTexelIntegral;
    EXPECT_LT(worst, integral ? 1e-7 : 3e-5);
    EXPECT_LT(horizon, integral ? 1e-12 : 3e-5);
  }
}

TEST(ShRender, AgreesWithEvaluate) {
  const ShCoeffs c = random_coeffs(12, 3);
  const ShFilter f{phong_factors(20.0, 12), ShWindow::kHanning, 0.0};
  const EnvMap out = sh_render(c, 48, 24, f, Convention::kGlsl);
  for (int y = 0; y < out.height(); y += 5)
    for (int x = 0; x < out.width(); x += 7) {
      const ShRgb e = sh_evaluate(c, out.texel_direction(x, y), f);
      EXPECT_NEAR(out.at(x, y).x, e.x, 1e-5 * (1.0 + std::fabs(e.x)));
      EXPECT_NEAR(out.at(x, y).z, e.z, 1e-5 * (1.0 + std::fabs(e.z)));
    }
}

TEST(ShFilter, WindowsAndFactors) {
  const std::vector<double> han = sh_filter_factors({{}, ShWindow::kHanning, 8.0}, 10);
  EXPECT_DOUBLE_EQ(han[0], 1.0);
  EXPECT_NEAR(han[4], 0.5, 1e-15);
  EXPECT_EQ(han[8], 0.0);
  EXPECT_EQ(han[10], 0.0);
  const std::vector<double> lan = sh_filter_factors({{}, ShWindow::kLanczos, 8.0}, 10);
  EXPECT_DOUBLE_EQ(lan[0], 1.0);
  EXPECT_NEAR(lan[4], 2.0 / kPi, 1e-15);
  EXPECT_EQ(lan[9], 0.0);
  // Default width L + 1 keeps the top band.
  EXPECT_GT(sh_filter_factors({{}, ShWindow::kHanning, 0.0}, 10)[10], 0.0);
  const std::vector<double> both = sh_filter_factors({phong_factors(5, 10), ShWindow::kLanczos, 8.0}, 10);
  EXPECT_NEAR(both[3], phong_factors(5, 10)[3] * lan[3], 1e-15);
  EXPECT_THROW(sh_filter_factors({{1.0, 0.5}, ShWindow::kNone, 0.0}, 4), Error);
  EXPECT_THROW(sh_filter_factors({{}, ShWindow::kHanning, -1.0}, 4), Error);
  const ShCoeffs c = random_coeffs(3, 1);
  const ShCoeffs g = sh_apply(c, {{1.0, 0.5, 0.25, 0.0}, ShWindow::kNone, 0.0});
  EXPECT_EQ(g.at(1, -1).x, 0.5 * c.at(1, -1).x);
  EXPECT_EQ(g.at(3, 2).y, 0.0);
}

TEST(ShProject, ProgressAndCancellation) {
  const EnvMap map = constant_map(64, 32, Rgb(1, 1, 1));
  // Reports come from worker threads one at a time but not necessarily in increasing order
  // (ProgressTracker promises serialised calls, not monotone ones), so check the range only.
  double last = -1.0;
  bool in_range = true;
  sh_project(map, 8, [&](double f) {
    in_range = in_range && f >= 0.0 && f <= 1.0;
    last = f;
    return true;
  });
  EXPECT_TRUE(in_range);
  EXPECT_DOUBLE_EQ(last, 1.0);
  try {
    sh_project(map, 8, [](double) { return false; });
    ADD_FAILURE() << "not cancelled";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kCancelled);
  }
  try {
    sh_render(sh_project(map, 4), 64, 32, {}, Convention::kBlender, [](double f) { return f < 0.5; });
    ADD_FAILURE() << "not cancelled";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kCancelled);
  }
  EXPECT_THROW(sh_project(EnvMap(), 2), Error);
  EXPECT_THROW(sh_project(map, -1), Error);
  EXPECT_THROW(sh_render(ShCoeffs(), 8, 4), Error);
  EXPECT_THROW(sh_render(ShCoeffs(2), 0, 4), Error);
}

}  // namespace
}  // namespace ibl

namespace ibl {
namespace {

// Random radiance in [0, 2) per channel.
EnvMap random_map(int w, int h, Convention conv, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 2.0f);
  EnvMap m(w, h, conv);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) m.set(x, y, Rgb(u(rng), u(rng), u(rng)));
  return m;
}

// High bands through the FFT path (power-of-two, Bluestein and odd widths; bands past W/2,
// where cos mφ aliases; odd heights, whose middle row has no mirror) against the plain
// texel sum c_lm = Σ_texels L Y_lm(centre) Ω_texel with sh_basis, for the midpoint rule
// (the one a brute-force sum states directly). Measured at most 7.9e-15 of max|c|; the
// φ-reduction and row pairing must not cost more than 1e-12.
TEST(ShProject, HighBandsMatchTexelSum) {
  struct Case {
    int w, h, band;
    Convention conv;
  };
  const Case cases[] = {{256, 6, 90, Convention::kBlender},
                        {1000, 5, 100, Convention::kPovRay},
                        {96, 7, 60, Convention::kGlsl},
                        {99, 4, 120, Convention::kBlender}};
  double worst = 0.0;
  for (const Case& c : cases) {
    ASSERT_TRUE(detail::LongitudeSeries::choose_fft(c.w, c.band)) << c.w;  // the path under test
    const EnvMap map = random_map(c.w, c.h, c.conv, 21u + static_cast<unsigned>(c.w));
    const ShCoeffs got = sh_project(map, c.band, {}, ShQuadrature::kTexelCentre);
    std::vector<double> ref(3 * static_cast<std::size_t>(sh_count(c.band)), 0.0);
    std::vector<double> y(static_cast<std::size_t>(sh_count(c.band)));
    for (int ty = 0; ty < c.h; ++ty) {
      const double omega = map.texel_solid_angle(ty);
      for (int tx = 0; tx < c.w; ++tx) {
        sh_basis(c.band, map.texel_direction(tx, ty), y.data());
        const Rgb v = map.at(tx, ty);
        for (std::size_t k = 0; k < y.size(); ++k)
          for (std::size_t ch = 0; ch < 3; ++ch) ref[3 * k + ch] += v[static_cast<int>(ch)] * omega * y[k];
      }
    }
    double scale = 0.0, err = 0.0;
    for (std::size_t k = 0; k < y.size(); ++k)
      for (std::size_t ch = 0; ch < 3; ++ch) {
        scale = std::max(scale, std::fabs(ref[3 * k + ch]));
        err = std::max(err, std::fabs(got.c[k][static_cast<int>(ch)] - ref[3 * k + ch]));
      }
    worst = std::max(worst, err / scale);
    EXPECT_LT(err / scale, 1e-12) << c.w << "x" << c.h << " L=" << c.band;
  }
  std::printf("[ measured ] high-band projection vs texel sum: max error %.3g of max|c|\n", worst);
}

// The texel-integral projection at a high band and a Bluestein width: one lit texel against
// the 24x24 Gauss–Legendre product rule over it (as TexelIntegralIsExactPerTexel at L = 20).
TEST(ShProject, TexelIntegralAtHighBand) {
  const int w = 100, h = 10, lmax = 60;
  ASSERT_TRUE(detail::LongitudeSeries::choose_fft(w, lmax));
  const int tx = 61, ty = 3;
  EnvMap map(w, h, Convention::kPovRay);
  map.set(tx, ty, Rgb(1.0f, 0.0f, 0.0f));
  const ShCoeffs c = sh_project(map, lmax);
  const std::vector<double> ref = texel_integral_reference(map, tx, ty, lmax);
  double err = 0.0, scale = 0.0;
  for (std::size_t k = 0; k < ref.size(); ++k) {
    err = std::max(err, std::fabs(c.c[k].x - ref[k]));
    scale = std::max(scale, std::fabs(ref[k]));
  }
  EXPECT_LT(err / scale, 1e-12);
}

// Rendering at high bands through the FFT path, every convention, against sh_evaluate at the
// texel centres. The output is float: allowed error one float rounding of the value (6e-8
// relative) plus 1e-11 of the largest value for the double-precision sums.
TEST(ShRender, HighBandsAgreeWithEvaluate) {
  struct Case {
    int w, h, band;
  };
  const Case cases[] = {{256, 9, 100}, {1000, 6, 100}, {96, 5, 80}, {31, 4, 100}};
  for (const Case& k : cases) {
    ASSERT_TRUE(detail::LongitudeSeries::choose_fft(k.w, k.band)) << k.w;  // the path under test
    const ShCoeffs c = random_coeffs(k.band, 77u + static_cast<unsigned>(k.w));
    const ShFilter f{phong_factors(400.0, k.band), ShWindow::kNone, 0.0};
    for (Convention conv : {Convention::kBlender, Convention::kPovRay, Convention::kGlsl}) {
      const EnvMap out = sh_render(c, k.w, k.h, f, conv);
      std::vector<ShRgb> ref;
      std::vector<Rgb> got;
      double scale = 0.0;
      for (int y = 0; y < k.h; ++y)
        for (int x = 0; x < k.w; x += 1 + k.w / 64) {
          ref.push_back(sh_evaluate(c, out.texel_direction(x, y), f));
          got.push_back(out.at(x, y));
          scale = std::max({scale, std::fabs(ref.back().x), std::fabs(ref.back().y), std::fabs(ref.back().z)});
        }
      for (std::size_t i = 0; i < ref.size(); ++i)
        for (int ch = 0; ch < 3; ++ch) {
          const double e = ref[i][ch];
          ASSERT_NEAR(got[i][ch], e, 1.2e-7 * std::fabs(e) + 1e-11 * scale)
              << k.w << "x" << k.h << " L=" << k.band << " conv=" << static_cast<int>(conv) << " i=" << i;
        }
    }
  }
}

// Thread-count independence where the FFT path and many order blocks and row batches run.
TEST(ShProject, HighBandDeterministicAcrossThreadCounts) {
  const EnvMap map = random_map(256, 100, Convention::kBlender, 4u);
  const ShCoeffs coeffs = random_coeffs(70, 6);
  ShCoeffs one;
  EnvMap one_map;
  tbb::task_arena arena(1);
  arena.execute([&] {
    one = sh_project(map, 70);
    one_map = sh_render(coeffs, 256, 100);
  });
  const ShCoeffs many = sh_project(map, 70);
  const EnvMap many_map = sh_render(coeffs, 256, 100);
  ASSERT_EQ(one.c.size(), many.c.size());
  for (std::size_t i = 0; i < one.c.size(); ++i) {
    EXPECT_EQ(one.c[i].x, many.c[i].x);
    EXPECT_EQ(one.c[i].z, many.c[i].z);
  }
  for (int y = 0; y < 100; ++y)
    for (int x = 0; x < 256; ++x) EXPECT_EQ(one_map.at(x, y).y, many_map.at(x, y).y);
}

}  // namespace
}  // namespace ibl
