#include "ibl/median_cut.h"

#include <gtest/gtest.h>

#include <cmath>

#include "ibl/error.h"
#include "prefilter/exact.h"
#include "ibl/sky.h"
#include "ibl/stats.h"

namespace ibl {
namespace {

TEST(MedianCut, LightsCarryTheMapsEnergyExactly) {
  const EnvMap sky = make_sky(256, 128);
  const MapStats s = compute_stats(sky);
  for (int count : {1, 4, 16, 64, 256}) {
    const std::vector<PointLight> lights = median_cut(sky, count);
    // A region of one texel is not cut further, so the sun's texels can end the cutting early.
    EXPECT_LE(static_cast<int>(lights.size()), count);
    EXPECT_GE(static_cast<int>(lights.size()), std::min(count, 16));
    double e[3] = {0, 0, 0};
    for (const PointLight& l : lights)
      for (int k = 0; k < 3; ++k) e[k] += l.energy[k];
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(e[k], s.power[k], 1e-4 * s.power[k]);
  }
}

TEST(MedianCut, RegionsHoldEqualEnergyAndTileTheMap) {
  EnvMap m(64, 32);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 64; ++x) m.set(x, y, Rgb(1, 1, 1));
  const std::vector<PointLight> lights = median_cut(m, 16);
  EXPECT_EQ(lights.size(), 16u);
  long texels = 0;
  for (const PointLight& l : lights) {
    texels += static_cast<long>(l.x1 - l.x0) * (l.y1 - l.y0);
    // A constant map: every region 1/16 of 4 pi within a texel row's worth.
    EXPECT_NEAR(l.energy.x, kFourPi / 16, 0.25 * kFourPi / 16);
  }
  EXPECT_EQ(texels, 64L * 32L);
}

TEST(MedianCut, OneSmallSunIsOneLightAtItsCentroid) {
  // A dark map with one bright disk: with 1 light, it points at the disk's centre.
  SkyParams p = default_sky_params();
  p.zenith = p.horizon = p.ground = Rgb(0, 0, 0);
  const EnvMap m = make_sky(512, 256, p);
  const std::vector<PointLight> lights = median_cut(m, 1);
  EXPECT_GT(lights[0].direction.dot(p.sun_direction.normalized()), std::cos(0.2 * kPi / 180));
  EXPECT_NEAR(lights[0].energy.x, p.sun_irradiance.x, 1e-3 * p.sun_irradiance.x);
}

TEST(MedianCut, MoreLightsApproachTheExactDiffuse) {
  const EnvMap sky = make_sky(256, 128);
  double last = 1e9;
  for (int count : {4, 16, 64, 256}) {
    const std::vector<PointLight> lights = median_cut(sky, count);
    double worst = 0, peak = 0;
    for (int i = 0; i < 64; ++i) {
      const double z = -1 + (i + 0.5) / 32.0;
      const double phi = 2.4 * i;
      const Vec3 n(std::sqrt(std::max(0.0, 1 - z * z)) * std::cos(phi), std::sqrt(std::max(0.0, 1 - z * z)) * std::sin(phi), z);
      const double ref = luminance(convolve_exact_at(sky, Lobe::diffuse(), n));
      peak = std::max(peak, ref);
      worst = std::max(worst, std::fabs(luminance(point_lights_diffuse(lights, n)) - ref));
    }
    EXPECT_LT(worst / peak, last * 1.05) << count;
    last = worst / peak;
  }
  EXPECT_LT(last, 0.02);
}

TEST(MedianCut, ChoosesTheFewestMeetingTheTolerance) {
  const EnvMap sky = make_sky(256, 128);
  const LightCountChoice c = choose_light_count(sky, 0.02, 1024, 128);
  EXPECT_TRUE(c.met);
  EXPECT_LE(c.max_error, 0.02);
  if (c.count > 1) {
    // Half as many lights do not meet it (else the choice was not the fewest).
    const LightCountChoice fewer = choose_light_count(sky, 0.02, c.count / 2, 128);
    EXPECT_GT(fewer.max_error, 0.02);
  }
}

TEST(MedianCut, RejectsBadArguments) {
  EXPECT_THROW(median_cut(EnvMap(), 4), Error);
  EXPECT_THROW(median_cut(EnvMap(8, 4), 0), Error);
  EXPECT_THROW(choose_light_count(EnvMap(8, 4), 0.0), Error);
}

}  // namespace
}  // namespace ibl
