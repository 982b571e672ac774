// Internal to the core: how a lobe's kernel meets the texels of an equirect grid. Shared by
// the exact sum (exact.cpp) and the bright-spot sum (spots.cpp).
#pragma once

#include <algorithm>
#include <cmath>

#include "ibl/lobe.h"
#include "ibl/types.h"

namespace ibl::detail {

// Half-width in azimuth of the cone {w : w . r >= t_c} on the row of polar angle theta_s,
// for an axis r of polar angle theta_r: with a = cos theta_s cos theta_r and
// b = sin theta_s sin theta_r the test is a + b cos(dphi) >= t_c. Returns < 0 when no point
// of the row is inside, pi when all are.
inline double cone_half_width(double cos_s, double sin_s, double cos_r, double sin_r, double t_c) {
  const double a = cos_s * cos_r;
  const double b = sin_s * sin_r;
  if (a + b < t_c) return -1.0;
  if (b <= 0.0) return kPi;
  const double c = (t_c - a) / b;
  if (c <= -1.0) return kPi;
  return std::acos(std::min(1.0, c));
}

// The columns of a w-wide row whose centres lie within `half` (radians of azimuth, from
// cone_half_width) plus half a texel of the image position s in [0, 1): `count` columns from
// `first` (in [0, w)), wrapping at w. One rule for the exact sums, the check's sums and the
// spot sums, so they visit the same texels.
struct ColumnRun {
  int first, count;
};
inline ColumnRun column_run(double s, double half, int w) {
  const double centre = s * w - 0.5;
  const int reach = std::min(w / 2 + 1, static_cast<int>(std::ceil(half / (kTwoPi / w) + 0.5)));
  int first = (static_cast<int>(std::floor(centre)) - reach) % w;
  if (first < 0) first += w;
  return {first, std::min(w, 2 * reach + 2)};
}

// Sub-samples per texel side for a lobe on a grid of `height` rows: 1 (texel centres) when
// the lobe's radius spans four texels or more; up to 16 for narrower lobes, so sub-samples
// are at most a quarter of the lobe's radius apart (the map is piecewise constant over its texels, and centre
// sampling would miss a narrow lobe entirely); 0 when the lobe is below 1/8 texel, a delta
// for a piecewise-constant map (its integral is the texel the axis falls in, wrong only
// within the lobe's width of a texel edge).
inline int subsamples_for(const Lobe& lobe, int height) {
  const double texel = kPi / height;
  const double radius = lobe.angular_radius();
  // Centres alone only from 4 texels per radius: at 2.5 (n = 2048 on a 512-wide map) the
  // centre rule erred by 1.5% of the peak next to a sun against 2 x 2 sub-samples (issue 18).
  if (radius >= 4.0 * texel) return 1;
  if (radius < texel / 8.0) return 0;
  return std::clamp(static_cast<int>(std::ceil(4.0 * texel / radius)), 2, 16);
}

// cos of the support cone for a lobe whose weight outside it is `fraction`, widened by a
// texel diagonal when texels are sub-sampled so every texel the lobe touches is visited.
inline double support_cos(const Lobe& lobe, double fraction, int m, int width, int height) {
  const double omc = lobe.support_one_minus_cos(fraction);
  if (m <= 1) return 1.0 - omc;
  const double theta_c = std::acos(std::clamp(1.0 - omc, -1.0, 1.0));
  const double diag = std::hypot(kPi / height, kTwoPi / width);
  return std::cos(std::min(kPi, theta_c + diag));
}

// Sub-samples are needed only where the kernel bends within a texel: within 8 of the lobe's
// radii of its axis. A Phong lobe's support ends before that (3.4 radii for a weight of 1e-5
// outside it); a GGX lobe's tail reaches the horizon (ggx_kernel.h) and is smooth there, so
// its texels beyond this cone are taken by their centres (sub-sampling the whole hemisphere
// made the check of a roughness 0.1 map take 7 s).
inline double subsample_cos(const Lobe& lobe) { return std::cos(std::min(kPi, 8.0 * lobe.angular_radius())); }

// The kernel integrated over one texel: polar angle theta of its centre, height dtheta,
// centre at azimuth dphi_c from the axis, width dphi, axis polar angle (cos_r, sin_r). With
// m = 1, or where the centre is at a cosine below t_sub from the axis (subsample_cos), the
// centre value times the exact solid angle omega; else the sin-weighted mean of m x m
// sub-samples times omega.
inline double texel_weight(const Lobe& lobe, double theta, double dtheta, double dphi_c,
                           double dphi, double cos_r, double sin_r, int m, double omega,
                           double t_sub) {
  const double t_centre = std::cos(theta) * cos_r + std::sin(theta) * sin_r * std::cos(dphi_c);
  if (m <= 1 || t_centre < t_sub) return omega * lobe.kernel(t_centre);
  double sum = 0, area = 0;
  for (int a = 0; a < m; ++a) {
    const double th = theta + ((a + 0.5) / m - 0.5) * dtheta;
    const double ct = std::cos(th), st = std::sin(th);
    for (int b = 0; b < m; ++b) {
      const double ph = dphi_c + ((b + 0.5) / m - 0.5) * dphi;
      sum += st * lobe.kernel(ct * cos_r + st * sin_r * std::cos(ph));
      area += st;
    }
  }
  return area > 0.0 ? omega * sum / area : 0.0;
}

// Azimuth of image column position s in the convention's own sense.
inline double column_azimuth(bool blender, double s) {
  return blender ? (0.5 - s) * kTwoPi : s * kTwoPi;
}

}  // namespace ibl::detail
