// kernel_power.h against std::pow in double: whole, fractional and huge exponents, t from the
// tiniest normal float to 1, t <= 0, and buffer lengths that leave vector remainders. The
// bound is the header's: 1e-6 + 8e-8 |f log2 t| relative (float's rounding of f log2 t).
#include "prefilter/kernel_power.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace ibl {
namespace {

// t spread over 30 decades and close to 1 (where large exponents are decided), plus t <= 0.
std::vector<double> sample_ts(int count) {
  std::vector<double> t;
  for (int i = 0; i < count; ++i) {
    const double u = (i + 0.5) / count;
    t.push_back(i % 3 == 0 ? std::pow(10.0, -30.0 * u) : 1.0 - std::pow(10.0, -9.0 * u));
  }
  t.insert(t.end(), {0.0, -0.0, -1e-300, -0.5, -1.0, 1.0});
  return t;
}

TEST(KernelPower, FractionalPowerWithinItsBoundOfPow) {
  for (const int count : {1, 3, 7, 4001}) {  // remainders of 4- and 8-wide vectors
    for (const double f : {1e-3, 0.05, 0.2, 0.35, 0.5, 0.75, 0.999}) {
      std::vector<double> t = sample_ts(count);
      std::vector<double> got = t;
      fractional_power_in_place(got.data(), static_cast<int>(got.size()), f);
      double worst = 0;
      for (std::size_t i = 0; i < t.size(); ++i) {
        if (t[i] <= 0) {
          ASSERT_EQ(got[i], 0.0) << "t = " << t[i];
          continue;
        }
        if (t[i] < 1e-30) continue;
        const double bound = 1e-6 + 8e-8 * std::fabs(f * std::log2(t[i]));
        worst = std::max(worst, std::fabs(got[i] / std::pow(t[i], f) - 1.0) / bound);
      }
      EXPECT_LE(worst, 1.0) << "f = " << f << ", " << count << " values (error / bound)";
    }
  }
}

TEST(KernelPower, AnyExponentWithinItsBoundOfPow) {
  const std::vector<double> t = sample_ts(3001);
  for (const double n : {0.0, 0.35, 1.0, 2.0, 6.0, 6.35, 20.2, 64.0, 203.1, 645.5, 2048.0, 4095.9, 1e5 + 0.5, 3e6}) {
    std::vector<double> got = t;
    kernel_power_in_place(got.data(), static_cast<int>(got.size()), n);
    double worst = 0;
    for (std::size_t i = 0; i < t.size(); ++i) {
      if (t[i] <= 0) {
        ASSERT_EQ(got[i], 0.0) << "n = " << n << ", t = " << t[i];
        continue;
      }
      const double want = std::pow(t[i], n);
      if (want < 1e-290 || t[i] < 1e-30) continue;  // below double's range for the squaring
      // The whole part is exact to rounding (a few ulps a squaring: 1e-12 |n ln t| covers it),
      // the fraction within the bound above; none for n above 2^20 (std::pow itself).
      const double f = n - std::floor(n);
      const double bound = n > 1048576.0 ? 1e-15 : 1e-6 + 8e-8 * std::fabs(f * std::log2(t[i])) + 1e-12 * std::fabs(n * std::log(t[i]));
      worst = std::max(worst, std::fabs(got[i] / want - 1.0) / bound);
    }
    EXPECT_LE(worst, 1.0) << "n = " << n << " (error / bound)";
  }
}

}  // namespace
}  // namespace ibl
