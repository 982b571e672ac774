#include "light/sun_background.h"

#include <algorithm>
#include <utility>

#include "ibl/convention.h"

namespace ibl::sun_detail {

namespace {

// Solid-angle-weighted median: the smallest value whose cumulative weight reaches half the
// total. Reorders `items`.
double weighted_median(std::vector<std::pair<double, double>>& items) {
  if (items.empty()) return 0.0;
  std::sort(items.begin(), items.end());
  double total = 0;
  for (const auto& it : items) total += it.second;
  double acc = 0;
  for (const auto& it : items) {
    acc += it.second;
    if (acc >= 0.5 * total) return it.first;
  }
  return items.back().first;
}

}  // namespace

// Rule 1 of sun.h: the background luminance of every texel.
std::vector<double> texel_background(const EnvMap& map, const Grid& g, const std::vector<double>& lum,
                                     double radius) {
  const int w = g.width(), h = g.height();
  const int cw = std::min(w, 64), ch = std::min(h, 32);
  const auto cell_x = [&](int x) { return static_cast<int>(static_cast<long long>(x) * cw / w); };
  const auto cell_y = [&](int y) { return static_cast<int>(static_cast<long long>(y) * ch / h); };
  std::vector<std::vector<std::pair<double, double>>> cells(static_cast<std::size_t>(cw) * ch);
  std::vector<double> cell_omega(cells.size(), 0.0);
  double mean = 0;
  for (int y = 0; y < h; ++y) {
    const int cy = cell_y(y);
    for (int x = 0; x < w; ++x) {
      const std::size_t c = static_cast<std::size_t>(cy) * cw + cell_x(x);
      const double l = lum[static_cast<std::size_t>(y) * w + x];
      cells[c].emplace_back(l, g.omega(y));
      cell_omega[c] += g.omega(y);
      mean += l * g.omega(y);
    }
  }
  mean /= kFourPi;
  std::vector<double> level(cells.size());
  std::vector<Vec3> centre(cells.size());
  for (int cy = 0; cy < ch; ++cy) {
    for (int cx = 0; cx < cw; ++cx) {
      const std::size_t c = static_cast<std::size_t>(cy) * cw + cx;
      level[c] = weighted_median(cells[c]);
      centre[c] = image_to_direction(map.convention(), (cx + 0.5) / cw, (cy + 0.5) / ch);
    }
  }
  const double cos_r = std::cos(radius);
  std::vector<double> background(cells.size());
  std::vector<std::pair<double, double>> cap;
  for (std::size_t c = 0; c < cells.size(); ++c) {
    cap.clear();
    for (std::size_t o = 0; o < cells.size(); ++o) {
      if (centre[c].dot(centre[o]) >= cos_r || o == c) cap.emplace_back(level[o], cell_omega[o]);
    }
    background[c] = weighted_median(cap);
  }
  const double floor = 1e-6 * mean;
  std::vector<double> out(g.size());
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      out[static_cast<std::size_t>(y) * w + x] =
          std::max(floor, background[static_cast<std::size_t>(cell_y(y)) * cw + cell_x(x)]);
    }
  }
  return out;
}

}  // namespace ibl::sun_detail
