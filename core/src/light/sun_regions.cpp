#include "light/sun_regions.h"

#include <array>
#include <utility>

namespace ibl::sun_detail {

std::vector<char> bright_texels(const std::vector<double>& lum, const std::vector<double>& background,
                                double grow_contrast) {
  std::vector<char> bright(lum.size());
  for (std::size_t i = 0; i < lum.size(); ++i) bright[i] = lum[i] > grow_contrast * background[i];
  return bright;
}

std::vector<Component> find_components(const Grid& g, const std::vector<double>& lum,
                                       const std::vector<double>& background,
                                       const std::vector<char>& bright, double seed_contrast) {
  const int w = g.width(), h = g.height();
  std::vector<int> label(g.size(), -1);
  std::vector<Component> out;
  std::vector<std::size_t> stack;
  // Bright texels of the pole rows, for rule 3's pole adjacency.
  std::array<std::vector<std::size_t>, 2> pole;
  for (int x = 0; x < w; ++x) {
    if (bright[static_cast<std::size_t>(x)]) pole[0].push_back(static_cast<std::size_t>(x));
    const std::size_t last = static_cast<std::size_t>(h - 1) * w + x;
    if (bright[last]) pole[1].push_back(last);
  }
  int next = 0;
  for (std::size_t start = 0; start < g.size(); ++start) {
    if (!bright[start] || label[start] >= 0) continue;
    Component comp;
    bool seeded = false;
    bool pole_done[2] = {false, false};
    label[start] = next;
    stack.assign(1, start);
    while (!stack.empty()) {
      const std::size_t i = stack.back();
      stack.pop_back();
      comp.texels.push_back(i);
      const int y = static_cast<int>(i / w);
      comp.energy += lum[i] * g.omega(y);
      if (lum[i] > lum[comp.peak] || comp.texels.size() == 1) comp.peak = i;
      if (lum[i] > seed_contrast * background[i]) seeded = true;
      const auto push = [&](std::size_t j) {
        if (bright[j] && label[j] < 0) {
          label[j] = next;
          stack.push_back(j);
        }
      };
      for_each_grid_neighbour(w, h, i, push);
      for (int p = 0; p < 2; ++p) {
        const int row = p == 0 ? 0 : h - 1;
        if (y == row && !pole_done[p]) {
          pole_done[p] = true;
          for (std::size_t j : pole[p]) push(j);
        }
      }
    }
    if (seeded) out.push_back(std::move(comp));
    ++next;
  }
  return out;
}

void grow_layers(const Grid& g, const std::vector<std::size_t>& set, int layers,
                 const std::vector<char>& blocked, std::vector<int>& layer,
                 std::vector<std::size_t>& touched) {
  const int w = g.width(), h = g.height();
  touched.clear();
  std::vector<std::size_t> frontier = set;
  for (std::size_t i : set) {
    layer[i] = 0;
    touched.push_back(i);
  }
  for (int k = 1; k <= layers && !frontier.empty(); ++k) {
    std::vector<std::size_t> next;
    bool pole_hit[2] = {false, false};
    const auto add = [&](std::size_t j) {
      if (layer[j] < 0 && !blocked[j]) {
        layer[j] = k;
        touched.push_back(j);
        next.push_back(j);
      }
    };
    for (std::size_t i : frontier) {
      for_each_grid_neighbour(w, h, i, add);
      const int y = static_cast<int>(i / w);
      if (y == 0) pole_hit[0] = true;
      if (y == h - 1) pole_hit[1] = true;
    }
    for (int p = 0; p < 2; ++p) {
      if (!pole_hit[p]) continue;
      const std::size_t row = static_cast<std::size_t>(p == 0 ? 0 : h - 1) * w;
      for (int x = 0; x < w; ++x) add(row + x);
    }
    frontier = std::move(next);
  }
}

}  // namespace ibl::sun_detail
