// The GGX functions against integrals they must satisfy, by quadrature written out here.
#include "ibl/ggx.h"

#include <gtest/gtest.h>

#include <cmath>

#include "sphere/frame.h"
#include "sphere/sequence.h"

namespace ibl {
namespace {

// int over the hemisphere around +Z of f(w), by the midpoint rule in (theta, phi) with theta
// stretched toward the pole (theta = (pi/2) s^3) so narrow lobes get their share of points.
template <class F>
double hemisphere_integral(F&& f, int nt = 4000, int np = 256) {
  double sum = 0;
  for (int i = 0; i < nt; ++i) {
    const double s = (i + 0.5) / nt;
    const double theta = 0.5 * kPi * s * s * s;
    const double dtheta = 0.5 * kPi * 3.0 * s * s / nt;
    for (int j = 0; j < np; ++j) {
      const double phi = kTwoPi * (j + 0.5) / np;
      const Vec3 w(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
      sum += f(w) * std::sin(theta) * dtheta * (kTwoPi / np);
    }
  }
  return sum;
}

TEST(Ggx, ProjectedMicrofacetAreaIsOne) {
  // int D(h) (n.h) dw_h = 1 (Walter et al. 2007, eq. 4).
  for (double alpha : {0.01, 0.09, 0.25, 0.6, 1.0}) {
    const double s = hemisphere_integral([&](const Vec3& h) { return ggx_d(alpha, h.z) * h.z; });
    EXPECT_NEAR(s, 1.0, 2e-4) << alpha;
  }
}

TEST(Ggx, SmithMaskingConservesProjectedArea) {
  // Heitz 2014, eq. 2: int G1(o) max(0, o.h) D(h) dw_h = cos theta_o: the visible microfacets
  // project to the macro-surface's area. With Smith's G1 = 1 / (1 + Lambda(o)).
  for (double alpha : {0.1, 0.5, 1.0}) {
    for (double theta_o : {0.0, 0.6, 1.2, 1.5}) {
      const Vec3 o(std::sin(theta_o), 0, std::cos(theta_o));
      const double s = hemisphere_integral([&](const Vec3& h) { return std::max(0.0, o.dot(h)) * ggx_d(alpha, h.z); });
      EXPECT_NEAR(ggx_g1(alpha, o.z) * s, o.z, 5e-4) << alpha << " " << theta_o;
    }
  }
  EXPECT_DOUBLE_EQ(ggx_g2(0.3, 1.0, 1.0), 1.0);
  EXPECT_NEAR(ggx_g2(0.3, 0.5, 0.5), 1.0 / (1.0 + 2.0 * ggx_lambda(0.3, 0.5)), 1e-15);
}

TEST(Ggx, ReflectionSamplerHasItsStatedPdf) {
  // The pdf integrates to 1 over the sphere (the part below the horizon included), and the
  // sampler's mean of a test function matches the pdf's integral of it.
  const Vec3 n(0, 0, 1);
  for (double alpha : {0.05, 0.3, 0.8}) {
    for (double theta_o : {0.0, 1.3}) {
      const Vec3 o(std::sin(theta_o), 0, std::cos(theta_o));
      const auto f = [&](const Vec3& l) { return 1.0 + l.x + 2.0 * l.z * l.z; };
      // The sphere as two hemispheres; the pdf is peaked around the mirror direction.
      const Vec3 m = n * (2.0 * o.dot(n)) - o;
      const Frame fr = make_frame(m);
      double total = 0, expect = 0;
      for (const double sign : {1.0, -1.0}) {
        total += hemisphere_integral([&](const Vec3& w) {
          const Vec3 l = fr.to_world(Vec3(w.x, w.y, sign * w.z));
          return pdf_ggx_reflection(alpha, n, o, l);
        }, 2000, 1024);
        expect += hemisphere_integral([&](const Vec3& w) {
          const Vec3 l = fr.to_world(Vec3(w.x, w.y, sign * w.z));
          return pdf_ggx_reflection(alpha, n, o, l) * f(l);
        }, 2000, 1024);
      }
      // The pdf grows without bound toward l = -o (o.h -> 0) for grazing o: the midpoint
      // rule converges slowly there (0.9975 at this resolution, 0.9996 at four times it).
      EXPECT_NEAR(total, 1.0, 4e-3) << alpha << " " << theta_o;
      double mean = 0;
      const int count = 1 << 16;
      for (int i = 0; i < count; ++i) mean += f(sample_ggx_reflection(alpha, n, o, sobol_2d(static_cast<std::uint32_t>(i), 7)));
      EXPECT_NEAR(mean / count, expect, 5e-3 * expect) << alpha << " " << theta_o;
    }
  }
}

TEST(Ggx, SchlickAndTheBrdf) {
  EXPECT_DOUBLE_EQ(schlick_fresnel(0.04, 1.0), 0.04);
  EXPECT_DOUBLE_EQ(schlick_fresnel(0.04, 0.0), 1.0);
  // At normal incidence and reflection, f = D(1) G2 / 4 = 1 / (4 pi alpha^2).
  const Vec3 n(0, 0, 1);
  EXPECT_NEAR(ggx_brdf_no_fresnel(0.2, n, n, n), 1.0 / (4.0 * kPi * 0.04), 1e-12);
  EXPECT_EQ(ggx_brdf_no_fresnel(0.2, n, Vec3(0, 0, -1), n), 0.0);
}

}  // namespace
}  // namespace ibl
