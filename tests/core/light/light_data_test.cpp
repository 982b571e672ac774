// The sun split and the hybrid irradiance on the eight blender-data panoramas (label
// blender-data): a missing panorama fails the test, it is never skipped.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "blender_data.h"
#include "ibl/sun.h"
#include "light/hybrid.h"
#include "light/hybrid_accuracy.h"
#include "test_helpers.h"

namespace ibl {
namespace {

using test::Accuracy;
using test::angle_deg;
using test::kDeg;
using test::measure;
using test::power;

struct MapExpectation {
  const char* name;
  bool has_sun;
};

// The decisions of the default settings (SunSettings) on the eight panoramas. sunrise's sun
// carries 59% of the power (DESIGN.md section 4) and courtyard has no sun in view (its
// brightest patch is sunlit wall and ground, 19 deg of spread); the others: city's sun,
// interior's and night's lamps and studio's brightest softbox are compact and deliver over
// a third of the irradiance at their normals; forest's sun glare through the leaves is 8 deg
// and delivers 24%; sunset's sun delivers 5%.
const MapExpectation kMaps[] = {{"city", true},   {"courtyard", false}, {"forest", true},
                                {"interior", true}, {"night", true},      {"studio", true},
                                {"sunrise", true},  {"sunset", false}};

class SunData : public ::testing::TestWithParam<MapExpectation> {};

TEST_P(SunData, DecisionAndEnergyConservation) {
  const MapExpectation& e = GetParam();
  const EnvMap map = test::load_blender_data(e.name);
  const SunAnalysis a = analyze_sun(map);
  EXPECT_EQ(a.has_sun, e.has_sun) << e.name << ": " << a.reason;
  // Residual + sun = input per channel to float rounding of the texel sums (1e-5).
  const auto in = power(map), res = power(a.residual);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(res[k] + a.sun.irradiance[k], in[k], 1e-5 * in[k]) << e.name << " channel " << k;
  }
  for (int y = 0; y < map.height(); ++y) {
    for (int x = 0; x < map.width(); ++x) {
      for (int k = 0; k < 3; ++k) {
        ASSERT_TRUE(std::isfinite(a.residual.at(x, y)[k]) && a.residual.at(x, y)[k] >= 0.0f) << e.name;
      }
    }
  }
  if (!a.has_sun) {
    EXPECT_EQ(a.sun_index, -1);
    return;
  }
  const BrightRegion& r = a.regions[static_cast<std::size_t>(a.sun_index)];
  EXPECT_GE(r.share, 0.2);
  EXPECT_LE(r.light.half_angle, 15.0 * kDeg);
  EXPECT_LE(r.spread_half_angle, 15.0 * kDeg);
  for (int k = 0; k < 3; ++k) EXPECT_GT(a.sun.irradiance[k], 0.0f) << e.name;
}

TEST(SunSunrise, SunIsWhereTheMapIsBrightest) {
  const EnvMap map = test::load_blender_data("sunrise");
  const SunAnalysis a = analyze_sun(map);
  ASSERT_TRUE(a.has_sun);
  // DESIGN.md section 4: the sun carries 59% of the power.
  EXPECT_NEAR(luminance(a.sun.irradiance) / luminance(a.input_power), 0.6, 0.03);
  EXPECT_GT(a.regions[0].share, 0.6);
  EXPECT_LT(a.sun.half_angle, 1.0 * kDeg);
  int bx = 0, by = 0;
  for (int y = 0; y < map.height(); ++y)
    for (int x = 0; x < map.width(); ++x)
      if (luminance(map.at(x, y)) > luminance(map.at(bx, by))) bx = x, by = y;
  EXPECT_LT(angle_deg(a.sun.direction, map.texel_direction(bx, by)), 1.0);
  EXPECT_GT(a.sun.direction.z, 0.0);  // above the horizon
}

INSTANTIATE_TEST_SUITE_P(BlenderData, SunData, ::testing::ValuesIn(kMaps),
                         [](const ::testing::TestParamInfo<MapExpectation>& p) {
                           return std::string(p.param.name);
                         });

class HybridData : public ::testing::TestWithParam<std::string> {};

// DESIGN.md section 4 gives SH9 on these maps 0.5-3.3% mean and 1.7-11.6% max error of the
// peak; the hybrid must stay within 0.5% mean and 1% max on every one of them.
TEST_P(HybridData, AgainstTheExactTexelSum) {
  const std::string name = GetParam();
  const EnvMap map = test::load_blender_data(name);
  const SunAnalysis a = analyze_sun(map);
  const HybridIrradiance h = make_hybrid_irradiance(a);
  const Accuracy acc = measure(map, a, h, 240);
  std::printf("[ hybrid   ] %-9s sun %-3s probes %d  mean %.4f%%  max %.4f%% of peak  (residual: %s)\n",
              name.c_str(), a.has_sun ? "yes" : "no", acc.probes, 100 * acc.mean, 100 * acc.max,
              h.report.detail.c_str());
  EXPECT_LE(acc.mean, 0.005) << name;
  EXPECT_LE(acc.max, 0.01) << name;
}

INSTANTIATE_TEST_SUITE_P(BlenderData, HybridData,
                         ::testing::ValuesIn(test::blender_data_maps()),
                         [](const ::testing::TestParamInfo<std::string>& p) { return p.param; });

}  // namespace
}  // namespace ibl
