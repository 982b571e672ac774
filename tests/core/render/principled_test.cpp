// The Principled material (scene.h, render/principled.h) in both tracers, against closed
// forms: the furnace (a white material in a constant map shows the map, by the split sum's
// second factor and by the path tracer's integral of the BRDF), the mirror (the map at r
// times S), Frostbite's direction at its ends, and what the scene file accepts.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "ibl/dfg.h"
#include "ibl/error.h"
#include "ibl/ggx.h"
#include "ibl/reference_tracer.h"
#include "ibl/scene_file.h"
#include "ibl/sky.h"
#include "ibl/tracer.h"
#include "render/principled.h"
#include "render/sphere_scene.h"
#include "sphere/rng.h"
#include "sphere/sampling.h"
#include "sphere/sequence.h"

namespace ibl {
namespace {

Material principled(const Rgb& base, double metallic, double roughness, double ior = 1.5) {
  Material m;
  m.name = "principled";
  m.model = Material::Model::kPrincipled;
  m.albedo = base;
  m.metallic = metallic;
  m.roughness = roughness;
  m.ior = ior;
  return m;
}

using test::constant_map;
using test::sphere_scene;

bool pixel_hit(const Scene& s, int x, int y, Vec3* n, Vec3* dir) {
  Vec3 p;
  return test::pixel_hit(s, x, y, &p, n, dir);
}

TEST(Principled, WhiteMaterialsReflectAConstantMapExactly) {
  // White metal: S(mu, F0 = 1) = A + B compensated to exactly 1 (dfg.h). White dielectric:
  // W_d + S(F0_d) = (1 - S_d) + S_d = 1. Either way the pixel is the map's L: the GGX map of
  // a constant is that constant, and so is the diffuse map.
  const Rgb L(0.7f, 1.3f, 2.1f);
  for (double metallic : {0.0, 1.0}) {
    for (double r : {0.0, 0.05, 0.3, 0.7, 1.0}) {
      const Scene s = sphere_scene(principled(Rgb(1, 1, 1), metallic, r), 12);
      LightingOptions lo;
      lo.verify = false;
      const Lighting light = prepare_lighting(constant_map(64, 32, L), s, lo);
      const RenderResult out = render(s, light);
      int hits = 0;
      for (int y = 0; y < 12; ++y)
        for (int x = 0; x < 12; ++x) {
          Vec3 n, d;
          if (!pixel_hit(s, x, y, &n, &d)) continue;
          ++hits;
          for (int c = 0; c < 3; ++c) {
            ASSERT_NEAR(out.linear[y * 12 + x][c], L[c], 2e-4 * L[c])
                << "metallic " << metallic << " roughness " << r << " at " << x << "," << y;
          }
        }
      EXPECT_GT(hits, 40);
    }
  }
}

TEST(Principled, BrdfIntegratesToTheTablesAlbedo) {
  // The path tracer's BRDF (principled_eval) integrated over the hemisphere by its own
  // sampler (GGX's visible reflection plus cosine, the mixture's pdf) must give W_d + S: the
  // table's A, B (a quadrature of ggx.h, 5.7e-4) against a Monte Carlo of the same BRDF.
  const DfgTable& table = shared_dfg_table();
  const Vec3 n(0, 0, 1);
  for (double mu : {0.15, 0.5, 0.95}) {
    for (double r : {0.2, 0.5, 0.9}) {
      const Material m = principled(Rgb(0.9f, 0.6f, 0.3f), 0.5, r);
      const PrincipledPoint p = principled_point(m, mu, table);
      const Vec3 v(std::sqrt(1 - mu * mu), 0, mu);
      const int count = 1 << 17;
      double sum[3] = {0, 0, 0};
      Pcg32 rng(11);
      for (int i = 0; i < count; ++i) {
        const Vec2 u = sobol_2d(static_cast<std::uint32_t>(i), 5u);
        const bool spec = rng.next_double() < 0.5;
        const Vec3 l = spec ? sample_ggx_reflection(p.alpha, n, v, u) : sample_cosine_hemisphere(n, u);
        const double pdf = 0.5 * pdf_ggx_reflection(p.alpha, n, v, l) + 0.5 * pdf_cosine_hemisphere(n.dot(l));
        if (!(pdf > 0)) continue;
        const Rgb f = principled_eval(p, n, v, l);
        for (int c = 0; c < 3; ++c) sum[c] += f[c] / pdf;
      }
      for (int c = 0; c < 3; ++c) {
        const double want = p.diffuse_weight[c] + p.specular_albedo[c];
        EXPECT_NEAR(sum[c] / count, want, 4e-3 * want + 1e-3) << "mu " << mu << " r " << r << " ch " << c;
      }
    }
  }
}

TEST(Principled, ReferenceTracerFurnace) {
  // The brute-force path tracer in a constant map: a white metal and a white dielectric of
  // roughness 0.4 show the map, within its Monte Carlo noise and the table's error.
  const Rgb L(1, 1, 1);
  for (double metallic : {0.0, 1.0}) {
    Scene s = sphere_scene(principled(Rgb(1, 1, 1), metallic, 0.4), 8);
    ReferenceSettings rs;
    rs.samples = 512;
    rs.max_bounces = 1;
    const ReferenceResult ref = render_reference(s, constant_map(64, 32, L), rs);
    double sum = 0;
    int hits = 0;
    for (std::size_t i = 0; i < ref.linear.size(); ++i) {
      if (ref.object[i] != 0) continue;
      sum += luminance(ref.linear[i]);
      ++hits;
    }
    ASSERT_GT(hits, 10);
    EXPECT_NEAR(sum / hits, 1.0, 0.01) << "metallic " << metallic;
  }
}

TEST(Principled, MirrorIsTheMapAtRTimesTheAlbedo) {
  // Roughness below kMinGgxRoughness: the input map at the mirror direction times
  // S(mu, F0) (a metal: no diffuse), as a closed form of the pixel.
  EnvMap map(64, 32);
  Pcg32 rng(3);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 64; ++x) map.set(x, y, Rgb(rng.next_float(), rng.next_float(), rng.next_float()));
  const Material m = principled(Rgb(0.9f, 0.7f, 0.4f), 1, 0.01);
  Scene s = sphere_scene(m, 16);
  s.environment.split_sun = false;
  s.render.footprints = false;  // the map at r itself, not its mean over the pixel's cone
  const Lighting light = prepare_lighting(map, s);
  EXPECT_TRUE(light.ggx.empty());
  EXPECT_TRUE(light.diffuse.empty());
  const RenderResult out = render(s, light);
  int hits = 0;
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x) {
      Vec3 n, d;
      if (!pixel_hit(s, x, y, &n, &d)) continue;
      ++hits;
      const Vec3 r = (d - n * (2 * d.dot(n))).normalized();
      const PrincipledPoint p = principled_point(m, -d.dot(n), shared_dfg_table());
      const Rgb want = map.lookup(r);
      for (int c = 0; c < 3; ++c) {
        ASSERT_NEAR(out.linear[y * 16 + x][c], want[c] * p.specular_albedo[c], 1e-5) << x << "," << y;
      }
    }
  EXPECT_GT(hits, 60);
}

TEST(Principled, FrostbiteDirectionAtItsEnds) {
  const Vec3 n(0, 0, 1);
  const Vec3 r = Vec3(0.6, 0, 0.8);
  // alpha 0: the mirror direction; alpha 1: the normal.
  const Vec3 a = frostbite_direction(n, r, 0.0);
  const Vec3 b = frostbite_direction(n, r, 1.0);
  EXPECT_NEAR((a - r).length(), 0.0, 1e-12);
  EXPECT_NEAR((b - n).length(), 0.0, 1e-12);
  const Vec3 c = frostbite_direction(n, r, 0.3);
  EXPECT_NEAR(c.length(), 1.0, 1e-12);
  EXPECT_GT(c.z, r.z);  // pulled toward n
}

TEST(Principled, SceneFileAndLobes) {
  const std::string json = R"({
    "materials": {
      "gold": {"base_color": [1, 0.8, 0.3], "metallic": 1, "roughness": 0.3},
      "paint": {"base_color": 0.5, "roughness": 0.6, "ior": 1.45},
      "chrome": {"metallic": 1, "roughness": 0},
      "unused": {"roughness": 0.9},
      "phong": {"albedo": 0.5, "exponent": 32, "mix": 0.5}
    },
    "objects": [
      {"type": "sphere", "center": [0, 0, 0], "material": "gold"},
      {"type": "sphere", "center": [3, 0, 0], "material": "paint"},
      {"type": "sphere", "center": [6, 0, 0], "material": "chrome"},
      {"type": "sphere", "center": [9, 0, 0], "material": "phong"},
      {"type": "sphere", "center": [12, 0, 0], "material": "gold"}
    ]})";
  const Scene s = parse_scene(json, "inline.json", ".");
  ASSERT_EQ(s.materials.size(), 5u);
  const std::vector<double> rs = scene_roughnesses(s);
  ASSERT_EQ(rs.size(), 2u);  // gold, paint; chrome is a mirror, "unused" costs nothing
  EXPECT_EQ(rs[0], 0.3);
  EXPECT_EQ(rs[1], 0.6);
  const std::vector<Lobe> lobes = scene_lobes(s);
  std::vector<std::string> names;
  for (const Lobe& l : lobes) names.push_back(l.name());
  EXPECT_EQ(names, (std::vector<std::string>{"diffuse", "phong_32", "ggx_0.3", "ggx_0.6"}));
  EXPECT_TRUE(scene_has_principled(s));

  // Phong's keys in a Principled material, and values out of range, are named errors.
  const auto error_of = [](const std::string& text) -> std::string {
    try {
      parse_scene(text, "bad.json", ".").validate();
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(error_of(R"({"materials": {"m": {"roughness": 0.3, "mix": 0.5}}})").find("\"mix\""), std::string::npos);
  EXPECT_NE(error_of(R"({"materials": {"m": {"metallic": 1.5}}})").find("metallic must be in [0, 1]"), std::string::npos);
  EXPECT_NE(error_of(R"({"materials": {"m": {"roughness": -0.1}}})").find("roughness must be in [0, 1]"), std::string::npos);
  EXPECT_NE(error_of(R"({"materials": {"m": {"roughness": 0.5, "ior": 0.5}}})").find("ior must be in [1, 10]"), std::string::npos);
  EXPECT_NE(error_of(R"({"materials": {"m": {"roughness": 0.5, "sheen": 1}}})").find("sheen"), std::string::npos);
}

}  // namespace
}  // namespace ibl
