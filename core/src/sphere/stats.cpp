#include "ibl/stats.h"

#include <limits>

namespace ibl {

MapStats compute_stats(const EnvMap& map) {
  MapStats s;
  const float inf = std::numeric_limits<float>::infinity();
  s.min = Rgb(inf, inf, inf);
  s.max = Rgb(-inf, -inf, -inf);
  double power[3] = {0, 0, 0};
  s.peak_luminance = -1;
  for (int y = 0; y < map.height(); ++y) {
    const double omega = map.texel_solid_angle(y);
    double row[3] = {0, 0, 0};
    for (int x = 0; x < map.width(); ++x) {
      const Rgb c = map.at(x, y);
      for (int k = 0; k < 3; ++k) {
        s.min[k] = std::min(s.min[k], c[k]);
        s.max[k] = std::max(s.max[k], c[k]);
        row[k] += c[k];
      }
      const double lum = luminance(c);
      if (lum > s.peak_luminance) {
        s.peak_luminance = lum;
        s.brightest_x = x;
        s.brightest_y = y;
      }
    }
    for (int k = 0; k < 3; ++k) power[k] += row[k] * omega;
  }
  for (int k = 0; k < 3; ++k) {
    s.power[k] = static_cast<float>(power[k]);
    s.mean[k] = static_cast<float>(power[k] / kFourPi);
  }
  s.brightest_direction = map.texel_direction(s.brightest_x, s.brightest_y);
  return s;
}

}  // namespace ibl
