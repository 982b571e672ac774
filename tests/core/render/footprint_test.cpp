// Ray cones (render/footprint.h): the reflected footprint against the reflected directions of
// rays spread over a pixel, the cone's mean against a brute-force mean over the cone, and a
// mirror sphere at 1 and 4 samples a pixel against the path-traced reference (its sun's
// reflection a speck of a pixel or two).
#include "render/footprint.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "ibl/reference_tracer.h"
#include "ibl/sky.h"
#include "ibl/tracer.h"
#include "render/sphere_scene.h"
#include "sphere/cap_moment.h"
#include "sphere/frame.h"
#include "sphere/sampling.h"
#include "sphere/sequence.h"

namespace ibl {
namespace {

Vec3 reflect(const Vec3& d, const Vec3& n) { return d - n * (2 * d.dot(n)); }

TEST(Footprint, ReflectedSpreadHoldsThePixelsReflectedSolidAngle) {
  // The reflected directions of the rays through a pixel's corners span (to first order) the
  // parallelogram of the two edge differences; its solid angle against reflected_spread^2.
  Material m;
  m.exponent = std::numeric_limits<double>::infinity();
  m.mix = 1;
  const Scene s = test::sphere_scene(m, 48, 0.3);
  const CatcherCamera cc = catcher_camera(s.camera);
  const Vec3 forward = (s.camera.look_at - s.camera.position).normalized();
  const double pixel = 2.0 * std::tan(0.5 * s.camera.vertical_fov) / s.camera.height;
  const auto refl = [&](double x, double y, Vec3* r, SurfaceHit* h) {
    const Vec3 d = camera_ray(cc, x, y).normalized();
    if (!s.objects[0].shape->intersect(Ray{s.camera.position, d}, 0, 1e30, h)) return false;
    *r = reflect(d, h->normal).normalized();
    return true;
  };
  int checked = 0;
  double worst = 0;
  for (int y = 4; y < 44; y += 3)
    for (int x = 4; x < 44; x += 3) {
      // A small pixel-shaped patch about the centre (a tenth of the pixel), scaled up.
      const double e = 0.05, cx = x + 0.5, cy = y + 0.5;
      Vec3 r0, rx, ry;
      SurfaceHit h0, hx, hy;
      if (!refl(cx, cy, &r0, &h0) || !refl(cx + 2 * e, cy, &rx, &hx) || !refl(cx, cy + 2 * e, &ry, &hy)) continue;
      const Vec3 d0 = camera_ray(cc, cx, cy).normalized();
      const double mu = -d0.dot(h0.normal);
      if (mu < 0.3) continue;  // near the silhouette the first order does not hold over a pixel
      const double want = (rx - r0).cross(ry - r0).length() / (4 * e * e);  // per pixel
      const double c = std::max(0.0, d0.dot(forward));
      const double spread = pixel * c * std::sqrt(c);
      const double got = std::pow(reflected_footprint(spread, spread * h0.t, h0.curvature, mu).spread(), 2);
      // Within 2%: the pixel's own spread is taken as square (it is cos^2 by cos of the
      // angle to the axis, 0.95 to 1 here), which reflected_footprint's two sides then weigh
      // differently.
      EXPECT_NEAR(got, want, 0.02 * want) << "pixel " << x << "," << y << " n.v " << mu;
      worst = std::max(worst, std::abs(got / want - 1));
      ++checked;
    }
  EXPECT_GT(checked, 60);
  std::printf("reflected footprint's solid angle: worst %.3f%% off the pixel's reflected directions\n", 100 * worst);
  // Flat: the spread is unchanged; the cone keeps the footprint's solid angle.
  EXPECT_DOUBLE_EQ(reflected_footprint(0.01, 5.0, 0.0, 0.4).spread(), 0.01);
  EXPECT_NEAR(cap_solid_angle(cone_half_angle(0.01)), 1e-4, 1e-9);
}

// A map of a constant residual and a sun of a few texels, the sun's excess in `background`.
struct SunMap {
  EnvMap background, residual;
  Vec3 sun;
  double power = 0;  // sum of excess dw (luminance of the grey excess)
};

SunMap sun_map() {
  SunMap m;
  m.residual = test::constant_map(256, 128, Rgb(0.5f, 0.5f, 0.5f));
  m.background = m.residual;
  m.sun = Vec3(0.3, 0.5, 0.6).normalized();
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 256; ++x) {
      const double c = m.residual.texel_direction(x, y).dot(m.sun);
      if (c < std::cos(0.03)) continue;  // 1.7 degrees: about 20 texels of 1.4 degrees
      const float excess = static_cast<float>(1000.0 * (1.5 - 0.5 * std::acos(std::min(1.0, c)) / 0.03));
      m.background.set(x, y, m.residual.at(x, y) + Rgb(excess, excess, excess));
      m.power += excess * m.residual.texel_solid_angle(y);
    }
  return m;
}

TEST(Footprint, MeanOverTheConeAgainstBruteForce) {
  const SunMap m = sun_map();
  const FootprintLookup f(m.background, m.residual);
  ASSERT_GT(f.sun_texels(), 4u);
  const Frame fr = make_frame(m.sun);
  double worst = 0;
  for (double a : {0.03, 0.05, 0.1}) {
    for (double off : {0.0, 0.5, 1.0, 1.3}) {
      const double g = off * a;
      const Vec3 w = fr.to_world(Vec3(std::sin(g), 0, std::cos(g)));
      // The mean of the piecewise-constant texels over the cone: uniform stratified samples.
      const int n = 1 << 16;
      double sum = 0;
      for (int i = 0; i < n; ++i) sum += m.background.lookup_nearest(sample_uniform_cone(w, 1 - std::cos(a), sobol_2d(static_cast<std::uint32_t>(i), 3))).x;
      const double want = sum / n - 0.5, got = f.mean(w, a).x - 0.5;  // the sun's part
      // A texel counts as a cap of its solid angle, so where the cone's edge crosses the sun
      // the two differ by part of the edge's texels: within 1.5% of the sun's mean over a
      // cone of its own size (measured: 1.02%).
      const double scale = m.power / cap_solid_angle(a);
      EXPECT_NEAR(got, want, 0.015 * scale + 1e-3) << "a " << a << " off " << off;
      worst = std::max(worst, std::abs(got - want) / scale);
    }
  }
  // A cone holding the whole sun: its power exactly, whatever the texels' shapes.
  const double a = 0.2;
  EXPECT_NEAR(f.mean(m.sun, a).x - 0.5, m.power / cap_solid_angle(a), 1e-4 * m.power / cap_solid_angle(a));
  std::printf("the cone's mean of the sun: worst %.3f%% of its power over the cone\n", 100 * worst);
  // A cone narrower than a texel reads the background itself.
  EXPECT_EQ(f.mean(m.sun, 1e-4).x, m.background.lookup(m.sun).x);
}

// A lone mirror (or Phong 256) sphere at `spp` jittered samples against the reference.
double against_reference(const Material& mat, int spp, bool footprints, const ReferenceResult& ref,
                         const EnvMap& input, Scene s) {
  s.render.samples = spp;
  s.render.jitter = true;
  s.render.footprints = footprints;
  s.render.sun_samples = 64;
  s.materials = {mat};
  const Lighting light = prepare_lighting(input, s);
  EXPECT_TRUE(light.has_sun);
  return region_error(render(s, light).linear, ref, 0).relative();
}

TEST(Footprint, MirrorSunConvergesAtOneSampleAPixel) {
  // The default sky's sun (E = 12; split off with a 1.5 degree half-angle) on a 512 map,
  // seen in a mirror sphere 40 pixels across from above: its reflection is half a pixel and
  // holds 60% of the sphere's light, so the region's error is mostly that pixel's.
  // Measured: the mirror 68.8% -> 1.3% at 1 spp and 15.2% -> 0.9% at 4 spp (without the
  // refinement of samples whose footprint the sun dominates, 8.4% and 2.9%: the footprint is
  // linearised at the cell's centre, and its solid angle grows toward the silhouette);
  // Phong 256 52.5% -> 18.3% and 17.3% -> 11.7%, against a reference whose own noise is 6.8%
  // there (the sun through its lobe).
  const EnvMap input = make_sky(512, 256);
  Material mirror;
  mirror.specular = Rgb(0.9f, 0.9f, 0.9f);
  mirror.exponent = std::numeric_limits<double>::infinity();
  mirror.mix = 1;
  Material phong = mirror;
  phong.exponent = 256;
  for (const Material& mat : {mirror, phong}) {
    Scene s = test::sphere_scene(mat, 48, 0.5);
    ReferenceSettings rs;
    rs.samples = 1024;
    rs.max_bounces = 1;
    const ReferenceResult ref = render_reference(s, input, rs);
    rs.seed = 8;
    const double noise = region_error(render_reference(s, input, rs).linear, ref, 0).relative() / std::sqrt(2.0);
    for (int spp : {1, 4}) {
      const double on = against_reference(mat, spp, true, ref, input, s);
      const double off = against_reference(mat, spp, false, ref, input, s);
      std::printf("%s %d spp: footprints %.2f%%, without %.2f%% (reference noise %.2f%%)\n",
                  std::isinf(mat.exponent) ? "mirror" : "phong 256", spp, 100 * on, 100 * off, 100 * noise);
      if (std::isinf(mat.exponent)) {
        EXPECT_LT(on, spp == 1 ? 0.02 : 0.015) << "spp " << spp;  // the 2% at 1 spp
        EXPECT_LT(on, 0.25 * off) << "spp " << spp;
      } else {
        EXPECT_LT(on, 0.06 + 2 * noise) << "spp " << spp;
        EXPECT_LT(on, off) << "spp " << spp;
      }
    }
  }
}

}  // namespace
}  // namespace ibl
