// The DFG table (dfg.h) against a brute-force integral over l written out here, its limits,
// and its stated quadrature error.
#include "ibl/dfg.h"

#include <gtest/gtest.h>

#include <cmath>

#include "ibl/error.h"
#include "ibl/ggx.h"
#include "sphere/frame.h"

namespace ibl {
namespace {

// A and B by the midpoint rule over l on the sphere, in a frame around the mirror direction
// (theta stretched toward it, theta = pi s^2) so narrow lobes get their points: the BRDF of
// ggx.h times n.l, split by Schlick's F.
DirectionalAlbedo brute_force(double mu, double roughness) {
  const double alpha = roughness * roughness;
  const Vec3 n(0, 0, 1);
  const Vec3 v(std::sqrt(1.0 - mu * mu), 0, mu);
  const Frame f = make_frame(n * (2.0 * mu) - v);
  const int nt = 3000, np = 1000;
  double a = 0, b = 0;
  for (int i = 0; i < nt; ++i) {
    const double s = (i + 0.5) / nt;
    const double theta = kPi * s * s;
    const double dtheta = kPi * 2.0 * s / nt;
    for (int j = 0; j < np; ++j) {
      const double phi = kTwoPi * (j + 0.5) / np;
      const Vec3 l = f.to_world(Vec3(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)));
      if (l.z <= 0.0) continue;
      const double fr = ggx_brdf_no_fresnel(alpha, n, l, v) * l.z * std::sin(theta) * dtheta * (kTwoPi / np);
      const Vec3 h = (l + v).normalized();
      const double fc = std::pow(1.0 - std::clamp(v.dot(h), 0.0, 1.0), 5.0);
      a += fr * (1.0 - fc);
      b += fr * fc;
    }
  }
  return {a, b};
}

TEST(Dfg, DirectionalAlbedoAgainstBruteForce) {
  for (double r : {0.25, 0.5, 1.0}) {
    for (double mu : {0.1, 0.5, 0.95}) {
      const DirectionalAlbedo q = ggx_directional_albedo(mu, r);
      const DirectionalAlbedo bf = brute_force(mu, r);
      EXPECT_NEAR(q.scale, bf.scale, 2e-3) << "r " << r << " mu " << mu;
      EXPECT_NEAR(q.bias, bf.bias, 1e-3) << "r " << r << " mu " << mu;
    }
  }
}

TEST(Dfg, RoughnessOneAtNormalIncidenceInClosedForm) {
  // r = 1, v = n: D = 1 / pi, Lambda(v) = 0 and G2 = G1(l) = 2 mu_l / (1 + mu_l), so
  // E = (1 / 4pi) int G1 dl = int_0^1 mu / (1 + mu) dmu = 1 - ln 2.
  const DirectionalAlbedo d = ggx_directional_albedo(1.0, 1.0);
  EXPECT_NEAR(d.scale + d.bias, 1.0 - std::log(2.0), 1e-6);
}

TEST(Dfg, SmoothLimitIsTheMirrorsFresnel) {
  // As roughness falls every normal is n: G2 -> 1, v.h -> mu, so A + B -> 1 and B -> (1 - mu)^5.
  for (double mu : {0.3, 0.8}) {
    const DirectionalAlbedo d = ggx_directional_albedo(mu, 0.02);
    EXPECT_NEAR(d.scale + d.bias, 1.0, 2e-3) << mu;
    EXPECT_NEAR(d.bias, std::pow(1.0 - mu, 5.0), 1e-3) << mu;
  }
  // Rough single scattering loses energy, most at grazing view: E falls with roughness.
  EXPECT_GT(ggx_average_albedo(0.2), ggx_average_albedo(0.6));
  EXPECT_GT(ggx_average_albedo(0.6), ggx_average_albedo(1.0));
  EXPECT_NEAR(ggx_average_albedo(0.02), 1.0, 2e-3);
}

TEST(Dfg, TableStatesItsErrorAndReadsItsEntries) {
  const DfgTable t = make_dfg_table(16, 48);
  EXPECT_EQ(t.size, 16);
  EXPECT_LT(t.quadrature_error, 1e-3);
  // The entries against the brute force, at a few texel centres.
  for (int j : {3, 9, 15}) {
    for (int i : {1, 8, 14}) {
      const double mu = (i + 0.5) / 16, r = (j + 0.5) / 16;
      const DirectionalAlbedo bf = brute_force(mu, r);
      const DfgSample s = dfg_lookup(t, mu, r);
      EXPECT_NEAR(s.scale, bf.scale, 2e-3 + t.quadrature_error) << i << "," << j;
      EXPECT_NEAR(s.bias, bf.bias, 1e-3 + t.quadrature_error) << i << "," << j;
    }
  }
  // F0 = 1 compensated reflects everything (Cycles' 1 / E scaling); F0 = 0.04 less than 1.
  const DfgSample s = dfg_lookup(t, 0.4, 0.8);
  EXPECT_NEAR(multiscatter_specular(s, 1.0), 1.0, 1e-12);
  EXPECT_LT(multiscatter_specular(s, 1.0, false), 0.95);
  EXPECT_GT(multiscatter_specular(s, 0.04), multiscatter_specular(s, 0.04, false));
  const EnvMap img = dfg_image(t);
  EXPECT_EQ(img.width(), 16);
  EXPECT_EQ(img.height(), 16);
  EXPECT_FLOAT_EQ(img.at(5, 7)[0], t.scale[7 * 16 + 5]);
  EXPECT_THROW(make_dfg_table(1), Error);
  EXPECT_THROW(make_dfg_table(32, 4), Error);
}

}  // namespace
}  // namespace ibl
