#include "sphere/sampling.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "chi2.h"
#include "sphere/rng.h"

namespace ibl {
namespace {

constexpr int kSamples = 200000;

Vec3 random_unit(Pcg32& rng) {
  const double z = 2.0 * rng.next_double() - 1.0;
  const double phi = kTwoPi * rng.next_double();
  const double r = std::sqrt(1.0 - z * z);
  Vec3 v(r * std::cos(phi), r * std::sin(phi), z);
  return v / v.length();
}

std::vector<Vec3> test_axes() {
  Pcg32 rng(123, 4);
  return {Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 0, 1), Vec3(0, 0, -1), random_unit(rng),
          random_unit(rng)};
}

double degrees(double d) { return d * kPi / 180.0; }

TEST(Sampling, UniformSphereMatchesItsPdf) {
  for (const Vec3& axis : test_axes()) {
    test::DirectionGrid grid;
    grid.axis = axis;
    const test::Chi2Result r = test::chi2_direction_test(
        grid, [](const Vec2& u) { return sample_uniform_sphere(u); },
        [](const Vec3&) { return pdf_uniform_sphere(); }, kSamples, 1,
        1e-4, [](const Vec3& d) { ASSERT_NEAR(d.length(), 1.0, 1e-14); });
    std::cout << "[ measured ] uniform sphere, axis " << axis << ": " << r << "\n";
    EXPECT_TRUE(r.passed()) << r;
  }
  EXPECT_DOUBLE_EQ(pdf_uniform_sphere(), 1.0 / (4.0 * kPi));
}

TEST(Sampling, UniformSphereEndpoints) {
  EXPECT_LT((sample_uniform_sphere(Vec2(0, 0)) - Vec3(0, 0, 1)).length(), 1e-15);
  const Vec3 south = sample_uniform_sphere(Vec2(std::nextafter(1.0, 0.0), 0.5));
  EXPECT_NEAR(south.z, -1.0, 1e-15);
  EXPECT_NEAR(south.length(), 1.0, 1e-15);
}

TEST(Sampling, UniformConeMatchesItsPdfAndStaysInside) {
  std::uint64_t seed = 100;
  for (double alpha_deg : {0.25, 5.0, 30.0, 90.0, 150.0}) {
    const double alpha = degrees(alpha_deg);
    // 1 - cos alpha without cancellation.
    const double extent = 2.0 * std::sin(0.5 * alpha) * std::sin(0.5 * alpha);
    const double cos_alpha = std::cos(alpha);
    for (const Vec3& axis : test_axes()) {
      test::DirectionGrid grid;
      grid.axis = axis;
      grid.u_max = extent;
      double min_dot = 2;
      const test::Chi2Result r = test::chi2_direction_test(
          grid, [&](const Vec2& u) { return sample_uniform_cone(axis, extent, u); },
          [&](const Vec3& d) {
            return d.dot(axis) >= cos_alpha ? pdf_uniform_cone(extent) : 0.0;
          },
          kSamples, ++seed, 1e-4, [&](const Vec3& d) {
            ASSERT_NEAR(d.length(), 1.0, 1e-14);
            min_dot = std::min(min_dot, d.dot(axis));
          });
      std::cout << "[ measured ] cone " << alpha_deg << " deg, axis " << axis << ": " << r << "\n";
      EXPECT_TRUE(r.passed()) << alpha_deg << " deg, axis " << axis << ": " << r;
      EXPECT_GE(min_dot, cos_alpha - 1e-12) << alpha_deg << " deg, axis " << axis;
      // The corners of the unit square.
      for (const Vec2& u : {Vec2(0, 0), Vec2(0, std::nextafter(1.0, 0.0)),
                            Vec2(std::nextafter(1.0, 0.0), std::nextafter(1.0, 0.0)), Vec2(0.5, 1.0)}) {
        const Vec3 d = sample_uniform_cone(axis, extent, u);
        EXPECT_GE(d.dot(axis), cos_alpha - 1e-12) << alpha_deg << " u = " << u;
        EXPECT_NEAR(d.length(), 1.0, 1e-14);
      }
      EXPECT_LT((sample_uniform_cone(axis, extent, Vec2(0.3, 0.0)) - axis).length(), 1e-15);
    }
    EXPECT_NEAR(pdf_uniform_cone(extent) * kTwoPi * extent, 1.0, 1e-15);
  }
}

TEST(Sampling, TinyConeKeepsItsShape) {
  // A sun of 0.25 degrees: 1 - cos theta of the samples is u2 * extent to many digits.
  const double extent = 2.0 * std::pow(std::sin(0.5 * degrees(0.25)), 2);
  const Vec3 axis(0, 0, -1);
  for (double u2 : {0.0, 0.1, 0.5, 0.9, 1.0}) {
    const Vec3 d = sample_uniform_cone(axis, extent, Vec2(0.3, u2));
    const double rho2 = d.x * d.x + d.y * d.y;
    const double one_minus_cos = rho2 / (1.0 - d.z);  // d.z < 0 near -Z: 1 - cos = rho^2/(1 + cos)
    EXPECT_NEAR(one_minus_cos, u2 * extent, 1e-10 * extent) << u2;
  }
}

TEST(Sampling, CosineHemisphereMatchesItsPdf) {
  for (const Vec3& n : test_axes()) {
    test::DirectionGrid grid;
    grid.axis = n;
    grid.u_max = 1.0;  // the hemisphere in fine cells, the other half expects nothing
    const test::Chi2Result r = test::chi2_direction_test(
        grid, [&](const Vec2& u) { return sample_cosine_hemisphere(n, u); },
        [&](const Vec3& d) { return pdf_cosine_hemisphere(d.dot(n)); }, kSamples, 3, 1e-4,
        [&](const Vec3& d) {
          ASSERT_NEAR(d.length(), 1.0, 1e-14);
          ASSERT_GE(d.dot(n), -1e-15);
        });
    std::cout << "[ measured ] cosine hemisphere, n " << n << ": " << r << "\n";
    EXPECT_TRUE(r.passed()) << r;
  }
  EXPECT_EQ(pdf_cosine_hemisphere(-0.5), 0.0);
  EXPECT_DOUBLE_EQ(pdf_cosine_hemisphere(1.0), 1.0 / kPi);
}

// Range of 1 - cos theta holding all but e^-25 of a Phong lobe's mass.
double phong_u_max(double n) { return std::min(1.0, 25.0 / (n + 1.0)); }

TEST(Sampling, PhongLobeMatchesItsPdf) {
  for (double n : {0.0, 1.0, 10.0, 100.0, 1e4}) {
    for (const Vec3& axis : test_axes()) {
      test::DirectionGrid grid;
      grid.axis = axis;
      grid.u_max = phong_u_max(n);
      grid.u_bins = 25;
      const test::Chi2Result r = test::chi2_direction_test(
          grid, [&](const Vec2& u) { return sample_phong_lobe(axis, n, u); },
          [&](const Vec3& d) { return pdf_phong_lobe(d.dot(axis), n); }, kSamples, 4, 1e-4,
          [&](const Vec3& d) {
            ASSERT_NEAR(d.length(), 1.0, 1e-14);
            ASSERT_GE(d.dot(axis), -1e-15);
          });
      std::cout << "[ measured ] Phong n = " << n << ", axis " << axis << ": " << r << "\n";
      EXPECT_TRUE(r.passed()) << "n = " << n << ", axis " << axis << ": " << r;
    }
  }
}

TEST(Sampling, PhongLobeMeanCosineIsTheClosedForm) {
  // E[cos theta] = (n+1)/(n+2), i.e. E[1 - cos theta] = 1/(n+2); 1 - cos measured without
  // cancellation as rho^2 / (1 + cos).
  for (double n : {0.0, 1.0, 10.0, 100.0, 1e4, 1e6}) {
    const Vec3 axis(0, 0, 1);
    Pcg32 rng(5, 5);
    const int count = kSamples;
    double sum = 0, sum2 = 0, sum_cos = 0;
    for (int i = 0; i < count; ++i) {
      const Vec2 u(rng.next_double(), rng.next_double());
      const Vec3 d = sample_phong_lobe(axis, n, u);
      const double omc = (d.x * d.x + d.y * d.y) / (1.0 + d.z);
      sum += omc;
      sum2 += omc * omc;
      sum_cos += d.z;
    }
    const double mean = sum / count;
    const double sigma = std::sqrt((sum2 / count - mean * mean) / count);
    const double expected = 1.0 / (n + 2.0);
    std::cout << "[ measured ] Phong n = " << n << ": mean(1 - cos) = " << mean
              << ", closed form " << expected << ", " << (mean - expected) / sigma << " sigma\n";
    EXPECT_NEAR(mean, expected, 5 * sigma) << n;
    EXPECT_NEAR(sum_cos / count, (n + 1.0) / (n + 2.0), 5 * sigma + 1e-15) << n;
  }
}

TEST(Sampling, PhongExponentZeroIsTheUniformHemisphere) {
  const Vec3 axis(0, 1, 0);
  for (double c : {0.01, 0.5, 1.0}) EXPECT_DOUBLE_EQ(pdf_phong_lobe(c, 0.0), 1.0 / kTwoPi);
  EXPECT_EQ(pdf_phong_lobe(-0.2, 0.0), 0.0);
  EXPECT_EQ(pdf_phong_lobe(-0.2, 10.0), 0.0);
  // cos theta = u2 for n = 0.
  for (double u2 : {0.1, 0.4, 0.8}) EXPECT_NEAR(sample_phong_lobe(axis, 0.0, Vec2(0.2, u2)).y, u2, 1e-14);
}

TEST(Sampling, Chi2TestSeesSmallErrors) {
  // The same machinery must reject a sampler that is slightly off its pdf, else passing
  // means little: Phong n = 10 against the pdf of n = 11, a cone 3% wider than its pdf says,
  // and the cosine sampler against the uniform hemisphere.
  const Vec3 axis(0, 0.6, 0.8);
  test::DirectionGrid grid;
  grid.axis = axis;
  grid.u_max = 1.0;
  const test::Chi2Result phong = test::chi2_direction_test(
      grid, [&](const Vec2& u) { return sample_phong_lobe(axis, 10.0, u); },
      [&](const Vec3& d) { return pdf_phong_lobe(d.dot(axis), 11.0); }, kSamples, 9);
  EXPECT_FALSE(phong.passed()) << phong;
  const test::Chi2Result cosine = test::chi2_direction_test(
      grid, [&](const Vec2& u) { return sample_cosine_hemisphere(axis, u); },
      [&](const Vec3& d) { return pdf_phong_lobe(d.dot(axis), 0.0); }, kSamples, 9);
  EXPECT_FALSE(cosine.passed()) << cosine;
  const double extent = 1.0 - std::cos(degrees(5.0));
  grid.u_max = 1.03 * extent;
  const test::Chi2Result cone = test::chi2_direction_test(
      grid, [&](const Vec2& u) { return sample_uniform_cone(axis, 1.03 * extent, u); },
      [&](const Vec3& d) { return 1.0 - d.dot(axis) <= extent ? pdf_uniform_cone(extent) : 0.0; },
      kSamples, 9);
  EXPECT_FALSE(cone.passed()) << cone;
  std::cout << "[ measured ] wrong samplers: Phong 10 vs 11: " << phong << "\n  cosine vs uniform: "
            << cosine << "\n  cone 3% wide: " << cone << "\n";
}

TEST(Sampling, EveryPdfIntegratesToOne) {
  auto check = [](const char* what, const test::DirectionGrid& grid,
                  const std::function<double(const Vec3&)>& pdf) {
    const double integral = grid.integrate(pdf);
    std::cout << "[ measured ] integral of the " << what << " pdf: " << integral - 1.0 << " off 1\n";
    EXPECT_NEAR(integral, 1.0, 1e-6) << what;
  };
  for (const Vec3& axis : test_axes()) {
    test::DirectionGrid grid;
    grid.axis = axis;
    // The sphere pdf over a grid around another axis than the one it is sampled around.
    check("uniform sphere", grid, [](const Vec3&) { return pdf_uniform_sphere(); });
    grid.u_max = 1.0;
    check("cosine hemisphere", grid, [&](const Vec3& d) { return pdf_cosine_hemisphere(d.dot(axis)); });
    for (double alpha_deg : {0.25, 5.0, 30.0, 90.0, 150.0}) {
      const double extent = 1.0 - std::cos(degrees(alpha_deg));
      grid.u_max = extent;
      check("cone", grid, [&](const Vec3& d) {
        return 1.0 - d.dot(axis) <= extent ? pdf_uniform_cone(extent) : 0.0;
      });
    }
    for (double n : {0.0, 1.0, 10.0, 100.0, 1e4}) {
      grid.u_max = phong_u_max(n);
      grid.u_bins = 25;
      check("Phong", grid, [&](const Vec3& d) { return pdf_phong_lobe(d.dot(axis), n); });
    }
  }
}

}  // namespace
}  // namespace ibl
