// Test helper: Pearson chi-square goodness of fit, for histograms and for direction samplers.
//
// A direction sampler is checked against its pdf like this:
//   - directions are binned in cells of (u, phi) around an axis, u = 1 - cos theta (so equal
//     steps in u are equal solid angles); the first `u_bins` rows cover [0, u_max] (where the
//     density lives), `rest_bins` more cover [u_max, 2] (the rest of the sphere);
//   - the expected count of each cell is N times the pdf integrated over the cell by
//     Gauss-Legendre quadrature in (u, phi) (d omega = du dphi), so a wrong normalisation of
//     the pdf shows up as well as a wrong shape of the sampler;
//   - cells are sorted by expected count and merged, smallest first, until every group
//     expects at least `min_expected` samples; a sample in a cell that expects none fails;
//   - the statistic is compared with the chi-square quantile at 1 - significance, with
//     (groups - 1) degrees of freedom.
// Samples come from Pcg32 with a fixed seed, so every run sees the same numbers.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <numeric>
#include <ostream>
#include <string>
#include <vector>

#include "sphere/rng.h"
#include "ibl/types.h"

namespace ibl {
namespace test {

// Regularised upper incomplete gamma function Q(a, x) = Gamma(a, x) / Gamma(a).
inline double gamma_q(double a, double x) {
  if (x <= 0.0) return 1.0;
  const double log_prefactor = a * std::log(x) - x - std::lgamma(a);
  if (x < a + 1.0) {
    // Power series for the lower function P(a, x) = x^a e^-x / Gamma(a+1) * sum x^n / (a+1)_n.
    double term = 1.0 / a;
    double sum = term;
    for (int n = 1; n < 100000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::fabs(term) < std::fabs(sum) * 1e-16) break;
    }
    return std::max(0.0, 1.0 - sum * std::exp(log_prefactor));
  }
  // Continued fraction for Q (modified Lentz): Q = e^-x x^a / Gamma(a) * 1/(x+1-a- 1(1-a)/(x+3-a- ...)).
  const double tiny = 1e-300;
  double b = x + 1.0 - a;
  double c = 1.0 / tiny;
  double d = 1.0 / b;
  double h = d;
  for (int i = 1; i < 100000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::fabs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::fabs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::fabs(delta - 1.0) < 1e-16) break;
  }
  return std::exp(log_prefactor) * h;
}

// Probability that a chi-square variable with `dof` degrees of freedom exceeds `x`.
inline double chi2_survival(double x, int dof) { return gamma_q(0.5 * dof, 0.5 * x); }

// The x with chi2_survival(x, dof) = significance, by bisection.
inline double chi2_quantile_upper(int dof, double significance) {
  double lo = 0.0, hi = dof + 10.0;
  while (chi2_survival(hi, dof) > significance) hi *= 2.0;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (chi2_survival(mid, dof) > significance ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

struct Chi2Result {
  double statistic = 0;
  int dof = 0;
  double threshold = 0;  // chi-square quantile at 1 - significance
  double p_value = 1;
  int groups = 0;        // cells after merging
  double significance = 0;
  std::string failure;   // a structural failure (e.g. a sample where none is expected)
  bool passed() const { return failure.empty() && dof > 0 && statistic <= threshold; }
};

inline std::ostream& operator<<(std::ostream& os, const Chi2Result& r) {
  os << "chi2 = " << r.statistic << " with " << r.dof << " dof (" << r.groups
     << " groups), threshold " << r.threshold << " at significance " << r.significance
     << ", p = " << r.p_value;
  if (!r.failure.empty()) os << "; " << r.failure;
  return os;
}

// Pearson's test of observed counts against expected counts (same length). Cells expecting
// no more than `zero_expected` samples are treated as impossible.
inline Chi2Result chi2_test(const std::vector<double>& observed,
                            const std::vector<double>& expected, double significance = 1e-4,
                            double min_expected = 5.0, double zero_expected = 1e-9) {
  Chi2Result r;
  r.significance = significance;
  if (observed.size() != expected.size()) {
    r.failure = "observed and expected differ in length";
    return r;
  }
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    if (expected[i] <= zero_expected) {
      if (observed[i] > 0) {
        r.failure = "cell " + std::to_string(i) + " expects " + std::to_string(expected[i]) +
                    " samples but holds " + std::to_string(observed[i]);
        return r;
      }
      continue;
    }
    order.push_back(i);
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return expected[a] < expected[b]; });
  std::vector<double> group_obs, group_exp;
  double pool_obs = 0, pool_exp = 0;
  for (std::size_t i : order) {
    pool_obs += observed[i];
    pool_exp += expected[i];
    if (pool_exp >= min_expected) {
      group_obs.push_back(pool_obs);
      group_exp.push_back(pool_exp);
      pool_obs = pool_exp = 0;
    }
  }
  if (pool_exp > 0) {
    if (group_exp.empty()) {
      group_obs.push_back(pool_obs);
      group_exp.push_back(pool_exp);
    } else {
      group_obs.back() += pool_obs;
      group_exp.back() += pool_exp;
    }
  }
  r.groups = static_cast<int>(group_exp.size());
  for (std::size_t g = 0; g < group_exp.size(); ++g) {
    const double diff = group_obs[g] - group_exp[g];
    r.statistic += diff * diff / group_exp[g];
  }
  r.dof = r.groups - 1;
  if (r.dof < 1) {
    r.failure = "fewer than two groups after merging";
    return r;
  }
  r.threshold = chi2_quantile_upper(r.dof, significance);
  r.p_value = chi2_survival(r.statistic, r.dof);
  return r;
}

// Gauss-Legendre nodes and weights on [-1, 1], by Newton's method on P_n.
struct GaussRule {
  std::vector<double> x, w;
};
inline GaussRule gauss_legendre(int n) {
  GaussRule g;
  g.x.resize(n);
  g.w.resize(n);
  for (int i = 0; i < n; ++i) {
    double x = std::cos(kPi * (i + 0.75) / (n + 0.5));
    double dp = 1;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1, p1 = x;  // P_0, P_1, then the recurrence up to P_n
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (x * p1 - p0) / (x * x - 1.0);
      const double dx = p1 / dp;
      x -= dx;
      if (std::fabs(dx) < 1e-16) break;
    }
    g.x[i] = x;
    g.w[i] = 2.0 / ((1.0 - x * x) * dp * dp);
  }
  return g;
}

// An orthonormal right-handed frame around a unit axis, built here (not with the library's
// make_frame) so that the binning does not share code with what it checks.
struct TestFrame {
  Vec3 t, b, n;
  explicit TestFrame(const Vec3& axis) : n(axis) {
    const Vec3 helper = std::fabs(axis.x) < 0.6 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);
    t = helper.cross(axis);
    t /= t.length();
    b = n.cross(t);
  }
  Vec3 direction(double u, double phi) const {
    const double cos_theta = 1.0 - u;
    const double sin_theta = std::sqrt(std::max(0.0, u * (2.0 - u)));
    return t * (sin_theta * std::cos(phi)) + b * (sin_theta * std::sin(phi)) + n * cos_theta;
  }
  // 1 - cos theta, accurate for directions close to the axis, and phi in [0, 2pi).
  void coordinates(const Vec3& d, double* u, double* phi) const {
    const double x = d.dot(t), y = d.dot(b), z = d.dot(n);
    const double rho2 = x * x + y * y;
    *u = z > 0 ? rho2 / (1.0 + z) : 1.0 - z;
    double p = std::atan2(y, x);
    if (p < 0) p += kTwoPi;
    if (p >= kTwoPi) p = 0;
    *phi = p;
  }
};

struct DirectionGrid {
  Vec3 axis = Vec3(0, 0, 1);
  double u_max = 2.0;  // rows of cells cover [0, u_max] finely, [u_max, 2] coarsely
  int u_bins = 20;
  int rest_bins = 10;
  int phi_bins = 40;
  int quadrature = 6;  // Gauss points per cell and dimension

  int rows() const { return u_bins + (u_max < 2.0 ? rest_bins : 0); }
  int cells() const { return rows() * phi_bins; }
  double row_edge(int i) const {
    if (i <= u_bins) return u_max * i / u_bins;
    return u_max + (2.0 - u_max) * (i - u_bins) / rest_bins;
  }
  // The cell of a direction. A sample within a relative 1e-9 beyond u_max (rounding at the
  // edge of a cone) counts in the last fine row.
  int cell(const TestFrame& f, const Vec3& d) const {
    double u, phi;
    f.coordinates(d, &u, &phi);
    int row;
    if (u <= u_max * (1.0 + 1e-9)) {
      row = std::min(static_cast<int>(u / u_max * u_bins), u_bins - 1);
    } else {
      row = u_bins + std::min(static_cast<int>((u - u_max) / (2.0 - u_max) * rest_bins),
                              rest_bins - 1);
    }
    const int col = std::min(static_cast<int>(phi / kTwoPi * phi_bins), phi_bins - 1);
    return row * phi_bins + col;
  }
  // Integral of the pdf over every cell.
  std::vector<double> cell_probabilities(const std::function<double(const Vec3&)>& pdf) const {
    const TestFrame f(axis);
    const GaussRule g = gauss_legendre(quadrature);
    std::vector<double> p(cells(), 0.0);
    for (int r = 0; r < rows(); ++r) {
      const double u0 = row_edge(r), u1 = row_edge(r + 1);
      for (int c = 0; c < phi_bins; ++c) {
        const double p0 = kTwoPi * c / phi_bins, p1 = kTwoPi * (c + 1) / phi_bins;
        double sum = 0;
        for (int i = 0; i < quadrature; ++i) {
          const double u = 0.5 * (u0 + u1) + 0.5 * (u1 - u0) * g.x[i];
          for (int j = 0; j < quadrature; ++j) {
            const double phi = 0.5 * (p0 + p1) + 0.5 * (p1 - p0) * g.x[j];
            sum += g.w[i] * g.w[j] * pdf(f.direction(u, phi));
          }
        }
        p[r * phi_bins + c] = sum * 0.25 * (u1 - u0) * (p1 - p0);
      }
    }
    return p;
  }
  double integrate(const std::function<double(const Vec3&)>& pdf) const {
    const std::vector<double> p = cell_probabilities(pdf);
    return std::accumulate(p.begin(), p.end(), 0.0);
  }
};

// Draws `samples` directions from `sample` with uniform points from Pcg32(seed) and tests
// their histogram on `grid` against the pdf. `each` (optional) sees every sample.
inline Chi2Result chi2_direction_test(const DirectionGrid& grid,
                                      const std::function<Vec3(const Vec2&)>& sample,
                                      const std::function<double(const Vec3&)>& pdf,
                                      int samples, std::uint64_t seed,
                                      double significance = 1e-4,
                                      const std::function<void(const Vec3&)>& each = nullptr) {
  const TestFrame f(grid.axis);
  std::vector<double> observed(grid.cells(), 0.0);
  Pcg32 rng(seed, 7);
  for (int i = 0; i < samples; ++i) {
    const double u1 = rng.next_double();
    const double u2 = rng.next_double();
    const Vec3 d = sample(Vec2(u1, u2));
    if (each) each(d);
    observed[grid.cell(f, d)] += 1.0;
  }
  std::vector<double> expected = grid.cell_probabilities(pdf);
  for (double& e : expected) e *= samples;
  return chi2_test(observed, expected, significance);
}

}  // namespace test
}  // namespace ibl
