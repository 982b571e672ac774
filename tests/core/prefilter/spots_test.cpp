// The spot split without a copy (find_spots, to_spot_free, to_source) and the pyramid without
// its base (coarser_levels): issue 16's 16k memory rests on both giving what the copying
// forms give, bit for bit.
#include "prefilter/spots.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <functional>
#include <vector>

#include "ibl/envmap.h"
#include "ibl/equirect.h"
#include "prefilter/pyramid.h"

namespace ibl {
namespace {

// A smooth sky with a small sun and a few isolated lamps, some of equal brightness (ties at
// the cap are where an order-dependent choice would show).
EnvMap sky_with_spots(int w, int h) {
  EnvMap m(w, h);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const Vec3 d = m.texel_direction(x, y);
      m.set(x, y, Rgb(0.2f + 0.1f * static_cast<float>(d.z), 0.3f, 0.4f + 0.05f * static_cast<float>(d.x)));
    }
  }
  for (int dy = -2; dy <= 2; ++dy)
    for (int dx = -3; dx <= 3; ++dx) m.set(40 + dx, 20 + dy, Rgb(900.0f + static_cast<float>(dx), 800.0f + static_cast<float>(dy), 700.0f));
  for (int i = 0; i < 12; ++i) m.set(5 + 9 * i, 50, Rgb(60.0f, 50.0f, 40.0f));
  return m;
}

bool same_bits(const EnvMap& a, const EnvMap& b) {
  return a.width() == b.width() && a.height() == b.height() &&
         std::memcmp(a.data(), b.data(), sizeof(float) * 3 * a.texel_count()) == 0;
}

double energy(const EnvMap& m, int k) {
  double e = 0;
  for (int y = 0; y < m.height(); ++y) {
    double row = 0;
    for (int x = 0; x < m.width(); ++x) row += m.at(x, y)[k];
    e += row * m.texel_solid_angle(y);
  }
  return e;
}

TEST(Spots, FindSpotsAndStatesAreSplitSpotsWithoutTheCopy) {
  const EnvMap map = sky_with_spots(128, 64);
  for (int cap : {0, 5, 20, 35, 2048}) {
    const SpotSplit copied = split_spots(map, cap, 16.0);
    const SpotSplit found = find_spots(map, cap, 16.0);
    EXPECT_TRUE(found.residual.empty());
    ASSERT_EQ(found.spots.size(), copied.spots.size()) << cap;
    EXPECT_EQ(found.clamp_luminance, copied.clamp_luminance);
    EnvMap working = map;
    to_spot_free(working, found.spots);
    EXPECT_TRUE(same_bits(working, copied.residual)) << cap;
    to_source(working, found.spots);
    EXPECT_TRUE(same_bits(working, map)) << "to_source must restore every bit, cap " << cap;
    // And back again: the states can alternate any number of times.
    to_spot_free(working, found.spots);
    EXPECT_TRUE(same_bits(working, copied.residual)) << cap;
  }
}

TEST(Spots, ClampIsTheCappedBrightestAgainstAFullSort) {
  // The reference ranks every texel's luminance (what find_spots avoids storing): the clamp
  // is max(ratio x mean, the (cap + 1)-th brightest), and exactly the texels above it, up to
  // the cap, become spots.
  const EnvMap map = sky_with_spots(128, 64);
  std::vector<float> lum;
  double mean = 0;
  for (int y = 0; y < map.height(); ++y) {
    double row = 0;
    for (int x = 0; x < map.width(); ++x) {
      lum.push_back(static_cast<float>(luminance(map.at(x, y))));
      row += luminance(map.at(x, y));
    }
    mean += row * map.texel_solid_angle(y);
  }
  mean /= 4.0 * kPi;
  std::vector<float> sorted = lum;
  std::sort(sorted.begin(), sorted.end(), std::greater<float>());
  for (int cap : {1, 5, 20, 35, 46, 47, 100}) {
    const double clamp = std::max(16.0 * mean, static_cast<double>(sorted[static_cast<std::size_t>(cap)]));
    const SpotSplit s = find_spots(map, cap, 16.0);
    EXPECT_EQ(s.clamp_luminance, clamp) << cap;
    std::size_t above = 0;
    for (float l : lum) above += static_cast<double>(l) > clamp ? 1 : 0;
    EXPECT_EQ(s.spots.size(), std::min<std::size_t>(above, static_cast<std::size_t>(cap))) << cap;
    for (const Spot& sp : s.spots) EXPECT_GT(luminance(sp.source), clamp) << cap;
  }
}

TEST(Spots, ResidualAndSpotsKeepTheMapsEnergy) {
  const EnvMap map = sky_with_spots(128, 64);
  const SpotSplit s = split_spots(map, 2048, 16.0);
  ASSERT_FALSE(s.spots.empty());
  for (int k = 0; k < 3; ++k) {
    const double total = energy(map, k);
    EXPECT_NEAR(energy(s.residual, k) + s.spot_energy[k], total, 1e-6 * total) << k;
  }
}

TEST(Pyramid, CoarserLevelsAreThePyramidWithoutItsBase) {
  const EnvMap map = sky_with_spots(128, 64);
  const std::vector<EnvMap> full = build_pyramid(map, 4);
  const std::vector<EnvMap> coarser = coarser_levels(map, 4);
  ASSERT_EQ(full.size(), coarser.size() + 1);
  EXPECT_TRUE(same_bits(full[0], map));
  for (std::size_t k = 0; k < coarser.size(); ++k) {
    EXPECT_TRUE(same_bits(full[k + 1], coarser[k])) << k;
    // Each level keeps the map's energy (downsample weighs children by solid angle).
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(energy(coarser[k], c), energy(map, c), 1e-5 * energy(map, c)) << k;
  }
  EXPECT_EQ(coarser.back().height(), 4);
}

}  // namespace
}  // namespace ibl
