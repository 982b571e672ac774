#include "ibl/median_cut.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "ibl/error.h"
#include "prefilter/exact.h"
#include "sphere/rng.h"
#include "sphere/sampling.h"

namespace ibl {

namespace {

// Summed-area table of luminance energy (L * solid angle), (W+1) x (H+1), for O(1) region sums.
class EnergyTable {
 public:
  explicit EnergyTable(const EnvMap& m) : w_(m.width()), h_(m.height()), sum_((w_ + 1) * static_cast<std::size_t>(h_ + 1), 0.0) {
    for (int y = 0; y < h_; ++y) {
      const double omega = m.texel_solid_angle(y);
      double row = 0;
      for (int x = 0; x < w_; ++x) {
        row += luminance(m.at(x, y)) * omega;
        at(x + 1, y + 1) = at(x + 1, y) + row;
      }
    }
  }
  // Energy of [x0, x1) x [y0, y1).
  double region(int x0, int y0, int x1, int y1) const {
    return get(x1, y1) - get(x0, y1) - get(x1, y0) + get(x0, y0);
  }

 private:
  double& at(int x, int y) { return sum_[static_cast<std::size_t>(y) * (w_ + 1) + x]; }
  double get(int x, int y) const { return sum_[static_cast<std::size_t>(y) * (w_ + 1) + x]; }
  int w_, h_;
  std::vector<double> sum_;
};

struct Region {
  int x0, y0, x1, y1;
};

void split(const EnvMap& m, const EnergyTable& table, const Region& r, int depth, std::vector<Region>& out) {
  const int rw = r.x1 - r.x0, rh = r.y1 - r.y0;
  if (depth == 0 || (rw <= 1 && rh <= 1)) {
    out.push_back(r);
    return;
  }
  // Longer side in angle: columns shrink by cos(latitude) = sin(theta) at the centre.
  const double theta = kPi * 0.5 * (r.y0 + r.y1) / m.height();
  const double angular_w = rw * (kTwoPi / m.width()) * std::sin(theta);
  const double angular_h = rh * (kPi / m.height());
  const bool cut_x = rh <= 1 || (rw > 1 && angular_w >= angular_h);
  const double total = table.region(r.x0, r.y0, r.x1, r.y1);
  Region a = r, b = r;
  if (cut_x) {
    int best = r.x0 + rw / 2;
    double best_diff = 1e300;
    for (int c = r.x0 + 1; c < r.x1; ++c) {
      const double d = std::fabs(2.0 * table.region(r.x0, r.y0, c, r.y1) - total);
      if (d < best_diff) { best_diff = d; best = c; }
    }
    a.x1 = best;
    b.x0 = best;
  } else {
    int best = r.y0 + rh / 2;
    double best_diff = 1e300;
    for (int c = r.y0 + 1; c < r.y1; ++c) {
      const double d = std::fabs(2.0 * table.region(r.x0, r.y0, r.x1, c) - total);
      if (d < best_diff) { best_diff = d; best = c; }
    }
    a.y1 = best;
    b.y0 = best;
  }
  split(m, table, a, depth - 1, out);
  split(m, table, b, depth - 1, out);
}

}  // namespace

std::vector<PointLight> median_cut(const EnvMap& map, int count) {
  if (map.empty()) throw Error(ErrorCode::kInvalidArgument, "median_cut: empty map");
  if (count < 1 || count > (1 << 20)) {
    throw Error(ErrorCode::kInvalidArgument, "median_cut: light count must be in 1 .. 2^20");
  }
  int depth = 0;
  while ((1 << depth) < count) ++depth;
  const EnergyTable table(map);
  std::vector<Region> regions;
  split(map, table, {0, 0, map.width(), map.height()}, depth, regions);
  std::vector<PointLight> lights;
  lights.reserve(regions.size());
  for (const Region& r : regions) {
    PointLight l;
    l.x0 = r.x0; l.y0 = r.y0; l.x1 = r.x1; l.y1 = r.y1;
    double e[3] = {0, 0, 0};
    Vec3 centroid(0, 0, 0), area_centroid(0, 0, 0);
    for (int y = r.y0; y < r.y1; ++y) {
      const double omega = map.texel_solid_angle(y);
      for (int x = r.x0; x < r.x1; ++x) {
        const Rgb c = map.at(x, y);
        const Vec3 d = map.texel_direction(x, y);
        for (int k = 0; k < 3; ++k) e[k] += c[k] * omega;
        centroid += d * (luminance(c) * omega);
        area_centroid += d * omega;
      }
    }
    // A dark region keeps its geometric centre.
    const Vec3 dir = centroid.length() > 0 ? centroid : area_centroid;
    l.direction = dir.length() > 0 ? dir.normalized() : map.texel_direction(r.x0, r.y0);
    l.energy = Rgb(static_cast<float>(e[0]), static_cast<float>(e[1]), static_cast<float>(e[2]));
    lights.push_back(l);
  }
  return lights;
}

Rgb point_lights_diffuse(const std::vector<PointLight>& lights, const Vec3& n) {
  double acc[3] = {0, 0, 0};
  for (const PointLight& l : lights) {
    const double c = n.dot(l.direction);
    if (c <= 0) continue;
    for (int k = 0; k < 3; ++k) acc[k] += l.energy[k] * c;
  }
  return Rgb(static_cast<float>(acc[0] / kPi), static_cast<float>(acc[1] / kPi), static_cast<float>(acc[2] / kPi));
}

LightCountChoice choose_light_count(const EnvMap& map, double tolerance, int max_count, int probes,
                                    const ProgressFn& progress) {
  if (!(tolerance > 0) || max_count < 1 || probes < 1) {
    throw Error(ErrorCode::kInvalidArgument, "choose_light_count: tolerance, max_count and probes must be positive");
  }
  std::vector<Vec3> dirs(static_cast<std::size_t>(probes));
  Pcg32 rng(2005, 7);
  for (Vec3& d : dirs) d = sample_uniform_sphere(Vec2(rng.next_double(), rng.next_double()));
  std::vector<double> ref(dirs.size());
  ProgressTracker tracker(progress, probes);
  tbb::parallel_for(std::size_t{0}, dirs.size(), [&](std::size_t i) {
    if (tracker.cancelled()) return;
    ref[i] = luminance(convolve_exact_at(map, Lobe::diffuse(), dirs[i]));
    tracker.advance();
  });
  tracker.throw_if_cancelled();
  const double peak = *std::max_element(ref.begin(), ref.end());
  LightCountChoice choice;
  for (int count = 1;; count *= 2) {
    std::vector<PointLight> lights = median_cut(map, std::min(count, max_count));
    double worst = 0, sum = 0;
    for (std::size_t i = 0; i < dirs.size(); ++i) {
      const double e = std::fabs(luminance(point_lights_diffuse(lights, dirs[i])) - ref[i]);
      worst = std::max(worst, e);
      sum += e;
    }
    choice.count = static_cast<int>(lights.size());
    choice.max_error = peak > 0 ? worst / peak : 0.0;
    choice.mean_error = peak > 0 ? sum / static_cast<double>(dirs.size()) / peak : 0.0;
    choice.lights = std::move(lights);
    choice.met = choice.max_error <= tolerance;
    if (choice.met || count >= max_count) break;
  }
  tracker.finish();
  return choice;
}

}  // namespace ibl
