// The texel grid the sun analysis (ibl/sun.h) works on: texel centre directions, solid
// angles, how far a texel reaches from its centre, and the sub-sample tables with which a
// candidate disk covers a texel (rule 8).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "ibl/envmap.h"

namespace ibl::sun_detail {

// Angle between two unit vectors, accurate for tiny angles too (acos(dot) loses half the
// digits near 0): atan2(|a x b|, a . b).
inline double angle_between(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).length(), a.dot(b));
}

// cos of an angle clamped to [0, pi], for comparisons of dot products with angles.
inline double cos_clamped(double angle) { return std::cos(std::clamp(angle, 0.0, kPi)); }

// The texel grid of a map: centre directions, solid angles, the largest angle from a texel's
// centre to its boundary, and sub-sample tables for disk coverage.
class Grid {
 public:
  explicit Grid(const EnvMap& map);

  int width() const { return w_; }
  int height() const { return h_; }
  std::size_t size() const { return static_cast<std::size_t>(w_) * h_; }
  double omega(int y) const { return omega_[y]; }
  double reach(int y) const { return reach_[y]; }
  double max_reach() const { return *std::max_element(reach_.begin(), reach_.end()); }
  Vec3 dir(int x, int y) const {
    return Vec3(row_sin_[y] * col_cos_[x], row_sin_[y] * col_sin_[x], row_cos_[y]);
  }
  Vec3 dir(std::size_t i) const { return dir(static_cast<int>(i % w_), static_cast<int>(i / w_)); }

  // Sub-sample tables for m x m sub-samples per texel (built on first use of each m).
  struct Sub {
    int m = 0;
    std::vector<double> col_cos, col_sin;  // W * m
    std::vector<double> row_sin, row_cos;  // H * m
    std::vector<double> row_weight;        // H: m * sum of the row's sub-sample sin(theta)
    std::vector<double> row_inv_size;      // H * m: 1 / linear size of a sub-sample
    double max_size = 0;                   // the largest sub-sample diagonal (radians)
  };
  const Sub& sub(int m);

  // Fraction of texel (x, y)'s solid angle inside the cap {w : w . c >= cos_a}, from the
  // sin(theta)-weighted m x m sub-samples (the solid-angle density in image coordinates).
  // Each sub-sample counts the fraction of its own width inside the cap's edge, linearly
  // (0.5 + signed distance / size, clamped): the area of a small square cut by a straight
  // edge parallel to a side. Against an inside/outside test this makes the coverage, and so
  // the fit's objective, continuous in the disk's centre and radius, which a simplex search
  // needs; the signed distance alpha - angle is (w . c - cos alpha) / sin alpha to first order.
  static double sub_coverage(const Sub& s, int x, int y, const Vec3& c, double cos_a, double inv_sin_a) {
    const int m = s.m;
    double inside = 0;
    for (int j = 0; j < m; ++j) {
      const std::size_t rj = static_cast<std::size_t>(y) * m + j;
      const double st = s.row_sin[rj], ct = s.row_cos[rj];
      const double scale = inv_sin_a * s.row_inv_size[rj];
      double row = 0;
      for (int i = 0; i < m; ++i) {
        const std::size_t k = static_cast<std::size_t>(x) * m + i;
        const double dot = st * (s.col_cos[k] * c.x + s.col_sin[k] * c.y) + ct * c.z;
        row += std::clamp(0.5 + (dot - cos_a) * scale, 0.0, 1.0);
      }
      inside += st * row;
    }
    return s.row_weight[y] > 0.0 ? inside / s.row_weight[y] : 0.0;
  }

 private:
  int w_, h_;
  Convention conv_;
  std::vector<double> row_sin_, row_cos_, omega_, reach_, col_cos_, col_sin_;
  Sub sub8_, sub16_;
};

}  // namespace ibl::sun_detail
