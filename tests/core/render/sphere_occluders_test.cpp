// The catcher's sun term in closed form (render/sun_blocked.h) against its cone samples.
#include "render/sphere_occluders.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "ibl/shadow_catcher.h"
#include "ibl/sky.h"
#include "ibl/tracer.h"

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

TEST(SkyBlocked, MatchesTheSamplesAroundASphere) {
  // Two spheres resting on the floor under the built-in sky (the map turned): the sky they block at floor points out to 2 units, with the
  // occlusion distance unbounded and 1.5, against 4096 MIS samples per strategy. The rule's
  // error and the samples' are both well under 1% of the unoccluded sky.
  Scene s;
  s.materials.push_back(Material{});
  s.objects.push_back({"a", std::make_shared<SphereShape>(Sphere{Vec3(0.2, -0.1, 0.5), 0.5}), 0});
  // A neighbour, 1.2 away and smaller: from most points their caps overlap.
  s.objects.push_back({"b", std::make_shared<SphereShape>(Sphere{Vec3(1.4, -0.1, 0.35), 0.35}), 0});
  const double rot = 0.4;
  const double cr = std::cos(rot), sr = std::sin(rot);
  const auto from_map = [&](const Vec3& m) { return Vec3(cr * m.x - sr * m.y, sr * m.x + cr * m.y, m.z); };
  const auto to_map = [&](const Vec3& w) { return Vec3(cr * w.x + sr * w.y, -sr * w.x + cr * w.y, w.z); };
  const OcclusionFn occluded = [&](const Vec3& o, const Vec3& d, double t_max) {
    return s.occluded(Ray{from_map(o), from_map(d)}, 0, t_max);
  };
  // The sky without its sun, as the tracer's floor sees it (the sun's shadow is the other
  // closed form's): its penumbra would otherwise be a spot straddling the cap's edge.
  const EnvMap sky = split_lighting(make_sky(256, 128), s).residual;
  for (double distance : {std::numeric_limits<double>::infinity(), 1.5}) {
    CatcherSettings cs;
    cs.sun_samples = 1;
    cs.env_samples = 4096;
    cs.occlusion_distance = distance;
    const ShadowCatcher sampled(horizontal_plane(0), DiskLight{}, sky, occluded, cs);
    const ShadowCatcher exact(horizontal_plane(0), DiskLight{}, sky, occluded, cs, {},
                              sky_blocked_by_spheres(s, distance, 0.0, rot));
    double worst = 0;
    int darkened = 0;
    for (int k = 0; k < 24; ++k) {
      const double r = 0.05 + 0.08 * k, phi = 0.7 * k;
      const Vec3 p(0.2 + r * std::cos(phi), -0.1 + r * std::sin(phi), 0);
      const CatcherSample a = exact.evaluate(to_map(p), 3), b = sampled.evaluate(to_map(p), 3);
      const double un = luminance(b.env_unoccluded);
      EXPECT_NEAR(luminance(a.env_unoccluded), un, 0.01 * un);
      const double err = std::abs(luminance(a.env_occluded) - luminance(b.env_occluded)) / un;
      worst = std::max(worst, err);
      EXPECT_LT(err, 0.01) << "at " << p.x << "," << p.y << " distance " << distance;
      if (luminance(a.env_occluded) < 0.95 * luminance(a.env_unoccluded)) ++darkened;
    }
    EXPECT_GT(darkened, 8);
    RecordProperty(std::isinf(distance) ? "worst_unbounded" : "worst_1_5", std::to_string(worst));
  }
}

TEST(SkyBlocked, TheTracersFloorIsTheCatchersRatioAtEveryPixel) {
  // The tracer reads the floor's sky terms from a grid of every second pixel (tracer.cpp,
  // SkyGrid) where the blend is safe, and from the catcher elsewhere; here against the
  // catcher itself at every pixel centre (one sphere on the floor, the sun and the sky both in
  // closed form: no samples on either side). The floor's ratio is the render over the same
  // render without the floor.
  Scene s;
  s.materials.push_back(Material{});
  s.objects.push_back({"ball", std::make_shared<SphereShape>(Sphere{Vec3(0, 0, 1), 1.0}), 0});
  s.camera.position = Vec3(0, -7, 3);
  s.camera.look_at = Vec3(0, 0, 0.5);
  s.camera.width = 160;
  s.camera.height = 90;
  s.camera.vertical_fov = 0.7;
  s.floor.enabled = true;
  s.floor.occlusion_distance = 2.0;
  s.render.samples = 1;
  s.render.jitter = false;
  const EnvMap map = make_sky(256, 128);
  const Lighting light = prepare_lighting(map, s);
  ASSERT_TRUE(light.has_sun);
  const RenderResult with = render(s, light);
  Scene bare = s;
  bare.floor.enabled = false;
  const RenderResult without = render(bare, light);
  const OcclusionFn occluded = [&s](const Vec3& o, const Vec3& d, double t_max) {
    return s.occluded(Ray{o, d}, 0, t_max);
  };
  const ShadowCatcher catcher(horizontal_plane(0), light.sun, light.residual, occluded, CatcherSettings{},
                              sun_blocked_by_spheres(s, light.sun, 0), sky_blocked_by_spheres(s, 2.0, 0, 0));
  const CatcherCamera cc = catcher_camera(s.camera);
  double sum = 0, worst = 0;
  int pixels = 0, shaded = 0;
  for (int y = 0; y < s.camera.height; ++y)
    for (int x = 0; x < s.camera.width; ++x) {
      const Vec3 d = camera_ray(cc, x + 0.5, y + 0.5).normalized();
      SurfaceHit h;
      int obj = -1;
      if (d.z >= 0 || s.intersect(Ray{s.camera.position, d}, 0, 1e30, &h, &obj)) continue;
      Vec3 p = s.camera.position + d * (-s.camera.position.z / d.z);
      p.z = 0;
      const Rgb want = catcher.evaluate(p, 1).ratio;
      const std::size_t i = static_cast<std::size_t>(y) * s.camera.width + x;
      for (int c = 0; c < 3; ++c) {
        const double got = double(with.linear[i][c]) / without.linear[i][c];
        sum += std::abs(got - want[c]) / 3;
        worst = std::max(worst, std::abs(got - want[c]));
      }
      ++pixels;
      if (want.y < 0.95f) ++shaded;
    }
  ASSERT_GT(shaded, 300);  // the contact shadow and the sun's shadow are in the picture
  std::printf("floor ratio against the catcher: mean |d| %.2e, worst %.4f over %d pixels (%d shaded)\n",
              sum / pixels, worst, pixels, shaded);
  // Measured: mean 2.7e-5, worst 0.0043 (a contact-shadow pixel); with every cell blended,
  // the worst was 0.2 of the pixel's value there.
  EXPECT_LT(sum / pixels, 1e-4);
  EXPECT_LT(worst, 0.01);
}

}  // namespace
}  // namespace ibl
