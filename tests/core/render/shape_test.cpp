// Analytic shapes, the Mandelbulb's sphere tracing, and the display transforms.
#include "ibl/shape.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "render/display.h"
#include "ibl/error.h"
#include "render/mandelbulb.h"
#include "sphere/rng.h"

namespace ibl {
namespace {

TEST(Shape, SphereHitsFromOutsideAndInside) {
  const SphereShape s(Sphere{Vec3(0, 0, 0), 2});
  SurfaceHit h;
  ASSERT_TRUE(s.intersect(Ray{Vec3(0, -10, 0), Vec3(0, 1, 0)}, 0, 100, &h));
  EXPECT_DOUBLE_EQ(h.t, 8);
  EXPECT_DOUBLE_EQ(h.normal.y, -1);
  ASSERT_TRUE(s.intersect(Ray{Vec3(0, 0, 0), Vec3(0, 1, 0)}, 0, 100, &h));  // from inside
  EXPECT_DOUBLE_EQ(h.t, 2);
  EXPECT_DOUBLE_EQ(h.normal.y, -1);  // facing the ray
  EXPECT_FALSE(s.intersect(Ray{Vec3(0, -10, 0), Vec3(0, 1, 0)}, 0, 7.9, &h));
  EXPECT_FALSE(s.intersect(Ray{Vec3(0, -10, 3), Vec3(0, 1, 0)}, 0, 100, &h));
  EXPECT_THROW(SphereShape(Sphere{Vec3(0, 0, 0), 0}), Error);
}

TEST(Shape, BoxNormalIsTheFaceHit) {
  const BoxShape b(Box{Vec3(-1, -1, 0), Vec3(1, 1, 3)});
  SurfaceHit h;
  ASSERT_TRUE(b.intersect(Ray{Vec3(0.3, 0.2, 10), Vec3(0, 0, -1)}, 0, 100, &h));
  EXPECT_DOUBLE_EQ(h.t, 7);
  EXPECT_EQ(h.normal, Vec3(0, 0, 1));
  ASSERT_TRUE(b.intersect(Ray{Vec3(-5, 0.5, 1), Vec3(1, 0, 0)}, 0, 100, &h));
  EXPECT_EQ(h.normal, Vec3(-1, 0, 0));
  EXPECT_THROW(BoxShape(Box{Vec3(1, 0, 0), Vec3(0, 1, 1)}), Error);
}

TEST(Shape, PlaneIsTwoSidedAndOptionallyBounded) {
  const PlaneShape p(Vec3(0, 0, 1), Vec3(0, 0, 2), 0.5);
  SurfaceHit h;
  ASSERT_TRUE(p.intersect(Ray{Vec3(0.1, 0.1, 3), Vec3(0, 0, -1)}, 0, 100, &h));
  EXPECT_DOUBLE_EQ(h.t, 2);
  EXPECT_EQ(h.normal, Vec3(0, 0, 1));
  ASSERT_TRUE(p.intersect(Ray{Vec3(0.1, 0.1, -3), Vec3(0, 0, 1)}, 0, 100, &h));
  EXPECT_EQ(h.normal, Vec3(0, 0, -1));
  EXPECT_FALSE(p.intersect(Ray{Vec3(2, 0, 3), Vec3(0, 0, -1)}, 0, 100, &h));  // outside the square
  EXPECT_FALSE(p.intersect(Ray{Vec3(0, 0, 3), Vec3(1, 0, 0)}, 0, 100, &h));   // parallel
  EXPECT_THROW(PlaneShape(Vec3(0, 0, 0), Vec3(0, 0, 0)), Error);
}

// The estimate in the spherical (trigonometric) form, written out here as the reference for the
// library's polynomial form of integer powers.
double trigonometric_estimate(double p, int iterations, double bailout, const Vec3& q) {
  Vec3 z = q;
  double dr = 1, r = z.length();
  for (int i = 0; i < iterations && r <= bailout; ++i) {
    const double theta = std::acos(std::clamp(z.z / r, -1.0, 1.0)), phi = std::atan2(z.y, z.x);
    dr = p * std::pow(r, p - 1) * dr + 1;
    z = Vec3(std::sin(p * theta) * std::cos(p * phi), std::sin(p * theta) * std::sin(p * phi), std::cos(p * theta)) *
            std::pow(r, p) + q;
    r = z.length();
  }
  return 0.5 * std::log(r) * r / dr;
}

TEST(Mandelbulb, PolynomialFormIsTheTrigonometricOne) {
  // Points from far outside to the surface (a ray's march toward the set): the orbits that
  // stay near |z| ~ 1 longest amplify rounding by ~p a step, so the tolerance grows as the
  // estimate falls.
  Pcg32 rng(4);
  int near = 0;
  for (double power : {2.0, 3.0, 8.0}) {
    MandelbulbParams p;
    p.power = power;
    for (int k = 0; k < 400; ++k) {
      const double z = 2 * rng.next_double() - 1, phi = kTwoPi * rng.next_double(), rho = std::sqrt(1 - z * z);
      const Vec3 dir(rho * std::cos(phi), rho * std::sin(phi), z);
      const Vec3 q = dir * (0.5 + 1.5 * rng.next_double());
      const double want = trigonometric_estimate(power, p.iterations, p.bailout, q);
      const double got = mandelbulb_distance(p, q);
      if (want < 0.01) ++near;
      EXPECT_NEAR(got, want, 1e-9 * std::abs(want) + 1e-7 * std::max(0.0, 0.01 - want) + 1e-15)
          << "power " << power << " at " << q.x << "," << q.y << "," << q.z;
    }
  }
  EXPECT_GT(near, 20);
  // A fractional power keeps the trigonometric form itself.
  MandelbulbParams f;
  f.power = 7.5;
  const Vec3 q(0.3, -0.7, 0.5);
  EXPECT_NEAR(mandelbulb_distance(f, q), trigonometric_estimate(7.5, f.iterations, f.bailout, q), 1e-15);
}

TEST(Mandelbulb, EstimateIsPositiveOutsideAndTheTraceStopsOnTheSurface) {
  MandelbulbParams p;
  p.center = Vec3(0, 0, 1);
  p.scale = 0.5;
  const MandelbulbShape bulb(p);
  // Far outside the estimate is about the distance to a set of radius ~1.
  EXPECT_GT(mandelbulb_distance(p, Vec3(3, 0, 0)), 1.0);
  EXPECT_LT(mandelbulb_distance(p, Vec3(0, 0, 0)), 1e-6);  // the origin is in the set
  SurfaceHit h;
  const Ray ray{Vec3(0, -5, 1), Vec3(0, 1, 0)};
  ASSERT_TRUE(bulb.intersect(ray, 0, 100, &h));
  // The hit lies on the surface: the estimate there is below the threshold, and it is inside
  // the bounding sphere (radius 1.5 scale) and outside the inner core (|q| > 0.5).
  const Vec3 q = (ray.origin + ray.direction * h.t - p.center) / p.scale;
  EXPECT_LT(mandelbulb_distance(p, q), p.epsilon);
  EXPECT_LT(q.length(), 1.5);
  EXPECT_GT(q.length(), 0.5);
  EXPECT_LT(h.normal.dot(ray.direction), 0);
  EXPECT_NEAR(h.normal.length(), 1.0, 1e-12);
  // A ray leaving from just above the hit along the normal escapes or hits elsewhere, never
  // at t ~ 0.
  SurfaceHit h2;
  const Vec3 start = ray.origin + ray.direction * h.t + h.normal * h.offset;
  if (bulb.intersect(Ray{start, h.normal}, 0, 100, &h2)) {
    EXPECT_GT(h2.t, h.offset);
  }
  EXPECT_FALSE(bulb.intersect(Ray{Vec3(0, -5, 3), Vec3(0, 1, 0)}, 0, 100, &h));  // above it
  p.epsilon = 0;
  EXPECT_THROW(MandelbulbShape{p}, Error);
}

TEST(Display, TonemapsAndSrgbEncoding) {
  EXPECT_EQ(srgb_encode(0), 0);
  EXPECT_EQ(srgb_encode(1), 255);
  EXPECT_EQ(srgb_encode(0.5), 188);        // 1.055 * 0.5^(1/2.4) - 0.055 = 0.7354
  EXPECT_EQ(srgb_encode(0.002), 7);        // the linear segment: 12.92 * 0.002 * 255 = 6.6
  EXPECT_EQ(srgb_encode(std::nan("")), 0);
  EXPECT_DOUBLE_EQ(tonemap_value(Tonemap::kReinhard, 1), 0.5);
  EXPECT_DOUBLE_EQ(tonemap_value(Tonemap::kClamp, 7), 1);
  EXPECT_NEAR(tonemap_value(Tonemap::kAces, 1e9), 1.0, 1e-6);
  EXPECT_EQ(tonemap_value(Tonemap::kAces, -1), 0);
  for (double x = 0.01; x < 100; x *= 1.5) {  // monotone
    EXPECT_LT(tonemap_value(Tonemap::kAces, x), tonemap_value(Tonemap::kAces, x * 1.5) + 1e-12);
  }
  EXPECT_EQ(parse_tonemap("reinhard"), Tonemap::kReinhard);
  EXPECT_THROW(parse_tonemap("filmic"), Error);
}

}  // namespace
}  // namespace ibl
