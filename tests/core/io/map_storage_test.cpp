// map_storage.h: the mantissa bits a tolerance needs and the rounding itself, against a
// reference computed in double by frexp/ldexp (x = m 2^e, m in [0.5, 1): the nearest value
// with b mantissa bits after the leading one is round(m 2^(b+1)) 2^(e-b-1)).
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <limits>

#include "ibl/map_storage.h"
#include "sphere/rng.h"

namespace ibl {
namespace {

double reference_round(double x, int bits) {
  int e = 0;
  const double m = std::frexp(x, &e);
  return std::ldexp(std::round(std::ldexp(m, bits + 1)), e - bits - 1);
}

TEST(MapStorage, BitsFromTheTolerance) {
  // 2^-(b+1) <= tolerance/64, smallest b: tolerance 0.005 -> 7.8e-5 -> b = 13 (6.1e-5).
  EXPECT_EQ(storage_mantissa_bits(0.005), 13);
  EXPECT_EQ(storage_mantissa_bits(0.01), 12);
  EXPECT_EQ(storage_mantissa_bits(0.5), 10);       // never below half's 10
  EXPECT_EQ(storage_mantissa_bits(1e-6), 23);      // beyond float: all bits
  EXPECT_EQ(storage_mantissa_bits(0.0), 23);
  EXPECT_EQ(storage_mantissa_bits(std::numeric_limits<double>::quiet_NaN()), 23);
  for (double t : {1e-5, 1e-4, 1e-3, 0.002, 0.005, 0.02, 0.1}) {
    const int b = storage_mantissa_bits(t);
    EXPECT_LE(storage_rounding(b), t / 64) << t;
    if (b > 10) {
      EXPECT_GT(storage_rounding(b - 1), t / 64) << t;
    }
  }
  EXPECT_EQ(storage_rounding(23), 0.0);
  EXPECT_EQ(storage_rounding(13), std::ldexp(1.0, -14));
}

TEST(MapStorage, RoundsToNearestLikeTheReference) {
  EnvMap m(64, 32);
  Pcg32 rng(7, 3);
  for (std::size_t i = 0; i < 3 * m.texel_count(); ++i) {
    // Normal floats over 60 binades, both signs.
    const double v = std::ldexp(0.5 + 0.5 * rng.next_double(), static_cast<int>(rng.next_double() * 60) - 30);
    m.data()[i] = static_cast<float>(i % 5 == 0 ? -v : v);
  }
  for (int bits : {10, 13, 17, 22}) {
    EnvMap r = m;
    round_mantissa(r, bits);
    double worst = 0;
    for (std::size_t i = 0; i < 3 * m.texel_count(); ++i) {
      const double x = m.data()[i], y = r.data()[i];
      ASSERT_EQ(y, reference_round(x, bits)) << x << " at " << bits << " bits";
      worst = std::max(worst, std::fabs(y - x) / std::fabs(x));
    }
    EXPECT_LE(worst, storage_rounding(bits));
    EXPECT_GT(worst, 0.9 * storage_rounding(bits));  // the bound is reached, not loose
    EnvMap again = r;
    round_mantissa(again, bits);  // idempotent
    for (std::size_t i = 0; i < 3 * m.texel_count(); ++i) ASSERT_EQ(again.data()[i], r.data()[i]);
  }
  EnvMap same = m;
  round_mantissa(same, 23);
  for (std::size_t i = 0; i < 3 * m.texel_count(); ++i) ASSERT_EQ(same.data()[i], m.data()[i]);
}

TEST(MapStorage, EdgesStayFinite) {
  EnvMap m(2, 1);
  float* p = m.data();
  p[0] = FLT_MAX;                                   // would round up past the largest float
  p[1] = 0.0f;
  p[2] = -0.0f;
  p[3] = std::numeric_limits<float>::denorm_min();  // subnormal: within one ulp of the mask
  p[4] = std::numeric_limits<float>::infinity();    // left for the writer to refuse
  p[5] = std::numeric_limits<float>::quiet_NaN();
  round_mantissa(m, 10);
  EXPECT_TRUE(std::isfinite(p[0]));
  EXPECT_LE(p[0], FLT_MAX);
  EXPECT_GE(p[0], FLT_MAX * (1 - 2 * storage_rounding(10)));
  EXPECT_EQ(p[1], 0.0f);
  EXPECT_EQ(p[2], 0.0f);
  EXPECT_TRUE(std::signbit(p[2]));
  EXPECT_LE(std::fabs(p[3]), 1e-38f);
  EXPECT_TRUE(std::isinf(p[4]));
  EXPECT_TRUE(std::isnan(p[5]));
}

}  // namespace
}  // namespace ibl
