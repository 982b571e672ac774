#include "light/sun_grid.h"

#include "ibl/convention.h"

namespace ibl::sun_detail {

Grid::Grid(const EnvMap& map) : w_(map.width()), h_(map.height()), conv_(map.convention()) {
  row_sin_.resize(h_);
  row_cos_.resize(h_);
  omega_.resize(h_);
  reach_.resize(h_);
  for (int y = 0; y < h_; ++y) {
    const double theta = kPi * (y + 0.5) / h_;
    row_sin_[y] = std::sin(theta);
    row_cos_[y] = std::cos(theta);
    omega_[y] = map.texel_solid_angle(y);
    // The farthest point of a texel from its centre is a corner: along an edge of constant
    // theta the distance grows with the azimuth offset, along an edge of constant azimuth
    // it is unimodal. The corners are at azimuth +-dphi/2 (symmetric) and the two edge rows.
    const Vec3 centre(row_sin_[y], 0.0, row_cos_[y]);
    const double half_dphi = kPi / w_;
    double r = 0;
    for (int edge = 0; edge <= 1; ++edge) {
      const double t = kPi * (y + edge) / h_;
      const Vec3 corner(std::sin(t) * std::cos(half_dphi), std::sin(t) * std::sin(half_dphi), std::cos(t));
      r = std::max(r, angle_between(centre, corner));
    }
    reach_[y] = r * (1.0 + 1e-9) + 1e-12;
  }
  col_cos_.resize(w_);
  col_sin_.resize(w_);
  for (int x = 0; x < w_; ++x) {
    // The convention's azimuth of the column centre, read off image_to_direction on the
    // equator so that this file holds no convention of its own.
    const Vec3 d = image_to_direction(conv_, (x + 0.5) / w_, 0.5);
    const double len = std::hypot(d.x, d.y);
    col_cos_[x] = d.x / len;
    col_sin_[x] = d.y / len;
  }
}

const Grid::Sub& Grid::sub(int m) {
  Sub& s = m <= 8 ? sub8_ : sub16_;
  if (s.m == m) return s;
  s.m = m;
  s.col_cos.resize(static_cast<std::size_t>(w_) * m);
  s.col_sin.resize(s.col_cos.size());
  for (int x = 0; x < w_; ++x) {
    for (int i = 0; i < m; ++i) {
      const Vec3 d = image_to_direction(conv_, (x + (i + 0.5) / m) / w_, 0.5);
      const double len = std::hypot(d.x, d.y);
      s.col_cos[static_cast<std::size_t>(x) * m + i] = d.x / len;
      s.col_sin[static_cast<std::size_t>(x) * m + i] = d.y / len;
    }
  }
  s.row_sin.resize(static_cast<std::size_t>(h_) * m);
  s.row_cos.resize(s.row_sin.size());
  s.row_inv_size.resize(s.row_sin.size());
  s.row_weight.assign(h_, 0.0);
  const double dtheta = kPi / h_ / m, dphi = kTwoPi / w_ / m;
  for (int y = 0; y < h_; ++y) {
    for (int j = 0; j < m; ++j) {
      const double theta = kPi * (y + (j + 0.5) / m) / h_;
      const std::size_t k = static_cast<std::size_t>(y) * m + j;
      s.row_sin[k] = std::sin(theta);
      s.row_cos[k] = std::cos(theta);
      s.row_weight[y] += m * std::sin(theta);
      // The geometric mean of the sub-sample's sides, dtheta and sin(theta) dphi.
      s.row_inv_size[k] = 1.0 / std::sqrt(dtheta * std::max(s.row_sin[k], 1e-300) * dphi);
    }
  }
  s.max_size = std::hypot(dtheta, dphi);
  return s;
}

}  // namespace ibl::sun_detail
