// The catcher's sun term in closed form (render/sun_blocked.h) against its cone samples.
#include "render/sun_blocked.h"

#include <gtest/gtest.h>

#include <cmath>

#include "ibl/shadow_catcher.h"

namespace ibl {
namespace {

DiskLight test_sun(double half_angle_deg, const Vec3& dir) {
  DiskLight sun;
  sun.direction = dir.normalized();
  sun.half_angle = half_angle_deg * kPi / 180;
  sun.extent = 2 * std::sin(0.5 * sun.half_angle) * std::sin(0.5 * sun.half_angle);
  sun.irradiance = Rgb(3, 2.5, 2);
  return sun;
}

Scene two_spheres() {
  Scene s;
  s.materials.push_back(Material{});
  s.objects.push_back({"a", std::make_shared<SphereShape>(Sphere{Vec3(0, 0, 1), 0.5}), 0});
  s.objects.push_back({"b", std::make_shared<SphereShape>(Sphere{Vec3(3, 1, 0.6), 0.6}), 0});
  return s;
}

TEST(SunBlocked, MatchesTheConeSamplesAcrossThePenumbra) {
  // A 4-degree sun at 50 degrees of elevation, the map turned by 0.6 rad: along a line
  // through both shadows, the closed-form visibility equals 2^16 Sobol cone samples' to
  // their error, from full sun through the penumbrae to the umbra.
  const Scene s = two_spheres();
  const double rot = 0.6;
  const DiskLight sun = test_sun(4.0, Vec3(-0.5, 0.2, 1.2));
  const SunBlockedMomentFn closed = sun_blocked_by_spheres(s, sun, rot);
  ASSERT_TRUE(static_cast<bool>(closed));
  const double cr = std::cos(rot), sr = std::sin(rot);
  const auto from_map = [&](const Vec3& m) { return Vec3(cr * m.x - sr * m.y, sr * m.x + cr * m.y, m.z); };
  const auto to_map = [&](const Vec3& w) { return Vec3(cr * w.x + sr * w.y, -sr * w.x + cr * w.y, w.z); };
  const OcclusionFn occluded = [&](const Vec3& o, const Vec3& d, double t_max) {
    return s.occluded(Ray{from_map(o), from_map(d)}, 0, t_max);
  };
  CatcherSettings cs;
  cs.sun_samples = 1 << 16;
  cs.env_samples = 1;
  EnvMap black(8, 4);
  const ShadowCatcher sampled(horizontal_plane(0), sun, black, occluded, cs);
  const ShadowCatcher exact(horizontal_plane(0), sun, black, occluded, cs, closed);
  // The shadows' centres in the world: each sphere's centre pushed along -sun to the floor.
  const Vec3 d_world = from_map(sun.direction).normalized();
  int partial = 0, umbra = 0;
  for (const Vec3& c : {Vec3(0, 0, 1), Vec3(3, 1, 0.6)}) {
    const Vec3 foot = c - d_world * (c.z / d_world.z);
    for (int k = -30; k <= 30; ++k) {
      const Vec3 p = foot + Vec3(0.03 * k, 0.01 * k, 0);
      Vec3 blocked;
      ASSERT_TRUE(closed(to_map(p), &blocked));
      const double v_exact = exact.evaluate(to_map(p), 1).sun_visibility;
      const double v_sampled = sampled.evaluate(to_map(p), 1).sun_visibility;
      EXPECT_NEAR(v_exact, v_sampled, 2e-3) << "at " << p.x << "," << p.y;
      if (v_exact > 0.02 && v_exact < 0.98) ++partial;
      if (v_exact < 1e-9) ++umbra;
    }
  }
  EXPECT_GT(partial, 10);
  EXPECT_GT(umbra, 5);
}

TEST(SunBlocked, LeavesOtherShapesAndOverlapsToTheSamples) {
  Scene s = two_spheres();
  const DiskLight sun = test_sun(4.0, Vec3(0, 0, 1));
  // Straight under sphere a: blocked by it alone.
  Vec3 blocked;
  ASSERT_TRUE(sun_blocked_by_spheres(s, sun, 0)(Vec3(0, 0, 0), &blocked));
  // Fully covered: the blocked moment is the disk's.
  EXPECT_NEAR(blocked.z, kPi * std::sin(sun.half_angle) * std::sin(sun.half_angle), 1e-12);
  // A box whose bounding sphere reaches the disk: no closed form there...
  s.objects.push_back({"box", std::make_shared<BoxShape>(Box{Vec3(5, 5, 1), Vec3(6, 6, 2)}), 0});
  EXPECT_FALSE(sun_blocked_by_spheres(s, sun, 0)(Vec3(5.5, 5.5, 0), &blocked));
  // ...but still where it cannot reach.
  EXPECT_TRUE(sun_blocked_by_spheres(s, sun, 0)(Vec3(0, 0, 0), &blocked));
  // Two spheres whose caps overlap on the disk.
  s.objects.push_back({"c", std::make_shared<SphereShape>(Sphere{Vec3(0.2, 0, 2), 0.5}), 0});
  EXPECT_FALSE(sun_blocked_by_spheres(s, sun, 0)(Vec3(0.1, 0, 0), &blocked));
  // A point sun has no closed form to give.
  EXPECT_FALSE(static_cast<bool>(sun_blocked_by_spheres(s, test_sun(0.0, Vec3(0, 0, 1)), 0)));
}

}  // namespace
}  // namespace ibl
