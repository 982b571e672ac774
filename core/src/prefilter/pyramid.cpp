#include "prefilter/pyramid.h"

#include <string>

#include "ibl/error.h"

namespace ibl {

EnvMap downsample(const EnvMap& map) {
  if (map.width() % 2 != 0 || map.height() % 2 != 0) {
    throw Error(ErrorCode::kBadSize, "downsample needs even sizes, got " + std::to_string(map.width()) +
                                         "x" + std::to_string(map.height()));
  }
  EnvMap out(map.width() / 2, map.height() / 2, map.convention());
  for (int y = 0; y < out.height(); ++y) {
    // Both child rows have their own solid angle; the parent's is their sum.
    const double w0 = map.texel_solid_angle(2 * y);
    const double w1 = map.texel_solid_angle(2 * y + 1);
    const double inv = 1.0 / (2.0 * (w0 + w1));
    for (int x = 0; x < out.width(); ++x) {
      Rgb c;
      for (int k = 0; k < 3; ++k) {
        const double top = static_cast<double>(map.at(2 * x, 2 * y)[k]) + map.at(2 * x + 1, 2 * y)[k];
        const double bottom = static_cast<double>(map.at(2 * x, 2 * y + 1)[k]) + map.at(2 * x + 1, 2 * y + 1)[k];
        c[k] = static_cast<float>((top * w0 + bottom * w1) * inv);
      }
      out.set(x, y, c);
    }
  }
  return out;
}

std::vector<EnvMap> coarser_levels(const EnvMap& map, int min_height) {
  std::vector<EnvMap> levels;
  const EnvMap* last = &map;
  while (last->height() > min_height && last->width() % 2 == 0 && last->height() % 2 == 0) {
    levels.push_back(downsample(*last));
    last = &levels.back();
  }
  return levels;
}

std::vector<EnvMap> build_pyramid(const EnvMap& map, int min_height) {
  std::vector<EnvMap> levels = coarser_levels(map, min_height);
  levels.insert(levels.begin(), map);
  return levels;
}

}  // namespace ibl
