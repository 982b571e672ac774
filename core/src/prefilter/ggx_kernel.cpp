#include "prefilter/ggx_kernel.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "ibl/error.h"
#include "ibl/types.h"
#include "prefilter/zonal.h"

namespace ibl {

GgxKernel::GgxKernel(double alpha) : alpha_(alpha) {
  if (!(alpha > 0.0 && alpha <= 1.0)) {
    throw Error(ErrorCode::kInvalidArgument, "GGX kernel: alpha must lie in (0, 1], got " + std::to_string(alpha));
  }
  a2_ = alpha * alpha;
  b_ = 1.0 - a2_;
  norm_ = integral_outside(0.0);
  peak_ = 1.0 / (4.0 * kPi * a2_ * norm_);
}

double GgxKernel::integral_outside(double x_c) const {
  const double x = std::clamp(x_c, 0.0, 0.5);
  if (b_ >= 0.05) {
    const double q_c = a2_ + b_ * x;
    // ln(q_h / q_c) with q_h - q_c = b (1/2 - x), by log1p for the part near the horizon.
    const double log_ratio = std::log1p(b_ * (0.5 - x) / q_c);
    return a2_ / (b_ * b_) * ((1.0 + a2_) / q_c - 2.0 - 2.0 * log_ratio);
  }
  // Roughness near 1: q stays within 5% of alpha^2 across [0, 1/2], a smooth integrand that
  // 32 Gauss-Legendre points integrate to rounding.
  if (x >= 0.5) return 0.0;
  static const GaussLegendreRule rule = gauss_legendre(32, -1.0, 1.0);
  const double half = 0.5 * (0.5 - x), mid = 0.5 * (0.5 + x);
  double sum = 0;
  for (std::size_t i = 0; i < rule.nodes.size(); ++i) {
    const double xi = mid + half * rule.nodes[i];
    const double q = a2_ + b_ * xi;
    sum += rule.weights[i] * a2_ * (1.0 - 2.0 * xi) / (q * q);
  }
  return half * sum;
}

double GgxKernel::at(double t) const {
  if (!(t > 0.0)) return 0.0;
  const double q = a2_ + b_ * 0.5 * (1.0 - std::min(t, 1.0));
  return a2_ * t / (4.0 * kPi * norm_ * q * q);
}

double GgxKernel::shape(double t) const {
  if (!(t > 0.0)) return 0.0;
  const double r = a2_ / (a2_ + b_ * 0.5 * (1.0 - std::min(t, 1.0)));
  return t * r * r;
}

double GgxKernel::outside(double one_minus_cos) const {
  return integral_outside(0.5 * one_minus_cos) / norm_;
}

double GgxKernel::support_one_minus_cos(double fraction) const {
  if (!(fraction > 0.0)) return 1.0;
  if (fraction >= 1.0) return 0.0;
  // outside() falls from 1 at 0 to 0 at the horizon; bisect geometrically, since the cone of
  // a narrow lobe is a few alpha^2 wide and that of a wide one most of the hemisphere.
  double lo = a2_ * 1e-12, hi = 1.0;
  if (outside(lo) <= fraction) return lo;
  for (int i = 0; i < 200 && hi > lo * (1.0 + 1e-12); ++i) {
    const double mid = std::sqrt(lo * hi);
    (outside(mid) > fraction ? lo : hi) = mid;
  }
  return hi;
}

std::vector<double> GgxKernel::factors(int max_band) const {
  if (max_band < 0) throw Error(ErrorCode::kInvalidArgument, "GGX factors: band must be >= 0");
  // Lambda_l = 2 pi int_0^{pi/2} k(cos theta) P_l(cos theta) sin theta dtheta. Panels in
  // theta from the peak's width (alpha / 2: its half maximum is at 1.29 alpha), doubling,
  // and never wider than half a period of P_max_band.
  static const GaussLegendreRule rule = gauss_legendre(10, -1.0, 1.0);
  const double cap = kPi / (max_band + 1.0);
  std::vector<double> out(static_cast<std::size_t>(max_band) + 1, 0.0);
  std::vector<double> p(static_cast<std::size_t>(max_band) + 1);
  double a = 0.0, width = std::min(0.5 * alpha_, cap);
  while (a < 0.5 * kPi) {
    const double b = std::min(0.5 * kPi, a + width);
    const double half = 0.5 * (b - a), mid = 0.5 * (a + b);
    for (std::size_t i = 0; i < rule.nodes.size(); ++i) {
      const double theta = mid + half * rule.nodes[i];
      const double t = std::cos(theta);
      const double s = std::sin(0.5 * theta);
      const double q = a2_ + b_ * s * s;  // x = sin^2(theta / 2), exact near the peak
      const double w = rule.weights[i] * half * kTwoPi * std::sin(theta) * a2_ * t / (4.0 * kPi * norm_ * q * q);
      p[0] = 1.0;
      if (max_band >= 1) p[1] = t;
      for (int l = 1; l < max_band; ++l) {
        const auto k = static_cast<std::size_t>(l);
        p[k + 1] = ((2.0 * l + 1.0) * t * p[k] - l * p[k - 1]) / (l + 1.0);
      }
      for (std::size_t l = 0; l < out.size(); ++l) out[l] += w * p[l];
    }
    a = b;
    width = std::min(2.0 * width, cap);
  }
  return out;
}

int GgxKernel::band_limit(double threshold, int search_to) const {
  if (!(threshold > 0.0 && threshold <= 1.0)) {
    throw Error(ErrorCode::kInvalidArgument, "band threshold must lie in (0, 1]");
  }
  // The factors of a peaked kernel fall steadily after its width's band (~1/alpha); search a
  // range twice as far as the last factor found above the threshold before trusting it.
  for (int to = std::min(64, search_to);; to = std::min(2 * to, search_to)) {
    const std::vector<double> f = factors(to);
    int last = 0;
    for (int l = 0; l <= to; ++l) {
      if (std::fabs(f[static_cast<std::size_t>(l)]) >= threshold) last = l;
    }
    if (2 * last + 8 <= to) return last;
    if (to >= search_to) return last + 8 > search_to ? search_to + 1 : last;
  }
}

}  // namespace ibl
