#include "ibl/occlusion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "ibl/error.h"
#include "sphere/rng.h"

namespace ibl {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

Vec3 random_unit(Pcg32& rng) {
  const double z = 2.0 * rng.next_double() - 1.0;
  const double phi = kTwoPi * rng.next_double();
  const double r = std::sqrt(1.0 - z * z);
  return Vec3(r * std::cos(phi), r * std::sin(phi), z);
}

bool inside(const Sphere& s, const Vec3& p) {
  return (p - s.center).length2() <= s.radius * s.radius;
}
bool inside(const Box& b, const Vec3& p) {
  return p.x >= b.lo.x && p.x <= b.hi.x && p.y >= b.lo.y && p.y <= b.hi.y && p.z >= b.lo.z &&
         p.z <= b.hi.z;
}

TEST(Occlusion, SphereRootsMatchTheClosedForm) {
  const Sphere s{Vec3(0, 0, 0), 1.0};
  double t0 = 0, t1 = 0;
  ASSERT_TRUE(intersect_sphere(s, Vec3(0, 0, -5), Vec3(0, 0, 1), &t0, &t1));
  EXPECT_DOUBLE_EQ(t0, 4.0);
  EXPECT_DOUBLE_EQ(t1, 6.0);
  // Backwards along the line: the roots are negative, the line still meets the sphere.
  ASSERT_TRUE(intersect_sphere(s, Vec3(0, 0, -5), Vec3(0, 0, -1), &t0, &t1));
  EXPECT_DOUBLE_EQ(t0, -6.0);
  EXPECT_DOUBLE_EQ(t1, -4.0);
  // A line at distance 0.6 from the centre: half-chord 0.8.
  ASSERT_TRUE(intersect_sphere(s, Vec3(-3, 0.6, 0), Vec3(1, 0, 0), &t0, &t1));
  EXPECT_NEAR(t0, 2.2, 1e-15);
  EXPECT_NEAR(t1, 3.8, 1e-15);
  // A non-unit direction scales t.
  ASSERT_TRUE(intersect_sphere(s, Vec3(-3, 0.6, 0), Vec3(2, 0, 0), &t0, &t1));
  EXPECT_NEAR(t0, 1.1, 1e-15);
  EXPECT_NEAR(t1, 1.9, 1e-15);
  EXPECT_FALSE(intersect_sphere(s, Vec3(-3, 1.0 + 1e-12, 0), Vec3(1, 0, 0), &t0, &t1));
}

TEST(Occlusion, SphereIsPreciseFarAway) {
  // The naive discriminant b^2 - ac loses all its digits at distance 1e8 (b^2 ~ 1e16 against
  // a difference of ~1); the stable form keeps the hit to the rounding of t itself.
  const Sphere s{Vec3(1e8, 0, 0), 1.0};
  double t0 = 0, t1 = 0;
  ASSERT_TRUE(intersect_sphere(s, Vec3(0, 0, 0), Vec3(1, 0, 0), &t0, &t1));
  EXPECT_NEAR(t0, 1e8 - 1.0, 3e-8);
  EXPECT_NEAR(t1, 1e8 + 1.0, 3e-8);
  // Grazing lines at 1e4: a relative miss or hit of 1e-9 of the radius is still resolved.
  const Sphere near{Vec3(1e4, 0, 0), 1.0};
  EXPECT_TRUE(intersect_sphere(near, Vec3(0, 1.0 - 1e-9, 0), Vec3(1, 0, 0), &t0, &t1));
  EXPECT_FALSE(intersect_sphere(near, Vec3(0, 1.0 + 1e-9, 0), Vec3(1, 0, 0), &t0, &t1));
}

TEST(Occlusion, SegmentRulesForSpheres) {
  const SimpleScene scene{{Sphere{Vec3(0, 0, 0), 1.0}}, {}, 1e-9};
  const Vec3 up(0, 0, 1);
  // In front, behind, and cut short before the sphere.
  EXPECT_TRUE(scene_occludes(scene, Vec3(0, 0, -5), up, kInf));
  EXPECT_FALSE(scene_occludes(scene, Vec3(0, 0, 5), up, kInf));
  EXPECT_FALSE(scene_occludes(scene, Vec3(0, 0, -5), up, 4.0 - 1e-6));
  EXPECT_TRUE(scene_occludes(scene, Vec3(0, 0, -5), up, 4.0 + 1e-6));
  // A solid: a segment starting inside is blocked, even a short one.
  EXPECT_TRUE(scene_occludes(scene, Vec3(0, 0, 0.5), up, 0.01));
  // Starting on the surface: leaving escapes (the exit root ~1e-16 is below the guard),
  // entering is blocked.
  Pcg32 rng(7, 1);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 n = random_unit(rng);
    const Vec3 p = n;  // on the unit sphere
    Vec3 out = random_unit(rng);
    if (out.dot(n) < 0) out = -out;
    if (out.dot(n) < 1e-3) continue;  // grazing: either answer is right
    EXPECT_FALSE(scene_occludes(scene, p, out, kInf)) << p << " " << out;
    EXPECT_TRUE(scene_occludes(scene, p, -out, kInf)) << p << " " << -out;
  }
}

TEST(Occlusion, SlabsHandleParallelRaysOnTheirPlanes) {
  const Box box{Vec3(0, 0, 0), Vec3(1, 1, 1)};
  double t0 = 0, t1 = 0;
  // Along +X in the plane y = 0 (a face of the box): d.y = 0 and o.y = lo.y. The naive slab
  // computes 0 * inf = NaN here.
  ASSERT_TRUE(intersect_box(box, Vec3(-1, 0, 0.5), Vec3(1, 0, 0), &t0, &t1));
  EXPECT_DOUBLE_EQ(t0, 1.0);
  EXPECT_DOUBLE_EQ(t1, 2.0);
  // Along an edge (y = 0, z = 1).
  ASSERT_TRUE(intersect_box(box, Vec3(-1, 0, 1), Vec3(1, 0, 0), &t0, &t1));
  EXPECT_DOUBLE_EQ(t0, 1.0);
  // Just outside the face plane: misses.
  EXPECT_FALSE(intersect_box(box, Vec3(-1, -1e-15, 0.5), Vec3(1, 0, 0), &t0, &t1));
  // Diagonal through the corners: t from 0 to 1 along (1, 1, 1).
  ASSERT_TRUE(intersect_box(box, Vec3(0, 0, 0), Vec3(1, 1, 1), &t0, &t1));
  EXPECT_DOUBLE_EQ(t0, 0.0);
  EXPECT_DOUBLE_EQ(t1, 1.0);
  // A tiny non-zero component: +-inf slab bounds, no NaN.
  ASSERT_TRUE(intersect_box(box, Vec3(-1, 0.5, 0.5), Vec3(1, 1e-320, 0), &t0, &t1));
  EXPECT_DOUBLE_EQ(t0, 1.0);
  EXPECT_DOUBLE_EQ(t1, 2.0);
}

TEST(Occlusion, IntervalsAgreeWithPointMembership) {
  // Brute force: for random lines, points inside the reported interval are inside the solid
  // and points a little beyond its ends are outside; lines reported as misses never pass
  // inside at any of 2000 points along them.
  const Sphere sphere{Vec3(0.3, -0.2, 0.5), 0.7};
  const Box box{Vec3(-0.4, -0.6, 0.1), Vec3(0.5, 0.2, 0.9)};
  Pcg32 rng(11, 3);
  int hits_s = 0, hits_b = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vec3 o(4 * rng.next_double() - 2, 4 * rng.next_double() - 2, 4 * rng.next_double() - 2);
    const Vec3 d = random_unit(rng);
    double t0 = 0, t1 = 0;
    if (intersect_sphere(sphere, o, d, &t0, &t1)) {
      ++hits_s;
      EXPECT_TRUE(inside(sphere, o + d * (0.5 * (t0 + t1))));
      EXPECT_FALSE(inside(sphere, o + d * (t0 - 1e-9)));
      EXPECT_FALSE(inside(sphere, o + d * (t1 + 1e-9)));
    } else {
      for (int k = 0; k <= 2000; ++k) EXPECT_FALSE(inside(sphere, o + d * (-5.0 + k * 0.005)));
    }
    if (intersect_box(box, o, d, &t0, &t1)) {
      ++hits_b;
      EXPECT_TRUE(inside(box, o + d * (0.5 * (t0 + t1))));
      EXPECT_FALSE(inside(box, o + d * (t0 - 1e-9)));
      EXPECT_FALSE(inside(box, o + d * (t1 + 1e-9)));
    } else {
      for (int k = 0; k <= 2000; ++k) EXPECT_FALSE(inside(box, o + d * (-5.0 + k * 0.005)));
    }
  }
  std::cout << "[ measured ] random lines hitting the sphere " << hits_s << ", the box " << hits_b
            << " of 2000\n";
  EXPECT_GT(hits_s, 100);
  EXPECT_GT(hits_b, 100);
}

TEST(Occlusion, MakeOcclusionChecksTheScene) {
  SimpleScene scene;
  scene.spheres.push_back({Vec3(0, 0, 3), 1.0});
  scene.boxes.push_back({Vec3(5, -1, 0), Vec3(6, 1, 2)});
  const OcclusionFn occ = make_occlusion(scene);
  EXPECT_TRUE(occ(Vec3(0, 0, 0), Vec3(0, 0, 1), kInf));
  EXPECT_FALSE(occ(Vec3(0, 0, 0), Vec3(0, 0, 1), 1.9));
  EXPECT_TRUE(occ(Vec3(0, 0, 1), Vec3(1, 0, 0), kInf));
  EXPECT_FALSE(occ(Vec3(0, 0, 0), Vec3(0, 0, -1), kInf));

  auto expect_invalid = [](const SimpleScene& s) {
    try {
      make_occlusion(s);
      ADD_FAILURE() << "no throw";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
    }
  };
  expect_invalid(SimpleScene{{Sphere{Vec3(0, 0, 0), 0.0}}, {}, 1e-9});
  expect_invalid(SimpleScene{{Sphere{Vec3(0, 0, 0), -1.0}}, {}, 1e-9});
  expect_invalid(SimpleScene{{Sphere{Vec3(0, std::nan(""), 0), 1.0}}, {}, 1e-9});
  expect_invalid(SimpleScene{{}, {Box{Vec3(0, 0, 1), Vec3(1, 1, 0)}}, 1e-9});
  expect_invalid(SimpleScene{{}, {Box{Vec3(0, 0, 0), Vec3(kInf, 1, 1)}}, 1e-9});
  expect_invalid(SimpleScene{{}, {}, -1.0});
}

}  // namespace
}  // namespace ibl
