// Rules 2 to 4 of ibl/sun.h: the bright regions of a map, as connected sets of texels on
// the sphere, and the layers of neighbours (rim and ring) grown around them.
#pragma once

#include <cstddef>
#include <vector>

#include "light/sun_grid.h"

namespace ibl::sun_detail {

// Rule 3 of sun.h, the grid part: the 8 neighbours of texel i, columns wrapping across the
// seam. The pole part (every texel of the first or last row touches all the others of its
// row) is handled by the walks themselves, once per walk, to stay linear in the row width.
template <typename Visit>
void for_each_grid_neighbour(int w, int h, std::size_t i, Visit&& visit) {
  const int x = static_cast<int>(i % w), y = static_cast<int>(i / w);
  for (int dy = -1; dy <= 1; ++dy) {
    const int yy = y + dy;
    if (yy < 0 || yy >= h) continue;
    for (int dx = -1; dx <= 1; ++dx) {
      if (dx == 0 && dy == 0) continue;
      int xx = x + dx;
      if (xx < 0) xx += w;
      if (xx >= w) xx -= w;
      if (xx == x && yy == y) continue;  // a one-column map wraps onto itself
      visit(static_cast<std::size_t>(yy) * w + xx);
    }
  }
}

struct Component {
  std::vector<std::size_t> texels;
  double energy = 0;  // sum of lum x solid angle, for the order of measurement
  std::size_t peak = 0;
};

// Rule 2: the bright texels, those whose luminance exceeds `grow_contrast` x their background.
std::vector<char> bright_texels(const std::vector<double>& lum, const std::vector<double>& background,
                                double grow_contrast);

// Rules 2 and 3: connected sets of bright texels that hold a seed (a texel above
// `seed_contrast` x its background).
std::vector<Component> find_components(const Grid& g, const std::vector<double>& lum,
                                       const std::vector<double>& background,
                                       const std::vector<char>& bright, double seed_contrast);

// Rule 4: layers of neighbours around a set of texels. layer[i] is 0 for the set, k for the
// k-th layer, -1 outside; `blocked` texels are neither entered nor walked through.
// `touched` collects every texel given a layer, to reset `layer` cheaply.
void grow_layers(const Grid& g, const std::vector<std::size_t>& set, int layers,
                 const std::vector<char>& blocked, std::vector<int>& layer,
                 std::vector<std::size_t>& touched);

}  // namespace ibl::sun_detail
