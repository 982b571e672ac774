// Where the seed's methods are known to fail, as tests (the numbers are in docs/stability.md):
// the concave box, where plain IBL sees through walls, and small very bright spots over a
// fractal, where the specular clamp trades bias for less variance.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "ibl/error.h"
#include "ibl/image_io.h"
#include "ibl/reference_tracer.h"
#include "ibl/scene_file.h"
#include "ibl/sky.h"
#include "ibl/tracer.h"

namespace ibl {
namespace {

TEST(RegionError, OnlyPixelsWhoseNeighbourhoodIsTheObject) {
  // 5 x 4 pixels: object 0 fills columns 0-3, column 4 is the background. The interior
  // pixels of object 0 are (1, 1), (2, 1), (1, 2), (2, 2); (3, y) touches the background.
  ReferenceResult ref;
  ref.width = 5;
  ref.height = 4;
  ref.object.assign(20, 0);
  ref.linear.assign(20, Rgb(2, 2, 2));
  for (int y = 0; y < 4; ++y) ref.object[static_cast<std::size_t>(y) * 5 + 4] = ReferenceResult::kBackground;
  std::vector<Rgb> picture(20, Rgb(2, 2, 2));
  picture[1 * 5 + 1] = Rgb(3, 3, 3);  // interior: counted, |3 - 2| = 1
  picture[2 * 5 + 2] = Rgb(1, 1, 1);  // interior: counted, |1 - 2| = 1
  picture[1 * 5 + 3] = Rgb(9, 9, 9);  // edge of the object: left out
  picture[0 * 5 + 1] = Rgb(9, 9, 9);  // the border row: left out
  const RegionError e = region_error(picture, ref, 0);
  EXPECT_EQ(e.pixels, 4);
  EXPECT_NEAR(e.abs_diff, 2.0, 1e-12);
  EXPECT_NEAR(e.reference, 8.0, 1e-12);
  EXPECT_NEAR(e.relative(), 0.25, 1e-12);
  EXPECT_EQ(region_error(picture, ref, 1).pixels, 0);
  EXPECT_EQ(region_error(picture, ref, 1).relative(), 0.0);
  picture.pop_back();
  EXPECT_THROW(region_error(picture, ref, 0), Error);
}

TEST(Stability, SecondaryRaysFixTheConcaveBox) {
  // Plain IBL lights the open box's inner walls with the whole sky; the brute-force path
  // tracer knows the walls hide it. Secondary rays must bring the box's error down by at
  // least a third (measured at 160x90: 5.3% -> 2.2%).
  Scene s = load_scene(std::string(IBL_EXAMPLES_DIR) + "/open_box.json");
  s.camera.width = 64;
  s.camera.height = 36;
  s.floor.enabled = false;
  const EnvMap sky = make_sky(256, 128);
  ReferenceSettings rs;
  rs.samples = 256;
  const ReferenceResult ref = render_reference(s, sky, rs);
  LightingOptions lo;
  lo.verify = false;
  const Lighting light = prepare_lighting(sky, s, lo);
  s.render.samples = 4;
  const double plain = region_error(render(s, light).linear, ref, 0).relative();
  s.render.secondary_rays = true;
  s.render.secondary_samples = 32;
  const double bounced = region_error(render(s, light).linear, ref, 0).relative();
  std::printf("open box: plain IBL %.2f%%, secondary rays %.2f%% against the path tracer\n",
              100 * plain, 100 * bounced);
  EXPECT_GT(plain, 0.03);  // the failure is real
  EXPECT_LT(bounced, plain * 2 / 3);
}

// The spread between seeds: mean over bright pixels of std / mean of a pixel's luminance.
double seed_spread(Scene s, const Lighting& light, int seeds) {
  std::vector<std::vector<double>> runs;
  for (int k = 0; k < seeds; ++k) {
    s.render.seed = static_cast<std::uint32_t>(k + 1);
    const RenderResult r = render(s, light);
    std::vector<double> l;
    for (const Rgb& c : r.linear) l.push_back(luminance(c));
    runs.push_back(l);
  }
  double sum = 0;
  int n = 0;
  for (std::size_t i = 0; i < runs[0].size(); ++i) {
    double m = 0, m2 = 0;
    for (const auto& run : runs) {
      m += run[i];
      m2 += run[i] * run[i];
    }
    m /= seeds;
    if (m <= 0.02) continue;
    sum += std::sqrt(std::max(0.0, m2 / seeds - m * m)) / m;
    ++n;
  }
  return n ? sum / n : 0;
}

TEST(Stability, SpecularClampCutsTheSpreadUnderBrightSpots) {
  // The Mandelbulb under three single-texel spots 10^4 times the sky: the spread between
  // seeds falls with sub-pixel samples, and the clamp cuts it further (measured at 64x36:
  // 9.7% -> 5.8% at 4 samples).
  Scene s = load_scene(std::string(IBL_EXAMPLES_DIR) + "/mandelbulb.json");
  s.camera.width = 24;
  s.camera.height = 14;
  s.floor.enabled = false;
  const EnvMap map = load_envmap(resolve_scene_path(s, s.environment.map)).map;
  LightingOptions lo;
  lo.verify = false;
  const Lighting light = prepare_lighting(map, s, lo);
  s.render.samples = 1;
  const double one = seed_spread(s, light, 4);
  s.render.samples = 4;
  const double four = seed_spread(s, light, 4);
  s.render.specular_clamp = 1.0;
  const double clamped = seed_spread(s, light, 4);
  std::printf("spots: spread %.2f%% at 1 sample, %.2f%% at 4, %.2f%% at 4 with the clamp\n",
              100 * one, 100 * four, 100 * clamped);
  EXPECT_LT(four, one);
  EXPECT_LT(clamped, four);
}

}  // namespace
}  // namespace ibl
