#include "ibl/sun.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "ibl/equirect.h"
#include "ibl/error.h"
#include "sphere/rng.h"
#include "ibl/sky.h"
#include "test_helpers.h"

namespace ibl {
namespace {

using test::angle_deg;
using test::from_az_el;
using test::kDeg;
using test::power;

EnvMap constant_map(int w, int h, Rgb c) {
  EnvMap m(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) m.set(x, y, c);
  return m;
}

struct SunCase {
  const char* name;
  double az_deg, el_deg, half_angle_deg;
  Rgb irradiance;
};

// Suns at the pole, on the seam (azimuth 180 deg is column 0 / W-1 in Blender's convention),
// on the horizon (half above the ground), below it, from 0.25 to 10 deg, in several colours.
const SunCase kCases[] = {
    {"default", 60, 35, 1.5, Rgb(12, 10.5f, 8.5f)},
    {"north_pole", 0, 90, 2.0, Rgb(15, 15, 15)},
    {"near_pole_tiny", 37, 89.8, 0.25, Rgb(9, 8, 7)},
    {"south_pole", 0, -90, 0.5, Rgb(3, 6, 20)},
    {"seam", 180, 12, 1.0, Rgb(20, 5, 1)},
    {"seam_tiny", 179.9, 40, 0.25, Rgb(10, 10, 10)},
    {"horizon", -45, 0, 3.0, Rgb(30, 22, 12)},
    {"tiny", 123.4, 47, 0.25, Rgb(6, 7, 9)},
    {"tiny_odd", -77.7, 21.3, 0.25, Rgb(10, 9, 6)},
    {"half_degree", 10, 55, 0.5, Rgb(12, 12, 12)},
    {"five", 200, 60, 5.0, Rgb(40, 35, 30)},
    {"ten", -100, 25, 10.0, Rgb(60, 50, 40)},
    {"ten_pole", 0, 90, 10.0, Rgb(50, 60, 70)},
};

// Whether make_sky's disk touches at least 3 rows or 3 columns of texels. A disk under two
// texels across can fall inside a 2 x 2 block; its four texels then hold its energy and
// centroid but not its size (a smaller, brighter disk gives the same four values to within
// make_sky's own sub-sampling), so only resolved disks are held to 10% in size.
bool resolved(const EnvMap& map, const SkyParams& p) {
  std::vector<char> rows(map.height(), 0), cols(map.width(), 0);
  for (int y = 0; y < map.height(); ++y) {
    for (int x = 0; x < map.width(); ++x) {
      if (!(map.at(x, y) == sky_radiance(p, map.texel_direction(x, y)))) rows[y] = cols[x] = 1;
    }
  }
  return std::count(rows.begin(), rows.end(), 1) >= 3 || std::count(cols.begin(), cols.end(), 1) >= 3;
}

void check_synthetic(const char* name, const SkyParams& p, bool require_resolved) {
  const EnvMap map = make_sky(1024, 512, p);
  const SunAnalysis a = analyze_sun(map);
  ASSERT_TRUE(a.has_sun) << name << ": " << a.reason;
  const DiskLight& s = a.sun;
  EXPECT_LT(angle_deg(s.direction, p.sun_direction), 0.1) << name;
  const bool res = resolved(map, p);
  if (require_resolved) {
    EXPECT_TRUE(res) << name << ": pick a position where the disk is resolved";
  }
  // Unresolved: the size is not in the data; the fit still lands within a factor 1.35.
  EXPECT_NEAR(s.half_angle / p.sun_half_angle, 1.0, res ? 0.1 : 0.35)
      << name << ": alpha " << s.half_angle / kDeg << " deg, resolved " << res;
  EXPECT_NEAR(s.extent, extent_of_half_angle(s.half_angle), 1e-15) << name;
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(s.irradiance[k] / p.sun_irradiance[k], 1.0, 0.005) << name << " channel " << k;
  }
  // One sun, one region: the seam and the poles do not cut it in pieces.
  EXPECT_EQ(a.regions_found, 1) << name;
  EXPECT_GT(a.regions[0].share, 0.5) << name;
}

class SunSynthetic : public ::testing::TestWithParam<SunCase> {};

TEST_P(SunSynthetic, DirectionSizeEnergy) {
  const SunCase& c = GetParam();
  SkyParams p = default_sky_params();
  p.sun_direction = from_az_el(c.az_deg, c.el_deg);
  p.sun_half_angle = c.half_angle_deg * kDeg;
  p.sun_irradiance = c.irradiance;
  check_synthetic(c.name, p, true);
}

INSTANTIATE_TEST_SUITE_P(Suns, SunSynthetic, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<SunCase>& p) { return std::string(p.param.name); });

TEST(Sun, SmallSunsAtRandomPlaces) {
  Pcg32 rng(77);
  for (int i = 0; i < 8; ++i) {
    SkyParams p = default_sky_params();
    const double z = 1.8 * rng.next_double() - 0.9, phi = kTwoPi * rng.next_double();
    const double r = std::sqrt(1.0 - z * z);
    p.sun_direction = Vec3(r * std::cos(phi), r * std::sin(phi), z);
    p.sun_half_angle = (0.25 + 0.35 * rng.next_double()) * kDeg;
    p.sun_irradiance = Rgb(8, 8, 8) * (0.5f + rng.next_float());
    check_synthetic(("random " + std::to_string(i)).c_str(), p, false);
  }
}

TEST(Sun, ResidualPlusSunIsTheInput) {
  for (const SunCase& c : {kCases[1], kCases[4], kCases[6], kCases[11]}) {
    SkyParams p = default_sky_params();
    p.sun_direction = from_az_el(c.az_deg, c.el_deg);
    p.sun_half_angle = c.half_angle_deg * kDeg;
    p.sun_irradiance = c.irradiance;
    const EnvMap map = make_sky(512, 256, p);
    const SunAnalysis a = analyze_sun(map);
    ASSERT_TRUE(a.has_sun) << c.name;
    const auto in = power(map), res = power(a.residual);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(res[k] + a.sun.irradiance[k], in[k], 1e-5 * in[k]) << c.name << " channel " << k;
      EXPECT_NEAR(a.input_power[k], in[k], 1e-5 * in[k]);
      EXPECT_NEAR(a.residual_power[k], res[k], 1e-5 * in[k]);
    }
    // The residual is the sky without its sun: near the sun it is within the sky's own range.
    const Rgb sky = sky_radiance(p, p.sun_direction);
    const Rgb got = a.residual.lookup_nearest(p.sun_direction);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], sky[k], 0.25 * sky[k] + 0.02) << c.name;
    // Outside the region, the residual is the input texel for texel.
    int changed = 0;
    for (int y = 0; y < map.height(); ++y) {
      for (int x = 0; x < map.width(); ++x) {
        if (!(map.at(x, y) == a.residual.at(x, y))) {
          ++changed;
          EXPECT_LT(angle_deg(map.texel_direction(x, y), p.sun_direction), 2.0 * c.half_angle_deg + 2.0)
              << c.name << " texel " << x << "," << y;
        }
      }
    }
    EXPECT_LE(changed, a.regions[0].texels);
  }
}

// A sun of one colour over a sky of another (found by fuzzing the C ABI): a green texel of 5000
// in a uniform (0.1, 0.2, 1) sky. The fill under it must not exceed its red and blue, or E_sun
// goes negative there and the residual gains power; every channel of E >= 0, and the residual
// plus the sun is still the input.
TEST(Sun, GreenSunOverABlueSkyHasNoNegativeChannel) {
  EnvMap map(32, 16);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 32; ++x) map.set(x, y, Rgb(0.1f, 0.2f, 1.0f));
  map.set(10, 5, Rgb(0.0f, 5000.0f, 0.0f));
  const SunAnalysis a = analyze_sun(map);
  ASSERT_FALSE(a.regions.empty());
  const auto in = power(map), res = power(a.residual);
  for (const auto& r : a.regions) {
    for (int k = 0; k < 3; ++k) EXPECT_GE(r.light.irradiance[k], 0.0f) << "channel " << k;
  }
  for (int k = 0; k < 3; ++k) {
    EXPECT_LE(res[k], in[k] * (1 + 1e-6)) << "channel " << k;
    if (a.has_sun) EXPECT_NEAR(res[k] + a.sun.irradiance[k], in[k], 1e-5 * in[k]) << "channel " << k;
  }
}

TEST(Sun, NoSunOnSmoothMaps) {
  const int w = 512, h = 256;
  EnvMap half(w, h), gradient(w, h), black(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const Vec3 d = half.texel_direction(x, y);
      half.set(x, y, d.z > 0 ? Rgb(1, 1, 1) : Rgb(0, 0, 0));
      // A strong smooth gradient: 1000 : 1 from the nadir to the zenith.
      const float g = static_cast<float>(std::pow(10.0, 1.5 * (d.z + 1.0)));
      gradient.set(x, y, Rgb(g, 0.8f * g, 0.6f * g));
    }
  }
  const struct {
    const char* name;
    EnvMap map;
  } maps[] = {{"constant", constant_map(w, h, Rgb(0.5f, 1.0f, 2.0f))},
              {"half_sky", half},
              {"gradient", gradient},
              {"black", black},
              {"default_sky_without_sun", [] {
                 SkyParams p = default_sky_params();
                 p.sun_irradiance = Rgb(0, 0, 0);
                 return make_sky(512, 256, p);
               }()}};
  for (const auto& m : maps) {
    const SunAnalysis a = analyze_sun(m.map);
    EXPECT_FALSE(a.has_sun) << m.name << ": " << a.reason;
    EXPECT_TRUE(a.regions.empty()) << m.name << ": " << a.regions.size() << " regions";
    EXPECT_EQ(a.sun_index, -1);
    ASSERT_EQ(a.residual.width(), m.map.width());
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) ASSERT_TRUE(a.residual.at(x, y) == m.map.at(x, y)) << m.name;
  }
}

TEST(Sun, DecisionThresholdsAreSettings) {
  const EnvMap map = make_sky(512, 256);  // the default sun: 1.5 deg, share about 0.8
  SunSettings s;
  ASSERT_TRUE(analyze_sun(map, s).has_sun);
  s.min_share = 0.99;
  const SunAnalysis strict = analyze_sun(map, s);
  EXPECT_FALSE(strict.has_sun) << strict.reason;
  EXPECT_EQ(strict.regions.size(), 1u);  // still measured and reported
  s = SunSettings();
  s.max_half_angle = 1.0 * kDeg;
  EXPECT_FALSE(analyze_sun(map, s).has_sun);
  s = SunSettings();
  s.seed_contrast = 1e9;  // no texel is that bright: no region at all
  const SunAnalysis none = analyze_sun(map, s);
  EXPECT_FALSE(none.has_sun);
  EXPECT_EQ(none.regions_found, 0);
}

TEST(Sun, TwoSunsTheStrongerWinsAndBothAreListed) {
  SkyParams p = default_sky_params();
  EnvMap map = make_sky(512, 256, p);
  // A second, weaker sun elsewhere, added with the same rendering.
  SkyParams q = p;
  q.sun_direction = from_az_el(-120, 20);
  q.sun_half_angle = 0.8 * kDeg;
  q.sun_irradiance = Rgb(3, 3, 3);
  const EnvMap other = make_sky(512, 256, q);
  SkyParams bare = q;
  bare.sun_irradiance = Rgb(0, 0, 0);
  const EnvMap sky = make_sky(512, 256, bare);
  for (int y = 0; y < map.height(); ++y)
    for (int x = 0; x < map.width(); ++x) map.set(x, y, map.at(x, y) + other.at(x, y) - sky.at(x, y));
  const SunAnalysis a = analyze_sun(map);
  ASSERT_TRUE(a.has_sun);
  ASSERT_EQ(a.regions.size(), 2u);
  EXPECT_EQ(a.sun_index, 0);
  EXPECT_LT(angle_deg(a.sun.direction, p.sun_direction), 0.1);
  EXPECT_LT(angle_deg(a.regions[1].light.direction, q.sun_direction), 0.1);
  EXPECT_NEAR(a.regions[1].light.irradiance.x / 3.0, 1.0, 0.01);
  EXPECT_GT(luminance(a.regions[0].light.irradiance), luminance(a.regions[1].light.irradiance));
  // Only the dominant one leaves the residual.
  EXPECT_GT(luminance(a.residual.lookup_nearest(q.sun_direction)), 100.0);
}

TEST(Sun, ConventionsAgree) {
  // The same sky in POV-Ray's column order: Blender s = 0.5 - phi / 2pi, POV s = phi / 2pi, so
  // Blender column x holds what POV column (W/2 - 1 - x) mod W holds, row for row.
  SkyParams p = default_sky_params();
  p.sun_direction = from_az_el(-150, 30);
  const EnvMap blender = make_sky(512, 256, p);
  EnvMap pov(512, 256, Convention::kPovRay);
  for (int y = 0; y < 256; ++y)
    for (int x = 0; x < 512; ++x) pov.set(((256 - 1 - x) % 512 + 512) % 512, y, blender.at(x, y));
  ASSERT_LT(angle_deg(pov.texel_direction(100, 50), blender.texel_direction(155, 50)), 1e-9);
  const SunAnalysis a = analyze_sun(blender), b = analyze_sun(pov);
  ASSERT_TRUE(a.has_sun && b.has_sun);
  EXPECT_LT(angle_deg(a.sun.direction, b.sun.direction), 1e-6);
  EXPECT_NEAR(a.sun.half_angle, b.sun.half_angle, 1e-3 * a.sun.half_angle);
  EXPECT_NEAR(a.sun.irradiance.x, b.sun.irradiance.x, 1e-4 * a.sun.irradiance.x);
  EXPECT_EQ(b.residual.convention(), Convention::kPovRay);
}

TEST(Sun, BadInputIsRefused) {
  const EnvMap map = make_sky(64, 32);
  const auto code = [&](const SunSettings& s) {
    try {
      analyze_sun(map, s);
    } catch (const Error& e) {
      return e.code();
    }
    return ErrorCode::kOk;
  };
  SunSettings s;
  s.grow_contrast = 1.0;
  EXPECT_EQ(code(s), ErrorCode::kInvalidArgument);
  s = SunSettings();
  s.seed_contrast = 2.0;  // below grow_contrast
  EXPECT_EQ(code(s), ErrorCode::kInvalidArgument);
  s = SunSettings();
  s.min_share = std::nan("");
  EXPECT_EQ(code(s), ErrorCode::kInvalidArgument);
  s = SunSettings();
  s.max_half_angle = 0;
  EXPECT_EQ(code(s), ErrorCode::kInvalidArgument);
  s = SunSettings();
  s.ring_texels = 0;
  EXPECT_EQ(code(s), ErrorCode::kInvalidArgument);
  s = SunSettings();
  s.max_regions = 0;
  EXPECT_EQ(code(s), ErrorCode::kInvalidArgument);
  try {
    analyze_sun(EnvMap());
    ADD_FAILURE() << "an empty map was analysed";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidArgument);
  }
  EnvMap nan = map;
  nan.set(3, 4, Rgb(1.0f, std::numeric_limits<float>::quiet_NaN(), 0.0f));
  try {
    analyze_sun(nan);
    ADD_FAILURE() << "a NaN texel was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kNonFinite);
    EXPECT_NE(std::string(e.what()).find("(3, 4)"), std::string::npos) << e.what();
  }
}

TEST(Sun, Cancellable) {
  const EnvMap map = make_sky(256, 128);
  int calls = 0;
  try {
    analyze_sun(map, {}, [&](double) { return ++calls < 2; });
    ADD_FAILURE() << "not cancelled";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kCancelled);
  }
  double last = 0;
  analyze_sun(map, {}, [&](double f) {
    EXPECT_GE(f, last);
    last = f;
    return true;
  });
  EXPECT_EQ(last, 1.0);
}

TEST(Sun, SmallMaps) {
  // Coarse grids (cells are texels, rows near the poles are few) still work and conserve.
  for (int w : {16, 33, 64}) {
    SkyParams p = default_sky_params();
    p.sun_half_angle = 5.0 * kDeg;
    p.sun_irradiance = Rgb(50, 50, 50);
    const EnvMap map = make_sky(w, std::max(1, w / 2), p);
    const SunAnalysis a = analyze_sun(map);
    const auto in = power(map), res = power(a.residual);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(res[k] + a.sun.irradiance[k], in[k], 1e-5 * in[k]) << w;
  }
}

// --- blender-data -----------------------------------------------------------------------

}  // namespace
}  // namespace ibl
