// The tracer against closed forms (furnace, mirror), a brute-force path-traced reference,
// the catcher floor's identities, and determinism.
#include "ibl/tracer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "ibl/env_sampler.h"
#include "ibl/equirect.h"
#include "ibl/image_io.h"
#include "ibl/error.h"
#include "sphere/rng.h"
#include "sphere/sampling.h"
#include "ibl/scene_file.h"
#include "sphere/sequence.h"
#include "ibl/shadow_catcher.h"
#include "ibl/sky.h"
#include "render/sphere_scene.h"

namespace ibl {
namespace {

using test::constant_map;
using test::pixel_hit;
using test::sphere_scene;

// A 64 x 32 map of uniform random texels, and a mirror whose colour tells the channels apart.
EnvMap random_map(std::uint64_t seed) {
  EnvMap map(64, 32);
  Pcg32 rng(seed);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 64; ++x) map.set(x, y, Rgb(rng.next_float(), rng.next_float(), rng.next_float()));
  return map;
}

Material coloured_mirror() {
  Material m;
  m.specular = Rgb(0.9f, 0.8f, 0.7f);
  m.exponent = std::numeric_limits<double>::infinity();
  m.mix = 1;
  return m;
}

TEST(Tracer, FurnaceEveryMaterialShowsTheBackground) {
  // A constant map L and a white surface: diffuse reflects E/pi = L, a normalised Phong lobe
  // of any exponent reflects L, a mirror reflects L; every mix of them too.
  const Rgb L(0.7f, 1.3f, 2.1f);
  for (double mix : {0.0, 0.4, 1.0}) {
    for (double n : {0.0, 1.0, 16.0, 1000.0, std::numeric_limits<double>::infinity()}) {
      Material m;
      m.albedo = Rgb(1, 1, 1);
      m.specular = Rgb(1, 1, 1);
      m.exponent = n;
      m.mix = mix;
      const Scene s = sphere_scene(m, 16);
      const Lighting light = prepare_lighting(constant_map(64, 32, L), s);
      EXPECT_FALSE(light.has_sun);
      const RenderResult r = render(s, light);
      int hits = 0;
      for (int y = 0; y < 16; ++y)
        for (int x = 0; x < 16; ++x) {
          Vec3 p, nn, d;
          if (!pixel_hit(s, x, y, &p, &nn, &d)) continue;
          ++hits;
          const Rgb c = r.linear[y * 16 + x];
          for (int ch = 0; ch < 3; ++ch) {
            ASSERT_NEAR(c[ch], L[ch], 1e-4 * L[ch]) << "mix " << mix << " n " << n << " at " << x << "," << y;
          }
        }
      EXPECT_GT(hits, 50);
    }
  }
}

TEST(Tracer, MirrorReflectsTheMapTexelExactly) {
  // A random map: the mirror's pixel is specular * intensity * map(R_z(-rotation) r).
  const EnvMap map = random_map(7);
  const Material m = coloured_mirror();
  Scene s = sphere_scene(m, 20);
  s.environment.rotation = 0.7;
  s.environment.intensity = 2.0;
  s.environment.split_sun = false;
  s.render.footprints = false;  // the map at r itself, not its mean over the pixel's cone
  const Lighting light = prepare_lighting(map, s);
  const RenderResult r = render(s, light);
  const double c = std::cos(0.7), sn = std::sin(0.7);
  int hits = 0;
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 20; ++x) {
      Vec3 p, n, d;
      if (!pixel_hit(s, x, y, &p, &n, &d)) {
        // A miss shows the background, rotated the same way.
        const Vec3 q(c * d.x + sn * d.y, -sn * d.x + c * d.y, d.z);
        const Rgb want = map.lookup(q) * 2.0f;
        for (int ch = 0; ch < 3; ++ch) ASSERT_NEAR(r.linear[y * 20 + x][ch], want[ch], 1e-5) << x << "," << y;
        continue;
      }
      ++hits;
      const Vec3 refl = (d - n * (2 * d.dot(n))).normalized();
      const Vec3 q(c * refl.x + sn * refl.y, -sn * refl.x + c * refl.y, refl.z);
      const Rgb want = map.lookup(q) * 2.0f;
      for (int ch = 0; ch < 3; ++ch) {
        ASSERT_NEAR(r.linear[y * 20 + x][ch], want[ch] * m.specular[ch], 1e-5) << x << "," << y;
      }
    }
  EXPECT_GT(hits, 80);
}

// The one-bounce radiance of a lone convex sphere by brute-force Monte Carlo over the input
// map (sun in its texels, no analytic sun, no prefiltering): multiple importance sampling of
// the map (EnvSampler, its pdf) and of the material (cosine with probability 1 - mix, the
// Phong lobe with probability mix), balance heuristic, restricted to n.w > 0 (the surface
// blocks the rest; a lone convex object blocks nothing else).
struct McResult {
  Rgb mean;
  Rgb std_error;
};

McResult path_trace(const EnvMap& map, const EnvSampler& sampler, const Material& m,
                    const Vec3& n, const Vec3& r, int samples, std::uint32_t seed) {
  double sum[3] = {0, 0, 0}, sum2[3] = {0, 0, 0};
  const double norm = (m.exponent + 1) / kTwoPi;
  auto f = [&](const Vec3& w, double* out) {
    const double cn = n.dot(w);
    if (cn <= 0) { out[0] = out[1] = out[2] = 0; return; }
    const double cr = std::max(0.0, r.dot(w));
    const Rgb L = map.lookup_nearest(w);
    const double lobe = norm * std::pow(cr, m.exponent);
    for (int ch = 0; ch < 3; ++ch) {
      out[ch] = L[ch] * ((1 - m.mix) * m.albedo[ch] * cn / kPi + m.mix * m.specular[ch] * lobe);
    }
  };
  auto pdf_material = [&](const Vec3& w) {
    return (1 - m.mix) * pdf_cosine_hemisphere(n.dot(w)) + m.mix * pdf_phong_lobe(r.dot(w), m.exponent);
  };
  Pcg32 rng(seed);
  for (int i = 0; i < samples; ++i) {
    double v[3] = {0, 0, 0};
    // Strategy 1: the map.
    {
      const DirectionSample ds = sampler.sample(sobol_2d(static_cast<std::uint32_t>(i), seed));
      double fv[3];
      f(ds.direction, fv);
      const double den = ds.pdf + pdf_material(ds.direction);
      for (int ch = 0; ch < 3; ++ch) v[ch] += den > 0 ? fv[ch] / den : 0;
    }
    // Strategy 2: the material's mixture.
    {
      const Vec2 u = sobol_2d(static_cast<std::uint32_t>(i), seed ^ 0x5bd1e995u);
      const Vec3 w = rng.next_double() < m.mix ? sample_phong_lobe(r, m.exponent, u)
                                              : sample_cosine_hemisphere(n, u);
      double fv[3];
      f(w, fv);
      const double den = sampler.pdf(w) + pdf_material(w);
      for (int ch = 0; ch < 3; ++ch) v[ch] += den > 0 ? fv[ch] / den : 0;
    }
    for (int ch = 0; ch < 3; ++ch) {
      sum[ch] += v[ch];
      sum2[ch] += v[ch] * v[ch];
    }
  }
  McResult out;
  for (int ch = 0; ch < 3; ++ch) {
    const double mean = sum[ch] / samples;
    const double var = std::max(0.0, sum2[ch] / samples - mean * mean);
    out.mean[ch] = static_cast<float>(mean);
    out.std_error[ch] = static_cast<float>(std::sqrt(var / samples));
  }
  return out;
}

TEST(Tracer, ConvexSceneMatchesABruteForcePathTracedReference) {
  // The stated bias of the method on a lone convex object: (1) the prefiltered maps' error,
  // at most tolerance * the map's peak; (2) the glossy lobe's part below the surface, which
  // a map looked up by the reflection vector cannot know about:
  //   B = mix spec integral over n.w < 0 of L_res(w) (n+1)/2pi max(0, r.w)^n dw,
  // computed here exactly by the texel sum over the residual. render - (reference + B) must
  // stay within the prefilter bound plus 4 standard errors of the reference.
  const EnvMap sky = make_sky(256, 128);
  Material m;
  m.albedo = Rgb(0.8f, 0.8f, 0.8f);
  m.specular = Rgb(0.9f, 0.9f, 0.9f);
  m.exponent = 16;
  m.mix = 0.4;
  Scene s = sphere_scene(m, 16);
  s.render.sun_samples = 256;
  s.render.tolerance = 0.005;
  s.render.footprints = false;  // the reference is the pixel centre's, not the pixel's mean
  const Lighting light = prepare_lighting(sky, s);
  ASSERT_TRUE(light.has_sun);
  const RenderResult r = render(s, light);
  // Secondary rays treat the lobe below the surface as blocked by it: no bias B, up to the
  // control variate's own noise (K lobe samples).
  Scene s2 = s;
  s2.render.secondary_rays = true;
  s2.render.secondary_samples = 2048;
  const RenderResult r2 = render(s2, light);
  double sum_abs2 = 0, sum_below = 0;
  const EnvSampler sampler(sky);
  double peak_bound[3] = {0, 0, 0};
  for (std::size_t i = 0; i < light.reports.size(); ++i) {
    const double w = light.report_names[i] == "diffuse" ? (1 - m.mix) * m.albedo.x : m.mix * m.specular.x;
    for (int ch = 0; ch < 3; ++ch) peak_bound[ch] += s.render.tolerance * light.reports[i].peak * w;
  }
  int hits = 0;
  double worst = 0, sum_abs = 0, sum_ref = 0;
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) {
      Vec3 p, n, d;
      if (!pixel_hit(s, x, y, &p, &n, &d)) continue;
      ++hits;
      const Vec3 refl = (d - n * (2 * d.dot(n))).normalized();
      const McResult ref = path_trace(sky, sampler, m, n, refl, 8192, point_seed(99, y * 16 + x));
      double below[3] = {0, 0, 0};
      const EnvMap& res = light.residual;
      for (int ty = 0; ty < res.height(); ++ty) {
        const double dw = res.texel_solid_angle(ty);
        for (int tx = 0; tx < res.width(); ++tx) {
          const Vec3 w = res.texel_direction(tx, ty);
          if (n.dot(w) >= 0) continue;
          const double cr = refl.dot(w);
          if (cr <= 0) continue;
          const double k = (m.exponent + 1) / kTwoPi * std::pow(cr, m.exponent) * dw;
          const Rgb L = res.at(tx, ty);
          for (int ch = 0; ch < 3; ++ch) below[ch] += m.mix * m.specular[ch] * L[ch] * k;
        }
      }
      const Rgb got = r.linear[y * 16 + x];
      for (int ch = 0; ch < 3; ++ch) {
        const double want = ref.mean[ch] + below[ch];
        const double err = std::abs(got[ch] - want);
        const double bound = peak_bound[ch] + 4.0 * ref.std_error[ch] + 2e-3 * want;
        EXPECT_LE(err, bound) << "pixel " << x << "," << y << " ch " << ch << " got " << got[ch]
                              << " reference " << ref.mean[ch] << " + below-surface " << below[ch];
        worst = std::max(worst, err / want);
        const double err2 = std::abs(r2.linear[y * 16 + x][ch] - ref.mean[ch]);
        EXPECT_LE(err2, bound + 0.5 * below[ch]) << "secondary rays, pixel " << x << "," << y;
        sum_abs2 += err2;
        sum_below += below[ch];
        sum_abs += err;
        sum_ref += want;
      }
    }
  EXPECT_GT(hits, 40);
  // The mean relative difference is far below the bound (the prefilter is well within it).
  EXPECT_LT(sum_abs / sum_ref, 0.01) << "worst relative " << worst;
  // With secondary rays the error is well below the bias they remove.
  EXPECT_LT(sum_abs2, 0.5 * sum_below) << "mean |error| " << sum_abs2 / sum_ref << " bias " << sum_below / sum_ref;
  RecordProperty("mean_relative_difference", std::to_string(sum_abs / sum_ref));
  RecordProperty("secondary_mean_relative_difference", std::to_string(sum_abs2 / sum_ref));
  RecordProperty("below_surface_bias_relative", std::to_string(sum_below / sum_ref));
  std::printf("plain: mean |render - (reference + B)| %.4f%%, worst %.3f%%; B = %.3f%% of the "
              "reference; secondary rays: mean |render - reference| %.4f%%\n",
              100 * sum_abs / sum_ref, 100 * worst, 100 * sum_below / sum_ref, 100 * sum_abs2 / sum_ref);
  RecordProperty("worst_relative_difference", std::to_string(worst));
}

// Two mirror spheres side by side: a pixel's light is specular^h times the map along the
// path's last direction, where h is the number of mirror hits, followed here by its own
// ray-sphere chain. With secondary_depth d the tracer traces d bounces after the camera's hit
// and takes the map after the last, so it is exact (to float) on every path of at most d + 1
// hits and off on some longer ones: the depth is really followed, and only as far as asked.
TEST(Tracer, SecondaryDepthFollowsMirrorChainsExactlyThatFar) {
  const EnvMap map = random_map(11);
  const Material m = coloured_mirror();
  const int size = 48;
  Scene s = sphere_scene(m, size);
  const Sphere balls[2] = {{Vec3(-1.05, 0, 0), 1.0}, {Vec3(1.05, 0, 0), 1.0}};
  s.objects.clear();
  for (int i = 0; i < 2; ++i) s.objects.push_back({"ball" + std::to_string(i), std::make_shared<SphereShape>(balls[i]), 0});
  s.camera.position = Vec3(0, -6, 0.3);
  s.camera.vertical_fov = 0.5;
  s.environment.split_sun = false;
  s.render.footprints = false;
  s.render.secondary_rays = true;
  s.render.secondary_samples = 1;
  const Lighting light = prepare_lighting(map, s);
  // The chain: the hit count and the last direction, by the quadratic of each sphere.
  auto chain = [&](Vec3 o, Vec3 d, Vec3* last) {
    int hits = 0;
    int from = -1;
    for (; hits < 16; ++hits) {
      double best = 1e30;
      int hit = -1;
      for (int i = 0; i < 2; ++i) {
        if (i == from) continue;  // a convex mirror's reflection never meets itself again
        const Vec3 oc = o - balls[i].center;
        const double b = oc.dot(d), c = oc.dot(oc) - 1.0, disc = b * b - c;
        if (disc < 0) continue;
        const double t = -b - std::sqrt(disc);
        if (t > 1e-9 && t < best) { best = t; hit = i; }
      }
      if (hit < 0) break;
      o = o + d * best;
      const Vec3 n = (o - balls[hit].center).normalized();
      d = (d - n * (2 * d.dot(n))).normalized();
      from = hit;
    }
    *last = d;
    return hits;
  };
  for (int depth = 1; depth <= 3; ++depth) {
    s.render.secondary_depth = depth;
    const RenderResult r = render(s, light);
    int exact = 0, longer_off = 0;
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        const Vec3 d0 = camera_ray(catcher_camera(s.camera), x + 0.5, y + 0.5).normalized();
        Vec3 last;
        const int h = chain(s.camera.position, d0, &last);
        if (h == 0) continue;
        Rgb want = map.lookup(last);
        for (int k = 0; k < h; ++k) want = Rgb(want.x * m.specular.x, want.y * m.specular.y, want.z * m.specular.z);
        const Rgb got = r.linear[static_cast<std::size_t>(y) * size + x];
        const double diff = std::max({std::abs(got.x - want.x), std::abs(got.y - want.y), std::abs(got.z - want.z)});
        if (h <= depth + 1) {
          EXPECT_LT(diff, 2e-5) << "depth " << depth << ", pixel " << x << "," << y << ", " << h << " hits";
          ++exact;
        } else if (diff > 1e-3) {
          ++longer_off;
        }
      }
    EXPECT_GT(exact, 200) << "depth " << depth;
    if (depth < 3) {
      EXPECT_GT(longer_off, 0) << "depth " << depth << ": no longer path to tell it by";
    }
  }
}

TEST(Tracer, SecondaryRaysChangeNothingWhereNothingIsBlocked) {
  // On a lone convex diffuse sphere no secondary ray (cosine-distributed, so above the
  // surface) hits anything: the control variate adds exactly zero.
  Material m;
  m.mix = 0;
  Scene s = sphere_scene(m, 12);
  const Lighting light = prepare_lighting(make_sky(128, 64), s);
  const RenderResult plain = render(s, light);
  s.render.secondary_rays = true;
  const RenderResult bounced = render(s, light);
  for (std::size_t i = 0; i < plain.linear.size(); ++i) {
    for (int ch = 0; ch < 3; ++ch) ASSERT_EQ(plain.linear[i][ch], bounced.linear[i][ch]);
  }
}

// A view from above onto the floor, for the catcher tests.
Scene floor_scene() {
  Scene s;
  s.camera.position = Vec3(0, 0, 8);
  s.camera.look_at = Vec3(0, 0, 0);
  s.camera.up = Vec3(0, 1, 0);
  s.camera.vertical_fov = 60 * kPi / 180;
  s.camera.width = 48;
  s.camera.height = 48;
  Material m;
  s.materials = {m};
  s.floor.enabled = true;
  s.floor.height = 0;
  s.render.samples = 1;
  s.render.jitter = false;
  return s;
}

TEST(Tracer, FloorRatioIsOneWithNoObject) {
  Scene s = floor_scene();
  const Lighting light = prepare_lighting(make_sky(128, 64), s);
  const RenderResult with_floor = render(s, light);
  s.floor.enabled = false;
  const RenderResult without = render(s, light);
  for (std::size_t i = 0; i < with_floor.linear.size(); ++i) {
    for (int ch = 0; ch < 3; ++ch) ASSERT_EQ(with_floor.linear[i][ch], without.linear[i][ch]) << i;
  }
}

TEST(Tracer, ShadowFallsWhereTheSunPutsIt) {
  // A sphere 1 above the floor: its sun shadow is centred where the line from the sphere's
  // centre away from the sun meets the floor, c - s c_z / s_z.
  Scene s = floor_scene();
  s.floor.occlusion = false;  // sun shadows only
  s.floor.sun_samples = 64;
  const Vec3 c(0, 0, 1);
  s.objects.push_back({"ball", std::make_shared<SphereShape>(Sphere{c, 0.4}), 0});
  const Lighting light = prepare_lighting(make_sky(256, 128), s);
  ASSERT_TRUE(light.has_sun);
  const RenderResult r = render(s, light);
  Scene bare = s;
  bare.objects.clear();
  const RenderResult empty = render(bare, light);
  const Vec3 sun = light.sun.direction;
  const Vec3 want = c - sun * (c.z / sun.z);
  const CatcherCamera cc = catcher_camera(s.camera);
  Vec3 centroid(0, 0, 0);
  double weight = 0;
  double far_ratio = 0;
  const Vec3 opposite = c + (c - want);  // the mirror point: no shadow there
  double best = 1e30;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 48; ++x) {
      const Vec3 d = camera_ray(cc, x + 0.5, y + 0.5).normalized();
      SurfaceHit h;
      if (s.objects[0].shape->intersect(Ray{s.camera.position, d}, 0, 1e30, &h)) continue;
      const Vec3 p = s.camera.position + d * (-s.camera.position.z / d.z);
      const std::size_t i = y * 48 + x;
      const double ratio = luminance(r.linear[i]) / luminance(empty.linear[i]);
      if (ratio < 0.5) {
        centroid += p * (1 - ratio);
        weight += 1 - ratio;
      }
      const double dist = (p - Vec3(opposite.x, opposite.y, 0)).length();
      if (dist < best) {
        best = dist;
        far_ratio = ratio;
      }
    }
  ASSERT_GT(weight, 1.0);
  centroid /= weight;
  // One floor texel of this view is 2 * 8 tan(30 deg) / 48 = 0.19 units.
  EXPECT_NEAR(centroid.x, want.x, 0.1);
  EXPECT_NEAR(centroid.y, want.y, 0.1);
  EXPECT_NEAR(far_ratio, 1.0, 1e-6);
}

std::vector<std::string> example_scenes() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(IBL_EXAMPLES_DIR)) {
    if (e.path().extension() == ".json") out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(Tracer, EveryExampleRendersFiniteAndDeterministic) {
  const auto scenes = example_scenes();
  ASSERT_GE(scenes.size(), 3u);
  for (const std::string& path : scenes) {
    Scene s = load_scene(path);
    s.camera.width = 40;
    s.camera.height = 22;
    s.render.samples = 2;
    s.floor.sun_samples = 4;
    s.floor.env_samples = 4;
    s.render.secondary_rays = true;  // the longest path through the shader
    s.render.secondary_samples = 2;
    const std::string map = resolve_scene_path(s, s.environment.map);
    EnvMap input = map == "builtin:sky" ? make_sky(256, 128) : load_envmap(map).map;
    LightingOptions lo;
    lo.verify = false;
    const Lighting light = prepare_lighting(std::move(input), s, lo);
    const RenderResult a = render(s, light);
    const RenderResult b = render(s, light);
    ASSERT_EQ(a.linear.size(), b.linear.size());
    for (std::size_t i = 0; i < a.linear.size(); ++i) {
      for (int ch = 0; ch < 3; ++ch) {
        ASSERT_TRUE(std::isfinite(a.linear[i][ch])) << path << " pixel " << i;
        ASSERT_GE(a.linear[i][ch], 0.0f) << path << " pixel " << i;
        ASSERT_EQ(a.linear[i][ch], b.linear[i][ch]) << path << " pixel " << i;
      }
    }
    EXPECT_EQ(a.display, b.display) << path;
  }
}

TEST(Tracer, TurntableFramesAreTheTurnedScenesRenders) {
  // The five-sphere example (floor, mirror, sun) small: frame k of render_turntable is, bit
  // for bit, render() of the scene turned by 2 pi k / 3, though the frames share what they
  // can and render() makes it anew.
  Scene s = load_scene(std::string(IBL_EXAMPLES_DIR) + "/five_spheres.json");
  s.camera.width = 48;
  s.camera.height = 27;
  s.environment.rotation = 0.3;
  const Lighting light = prepare_lighting(make_sky(128, 64), s);
  int seen = 0;
  double last = -1;
  const double seconds = render_turntable(
      s, light, 3,
      [&](int k, const RenderResult& r) {
        EXPECT_EQ(k, seen++);
        Scene turned = s;
        turned.environment.rotation = 0.3 + kTwoPi * k / 3;
        const RenderResult want = render(turned, light);
        ASSERT_EQ(r.linear.size(), want.linear.size());
        for (std::size_t i = 0; i < want.linear.size(); ++i) {
          ASSERT_EQ(r.linear[i], want.linear[i]) << "frame " << k << " pixel " << i;
        }
        EXPECT_EQ(r.display, want.display);
      },
      [&](double f) {
        EXPECT_GE(f, last);  // one progress over all the frames
        last = f;
        return true;
      });
  EXPECT_EQ(seen, 3);
  EXPECT_GT(seconds, 0);
  EXPECT_GT(last, 0.9);
  EXPECT_THROW(render_turntable(s, light, 0, {}), Error);
}

TEST(Tracer, CancelStopsTheRender) {
  Material m;
  Scene s = sphere_scene(m, 64);
  const Lighting light = prepare_lighting(make_sky(64, 32), s);
  int calls = 0;
  try {
    render(s, light, [&](double) { return ++calls < 2; });
    FAIL() << "expected a cancel";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kCancelled);
  }
}

TEST(Tracer, MissingMapsAreReportedNotDereferenced) {
  Material m;
  m.mix = 0.5;
  m.exponent = 8;
  Scene s = sphere_scene(m, 8);
  Lighting light = prepare_lighting(make_sky(64, 32), s);
  light.phong.clear();
  try {
    render(s, light);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
    EXPECT_NE(std::string(e.what()).find("Phong map"), std::string::npos) << e.what();
  }
}

TEST(Tracer, OnlyTheLobesTheObjectsUseAreMade) {
  Scene s = sphere_scene(Material{}, 8);
  Material glossy;
  glossy.mix = 1;
  glossy.exponent = 64;
  Material unused;
  unused.mix = 0.5;
  unused.exponent = 500;
  s.materials = {glossy, unused};
  const Lighting light = prepare_lighting(make_sky(64, 32), s);
  EXPECT_TRUE(light.diffuse.empty());
  ASSERT_EQ(light.phong.size(), 1u);
  EXPECT_EQ(light.phong[0].first, 64);
}

}  // namespace
}  // namespace ibl
