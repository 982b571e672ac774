#include "sphere/frame.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sphere/rng.h"

namespace ibl {
namespace {

// Largest deviation from an orthonormal right-handed frame with n as its third axis.
double frame_error(const Frame& f, const Vec3& n) {
  double e = 0;
  e = std::max(e, std::fabs(f.t.length() - 1.0));
  e = std::max(e, std::fabs(f.b.length() - 1.0));
  e = std::max(e, std::fabs(f.t.dot(f.b)));
  e = std::max(e, std::fabs(f.t.dot(n)));
  e = std::max(e, std::fabs(f.b.dot(n)));
  e = std::max(e, (f.t.cross(f.b) - n).length());  // right-handed: t x b = n
  e = std::max(e, (f.n - n).length());
  return e;
}

std::vector<Vec3> test_axes() {
  std::vector<Vec3> axes = {Vec3(1, 0, 0), Vec3(-1, 0, 0), Vec3(0, 1, 0),
                            Vec3(0, -1, 0), Vec3(0, 0, 1),  Vec3(0, 0, -1),
                            Vec3(1, 0, -0.0), Vec3(0, -1, -0.0)};
  // Close to -Z, where 1 / (1 + z) of the original Frisvad frame blows up, and to +Z.
  for (int k = 1; k <= 15; ++k) {
    for (double sz : {-1.0, 1.0}) {
      const double z = sz * (1.0 - std::pow(10.0, -k));
      const double r = std::sqrt((1.0 - std::fabs(z)) * (1.0 + std::fabs(z)));
      for (int j = 0; j < 8; ++j) {
        const double phi = kTwoPi * j / 8 + 0.1;
        Vec3 n(r * std::cos(phi), r * std::sin(phi), z);
        axes.push_back(n / n.length());
      }
    }
  }
  return axes;
}

TEST(Frame, OrthonormalAndRightHandedForRandomDirections) {
  Pcg32 rng(31, 1);
  double worst = 0;
  for (int i = 0; i < 100000; ++i) {
    const double z = 2.0 * rng.next_double() - 1.0;
    const double phi = kTwoPi * rng.next_double();
    const double r = std::sqrt(1.0 - z * z);
    Vec3 n(r * std::cos(phi), r * std::sin(phi), z);
    n /= n.length();
    const double e = frame_error(make_frame(n), n);
    worst = std::max(worst, e);
    ASSERT_LT(e, 1e-6) << n;
  }
  std::cout << "[ measured ] make_frame, 1e5 random unit directions: max orthonormality error "
            << worst << "\n";
  EXPECT_LT(worst, 1e-12);
}

TEST(Frame, OrthonormalAndRightHandedOnAxesAndNearMinusZ) {
  double worst = 0;
  for (const Vec3& n : test_axes()) {
    const Frame f = make_frame(n);
    const double e = frame_error(f, n);
    worst = std::max(worst, e);
    EXPECT_TRUE(std::isfinite(f.t.x + f.t.y + f.t.z + f.b.x + f.b.y + f.b.z)) << n;
    EXPECT_LT(e, 1e-6) << n;
    EXPECT_LT(e, 1e-12) << n;
  }
  std::cout << "[ measured ] make_frame, axes and |z| = 1 - 1e-k: max orthonormality error "
            << worst << "\n";
}

TEST(Frame, ToLocalInvertsToWorld) {
  Pcg32 rng(2, 2);
  for (const Vec3& n : test_axes()) {
    const Frame f = make_frame(n);
    EXPECT_LT((f.to_world(Vec3(0, 0, 1)) - n).length(), 1e-15);
    for (int i = 0; i < 20; ++i) {
      const Vec3 v(rng.next_double() - 0.5, rng.next_double() - 0.5, rng.next_double() - 0.5);
      EXPECT_LT((f.to_local(f.to_world(v)) - v).length(), 1e-14);
      EXPECT_LT((f.to_world(f.to_local(v)) - v).length(), 1e-14);
    }
  }
}

TEST(Frame, SeedFrameIsDegenerateOnTheXAxisWhereMakeFrameIsNot) {
  // The seed's shader: o1 = normalize(vec3(0, -d.z, d.y)), o2 = cross(d, o1).
  for (double sx : {1.0, -1.0}) {
    const Vec3 d(sx, 0, 0);
    const Vec3 raw(0, -d.z, d.y);
    const double len = raw.length();
    EXPECT_EQ(len, 0.0);
    const Vec3 o1 = raw / len;  // what normalize() does: 0 / 0
    EXPECT_FALSE(std::isfinite(o1.x) && std::isfinite(o1.y) && std::isfinite(o1.z));
    const Frame f = make_frame(d);
    EXPECT_LT(frame_error(f, d), 1e-15);
  }
}

}  // namespace
}  // namespace ibl
