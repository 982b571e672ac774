// The error model (readback_model.h) against a brute force: a real EnvMap holding a point's
// kernel at its texel centres, read back by EnvMap::lookup at thousands of random probes.
#include "prefilter/readback_model.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "ibl/envmap.h"
#include "ibl/equirect.h"
#include "sphere/rng.h"
#include "sphere/sampling.h"

namespace ibl {
namespace {

// The largest |lookup - k| / k(1) of a width-wide map of a point at s, over random probes
// in a cone around s (out to three lobe radii or four texels) and, for lobes with a kink,
// within two texels of its horizon.
double brute_force_error(const Lobe& lobe, int width, const Vec3& s) {
  const int height = width / 2;
  EnvMap map(width, height, Convention::kBlender);
  const double k1 = lobe.kernel(1.0);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const float v = static_cast<float>(lobe.kernel(map.texel_direction(x, y).dot(s)) / k1);
      map.set(x, y, Rgb(v, v, v));
    }
  }
  Pcg32 rng(5, 11);
  const double texel = kPi / height;
  const double reach = std::max(4.0 * texel, 3.0 * lobe.angular_radius());
  double worst = 0;
  for (int i = 0; i < 40000; ++i) {
    const Vec3 r = sample_uniform_cone(s, 1.0 - std::cos(std::min(kPi, reach)), Vec2(rng.next_double(), rng.next_double()));
    worst = std::max(worst, std::fabs(luminance(map.lookup(r)) - lobe.kernel(r.dot(s)) / k1));
  }
  if (lobe.exponent < 4.0) {
    for (int i = 0; i < 40000; ++i) {
      Vec3 r = sample_uniform_sphere(Vec2(rng.next_double(), rng.next_double()));
      const double t = r.dot(s);
      if (std::fabs(t) > 2.0 * texel) continue;
      worst = std::max(worst, std::fabs(luminance(map.lookup(r)) - lobe.kernel(t) / k1));
    }
  }
  return worst;
}

// The model takes the worse of the point's own placement and the one half a texel off in
// both axes; the brute force checks the placement it is given, so both are given.
Vec3 corner_of(const Vec3& s, int width) {
  const Vec2 st = direction_to_image(Convention::kBlender, s);
  const int height = width / 2;
  return image_to_direction(Convention::kBlender, std::round(st.x * width) / width,
                            std::clamp(std::round(st.y * height) / height, 0.0, 1.0));
}

void expect_model_matches(const Lobe& lobe, int width, double elevation_deg, double azimuth) {
  const double e = elevation_deg * kPi / 180.0;
  const Vec3 s = image_to_direction(Convention::kBlender, azimuth, 0.5 - e / kPi);
  const double brute = std::max(brute_force_error(lobe, width, s), brute_force_error(lobe, width, corner_of(s, width)));
  const double model = point_readback_error(lobe, Convention::kBlender, width, width / 2, s);
  // Both read the same function by the same rule, at different probes: the model's grid of
  // quarter texels finds the mid-texel maxima that 40,000 random points come within ~3% of.
  EXPECT_GE(model, 0.9 * brute) << lobe.name() << " at " << width << " wide, " << elevation_deg << " deg";
  EXPECT_LE(model, 1.05 * brute) << lobe.name() << " at " << width << " wide, " << elevation_deg << " deg";
}

TEST(ReadbackModel, PhongOnTheEquator) { expect_model_matches(Lobe::phong(64), 256, 0.0, 0.3); }
TEST(ReadbackModel, NarrowPhongAt60Degrees) { expect_model_matches(Lobe::phong(2048), 1024, 60.0, 0.41); }
TEST(ReadbackModel, PhongInThePoleCap) { expect_model_matches(Lobe::phong(645), 512, 89.8, 0.2); }
TEST(ReadbackModel, PhongOnTheSeam) { expect_model_matches(Lobe::phong(203), 512, 20.0, 0.0005); }
TEST(ReadbackModel, DiffuseKinkAt30Degrees) { expect_model_matches(Lobe::diffuse(), 128, 30.0, 0.7); }

// Linear interpolation across the kink of max(0, t) errs by h / 4 of the slope when the kink
// falls midway between two samples h apart: on the equator's meridian crossing, h = pi / H.
TEST(ReadbackModel, DiffuseKinkIsAQuarterTexel) {
  const int width = 256;
  const double h = kPi / (width / 2);
  const Vec3 s = image_to_direction(Convention::kBlender, 0.25, 0.5);  // on the equator
  const double model = point_readback_error(Lobe::diffuse(), Convention::kBlender, width, width / 2, s);
  EXPECT_GT(model, 0.9 * h / 4.0);
  EXPECT_LT(model, 1.6 * h / 4.0);  // bilinear: up to the kink's error along both axes
}

TEST(ReadbackModel, ClustersMergeNeighboursAndKeepPower) {
  const int w = 64, h = 32;
  const Rgb none(0, 0, 0);
  std::vector<Spot> spots{{10, 10, Rgb(4, 4, 4), none, none}, {11, 10, Rgb(2, 2, 2), none, none},
                          {40, 20, Rgb(1, 1, 1), none, none}};
  const auto clusters = spot_clusters(spots, w, h, Convention::kBlender, 0.15, 8);
  ASSERT_EQ(clusters.size(), 2u);
  const double p0 = 4 * texel_solid_angle(w, h, 10), p1 = 2 * texel_solid_angle(w, h, 10);
  EXPECT_NEAR(clusters[0].power, p0 + p1, 1e-9);
  EXPECT_NEAR(clusters[1].power, texel_solid_angle(w, h, 20), 1e-9);
  // The merged point lies between its two texels, at the power-weighted mean direction.
  const Vec3 a = texel_direction(Convention::kBlender, w, h, 10, 10);
  const Vec3 b = texel_direction(Convention::kBlender, w, h, 11, 10);
  EXPECT_NEAR(clusters[0].dir.dot((a * p0 + b * p1).normalized()), 1.0, 1e-12);
  EXPECT_EQ(spot_clusters(spots, w, h, Convention::kBlender, 0.15, 1).size(), 1u);
}

}  // namespace
}  // namespace ibl
