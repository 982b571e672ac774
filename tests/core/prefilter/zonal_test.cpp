#include "prefilter/zonal.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "ibl/error.h"
#include "prefilter/sh.h"
#include "ibl/types.h"

namespace ibl {
namespace {

// Legendre P_l(t) by Bonnet's recurrence, written out here so the brute-force references do
// not share code with the library.
double legendre(int l, double t) {
  double p0 = 1.0;
  double p1 = t;
  if (l == 0) return 1.0;
  for (int k = 1; k < l; ++k) {
    const double p2 = ((2.0 * k + 1.0) * t * p1 - k * p0) / (k + 1.0);
    p0 = p1;
    p1 = p2;
  }
  return p1;
}

// Brute-force Phong factor, independent of the recurrence:
//   Λ_l = (n+1) ∫_0^1 t^n P_l(t) dt;  t = exp(-v/(n+1)) turns it into ∫_0^∞ e^(-v) P_l(..) dv,
// and v = w² removes the square-root behaviour at v = 0 (θ ≈ √(2v/(n+1)) near t = 1):
//   Λ_l = ∫_0^∞ 2w e^(-w²) P_l(exp(-w²/(n+1))) dw,
// smooth in w for every n, integrated by composite Simpson on [0, 8] (e^-64 is negligible).
// The integrand oscillates at most ~√2·l/√(n+1) radians per unit w, so 4e5 panels resolve
// l = 200 at n = 0 with over 500 points per period (Simpson error ~1e-10).
double phong_brute_force(double n, int l) {
  const int panels = 400000;
  const double wmax = 8.0;
  const double h = wmax / panels;
  auto g = [&](double w) { return 2.0 * w * std::exp(-w * w) * legendre(l, std::exp(-w * w / (n + 1.0))); };
  double sum = g(0.0) + g(wmax);
  for (int i = 1; i < panels; ++i) sum += (i % 2 == 1 ? 4.0 : 2.0) * g(i * h);
  return sum * h / 3.0;
}

TEST(GaussLegendre, IntegratesPolynomialsExactly) {
  for (int n : {1, 2, 3, 7, 20, 101}) {
    const GaussLegendreRule r = gauss_legendre(n, 0.0, 1.0);
    ASSERT_EQ(r.nodes.size(), static_cast<std::size_t>(n));
    for (int k = 0; k <= 2 * n - 1; ++k) {
      double s = 0.0;
      for (int i = 0; i < n; ++i) s += r.weights[i] * std::pow(r.nodes[i], k);
      EXPECT_NEAR(s, 1.0 / (k + 1.0), 1e-14) << "n=" << n << " k=" << k;
    }
    EXPECT_TRUE(std::is_sorted(r.nodes.begin(), r.nodes.end()));
  }
  EXPECT_THROW(gauss_legendre(0), Error);
  EXPECT_THROW(gauss_legendre(3, 1.0, 1.0), Error);
}

// R&H 2001 A_l out of the general Funk–Hecke quadrature of max(0, t) (no closed form used).
TEST(Zonal, RamamoorthiHanrahanConstantsFromFunkHecke) {
  const std::vector<double> a = funk_hecke_factors([](double t) { return std::max(0.0, t); }, 4);
  EXPECT_NEAR(a[0], kPi, 1e-6);
  EXPECT_NEAR(a[1], 2.0 * kPi / 3.0, 1e-6);
  EXPECT_NEAR(a[2], kPi / 4.0, 1e-6);
  EXPECT_NEAR(a[3], 0.0, 1e-6);
  EXPECT_NEAR(a[4], -kPi / 24.0, 1e-6);

  // R&H 2001 eq. 13: the constants are A_l times the l <= 2 basis normalisations, which we
  // take from our own basis at chosen directions: Y_22(x̂) = √(15/π)/4, Y_11(x̂) = √(3/π)/2,
  // Y_20(ẑ) = 2 · √(5/π)/4, Y_00.
  const std::vector<double> yx = sh_basis(2, Vec3(1, 0, 0));
  const std::vector<double> yz = sh_basis(2, Vec3(0, 0, 1));
  const double y22 = yx[sh_index(2, 2)];
  const double y11 = yx[sh_index(1, 1)];
  const double y20_coef = 0.5 * yz[sh_index(2, 0)];  // Y_20 = y20_coef (3z² - 1)
  const double y00 = yz[sh_index(0, 0)];
  EXPECT_NEAR(a[2] * y22, 0.429043, 1e-6);             // c1
  EXPECT_NEAR(a[1] * y11 / 2.0, 0.511664, 1e-6);       // c2 (the formula writes 2 c2)
  // c3 = 3 (π/4) √(5/π)/4 = 0.74312387 exactly; the paper prints 0.743125, 1.13e-6 off
  // (it rounds 3 × 0.2477079 up twice), so the printed value is met to 1.2e-6 only.
  EXPECT_NEAR(3.0 * a[2] * y20_coef, 0.75 * kPi * std::sqrt(5.0 / kPi) / 4.0, 1e-12);
  EXPECT_NEAR(3.0 * a[2] * y20_coef, 0.743125, 1.2e-6);  // c3
  EXPECT_NEAR(a[0] * y00, 0.886227, 1e-6);             // c4
  EXPECT_NEAR(a[2] * y20_coef, 0.247708, 1e-6);        // c5
}

TEST(Zonal, ClampedCosineClosedFormMatchesQuadratureAndPhongOne) {
  const int lmax = 120;
  const std::vector<double> q =
      funk_hecke_factors([](double t) { return std::max(0.0, t); }, lmax);
  const std::vector<double> irr = irradiance_factors(lmax);
  const std::vector<double> ph = phong_factors(1.0, lmax);
  for (int l = 0; l <= lmax; ++l) {
    EXPECT_NEAR(clamped_cosine_coefficient(l), q[l], 1e-12) << l;
    EXPECT_NEAR(irr[l], ph[l], 1e-15) << l;
    EXPECT_NEAR(irr[l] * kPi, clamped_cosine_coefficient(l), 1e-15) << l;
  }
  EXPECT_DOUBLE_EQ(irr[0], 1.0);
  // Past l = 170 the factorial form would overflow; the ratio form keeps decaying as l^-2.5.
  EXPECT_GT(std::fabs(clamped_cosine_coefficient(400)), 0.0);
  EXPECT_LT(std::fabs(clamped_cosine_coefficient(400)), 1e-5);
}

TEST(Zonal, PhongFirstFactorIsExact) {
  for (double n : {0.0, 1.0, 10.0, 1000.0, 1e6}) {
    const std::vector<double> f = phong_factors(n, 1);
    const double expected = (n + 1.0) / (n + 2.0);
    EXPECT_NEAR(f[0], 1.0, 1e-15);
    EXPECT_NEAR(f[1], expected, 1e-15) << n;
    // and independently of the recurrence, by brute force.
    EXPECT_NEAR(phong_brute_force(n, 1), expected, 1e-9) << n;
  }
  // The general quadrature agrees where t^n is smooth enough for it (exact for integer n).
  for (double n : {0.0, 1.0, 10.0, 1000.0}) {
    const double pn = n;
    const std::vector<double> g = funk_hecke_factors(
        [pn](double t) { return t > 0.0 ? (pn + 1.0) / kTwoPi * std::pow(t, pn) : 0.0; }, 1, 600);
    EXPECT_NEAR(g[0], 1.0, 1e-12) << n;
    EXPECT_NEAR(g[1], (n + 1.0) / (n + 2.0), 1e-12) << n;
  }
}

TEST(Zonal, PhongFactorsMatchBruteForce) {
  struct Case {
    double n;
    int l;
  };
  for (const Case c : {Case{0.0, 2}, Case{0.0, 7}, Case{0.5, 200}, Case{1.0, 4}, Case{2.5, 3},
                       Case{10.0, 6}, Case{37.3, 20}, Case{1000.0, 60}, Case{1e6, 200}}) {
    const double recurrence = phong_factors(c.n, c.l)[static_cast<std::size_t>(c.l)];
    EXPECT_NEAR(recurrence, phong_brute_force(c.n, c.l), 1e-9) << "n=" << c.n << " l=" << c.l;
  }
  // Integer n: the factors of the same parity vanish from l = n + 2 on.
  const std::vector<double> f = phong_factors(6.0, 12);
  EXPECT_EQ(f[8], 0.0);
  EXPECT_EQ(f[10], 0.0);
  EXPECT_NE(f[9], 0.0);
  EXPECT_THROW(phong_factors(-1.0, 3), Error);
  EXPECT_THROW(phong_factors(std::nan(""), 3), Error);
}

TEST(Zonal, PhongBandLimitFollowsThreeRootN) {
  // DESIGN.md §4: the factors fall below 0.01 at l ≈ 3√n.
  for (double n : {16.0, 256.0}) {
    const int band = phong_band_limit(n, 0.01);
    EXPECT_NEAR(band, 3.0 * std::sqrt(n), 2.0) << n;
    const std::vector<double> f = phong_factors(n, band + 200);
    EXPECT_GE(std::fabs(f[band]), 0.01);
    for (int l = band + 1; l <= band + 200; ++l) EXPECT_LT(std::fabs(f[l]), 0.01) << l;
  }
  // n = 1 (the clamped cosine / π): the first factor under 0.01 is Λ_3 = 0, within ±2 of 3√1,
  // but Λ_4 = -1/24 and Λ_6 = 1/64 are above it again, so the band to keep is 6.
  const std::vector<double> f1 = phong_factors(1.0, 10);
  int first_below = 0;
  while (std::fabs(f1[first_below]) >= 0.01) ++first_below;
  EXPECT_EQ(first_below, 3);
  EXPECT_EQ(phong_band_limit(1.0, 0.01), 6);
  EXPECT_DOUBLE_EQ(f1[6], 1.0 / 64.0);
  EXPECT_THROW(phong_band_limit(4.0, 0.0), Error);
}

TEST(Zonal, EnergyFractions) {
  // R&H: 99.2% of the clamped cosine's energy in l <= 2; exactly (1 + 4/3 + 5/16) / (8/3).
  EXPECT_NEAR(phong_energy_fraction(1.0, 2), 0.9921875, 1e-14);
  EXPECT_EQ(phong_energy_band(1.0, 0.99), 2);
  // The closed-form total against the quadrature of ∫ f² and against the summed series.
  for (double n : {0.0, 1.0, 3.5, 40.0}) {
    const double pn = n;
    const double quad = funk_hecke_energy(
        [pn](double t) { return t > 0.0 ? (pn + 1.0) / kTwoPi * std::pow(t, pn) : 0.0; }, 200);
    EXPECT_NEAR(quad, phong_energy(n), 1e-10 * phong_energy(n)) << n;
  }
  // n = 40: the series converges fast (factors ~ l^-41.5 past l = n): 400 bands are all of it.
  EXPECT_NEAR(phong_energy_fraction(40.0, 400), 1.0, 1e-12);
  // DESIGN.md §4: 99% of the energy below l ≈ 2.1√n.
  for (double n : {16.0, 64.0, 256.0, 500.0}) {
    EXPECT_NEAR(phong_energy_band(n, 0.99), 2.1 * std::sqrt(n), 2.0) << n;
  }
  EXPECT_THROW(phong_energy_band(4.0, 1.0), Error);
}

}  // namespace
}  // namespace ibl
