#include "light/sun_fill.h"

#include <limits>

namespace ibl::sun_detail {

Fill fit_fill(const EnvMap& map, const Grid& g, const Vec3& centre, const std::vector<std::size_t>& ring) {
  Fill f;
  f.frame = make_frame(centre);
  if (ring.empty()) return f;  // nothing around the region: the fill is black
  double sw = 0, su = 0, sv = 0;
  for (std::size_t i : ring) {
    const Vec3 d = g.dir(i);
    const double om = g.omega(static_cast<int>(i / g.width()));
    sw += om;
    su += om * d.dot(f.frame.t);
    sv += om * d.dot(f.frame.b);
  }
  f.mean_u = su / sw;
  f.mean_v = sv / sw;
  // With centred coordinates the normal equations split into the mean and a 2 x 2 system
  // for the slopes: [Suu Suv; Suv Svv] (bu, bv) = (Sul, Svl).
  double suu = 0, suv = 0, svv = 0, sl[3] = {0, 0, 0}, sul[3] = {0, 0, 0}, svl[3] = {0, 0, 0};
  for (int c = 0; c < 3; ++c) {
    f.lo[c] = std::numeric_limits<double>::infinity();
    f.hi[c] = -std::numeric_limits<double>::infinity();
  }
  for (std::size_t i : ring) {
    const Vec3 d = g.dir(i);
    const double om = g.omega(static_cast<int>(i / g.width()));
    const double u = d.dot(f.frame.t) - f.mean_u, v = d.dot(f.frame.b) - f.mean_v;
    suu += om * u * u;
    suv += om * u * v;
    svv += om * v * v;
    const Rgb l = map.at(static_cast<int>(i % g.width()), static_cast<int>(i / g.width()));
    for (int c = 0; c < 3; ++c) {
      sl[c] += om * l[c];
      sul[c] += om * u * l[c];
      svl[c] += om * v * l[c];
      f.lo[c] = std::min(f.lo[c], static_cast<double>(l[c]));
      f.hi[c] = std::max(f.hi[c], static_cast<double>(l[c]));
    }
  }
  const double det = suu * svv - suv * suv;
  const bool plane = ring.size() >= 8 && det > 1e-9 * (suu + svv) * (suu + svv);
  for (int c = 0; c < 3; ++c) {
    f.a[c] = sl[c] / sw;
    if (plane) {
      f.bu[c] = (svv * sul[c] - suv * svl[c]) / det;
      f.bv[c] = (suu * svl[c] - suv * sul[c]) / det;
    }
  }
  return f;
}

}  // namespace ibl::sun_detail
