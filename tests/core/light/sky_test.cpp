#include "ibl/sky.h"

#include <gtest/gtest.h>

#include "ibl/stats.h"

namespace ibl {
namespace {

TEST(Sky, SunEnergyIsExactAtEveryResolution) {
  const SkyParams p = default_sky_params();
  SkyParams no_sun = p;
  for (int w : {8, 64, 256, 1024}) {
    const EnvMap sky = make_sky(w, w / 2, p);
    // Energy of the sky alone, texel by texel, as make_sky lays it down.
    double sky_only[3] = {0, 0, 0};
    for (int y = 0; y < sky.height(); ++y)
      for (int x = 0; x < sky.width(); ++x) {
        const Rgb c = sky_radiance(no_sun, sky.texel_direction(x, y));
        for (int k = 0; k < 3; ++k) sky_only[k] += c[k] * sky.texel_solid_angle(y);
      }
    const MapStats s = compute_stats(sky);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(s.power[k] - sky_only[k], p.sun_irradiance[k], 2e-4 * p.sun_irradiance[k]) << w;
    }
  }
}

}  // namespace
}  // namespace ibl
