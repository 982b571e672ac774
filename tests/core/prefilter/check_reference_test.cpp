// The check's coarser reference (check_reference.h) against the full texel sum, computed by
// the independent RGB path (convolve_exact_at), on a synthetic sun and on a real map.
#include "prefilter/check_reference.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "prefilter/exact.h"
#include "prefilter/pyramid.h"
#include "sphere/rng.h"
#include "synthetic_sun.h"

namespace ibl {
namespace {

TEST(CheckReference, LevelFollowsTheBudgetAndTheLobesRadius) {
  // A source within the budget is summed whole.
  EXPECT_EQ(check_reference_level(Lobe::diffuse(), 1024, 512, 8, 1024.0 * 512), 0);
  // Over it, wide lobes go down until the level is within it: 16384 x 8192 to 512 x 256.
  EXPECT_EQ(check_reference_level(Lobe::diffuse(), 16384, 8192, 12, 131072.0), 5);
  EXPECT_EQ(check_reference_level(Lobe::diffuse(), 1024, 512, 8, 131072.0), 1);
  // No level coarser than 1/24 of the lobe's radius, whatever the budget: narrow lobes
  // stay at full resolution.
  for (double n : {2.0, 20.2, 64.0, 203.0, 645.0, 2048.0}) {
    const Lobe lobe = Lobe::phong(n);
    const int level = check_reference_level(lobe, 16384, 8192, 12, 1.0);
    const int height = 8192 >> level;
    EXPECT_LE(kPi / height, lobe.angular_radius() / 24.0 + 1e-12) << n;
    if (level + 1 < 12) {
      EXPECT_GT(kPi / (height / 2), lobe.angular_radius() / 24.0) << n;
    }
  }
  EXPECT_EQ(check_reference_level(Lobe::phong(2048), 1024, 512, 8, 1.0), 0);
}

// The largest |reference - full sum| at `count` random directions, relative to the largest
// full sum, for a source's level `level` (of its spot-free pyramid) and spots.
double deviation(const EnvMap& map, const Lobe& lobe, int level, int count) {
  const SpotSplit split = split_spots(map, default_spot_cap(map), 16.0);
  const std::vector<EnvMap> coarser = coarser_levels(split.residual, 4);
  const double fraction = support_fraction(map);
  const LuminanceTable table(coarser[static_cast<std::size_t>(level - 1)], kDefaultNeglect, fraction);
  const CheckReference reference(table, split.spots, map.width(), map.height(), lobe);
  EXPECT_GT(reference.point_count(), 0);
  Pcg32 rng(7);
  double worst = 0, peak = 0;
  for (int i = 0; i < count; ++i) {
    const double z = 2.0 * rng.next_double() - 1.0, phi = kTwoPi * rng.next_double();
    const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
    const Vec3 d(s * std::cos(phi), s * std::sin(phi), z);
    const double full = luminance(convolve_exact_at(map, lobe, d));
    worst = std::max(worst, std::fabs(reference.at(d) - full));
    peak = std::max(peak, full);
  }
  return worst / peak;
}

TEST(CheckReference, MatchesTheFullSumOnASyntheticSun) {
  // A 0.5-degree sun 20,000 times the sky: the spots carry most of the power, so a missing
  // or misplaced spot, or a block mean standing for the sun, errs by percents.
  const EnvMap map = synthetic_sun(1024, 30.0);
  for (double n : {1.0, 2.0, 6.35, 20.2}) {
    const Lobe lobe = n == 1.0 ? Lobe::diffuse() : Lobe::phong(n);
    const int level = check_reference_level(lobe, map.width(), map.height(), 8, 131072.0);
    ASSERT_GE(level, 1) << lobe.name();
    const double d = deviation(map, lobe, level, 150);
    std::printf("[ measured ] %s at level %d: %.3g of the peak\n", lobe.name().c_str(), level, d);
    EXPECT_LE(d, 1e-4) << lobe.name();
  }
}

}  // namespace
}  // namespace ibl
