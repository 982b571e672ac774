#include "light/disk_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "base/nelder_mead.h"

namespace ibl::sun_detail {

DiskFit::DiskFit(Grid& g, const Vec3& centre, double region_radius, std::vector<Texel> window,
                 double alpha_start)
    : g_(g), frame_(make_frame(centre)), window_(std::move(window)) {
  const double texel = kPi / g.height();
  limit_ = region_radius + g.max_reach();
  alpha_lo_ = 0.02 * texel;
  alpha_start_ = std::clamp(alpha_start, alpha_lo_, limit_);
  const int m = alpha_start_ > 4.0 * texel ? 8 : 16;
  sub_ = &g_.sub(m);
  // Nearest first: a disk can only touch the texels up to its offset + radius + a texel's
  // reach from the centroid, so each evaluation stops there (the covered texels are the
  // only ones that count in the objective).
  std::sort(window_.begin(), window_.end(),
            [](const Texel& a, const Texel& b) { return a.distance < b.distance; });
  max_reach_ = g.max_reach() + sub_->max_size;
  int y0 = g.height(), y1 = -1;
  for (const Texel& t : window_) {
    y0 = std::min(y0, t.y);
    y1 = std::max(y1, t.y);
  }
  row0_ = y0;
  cos_in_.assign(static_cast<std::size_t>(std::max(0, y1 - y0 + 1)), 0.0);
  cos_out_.assign(cos_in_.size(), 0.0);
}

double DiskFit::solve() {
  // A log-spaced scan of the radius with the disk at the centroid finds the right basin
  // (a real sun's core and halo can give several); Nelder-Mead then refines centre and
  // radius together, the radius as a log so it stays positive.
  constexpr int kScan = 32;
  double best_alpha = alpha_start_, best = objective(0, 0, alpha_start_);
  for (int k = 0; k < kScan; ++k) {
    const double a = alpha_lo_ * std::pow(limit_ / alpha_lo_, k / (kScan - 1.0));
    const double f = objective(0, 0, a);
    if (f < best) {
      best = f;
      best_alpha = a;
    }
  }
  // A disk of a texel or less is barely resolved: a slightly smaller disk at the centroid
  // renders almost like the true one a fraction of a texel away (their least-squares
  // residuals differ by 1e-4 of the fit), so each has its own basin. Such disks are
  // searched from a 3 x 3 grid of centres a quarter texel apart and two radii; a resolved
  // disk only from the scan's best.
  const double texel = kPi / g_.height();
  std::vector<std::array<double, 3>> starts;
  if (best_alpha < 3.0 * texel) {
    for (double scale : {1.0, 1.25}) {
      for (int i = -1; i <= 1; ++i) {
        for (int j = -1; j <= 1; ++j) {
          starts.push_back({0.25 * texel * i, 0.25 * texel * j, std::log(scale * best_alpha)});
        }
      }
    }
  } else {
    starts.push_back({0.0, 0.0, std::log(best_alpha)});
  }
  std::array<double, 3> at = starts.front();
  for (const std::array<double, 3>& start : starts) {
    double f_start = 0;
    const std::array<double, 3> found = refine(start, &f_start);
    if (f_start < best) {
      best = f_start;
      at = found;
    }
  }
  return std::exp(at[2]);
}

// Nelder-Mead from `start`, restarted from its best point with a fresh simplex while that
// helps: the objective has kinks where sub-samples enter or leave the edge's ramp, and a
// collapsed simplex can stall on one (the usual remedy, e.g. Press et al., Numerical
// Recipes 3rd ed., section 10.5).
std::array<double, 3> DiskFit::refine(const std::array<double, 3>& start, double* f_out) {
  // Each simplex search runs over (u, v, log alpha) until the simplex is below 1e-4 texel
  // in the centre and 1e-5 in log alpha.
  const double tiny = 1e-4 * kPi / g_.height();
  std::array<double, 3> at = start;
  double best = eval(start);
  for (int restart = 0; restart < 4; ++restart) {
    const double step = 0.3 * std::max(std::exp(at[2]), kPi / g_.height());
    const detail::NelderMeadResult<3> found = detail::nelder_mead<3>(
        [this](const std::array<double, 3>& q) { return eval(q); }, at, {step, step, 0.25},
        {tiny, tiny, 1e-5}, 400);
    if (!(found.f < best)) break;
    best = found.f;
    at = found.x;
  }
  *f_out = best;
  return at;
}

// Minus the squared correlation (sum w e c)^2 / sum w c^2 between the excess e and the
// coverage c of the disk (offset u, v in the tangent plane, radius alpha), w the texel
// solid angle: the least-squares residual sum w (e - s c)^2 minimised over the radiance s,
// less the constant sum w e^2. A disk that leaves the window, or anticorrelates, scores 0.
double DiskFit::objective(double u, double v, double alpha) {
  if (!(alpha >= alpha_lo_ && alpha <= limit_) || std::hypot(u, v) > limit_) {
    return std::numeric_limits<double>::max();
  }
  const Vec3 c = (frame_.n + frame_.t * u + frame_.b * v).normalized();
  const double cos_a = std::cos(alpha), inv_sin_a = 1.0 / std::sin(alpha);
  for (std::size_t r = 0; r < cos_in_.size(); ++r) {
    // A texel is surely all in (out) when its farthest point is a sub-sample's size inside
    // (outside) the edge: the linear ramp reaches that far.
    const double reach = g_.reach(row0_ + static_cast<int>(r)) + sub_->max_size;
    cos_in_[r] = alpha > reach ? std::cos(alpha - reach) : 2.0;  // 2: never fully inside
    cos_out_[r] = cos_clamped(alpha + reach);
  }
  double sec = 0, scc = 0;
  const double bound = angle_between(c, frame_.n) + alpha + max_reach_;
  for (const Texel& t : window_) {
    if (t.distance > bound) break;
    const double dot = g_.dir(t.x, t.y).dot(c);
    const std::size_t r = static_cast<std::size_t>(t.y - row0_);
    double cov;
    if (dot >= cos_in_[r]) {
      cov = 1.0;
    } else if (dot <= cos_out_[r]) {
      continue;
    } else {
      cov = Grid::sub_coverage(*sub_, t.x, t.y, c, cos_a, inv_sin_a);
      if (cov <= 0.0) continue;
    }
    sec += t.omega * t.excess * cov;
    scc += t.omega * cov * cov;
  }
  if (!(scc > 0.0) || sec <= 0.0) return 0.0;
  return -sec * sec / scc;
}


std::vector<DiskFit::Texel> fit_window(const EnvMap& map, const Grid& g, const Vec3& d,
                                       double region_radius, const std::vector<std::size_t>& texels,
                                       const std::vector<Rgb>& fill, std::vector<int>& layer) {
  const int w = g.width(), h = g.height();
  std::vector<DiskFit::Texel> window;
  const double limit = region_radius + g.max_reach();
  const double reach = 2.0 * limit + 2.0 * g.max_reach();
  const double cos_reach = cos_clamped(reach);
  const double theta_d = std::atan2(std::hypot(d.x, d.y), d.z);
  const int ya = std::max(0, static_cast<int>(std::floor((theta_d - reach) / kPi * h)) - 1);
  const int yb = std::min(h - 1, static_cast<int>(std::ceil((theta_d + reach) / kPi * h)) + 1);
  for (std::size_t k = 0; k < texels.size(); ++k) layer[texels[k]] = static_cast<int>(k);
  for (int y = ya; y <= yb; ++y) {
    for (int x = 0; x < w; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      if (layer[i] < 0 && g.dir(x, y).dot(d) < cos_reach) continue;
      double e = 0;
      if (layer[i] >= 0) {
        const Rgb l = map.at(x, y), f = fill[static_cast<std::size_t>(layer[i])];
        e = luminance(l) - luminance(f);
      }
      window.push_back({x, y, g.omega(y), e, angle_between(d, g.dir(x, y))});
    }
  }
  for (std::size_t i : texels) layer[i] = -1;
  return window;
}

}  // namespace ibl::sun_detail
