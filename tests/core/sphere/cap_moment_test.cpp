// The caps' and lenses' first moments (sphere/cap_moment.h) against a brute-force sum over a
// fine equal-area grid of the sphere.
#include "sphere/cap_moment.h"

#include <gtest/gtest.h>

#include <cmath>

#include "sphere/rng.h"

namespace ibl {
namespace {

// integral over A n B of w dw (moment) and of dw (area) by midpoint sums on an n x 2n grid
// in (cos theta, phi).
struct BruteLens {
  Vec3 moment{0, 0, 0};
  double area = 0;
};

BruteLens brute_lens_sums(const Vec3& ca, double a, const Vec3& cb, double b, int n) {
  BruteLens sum;
  const double cos_a = std::cos(a), cos_b = std::cos(b);
  const double dz = 2.0 / n, dphi = kPi / n, dw = dz * dphi;
  for (int i = 0; i < n; ++i) {
    const double z = -1 + (i + 0.5) * dz, r = std::sqrt(1 - z * z);
    for (int j = 0; j < 2 * n; ++j) {
      const double phi = (j + 0.5) * dphi;
      const Vec3 w(r * std::cos(phi), r * std::sin(phi), z);
      if (w.dot(ca) >= cos_a && w.dot(cb) >= cos_b) {
        sum.moment += w * dw;
        sum.area += dw;
      }
    }
  }
  return sum;
}

Vec3 brute_lens(const Vec3& ca, double a, const Vec3& cb, double b, int n) {
  return brute_lens_sums(ca, a, cb, b, n).moment;
}

Vec3 random_unit(Pcg32& rng) {
  const double z = 2 * rng.next_double() - 1, phi = kTwoPi * rng.next_double(), r = std::sqrt(1 - z * z);
  return Vec3(r * std::cos(phi), r * std::sin(phi), z);
}

TEST(CapMoment, CapIsPiSinSquaredAlongItsAxis) {
  const Vec3 c = Vec3(0.3, -0.5, 0.8).normalized();
  const Vec3 brute = brute_lens(c, 0.4, c, 0.4, 1500);
  const Vec3 m = cap_moment(c, 0.4);
  EXPECT_NEAR((m - brute).length(), 0.0, 2e-4);
  EXPECT_NEAR(m.length(), kPi * std::sin(0.4) * std::sin(0.4), 1e-12);
}

// Two random caps: half-angles 0.05 to 0.65, b's axis within 1.2 (a + b) of a's, so that
// most draws overlap.
struct CapPair {
  Vec3 ca, cb;
  double a, b, g;
};

CapPair random_caps(Pcg32& rng) {
  CapPair p;
  p.ca = random_unit(rng);
  p.a = 0.05 + 0.6 * rng.next_double();
  p.b = 0.05 + 0.6 * rng.next_double();
  const Vec3 off = random_unit(rng);
  const Vec3 side = (off - p.ca * off.dot(p.ca)).normalized();
  p.g = 1.2 * (p.a + p.b) * rng.next_double();
  p.cb = p.ca * std::cos(p.g) + side * std::sin(p.g);
  return p;
}

TEST(CapMoment, LensAgainstBruteForce) {
  Pcg32 rng(5);
  int overlapping = 0;
  for (int k = 0; k < 24; ++k) {
    const auto [ca, cb, a, b, g] = random_caps(rng);
    const Vec3 want = brute_lens(ca, a, cb, b, 1200);
    const Vec3 got = lens_moment(ca, a, cb, b);
    if (want.length() > 0) ++overlapping;
    // The grid's error is about its cell (3e-6 sr) times the boundary's length in cells.
    EXPECT_NEAR((got - want).length(), 0.0, 3e-4 + 2e-3 * want.length())
        << "a " << a << " b " << b << " g " << g << " got " << got.x << "," << got.y << "," << got.z
        << " want " << want.x << "," << want.y << "," << want.z;
    // Symmetric in its two caps.
    EXPECT_NEAR((lens_moment(cb, b, ca, a) - got).length(), 0.0, 1e-12);
  }
  EXPECT_GT(overlapping, 12);
}

TEST(CapMoment, ContainedAndDisjointCaps) {
  const Vec3 z(0, 0, 1), x(1, 0, 0);
  EXPECT_EQ(lens_moment(z, 0.3, x, 0.4).length(), 0.0);  // 90 degrees apart
  const Vec3 near_z = Vec3(0.05, 0, 1).normalized();
  EXPECT_NEAR((lens_moment(z, 0.5, near_z, 0.1) - cap_moment(near_z, 0.1)).length(), 0.0, 1e-15);
  EXPECT_NEAR((lens_moment(near_z, 0.1, z, 0.5) - cap_moment(near_z, 0.1)).length(), 0.0, 1e-15);
  EXPECT_EQ(lens_moment(z, 0.0, z, 0.5).length(), 0.0);  // a point has no area
}

// Two disks of radii r1, r2 whose centres are d apart, in the plane (the lens of two small
// caps up to their spherical excess, a relative O(a^2)).
double planar_lens_area(double r1, double r2, double d) {
  if (d >= r1 + r2) return 0;
  if (d <= std::abs(r1 - r2)) return kPi * std::min(r1, r2) * std::min(r1, r2);
  const double x = (d * d + r1 * r1 - r2 * r2) / (2 * d);  // the chord's distance from centre 1
  return r1 * r1 * std::acos(x / r1) - x * std::sqrt(r1 * r1 - x * x) +
         r2 * r2 * std::acos((d - x) / r2) - (d - x) * std::sqrt(r2 * r2 - (d - x) * (d - x));
}

TEST(CapMoment, LensSolidAngleAgainstBruteForce) {
  Pcg32 rng(11);
  int overlapping = 0;
  for (int k = 0; k < 24; ++k) {
    const auto [ca, cb, a, b, g] = random_caps(rng);
    const double want = brute_lens_sums(ca, a, cb, b, 1200).area;
    const double got = lens_solid_angle(ca, a, cb, b);
    if (want > 0) ++overlapping;
    EXPECT_NEAR(got, want, 3e-4 + 2e-3 * want) << "a " << a << " b " << b << " g " << g;
    EXPECT_NEAR(lens_solid_angle(cb, b, ca, a), got, 1e-12);
    // Never more than either cap, and the moment's length never more than the area.
    EXPECT_LE(got, std::min(cap_solid_angle(a), cap_solid_angle(b)) + 1e-15);
    EXPECT_LE(lens_moment(ca, a, cb, b).length(), got + 1e-12);
  }
  EXPECT_GT(overlapping, 12);
}

TEST(CapMoment, TinyLensesAreThePlaneDisksOverlap) {
  // A texel (0.2 degrees) against a pixel's footprint (0.05 to 0.6 degrees), the sizes the
  // tracer's footprints meet: no cancellation in the closed form.
  const Vec3 ca = Vec3(0.2, 0.7, -0.4).normalized();
  const Vec3 side = Vec3(1, 0, 0).cross(ca).normalized();
  const double a = 0.0035;
  for (double b : {0.0009, 0.004, 0.01}) {
    for (double f : {0.0, 0.3, 0.7, 0.95, 1.1}) {
      const double g = f * (a + b);
      const Vec3 cb = ca * std::cos(g) + side * std::sin(g);
      const double want = planar_lens_area(a, b, g);
      EXPECT_NEAR(lens_solid_angle(ca, a, cb, b), want, 1e-4 * want + 1e-14) << "b " << b << " f " << f;
    }
  }
}

}  // namespace
}  // namespace ibl
