#include "sphere/sequence.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "sphere/rng.h"

namespace ibl {
namespace {

constexpr std::uint32_t kSeeds[] = {0u, 1u, 2u, 12345u, 0xdeadbeefu, 0xffffffffu};

TEST(Sobol, PointsLieInTheHalfOpenUnitSquare) {
  for (std::uint32_t seed : kSeeds) {
    for (std::uint32_t i = 0; i < 4096; ++i) {
      const Vec2 p = sobol_2d(i, seed);
      ASSERT_GE(p.x, 0.0);
      ASSERT_LT(p.x, 1.0);
      ASSERT_GE(p.y, 0.0);
      ASSERT_LT(p.y, 1.0);
    }
  }
}

TEST(Sobol, EveryElementaryIntervalHoldsOnePoint) {
  // A (0, k, 2)-net in base 2: for N = 2^k, every box [i/2^a, (i+1)/2^a) x [j/2^b, (j+1)/2^b)
  // with a + b = k holds exactly one of the first N points. Also for the second block of N
  // points (the sequence is a (0, 2)-sequence), and for every seed (Owen scrambling keeps it).
  for (std::uint32_t seed : kSeeds) {
    for (int k = 4; k <= 10; ++k) {
      const std::uint32_t n = 1u << k;
      for (std::uint32_t start : {0u, n}) {
        for (int a = 0; a <= k; ++a) {
          const int b = k - a;
          std::vector<int> count(n, 0);
          for (std::uint32_t i = start; i < start + n; ++i) {
            const Vec2 p = sobol_2d(i, seed);
            const auto cx = static_cast<std::uint32_t>(std::floor(p.x * (1u << a)));
            const auto cy = static_cast<std::uint32_t>(std::floor(p.y * (1u << b)));
            ++count[(cy << a) | cx];
          }
          for (std::uint32_t c = 0; c < n; ++c) {
            ASSERT_EQ(count[c], 1) << "seed " << seed << " N = 2^" << k << " start " << start
                                   << " box 2^" << a << " x 2^" << b << " cell " << c;
          }
        }
      }
    }
  }
}

TEST(Sobol, ScramblingMovesTheFirstPoint) {
  // Unscrambled, point 0 is the origin; a random digit scramble moves it for most seeds.
  int zero = 0;
  for (std::uint32_t seed = 0; seed < 64; ++seed) zero += sobol_2d(0, seed).x == 0.0;
  EXPECT_LT(zero, 4);
}

TEST(Sobol, DifferentSeedsGiveDifferentPoints) {
  for (std::uint32_t s1 : kSeeds) {
    for (std::uint32_t s2 : kSeeds) {
      if (s1 == s2) continue;
      int same = 0;
      for (std::uint32_t i = 0; i < 256; ++i) {
        const Vec2 a = sobol_2d(i, s1), b = sobol_2d(i, s2);
        same += a.x == b.x || a.y == b.y;
      }
      EXPECT_LE(same, 2) << s1 << " vs " << s2;
    }
  }
  // The two dimensions are scrambled independently.
  int diagonal = 0;
  for (std::uint32_t i = 0; i < 256; ++i) diagonal += sobol_2d(i, 3).x == sobol_2d(i, 3).y;
  EXPECT_LE(diagonal, 2);
}

TEST(Sobol, SmoothIntegrandConvergesFasterThanRandom) {
  // I = integral of x y over the unit square = 1/4.
  const int n = 1024;
  const int seeds = 32;
  double sobol_err = 0, random_err = 0;
  double sobol_mean = 0;
  Pcg32 rng(8, 8);
  for (int s = 0; s < seeds; ++s) {
    double sum = 0, sum_r = 0;
    for (int i = 0; i < n; ++i) {
      const Vec2 p = sobol_2d(i, 1000u + s);
      sum += p.x * p.y;
      sum_r += rng.next_double() * rng.next_double();
    }
    sobol_err += std::fabs(sum / n - 0.25);
    random_err += std::fabs(sum_r / n - 0.25);
    sobol_mean += sum / n;
  }
  sobol_err /= seeds;
  random_err /= seeds;
  std::cout << "[ measured ] integral of xy, N = 1024, mean |error| over " << seeds
            << " seeds: Sobol " << sobol_err << ", random " << random_err << "\n";
  EXPECT_LT(sobol_err, 1e-4);
  EXPECT_LT(sobol_err * 20, random_err);
  // Unbiased over seeds: the average of the estimates is close to 1/4.
  EXPECT_NEAR(sobol_mean / seeds, 0.25, 3e-5);
}

TEST(Sobol, ErrorFallsFasterThanOneOverSqrtN) {
  // Owen-scrambled nets: RMS error of a smooth integrand ~ N^-1.5. From N = 64 to 4096 the
  // error must fall by much more than the sqrt(64) = 8 of random sampling.
  auto rms = [](int n) {
    double sq = 0;
    for (std::uint32_t s = 0; s < 64; ++s) {
      double sum = 0;
      for (int i = 0; i < n; ++i) {
        const Vec2 p = sobol_2d(i, 77u + s);
        sum += std::exp(p.x) * std::cos(p.y);
      }
      const double exact = (std::exp(1.0) - 1.0) * std::sin(1.0);
      sq += (sum / n - exact) * (sum / n - exact);
    }
    return std::sqrt(sq / 64);
  };
  const double e64 = rms(64), e4096 = rms(4096);
  std::cout << "[ measured ] exp(x) cos(y): RMS error N = 64: " << e64 << ", N = 4096: " << e4096
            << " (ratio " << e64 / e4096 << ")\n";
  EXPECT_GT(e64 / e4096, 100.0);
}

TEST(Stratified, OnePointPerCell) {
  Pcg32 rng(4, 4);
  for (const auto& [nx, ny] : std::vector<std::pair<int, int>>{{1, 1}, {7, 3}, {16, 16}, {5, 11}, {64, 1}}) {
    std::vector<int> count(nx * ny, 0);
    for (int i = 0; i < nx * ny; ++i) {
      const Vec2 p = stratified_2d(i, nx, ny, rng);
      ASSERT_GE(p.x, 0.0);
      ASSERT_LT(p.x, 1.0);
      ASSERT_GE(p.y, 0.0);
      ASSERT_LT(p.y, 1.0);
      const int cx = static_cast<int>(p.x * nx), cy = static_cast<int>(p.y * ny);
      // Row-major: cell index = cy * nx + cx.
      ASSERT_EQ(cy * nx + cx, i) << nx << "x" << ny;
      ++count[cy * nx + cx];
    }
    for (int c : count) ASSERT_EQ(c, 1);
  }
}

TEST(Stratified, JitterIsUniformInsideTheCell) {
  // Position inside the cell, over many draws of the same cell: mean 1/2, variance 1/12.
  Pcg32 rng(6, 6);
  const int n = 200000;
  double sx = 0, sxx = 0, sy = 0;
  for (int i = 0; i < n; ++i) {
    const Vec2 p = stratified_2d(5, 4, 3, rng);  // cell (1, 1)
    const double fx = p.x * 4 - 1, fy = p.y * 3 - 1;
    sx += fx;
    sxx += fx * fx;
    sy += fy;
  }
  EXPECT_NEAR(sx / n, 0.5, 5 * std::sqrt(1.0 / 12 / n));
  EXPECT_NEAR(sy / n, 0.5, 5 * std::sqrt(1.0 / 12 / n));
  EXPECT_NEAR(sxx / n - (sx / n) * (sx / n), 1.0 / 12, 2e-3);
}

}  // namespace
}  // namespace ibl
