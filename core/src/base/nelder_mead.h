// A small derivative-free minimiser: the downhill simplex method of J. A. Nelder and R. Mead,
// "A simplex method for function minimization", The Computer Journal 7(4), 1965, with the
// usual coefficients (reflection 1, expansion 2, contraction 1/2, shrink 1/2).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <numeric>

namespace ibl::detail {

template <std::size_t N>
struct NelderMeadResult {
  std::array<double, N> x{};  // the best vertex of the last simplex
  double f = 0;               // the objective there
};

// Minimises f(std::array<double, N>) from the simplex {start, start + steps[k] e_k}. Stops
// when every vertex lies within tolerance[k] of the best one in every coordinate k, or after
// `max_iterations` iterations. Ties go to the lower vertex index, so a run is deterministic.
template <std::size_t N, typename Objective>
NelderMeadResult<N> nelder_mead(Objective&& f, const std::array<double, N>& start,
                                const std::array<double, N>& steps,
                                const std::array<double, N>& tolerance, int max_iterations) {
  using Point = std::array<double, N>;
  constexpr std::size_t kVertices = N + 1;
  std::array<Point, kVertices> p{};
  p.fill(start);
  for (std::size_t k = 0; k < N; ++k) p[k + 1][k] += steps[k];
  std::array<double, kVertices> fp{};
  for (std::size_t i = 0; i < kVertices; ++i) fp[i] = f(p[i]);
  for (int iter = 0; iter < max_iterations; ++iter) {
    std::array<std::size_t, kVertices> order{};
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return fp[a] < fp[b]; });
    const std::size_t lo = order[0], hi = order[N], second = order[N - 1];
    double size = 0;
    for (std::size_t i = 0; i < kVertices; ++i) {
      for (std::size_t k = 0; k < N; ++k) size = std::max(size, std::abs(p[i][k] - p[lo][k]) / tolerance[k]);
    }
    if (size < 1.0) break;
    // The centroid of every vertex but the worst, and points on the line through the worst.
    Point mid{};
    for (std::size_t i = 0; i < kVertices; ++i) {
      if (i == hi) continue;
      for (std::size_t k = 0; k < N; ++k) mid[k] += p[i][k] / static_cast<double>(N);
    }
    const auto along = [&](double t) {
      Point q;
      for (std::size_t k = 0; k < N; ++k) q[k] = mid[k] + t * (p[hi][k] - mid[k]);
      return q;
    };
    const Point r = along(-1.0);
    const double fr = f(r);
    if (fr < fp[lo]) {
      const Point e = along(-2.0);
      const double fe = f(e);
      if (fe < fr) {
        p[hi] = e, fp[hi] = fe;
      } else {
        p[hi] = r, fp[hi] = fr;
      }
    } else if (fr < fp[second]) {
      p[hi] = r, fp[hi] = fr;
    } else {
      const Point c = fr < fp[hi] ? along(-0.5) : along(0.5);
      const double fc = f(c);
      if (fc < std::min(fr, fp[hi])) {
        p[hi] = c, fp[hi] = fc;
      } else {
        for (std::size_t i = 0; i < kVertices; ++i) {  // shrink toward the best vertex
          if (i == lo) continue;
          for (std::size_t k = 0; k < N; ++k) p[i][k] = p[lo][k] + 0.5 * (p[i][k] - p[lo][k]);
          fp[i] = f(p[i]);
        }
      }
    }
  }
  std::size_t lo = 0;
  for (std::size_t i = 1; i < kVertices; ++i) {
    if (fp[i] < fp[lo]) lo = i;
  }
  return {p[lo], fp[lo]};
}

}  // namespace ibl::detail
