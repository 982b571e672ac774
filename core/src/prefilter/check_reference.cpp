#include "prefilter/check_reference.h"

#include <algorithm>
#include <cmath>

#include "ibl/equirect.h"
#include "prefilter/kernel_power.h"
#include "prefilter/texel_kernel.h"

namespace ibl {

int check_reference_level(const Lobe& lobe, int source_width, int source_height, int levels,
                          double full_texels) {
  // 1/24 of the radius: the block's mean stands for its texels to second order in the
  // block's size over the lobe's, (1/24)^2 / 12 = 1.4e-4 of what the block adds.
  const double finest = lobe.angular_radius() / 24.0;
  int level = 0;
  double texels = static_cast<double>(source_width) * source_height;
  int height = source_height;
  while (texels > full_texels && level + 1 < levels && height % 2 == 0 && kPi / (height / 2) <= finest) {
    ++level;
    texels /= 4.0;
    height /= 2;
  }
  return level;
}

CheckReference::CheckReference(const LuminanceTable& level_table, const std::vector<Spot>& spots,
                               int source_width, int source_height, const Lobe& lobe)
    : table_(level_table), lobe_(lobe) {
  // Every spot at its own texel centre, as the full sum has it (m = 1): merged points, as
  // add_spots sums wide lobes, differed from the full sum by 0.09% of the peak on the
  // diffuse map of an 8k sunrise (a merged point straddles the lobe's horizon, where the
  // kernel bends), every spot by 0.0x%. The spots are at most one texel in 256.
  const Convention c = level_table.source().convention();
  points_.reserve(spots.size());
  for (const Spot& s : spots) {
    const Vec3 d = texel_direction(c, source_width, source_height, s.x, s.y);
    const double omega = texel_solid_angle(source_width, source_height, s.y);
    points_.push_back({d.z, std::hypot(d.x, d.y), std::atan2(d.y, d.x), s.excess * static_cast<float>(omega)});
  }
  for (const PointSpot& p : points_) {
    point_lum_.push_back(luminance(p.power));
    point_cos_phi_.push_back(std::cos(p.phi));
    point_sin_phi_.push_back(std::sin(p.phi));
  }
}

double CheckReference::at(const Vec3& dir) const {
  const ExactLuminanceSums level = exact_luminance_sums(table_, lobe_, dir);
  // The spots as points: omega t^n lum with omega folded into the point's power, over the
  // same support cone as the level's sum (texel_kernel.h, m = 1).
  const Vec3 r = dir.normalized();
  const double cos_r = r.z, sin_r = std::hypot(r.x, r.y);
  const double phi_r = std::atan2(r.y, r.x);
  const double cpr = std::cos(phi_r), spr = std::sin(phi_r);
  const EnvMap& level_map = table_.source();
  const double t_c = detail::support_cos(lobe_, table_.fraction(), 1, level_map.width(), level_map.height());
  thread_local std::vector<double> t, lum;
  t.clear();
  lum.clear();
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const PointSpot& p = points_[i];
    const double c = cos_r * p.cos_t + sin_r * p.sin_t * (cpr * point_cos_phi_[i] + spr * point_sin_phi_[i]);
    if (c < t_c || !(c > 0.0)) continue;
    t.push_back(c);
    lum.push_back(point_lum_[i]);
  }
  if (lobe_.kind != Lobe::Kind::kDiffuse) lobe_.shape_in_place(t.data(), static_cast<int>(t.size()));
  double spots = 0;
  for (std::size_t i = 0; i < t.size(); ++i) spots += t[i] * lum[i];
  return level.weight > 0.0 ? (level.acc + spots) / level.weight : 0.0;
}

}  // namespace ibl
