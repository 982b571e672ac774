// The split-sum GGX kernel (ggx_kernel.h) against what it is derived from: D(h) t / 4 with
// n = v = r, normalised by quadrature here; Karis's sampled estimator; the diffuse kernel
// at roughness 1; and general Funk-Hecke quadrature.
#include "prefilter/ggx_kernel.h"

#include <gtest/gtest.h>

#include <cmath>

#include "ibl/ggx.h"
#include "ibl/error.h"
#include "ibl/lobe.h"
#include "prefilter/zonal.h"
#include "sphere/frame.h"
#include "sphere/sequence.h"

namespace ibl {
namespace {

// D(h) t / 4 for t = r.l, written from ggx.h's D with n.h = sqrt((1 + t) / 2).
double unnormalised(double alpha, double t) {
  return t > 0.0 ? ggx_d(alpha, std::sqrt(0.5 * (1.0 + t))) * t / 4.0 : 0.0;
}

// 2 pi int_{t0}^{1} f(t) dt by the midpoint rule in theta with theta = theta_max s^3.
template <class F>
double zonal_integral(F&& f, double theta_max = 0.5 * kPi, int n = 400000) {
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    const double s = (i + 0.5) / n;
    const double theta = theta_max * s * s * s;
    sum += f(std::cos(theta)) * std::sin(theta) * theta_max * 3.0 * s * s / n;
  }
  return kTwoPi * sum;
}

TEST(GgxKernel, NormalisedAgainstQuadrature) {
  for (double r : {0.02, 0.05, 0.1, 0.3, 0.7, 0.99, 0.995, 1.0}) {
    const double alpha = r * r;
    const GgxKernel k(alpha);
    const double norm = zonal_integral([&](double t) { return unnormalised(alpha, t); });
    for (double t : {1.0, 0.9999, 0.99, 0.9, 0.5, 0.1}) {
      EXPECT_NEAR(k.at(t), unnormalised(alpha, t) / norm, 2e-4 * k.at(t)) << r << " " << t;
      EXPECT_NEAR(k.shape(t), k.at(t) / k.peak(), 1e-12 * std::max(1.0, k.shape(t))) << r << " " << t;
    }
    EXPECT_EQ(k.at(0.0), 0.0);
    EXPECT_EQ(k.at(-0.5), 0.0);
  }
}

TEST(GgxKernel, RoughnessOneIsTheDiffuseKernel) {
  const Lobe g = Lobe::ggx(1.0), d = Lobe::diffuse();
  for (double t : {1.0, 0.7, 0.2, 0.01}) EXPECT_NEAR(g.kernel(t), d.kernel(t), 1e-12);
  const std::vector<double> f = g.band_factors(12), e = irradiance_factors(12);
  for (int l = 0; l <= 12; ++l) EXPECT_NEAR(f[l], e[l], 1e-9) << l;
  EXPECT_DOUBLE_EQ(g.exponent, 1.0);
}

TEST(GgxKernel, WeightOutsideAConeAndItsInverse) {
  for (double r : {0.05, 0.2, 0.5, 0.99}) {
    const double alpha = r * r;
    const GgxKernel k(alpha);
    for (double theta_c : {0.01, 0.1, 0.5, 1.2}) {
      const double inside = zonal_integral([&](double t) { return k.at(t); }, theta_c);
      EXPECT_NEAR(k.outside(1.0 - std::cos(theta_c)), 1.0 - inside, 2e-5) << r << " " << theta_c;
    }
    for (double fraction : {0.5, 1e-2, 1e-5}) {
      const double omc = k.support_one_minus_cos(fraction);
      EXPECT_NEAR(k.outside(omc), fraction, 1e-6 * fraction + 1e-13) << r << " " << fraction;
    }
  }
  // The tail: a roughness 0.1 lobe keeps 1.3% of its weight beyond 10 degrees; a Phong lobe
  // of the same peak keeps none.
  const Lobe g = Lobe::ggx(0.1);
  EXPECT_NEAR(g.weight_outside(1.0 - std::cos(10.0 * kPi / 180.0)), 0.0128, 0.001);
  EXPECT_LT(Lobe::phong(g.exponent).weight_outside(1.0 - std::cos(10.0 * kPi / 180.0)), 1e-30);
}

TEST(GgxKernel, FactorsAgainstGeneralQuadrature) {
  for (double r : {0.3, 0.5, 0.8}) {
    const GgxKernel k(r * r);
    const std::vector<double> f = k.factors(40);
    const std::vector<double> g = funk_hecke_factors([&](double t) { return k.at(t); }, 40, 2000);
    EXPECT_NEAR(f[0], 1.0, 1e-10) << r;  // the closed-form normalisation
    for (int l = 0; l <= 40; ++l) EXPECT_NEAR(f[l], g[l], 1e-9) << r << " band " << l;
  }
  // A narrow lobe (roughness 0.1): Lambda_1 = E[t] exactly (P_1(t) = t), the mean pulled
  // well below 1 - 1/(n + 2) of the Phong lobe of the same peak by the tail; and the band
  // limit holds.
  const GgxKernel narrow(0.01);
  const std::vector<double> f = narrow.factors(600);
  EXPECT_NEAR(f[0], 1.0, 1e-9);
  const double mean_t = zonal_integral([&](double t) { return t * narrow.at(t); });
  EXPECT_NEAR(f[1], mean_t, 1e-6);
  EXPECT_LT(f[1], 1.0 - 1.0 / (1e4 + 2.0) - 1e-3);
  const int band = narrow.band_limit(1e-3, 2048);
  for (int l = band + 1; l <= 600; ++l) EXPECT_LT(std::fabs(f[l]), 1e-3) << l;
  EXPECT_GE(std::fabs(f[band]), 1e-3);
}

TEST(GgxKernel, KarisEstimatorConvergesToTheKernel) {
  // Karis 2013's prefilter: l sampled through D about n = v = r, each weighted by n.l, the
  // sum divided by the sum of weights. For the map L(w) = P_2(w.z) the convolution is
  // Lambda_2 P_2(r.z) (Funk-Hecke): the estimator must converge to the kernel's factor.
  for (double rough : {0.25, 0.5, 0.8}) {
    const double alpha = rough * rough;
    const GgxKernel k(alpha);
    const double lambda2 = k.factors(2)[2];
    for (double theta_r : {0.0, 0.8, 1.4}) {
      const Vec3 r(std::sin(theta_r), 0, std::cos(theta_r));
      double acc = 0, wsum = 0;
      for (int i = 0; i < (1 << 18); ++i) {
        const Vec3 l = sample_ggx_reflection(alpha, r, r, sobol_2d(static_cast<std::uint32_t>(i), 3));
        const double w = r.dot(l);
        if (w <= 0.0) continue;
        acc += w * 0.5 * (3.0 * l.z * l.z - 1.0);
        wsum += w;
      }
      const double expect = lambda2 * 0.5 * (3.0 * r.z * r.z - 1.0);
      EXPECT_NEAR(acc / wsum, expect, 2e-3) << rough << " " << theta_r;
    }
  }
}

TEST(GgxKernel, LobeValidationAndNames) {
  EXPECT_THROW(Lobe::ggx(0.0), Error);
  EXPECT_THROW(Lobe::ggx(0.01), Error);
  EXPECT_THROW(Lobe::ggx(1.5), Error);
  EXPECT_THROW(Lobe::ggx(std::nan("")), Error);
  EXPECT_EQ(Lobe::ggx(0.3).name(), "ggx_0.3");
  EXPECT_EQ(Lobe::ggx(1.0).name(), "ggx_1");
  EXPECT_NEAR(Lobe::ggx(0.1).exponent, 1e4, 1e-6);
  EXPECT_THROW(GgxKernel(0.0), Error);
}

}  // namespace
}  // namespace ibl
