#include "render/footprint.h"

#include <algorithm>
#include <cmath>

#include "prefilter/pyramid.h"
#include "prefilter/spots.h"
#include "sphere/cap_moment.h"

namespace ibl {

ReflectedFootprint reflected_footprint(double spread, double width, double curvature, double cos_theta) {
  const double c = std::clamp(cos_theta, 1e-3, 1.0);
  ReflectedFootprint f;
  f.along = std::abs(spread + 2.0 * curvature * width / c);
  f.across = std::abs(spread + 2.0 * curvature * width * c);
  return f;
}

double cone_half_angle(double spread) { return spread / std::sqrt(kPi); }

FootprintLookup::FootprintLookup(const EnvMap& background, const EnvMap& residual) : background_(background) {
  if (residual.empty()) return;
  texel_angle_ = kPi / residual.height();
  const auto add = [&](int x, int y, const Rgb& excess) {
    const double omega = residual.texel_solid_angle(y);
    const double radius = 2.0 * std::asin(std::min(1.0, std::sqrt(omega / (4.0 * kPi))));
    sun_.push_back({residual.texel_direction(x, y), radius, excess});
    max_sun_radius_ = std::max(max_sun_radius_, radius);
  };
  // The residual's own bright texels (a studio's softboxes, lamps) are split off too: a mip
  // level spreads a light smaller than the footprint over the neighbours' footprints.
  const SpotSplit split = find_spots(residual, kMaxSpots, kSpotRatio);
  smooth_ = residual;
  to_spot_free(smooth_, split.spots);
  for (const Spot& s : split.spots) add(s.x, s.y, s.excess);
  if (smooth_.width() % 2 == 0 && smooth_.height() % 2 == 0) levels_ = coarser_levels(smooth_, 4);
  if (&background == &residual || background.width() != residual.width() ||
      background.height() != residual.height()) {
    return;
  }
  for (int y = 0; y < residual.height(); ++y) {
    for (int x = 0; x < residual.width(); ++x) {
      const Rgb d = background.at(x, y) - residual.at(x, y);
      if (d.x != 0.0f || d.y != 0.0f || d.z != 0.0f) add(x, y, d);
    }
  }
}

Rgb FootprintLookup::mean(const Vec3& w, double half_angle) const {
  if (smooth_.empty() || !(2.0 * half_angle > texel_angle_)) return background_.lookup(w);
  thread_local std::vector<const SunTexel*> near;
  gather(w, half_angle, &near);
  Rgb spots;
  return cone_mean(w, half_angle, near, &spots);
}

void FootprintLookup::gather(const Vec3& w, double reach, std::vector<const SunTexel*>* out) const {
  out->clear();
  const double cos_reach = std::cos(std::min(kPi, reach + max_sun_radius_));
  for (const SunTexel& t : sun_) {
    if (t.direction.dot(w) >= cos_reach) out->push_back(&t);
  }
}

Rgb FootprintLookup::cone_mean(const Vec3& w, double half_angle, const std::vector<const SunTexel*>& near,
                               Rgb* spots) const {
  half_angle = std::min(half_angle, 0.5 * kPi);  // lens_solid_angle's domain; blurred anyway
  // The smooth rest: level l has texels of 2^l texel_angle_; l = log2(diameter / texel_angle_).
  const double l = std::clamp(std::log2(2.0 * half_angle / texel_angle_), 0.0, static_cast<double>(levels_.size()));
  const int l0 = static_cast<int>(std::floor(l));
  const auto level = [&](int k) -> const EnvMap& { return k == 0 ? smooth_ : levels_[static_cast<std::size_t>(k - 1)]; };
  Rgb out = level(l0).lookup(w);
  const double f = l - l0;
  if (f > 0 && l0 + 1 <= static_cast<int>(levels_.size())) {
    out = out * static_cast<float>(1.0 - f) + level(l0 + 1).lookup(w) * static_cast<float>(f);
  }
  if (!near.empty()) {
    const double cone = cap_solid_angle(half_angle);
    const double cos_reach = std::cos(std::min(kPi, half_angle + max_sun_radius_));
    double sum[3] = {0, 0, 0};
    for (const SunTexel* t : near) {
      if (t->direction.dot(w) < cos_reach) continue;
      const double overlap = lens_solid_angle(w, half_angle, t->direction, t->radius);
      if (overlap <= 0.0) continue;
      for (int k = 0; k < 3; ++k) sum[k] += t->excess[k] * overlap;
    }
    for (int k = 0; k < 3; ++k) (*spots)[k] = static_cast<float>(sum[k] / cone);
    out += *spots;
  } else {
    *spots = Rgb(0, 0, 0);
  }
  return out;
}

Rgb FootprintLookup::mean(const Vec3& w, const Vec3& along, const ReflectedFootprint& f, double* spot_share) const {
  if (spot_share) *spot_share = 0;
  if (!(f.across > 0.0) || !(f.along > 0.0)) return background_.lookup(w);
  const int m = std::clamp(static_cast<int>(std::ceil(f.along / f.across - 1e-9)), 1, kMaxProbes);
  const double side = f.along / m;
  const double a = cone_half_angle(std::sqrt(side * f.across));
  if (smooth_.empty() || !(2.0 * a > texel_angle_)) return background_.lookup(w);
  // The spots near the whole footprint once, then each probe among them.
  thread_local std::vector<const SunTexel*> near;
  gather(w, 0.5 * f.along + a, &near);
  Rgb sum(0, 0, 0), spots_sum(0, 0, 0), spots;
  for (int i = 0; i < m; ++i) {
    const double u = (i + 0.5) * side - 0.5 * f.along;  // the square's centre, along its length
    sum += cone_mean(m == 1 ? w : (w * std::cos(u) + along * std::sin(u)).normalized(), a, near, &spots);
    spots_sum += spots;
  }
  const double total = luminance(sum);
  if (spot_share && total > 0) *spot_share = luminance(spots_sum) / total;
  return sum * static_cast<float>(1.0 / m);
}

}  // namespace ibl
