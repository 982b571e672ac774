#include "sphere/frame.h"

#include <cmath>

namespace ibl {

Frame make_frame(const Vec3& n) {
  // Duff et al. 2017, listing 3.
  const double sign = std::copysign(1.0, n.z);
  const double a = -1.0 / (sign + n.z);
  const double b = n.x * n.y * a;
  Frame f;
  f.t = Vec3(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
  f.b = Vec3(b, sign + n.y * n.y * a, -n.y);
  f.n = n;
  return f;
}

}  // namespace ibl
