#include "sphere/rng.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "chi2.h"

namespace ibl {
namespace {

TEST(Pcg32, MatchesTheReferenceDemoForSeed42Stream54) {
  // pcg32-demo (pcg-c-basic): pcg32_srandom_r(&rng, 42u, 54u), then pcg32_random_r.
  Pcg32 rng(42u, 54u);
  const std::uint32_t expected[] = {0xa15c02b7u, 0x7b47f409u, 0xba1d3330u,
                                    0x83d2f293u, 0xbfa4784bu, 0xcbed606eu};
  for (std::uint32_t e : expected) EXPECT_EQ(rng.next_u32(), e);
}

TEST(Pcg32, SameSeedSameSequenceOtherStreamOtherSequence) {
  Pcg32 a(123, 1), b(123, 1), c(123, 2), d(124, 1);
  int same_c = 0, same_d = 0;
  for (int i = 0; i < 1000; ++i) {
    const std::uint32_t x = a.next_u32();
    ASSERT_EQ(x, b.next_u32());
    same_c += x == c.next_u32();
    same_d += x == d.next_u32();
  }
  EXPECT_LE(same_c, 1);
  EXPECT_LE(same_d, 1);
}

TEST(Pcg32, FloatsAndDoublesAreInTheHalfOpenUnitInterval) {
  Pcg32 rng(1, 2);
  double sum_f = 0, sum_d = 0, min_d = 1, max_d = 0;
  const int n = 1000000;
  for (int i = 0; i < n; ++i) {
    const float f = rng.next_float();
    const double d = rng.next_double();
    ASSERT_GE(f, 0.0f);
    ASSERT_LT(f, 1.0f);
    ASSERT_GE(d, 0.0);
    ASSERT_LT(d, 1.0);
    sum_f += f;
    sum_d += d;
    min_d = std::min(min_d, d);
    max_d = std::max(max_d, d);
  }
  // Mean 1/2 with standard error 1/sqrt(12 n) = 2.9e-4.
  EXPECT_NEAR(sum_f / n, 0.5, 5 * 2.9e-4);
  EXPECT_NEAR(sum_d / n, 0.5, 5 * 2.9e-4);
  EXPECT_LT(min_d, 1e-5);
  EXPECT_GT(max_d, 1.0 - 1e-5);
}

TEST(Pcg32, FloatsUse24BitsAndDoubles53) {
  // Every float is k / 2^24; doubles have finer steps than 2^-32 (a 32-bit draw would not).
  Pcg32 rng(77, 3);
  int finer = 0;
  for (int i = 0; i < 10000; ++i) {
    const double f = rng.next_float() * 16777216.0;
    ASSERT_EQ(f, std::floor(f));
    const double d = rng.next_double() * 4294967296.0;
    finer += d != std::floor(d);
  }
  EXPECT_GT(finer, 9900);
}

TEST(Pcg32, NextBelowIsUnbiasedOverSevenBins) {
  Pcg32 rng(2024, 5);
  const int n = 700000;
  std::vector<double> observed(7, 0), expected(7, n / 7.0);
  for (int i = 0; i < n; ++i) {
    const std::uint32_t k = rng.next_below(7);
    ASSERT_LT(k, 7u);
    observed[k] += 1;
  }
  const test::Chi2Result r = test::chi2_test(observed, expected);
  std::cout << "[ measured ] next_below(7): " << r << "\n";
  EXPECT_TRUE(r.passed()) << r;
}

TEST(Pcg32, NextBelowHasNoModuloBiasForALargeBound) {
  // bound = 3 * 2^30: a plain u32 % bound would put half the draws in [0, 2^30) instead of
  // a third, which three bins of width 2^30 see at once.
  const std::uint32_t bound = 3u << 30;
  Pcg32 rng(99, 1);
  const int n = 300000;
  std::vector<double> observed(3, 0), expected(3, n / 3.0);
  for (int i = 0; i < n; ++i) {
    const std::uint32_t k = rng.next_below(bound);
    ASSERT_LT(k, bound);
    observed[k >> 30] += 1;
  }
  const test::Chi2Result r = test::chi2_test(observed, expected);
  std::cout << "[ measured ] next_below(3*2^30) in thirds: " << r << "\n";
  EXPECT_TRUE(r.passed()) << r;
}

TEST(Pcg32, NextBelowStaysBelowEveryBound) {
  Pcg32 rng(5, 5);
  for (std::uint32_t bound : {1u, 2u, 3u, 1000u, 0x80000001u, 0xFFFFFFFFu}) {
    for (int i = 0; i < 10000; ++i) ASSERT_LT(rng.next_below(bound), bound);
  }
  for (int i = 0; i < 100; ++i) EXPECT_EQ(rng.next_below(1), 0u);
}

TEST(Chi2Helper, QuantilesMatchTables) {
  // Upper quantiles of the chi-square distribution (standard tables).
  EXPECT_NEAR(test::chi2_quantile_upper(1, 0.05), 3.841, 1e-3);
  EXPECT_NEAR(test::chi2_quantile_upper(6, 0.01), 16.812, 1e-3);
  EXPECT_NEAR(test::chi2_quantile_upper(10, 0.001), 29.588, 1e-3);
  EXPECT_NEAR(test::chi2_quantile_upper(100, 0.05), 124.342, 1e-3);
  EXPECT_NEAR(test::chi2_survival(2.0, 2), std::exp(-1.0), 1e-12);  // 2 dof: e^(-x/2)
  const test::GaussRule g = test::gauss_legendre(6);
  double integral = 0;  // integrates x^10 exactly on [-1, 1]
  for (int i = 0; i < 6; ++i) integral += g.w[i] * std::pow(g.x[i], 10);
  EXPECT_NEAR(integral, 2.0 / 11.0, 1e-14);
  // A biased histogram fails.
  EXPECT_FALSE(test::chi2_test({150, 100, 50}, {100, 100, 100}).passed());
  EXPECT_TRUE(test::chi2_test({103, 99, 98}, {100, 100, 100}).passed());
  EXPECT_FALSE(test::chi2_test({1, 100, 99}, {0, 100, 100}).passed());  // impossible cell
}

}  // namespace
}  // namespace ibl
