// The tracer's Principled materials against the brute-force path tracer of the same BRDF
// (reference_tracer.h, render/principled.h) on real panoramas: what the split sum, the GGX
// maps, Frostbite's direction and the split-off sun cost on each material of
// examples/principled_spheres.json, one lone sphere at a time (so no sphere reflects another:
// the difference is the fast tracer's approximations alone, the split sum above all).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "blender_data.h"
#include "ibl/image_io.h"
#include "ibl/reference_tracer.h"
#include "ibl/scene_file.h"
#include "ibl/tracer.h"
#include "render/sphere_scene.h"

namespace ibl {
namespace {

struct Errors {
  double plain = 0;      // region_error().relative() of the plain tracer
  double secondary = 0;  // with secondary rays (the lobe below the surface blocked by it)
  double noise = 0;      // the reference's own: |ref(seed 7) - ref(seed 8)| / sqrt 2
};

Errors measure(const Material& m, const EnvMap& input, const std::string& label) {
  // 40x40 pixels, seen from 25 degrees above, 16 jittered samples a pixel (set below).
  Scene s = test::sphere_scene(m, 40, 0.44);
  s.render.jitter = true;
  ReferenceSettings rs;
  rs.samples = 1024;
  rs.max_bounces = 1;  // a lone convex sphere: nothing to bounce off
  const ReferenceResult ref = render_reference(s, input, rs);
  rs.seed = 8;
  const ReferenceResult ref2 = render_reference(s, input, rs);
  Errors e;
  e.noise = region_error(ref2.linear, ref, 0).relative() / std::sqrt(2.0);
  LightingOptions lo;
  lo.verify = false;
  const Lighting light = prepare_lighting(input, s, lo);
  s.render.samples = 16;
  s.render.sun_samples = 16;
  e.plain = region_error(render(s, light).linear, ref, 0).relative();
  s.render.secondary_rays = true;
  s.render.secondary_samples = 64;
  const RenderResult got = render(s, light);
  e.secondary = region_error(got.linear, ref, 0).relative();
  if (const char* dir = std::getenv("IBL_PRINCIPLED_IMAGES")) {  // to look at them
    EnvMap a(got.width, got.height), b(got.width, got.height);
    for (int y = 0; y < got.height; ++y)
      for (int x = 0; x < got.width; ++x) {
        a.set(x, y, got.linear[static_cast<std::size_t>(y) * got.width + x]);
        b.set(x, y, ref.linear[static_cast<std::size_t>(y) * got.width + x]);
      }
    SaveOptions so;
    so.overwrite = true;
    save_envmap(std::string(dir) + "/" + label + "_tracer.exr", a, so);
    save_envmap(std::string(dir) + "/" + label + "_reference.exr", b, so);
  }
  return e;
}

TEST(PrincipledData, LoneSpheresAgainstThePathTracer) {
  const Scene example = load_scene(std::string(IBL_EXAMPLES_DIR) + "/principled_spheres.json");
  for (const std::string map : {"sunrise", "studio"}) {
    const EnvMap input = test::load_blender_data(map);
    for (const Material& m : example.materials) {
      const Errors e = measure(m, input, map + "_" + m.name);
      std::printf("%-8s %-16s plain %6.2f%%  secondary rays %6.2f%%  reference noise %6.2f%%\n", map.c_str(),
                  m.name.c_str(), 100 * e.plain, 100 * e.secondary, 100 * e.noise);
      RecordProperty(map + "_" + m.name, std::to_string(e.plain));
      // What was measured (docs/ggx.md), with about a quarter more, plus twice the
      // reference's noise. Both tracers share the BRDF (the furnace tests check it, and the
      // addon's Principled checks check it against Cycles), so this is the fast tracer's own
      // error: the split sum's, a few % on dielectrics, growing on metals as the lobe
      // narrows and the light gets harder (studio's softboxes at grazing angles).
      const double base = m.metallic == 0 ? 0.04
                          : m.roughness < 0.2 ? 0.34
                          : m.roughness < 0.5 ? 0.22
                          : m.roughness < 0.8 ? 0.16 : 0.08;
      EXPECT_LT(e.plain, base + 2 * e.noise) << map << " " << m.name;
      EXPECT_LT(e.secondary, base + 2 * e.noise) << map << " " << m.name << ", secondary rays";
    }
  }
}

}  // namespace
}  // namespace ibl
