#include "ibl/envmap.h"

#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include "ibl/equirect.h"
#include "ibl/error.h"
#include "sphere/rng.h"

namespace ibl {
namespace {

constexpr Convention kAll[] = {Convention::kBlender, Convention::kPovRay, Convention::kGlsl};

// A map of independent random values in [lo, hi) per channel.
EnvMap random_map(int w, int h, Convention c, std::uint64_t seed, float lo = 0.5f, float hi = 2.0f) {
  EnvMap m(w, h, c);
  Pcg32 rng(seed, 11);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      m.set(x, y, Rgb(lo + (hi - lo) * rng.next_float(), lo + (hi - lo) * rng.next_float(),
                      lo + (hi - lo) * rng.next_float()));
  return m;
}

double max_channel_diff(const Rgb& a, const Rgb& b) {
  return std::max({std::fabs(double(a.x) - b.x), std::fabs(double(a.y) - b.y),
                   std::fabs(double(a.z) - b.z)});
}

TEST(EnvMap, RejectsNonPositiveSizes) {
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{0, 1}, {1, 0}, {0, 0}, {-1, 5}, {5, -1}, {-4, -2}}) {
    try {
      EnvMap m(w, h);
      ADD_FAILURE() << "accepted " << w << "x" << h;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kBadSize) << w << "x" << h;
    }
  }
  EXPECT_TRUE(EnvMap().empty());
  const EnvMap one(1, 1);
  EXPECT_FALSE(one.empty());
  EXPECT_EQ(one.texel_count(), 1u);
  EXPECT_EQ(one.at(0, 0), Rgb(0, 0, 0));  // a new map is black
}

TEST(EnvMap, GeometryMatchesEquirect) {
  for (Convention c : kAll) {
    const EnvMap m(6, 3, c);
    EXPECT_EQ(m.convention(), c);
    for (int y = 0; y < 3; ++y) {
      EXPECT_EQ(m.texel_solid_angle(y), texel_solid_angle(6, 3, y));
      for (int x = 0; x < 6; ++x) EXPECT_EQ(m.texel_direction(x, y), texel_direction(c, 6, 3, x, y));
    }
  }
}

TEST(EnvMap, BilinearLookupAtTexelCentresIsExact) {
  for (Convention c : kAll) {
    for (const auto& [w, h] : std::vector<std::pair<int, int>>{{1, 1}, {2, 1}, {5, 3}, {8, 4}, {33, 16}, {64, 32}}) {
      const EnvMap m = random_map(w, h, c, 100 + w);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const Rgb got = m.lookup(m.texel_direction(x, y));
          ASSERT_EQ(got, m.at(x, y)) << convention_name(c) << " " << w << "x" << h << " (" << x
                                     << ", " << y << ")";
        }
    }
  }
}

TEST(EnvMap, LookupIsLinearBetweenCentres) {
  for (Convention c : kAll) {
    const int w = 16, h = 8;
    // Linear in s: the value at a texel centre is s W (column x holds x + 0.5); linear in t
    // in the green channel.
    EnvMap m(w, h, c);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) m.set(x, y, Rgb(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f, 1.0f));
    Pcg32 rng(3, 3);
    for (int i = 0; i < 10000; ++i) {
      // Between the first and the last centre in s, and between the first and last row centre
      // in t, so that neither the seam nor a pole is involved.
      const double s = (0.5 + (w - 1) * rng.next_double()) / w;
      const double t = (0.5 + (h - 1) * rng.next_double()) / h;
      const Rgb v = m.lookup(image_to_direction(c, s, t));
      ASSERT_NEAR(v.x, s * w, 2e-5) << s;
      ASSERT_NEAR(v.y, t * h, 2e-5) << t;
      ASSERT_NEAR(v.z, 1.0, 1e-6);
    }
  }
}

TEST(EnvMap, LookupIsContinuousAcrossTheSeam) {
  for (Convention c : kAll) {
    const int w = 16, h = 8;
    const EnvMap m = random_map(w, h, c, 7);
    for (int j = 0; j <= 100; ++j) {
      const double t = 0.01 + 0.98 * j / 100.0;
      for (double e : {1e-4, 1e-7, 1e-10}) {
        const Rgb left = m.lookup(image_to_direction(c, 1.0 - e, t));
        const Rgb right = m.lookup(image_to_direction(c, e, t));
        // Values are within [0.5, 2): the gradient is at most 1.5 per texel.
        ASSERT_LT(max_channel_diff(left, right), 1.5 * 2 * e * w + 1e-6)
            << convention_name(c) << " t " << t << " e " << e;
      }
      // Exactly on the seam: the average of the last and first columns of the row pair.
      const Rgb on = m.lookup(image_to_direction(c, 0.0, t));
      const Rgb near = m.lookup(image_to_direction(c, 1e-12, t));
      ASSERT_LT(max_channel_diff(on, near), 1e-6);
    }
  }
}

// |L(A) - L(B)| for the directions at polar angle eps from a pole on either side of it along
// the great circle through meridian s0 (A at s0, B half a turn away).
double pole_jump(const EnvMap& m, double s0, double eps, bool north) {
  const double t = north ? eps / kPi : 1.0 - eps / kPi;
  const Rgb a = m.lookup(image_to_direction(m.convention(), s0, t));
  const Rgb b = m.lookup(image_to_direction(m.convention(), s0 + 0.5, t));
  return max_channel_diff(a, b);
}

void expect_continuous_across_poles(int w, int h) {
  for (Convention c : kAll) {
    // Every row varies with x, the pole rows included.
    const EnvMap m = random_map(w, h, c, 1000 + w * 7 + h, 0.0f, 1.0f);
    double worst = 0;
    for (int i = 0; i < 64; ++i) {
      const double s0 = (i + 0.37) / 64.0;
      for (double eps : {1e-2, 1e-4, 1e-6, 1e-9}) {
        for (bool north : {true, false}) {
          const double jump = pole_jump(m, s0, eps, north);
          worst = std::max(worst, jump);
          // Values in [0, 1): the slope in t is at most H per unit t, i.e. H / pi per radian.
          EXPECT_LT(jump, 2.0 * eps * h / kPi + 1e-6)
              << convention_name(c) << " " << w << "x" << h << " s0 " << s0 << " eps " << eps
              << (north ? " north" : " south");
        }
      }
    }
    std::cout << "[ measured ] " << convention_name(c) << " " << w << "x" << h
              << ": largest jump across a pole " << worst << "\n";
  }
}

TEST(EnvMap, LookupIsContinuousAcrossThePolesEvenWidth) {
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{2, 1}, {4, 2}, {8, 4}, {32, 16}, {64, 32}}) {
    expect_continuous_across_poles(w, h);
  }
}

// Odd widths: half a turn is not a whole number of columns; the blend toward the pole
// row's mean keeps the crossing continuous anyway.
TEST(EnvMap, LookupIsContinuousAcrossThePolesOddWidth) {
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{5, 3}, {33, 16}, {1023, 511}}) {
    expect_continuous_across_poles(w, h);
  }
}

// At the pole itself the lookup has one value whatever the meridian of approach, even for
// a top row whose content varies with longitude.
TEST(EnvMap, LookupHasOneLimitAtThePole) {
  for (Convention c : kAll) {
    const int w = 8, h = 4;
    EnvMap m(w, h, c);
    // Top row: cos(2 phi) pattern in columns, which survives the average over opposite columns.
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        m.set(x, y, Rgb(static_cast<float>(1.0 + 0.5 * std::cos(4.0 * kPi * (x + 0.5) / w)), 1, 1));
    const Rgb at_pole = m.lookup(Vec3(0, 0, 1));
    for (int i = 0; i < 16; ++i) {
      const double s0 = i / 16.0;
      const Rgb near = m.lookup(image_to_direction(c, s0, 1e-9));
      EXPECT_LT(max_channel_diff(near, at_pole), 1e-4)
          << convention_name(c) << " meridian s = " << s0 << ": " << near.x << " vs " << at_pole.x;
    }
  }
}

TEST(EnvMap, PoleCrossingHasNoJump) {
  // The jump across the north pole on a smooth top row, 0.5 + 0.5 cos(phi), odd and even
  // widths: none for either.
  for (int w : {15, 16, 1023, 1024}) {
    const int h = w / 2;
    EnvMap m(w, h, Convention::kBlender);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        m.set(x, y, Rgb(static_cast<float>(0.5 + 0.5 * std::cos(kTwoPi * (x + 0.5) / w)), 0, 0));
    double worst = 0;
    for (int i = 0; i < 200; ++i) worst = std::max(worst, pole_jump(m, (i + 0.5) / 200.0, 1e-9, true));
    std::cout << "[ measured ] " << w << "x" << h << " top row 0.5 + 0.5 cos(phi): jump across the north pole "
              << worst << "\n";
    EXPECT_LT(worst, 1e-5) << w;
  }
}

TEST(EnvMap, NearestLookupIsTheTexelOfTheDirection) {
  for (Convention c : kAll) {
    for (const auto& [w, h] : std::vector<std::pair<int, int>>{{1, 1}, {5, 3}, {16, 8}, {33, 17}}) {
      const EnvMap m = random_map(w, h, c, 55 + w);
      Pcg32 rng(9, 9);
      for (int i = 0; i < 20000; ++i) {
        const double z = 2.0 * rng.next_double() - 1.0;
        const double phi = kTwoPi * rng.next_double();
        const double r = std::sqrt(1.0 - z * z);
        const Vec3 d(r * std::cos(phi), r * std::sin(phi), z);
        const TexelIndex t = direction_to_texel(c, w, h, d);
        ASSERT_EQ(m.lookup_nearest(d), m.at(t.x, t.y));
      }
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) ASSERT_EQ(m.lookup_nearest(m.texel_direction(x, y)), m.at(x, y));
      EXPECT_EQ(m.lookup_nearest(Vec3(0, 0, 1)), m.at(direction_to_texel(c, w, h, Vec3(0, 0, 1)).x, 0));
    }
  }
}

TEST(EnvMap, ConstantMapLooksUpConstantEverywhere) {
  for (Convention c : kAll) {
    for (int w : {1, 2, 5, 16}) {
      EnvMap m(w, 3, c);
      for (int y = 0; y < 3; ++y)
        for (int x = 0; x < w; ++x) m.set(x, y, Rgb(0.25f, 2.0f, 7.0f));
      Pcg32 rng(1, 1);
      for (int i = 0; i < 2000; ++i) {
        const Vec3 d = image_to_direction(c, rng.next_double(), rng.next_double());
        ASSERT_LT(max_channel_diff(m.lookup(d), Rgb(0.25f, 2.0f, 7.0f)), 1e-6);
      }
      for (const Vec3& d : {Vec3(0, 0, 1), Vec3(0, 0, -1), Vec3(-1, 0, 0), Vec3(1, 0, 0)})
        EXPECT_LT(max_channel_diff(m.lookup(d), Rgb(0.25f, 2.0f, 7.0f)), 1e-6);
    }
  }
}

}  // namespace
}  // namespace ibl
