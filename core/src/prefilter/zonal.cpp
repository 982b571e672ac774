#include "prefilter/zonal.h"

#include <cmath>
#include <string>

#include "ibl/error.h"
#include "ibl/types.h"

namespace ibl {
namespace {

struct LegendreAt {
  double value;  // P_n(x)
  double slope;  // P_n'(x)
};

// P_n(x) by Bonnet's recurrence, (k+1) P_{k+1} = (2k+1) x P_k - k P_{k-1}, and
// P_n'(x) = n (x P_n - P_{n-1}) / (x² - 1), for |x| < 1 (Gauss nodes stay away from ±1).
LegendreAt legendre_value_and_slope(int n, double x) {
  double p0 = 1.0;
  double p1 = x;
  for (int k = 1; k < n; ++k) {
    const double p2 = ((2.0 * k + 1.0) * x * p1 - k * p0) / (k + 1.0);
    p0 = p1;
    p1 = p2;
  }
  return {p1, n * (x * p1 - p0) / (x * x - 1.0)};
}

// Searches over bands stop here rather than loop for ever on a request no map could use
// (a tiny threshold on the slowly decaying n = 0 hemisphere needs ~threshold^(-2/3) bands).
constexpr int kMaxSearchBand = 10000000;

void check_exponent(double n) {
  if (!std::isfinite(n) || n < 0.0) {
    throw Error(ErrorCode::kInvalidArgument,
                "Phong exponent must be finite and >= 0, got " + std::to_string(n));
  }
}

void check_band(int max_band) {
  if (max_band < 0) {
    throw Error(ErrorCode::kInvalidArgument,
                "band must be >= 0, got " + std::to_string(max_band));
  }
}

// One step of the Phong recurrence (G&R 7.126.2 ratio, see zonal.h): Λ_l from Λ_{l-2}.
double phong_step(double n, int l, double lambda_lm2) {
  const double dl = l;
  return lambda_lm2 * (n - dl + 2.0) / (n + dl + 1.0);
}

}  // namespace

GaussLegendreRule gauss_legendre(int n, double a, double b) {
  if (n < 1) {
    throw Error(ErrorCode::kInvalidArgument,
                "Gauss-Legendre needs at least one point, got " + std::to_string(n));
  }
  if (!std::isfinite(a) || !std::isfinite(b) || !(a < b)) {
    throw Error(ErrorCode::kInvalidArgument, "Gauss-Legendre interval must be finite with a < b");
  }
  GaussLegendreRule rule;
  rule.nodes.resize(static_cast<std::size_t>(n));
  rule.weights.resize(static_cast<std::size_t>(n));
  const double half = 0.5 * (b - a);
  const double mid = 0.5 * (a + b);
  const double dn = n;
  // The roots are symmetric about 0: find the positive half (and the middle one for odd n).
  for (int i = 0; i < (n + 1) / 2; ++i) {
    // Tricomi's asymptotic guess for the i-th largest root (Abramowitz & Stegun 22.16.6
    // leading term): cos(π (i + 3/4) / (n + 1/2)). Newton then converges quadratically.
    double x = std::cos(kPi * (i + 0.75) / (dn + 0.5));
    for (int iter = 0; iter < 100; ++iter) {
      const LegendreAt p = legendre_value_and_slope(n, x);
      const double dx = p.value / p.slope;
      x -= dx;
      if (std::fabs(dx) < 1e-15) break;  // at rounding level; the step just taken polishes it
    }
    // P_n' at the converged root, for the weight 2 / ((1 - x²) P_n'(x)²).
    const double dp = legendre_value_and_slope(n, x).slope;
    const double w = 2.0 / ((1.0 - x * x) * dp * dp);
    const auto lo = static_cast<std::size_t>(i);
    const auto hi = static_cast<std::size_t>(n - 1 - i);
    rule.nodes[lo] = mid - half * x;  // ascending order
    rule.nodes[hi] = mid + half * x;
    rule.weights[lo] = half * w;
    rule.weights[hi] = half * w;
  }
  if (n % 2 == 1) rule.nodes[static_cast<std::size_t>(n / 2)] = mid;  // the root 0 exactly
  return rule;
}

std::vector<double> legendre_polynomials(int max_l, double t) {
  check_band(max_l);
  std::vector<double> p(static_cast<std::size_t>(max_l) + 1);
  p[0] = 1.0;
  if (max_l >= 1) p[1] = t;
  for (int k = 1; k < max_l; ++k) {
    const auto i = static_cast<std::size_t>(k);
    p[i + 1] = ((2.0 * k + 1.0) * t * p[i] - k * p[i - 1]) / (k + 1.0);
  }
  return p;
}

std::vector<double> funk_hecke_factors(const ZonalKernel& f, int max_band, int points) {
  check_band(max_band);
  if (!f) throw Error(ErrorCode::kInvalidArgument, "Funk-Hecke: empty kernel");
  if (points < 0) throw Error(ErrorCode::kInvalidArgument, "Funk-Hecke: points must be >= 0");
  const int n = points > 0 ? points : max_band + 64;
  std::vector<double> lambda(static_cast<std::size_t>(max_band) + 1, 0.0);
  // Λ_l = 2π ∫ f P_l dt; the two halves separately so a kink at t = 0 sits on a panel edge.
  for (const auto& panel : {gauss_legendre(n, -1.0, 0.0), gauss_legendre(n, 0.0, 1.0)}) {
    for (std::size_t k = 0; k < panel.nodes.size(); ++k) {
      const double t = panel.nodes[k];
      const double wf = panel.weights[k] * f(t);
      if (wf == 0.0) continue;
      const std::vector<double> p = legendre_polynomials(max_band, t);
      for (std::size_t l = 0; l < p.size(); ++l) lambda[l] += wf * p[l];
    }
  }
  for (double& v : lambda) v *= kTwoPi;
  return lambda;
}

double funk_hecke_energy(const ZonalKernel& f, int points) {
  if (!f) throw Error(ErrorCode::kInvalidArgument, "Funk-Hecke: empty kernel");
  if (points < 0) throw Error(ErrorCode::kInvalidArgument, "Funk-Hecke: points must be >= 0");
  const int n = points > 0 ? points : 64;
  double sum = 0.0;
  for (const auto& panel : {gauss_legendre(n, -1.0, 0.0), gauss_legendre(n, 0.0, 1.0)}) {
    for (std::size_t k = 0; k < panel.nodes.size(); ++k) {
      const double v = f(panel.nodes[k]);
      sum += panel.weights[k] * v * v;
    }
  }
  // 4π ∫ f² dω with dω = 2π dt about the axis.
  return 8.0 * kPi * kPi * sum;
}

double clamped_cosine_coefficient(int l) {
  check_band(l);
  if (l == 1) return kTwoPi / 3.0;
  if (l % 2 == 1) return 0.0;
  // r_l = l! / (2^l ((l/2)!)²) = C(l, l/2) / 2^l, built by r_l = r_{l-2} (l-1)/l from r_0 = 1:
  // a product of ratios below 1, no factorial overflows (R&H 2001 eq. 8 as written would
  // overflow l! past l = 170).
  double r = 1.0;
  for (int k = 2; k <= l; k += 2) r *= (k - 1.0) / k;
  const double sign = ((l / 2) % 2 == 1) ? 1.0 : -1.0;  // (-1)^(l/2 - 1)
  const double dl = l;
  return kTwoPi * sign / ((dl + 2.0) * (dl - 1.0)) * r;
}

std::vector<double> irradiance_factors(int max_band) {
  check_band(max_band);
  std::vector<double> a(static_cast<std::size_t>(max_band) + 1);
  for (int l = 0; l <= max_band; ++l) a[static_cast<std::size_t>(l)] = clamped_cosine_coefficient(l) / kPi;
  return a;
}

std::vector<double> phong_factors(double n, int max_band) {
  check_exponent(n);
  check_band(max_band);
  std::vector<double> lambda(static_cast<std::size_t>(max_band) + 1);
  lambda[0] = 1.0;
  if (max_band >= 1) lambda[1] = (n + 1.0) / (n + 2.0);
  for (int l = 2; l <= max_band; ++l) {
    const auto i = static_cast<std::size_t>(l);
    lambda[i] = phong_step(n, l, lambda[i - 2]);
  }
  return lambda;
}

int phong_band_limit(double n, double threshold) {
  check_exponent(n);
  if (!(threshold > 0.0 && threshold <= 1.0)) {
    throw Error(ErrorCode::kInvalidArgument, "band threshold must lie in (0, 1]");
  }
  // Walk the recurrence keeping Λ_{l-1} and Λ_l. Once two consecutive factors are below the
  // threshold, every later one is too (each parity shrinks in magnitude), so the answer is
  // the last l with |Λ_l| >= threshold.
  double prev = 1.0;                    // Λ_0
  double cur = (n + 1.0) / (n + 2.0);   // Λ_1
  int last_above = 0;                   // Λ_0 = 1 >= any threshold in (0, 1]
  if (std::fabs(cur) >= threshold) last_above = 1;
  for (int l = 2; l <= kMaxSearchBand; ++l) {
    const double next = phong_step(n, l, prev);
    prev = cur;
    cur = next;
    if (std::fabs(cur) >= threshold) last_above = l;
    if (std::fabs(prev) < threshold && std::fabs(cur) < threshold) return last_above;
  }
  throw Error(ErrorCode::kInvalidArgument, "band threshold needs more than 1e7 bands");
}

double phong_energy(double n) {
  check_exponent(n);
  // 4π ∫ f² dω = 4π · 2π ∫_0^1 ((n+1)/2π)² t^(2n) dt = 2(n+1)² / (2n+1).
  return 2.0 * (n + 1.0) * (n + 1.0) / (2.0 * n + 1.0);
}

double phong_energy_fraction(double n, int max_band) {
  const std::vector<double> lambda = phong_factors(n, max_band);
  double sum = 0.0;
  for (std::size_t l = 0; l < lambda.size(); ++l) {
    sum += (2.0 * static_cast<double>(l) + 1.0) * lambda[l] * lambda[l];
  }
  return sum / phong_energy(n);
}

int phong_energy_band(double n, double fraction) {
  check_exponent(n);
  if (!(fraction > 0.0 && fraction < 1.0)) {
    throw Error(ErrorCode::kInvalidArgument, "energy fraction must lie in (0, 1)");
  }
  const double target = fraction * phong_energy(n);
  double prev = 1.0;
  double cur = (n + 1.0) / (n + 2.0);
  double sum = 1.0;  // band 0
  if (sum >= target) return 0;
  sum += 3.0 * cur * cur;
  if (sum >= target) return 1;
  for (int l = 2; l <= kMaxSearchBand; ++l) {
    const double next = phong_step(n, l, prev);
    prev = cur;
    cur = next;
    sum += (2.0 * l + 1.0) * cur * cur;
    if (sum >= target) return l;
  }
  throw Error(ErrorCode::kInvalidArgument, "energy fraction needs more than 1e7 bands");
}

}  // namespace ibl
