// Rule 5 of ibl/sun.h: the fill, the local sky level under a bright region, estimated from
// the ring of texels around it.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

#include "ibl/envmap.h"
#include "light/sun_grid.h"
#include "sphere/frame.h"

namespace ibl::sun_detail {

// Rule 5: the fill, a clamped plane per channel in tangent coordinates around `centre`.
struct Fill {
  Frame frame;
  double mean_u = 0, mean_v = 0;
  double a[3] = {0, 0, 0}, bu[3] = {0, 0, 0}, bv[3] = {0, 0, 0};
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};

  Rgb at(const Vec3& d) const {
    const double u = d.dot(frame.t) - mean_u, v = d.dot(frame.b) - mean_v;
    Rgb out;
    for (int c = 0; c < 3; ++c) {
      out[c] = static_cast<float>(std::clamp(a[c] + bu[c] * u + bv[c] * v, lo[c], hi[c]));
    }
    return out;
  }
};

// Per channel, the plane a + b u + c v fitted to the ring's texels by least squares weighted
// by solid angle, in tangent coordinates around `centre` (the ring's mean when the ring has
// fewer than 8 texels or the fit is singular), clamped to the range of the ring's values.
// An empty ring gives a black fill.
Fill fit_fill(const EnvMap& map, const Grid& g, const Vec3& centre, const std::vector<std::size_t>& ring);

}  // namespace ibl::sun_detail
