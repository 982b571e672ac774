#include "prefilter/spots.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <numeric>
#include <unordered_map>

#include "ibl/equirect.h"
#include "ibl/error.h"
#include "prefilter/exact.h"
#include "prefilter/kernel_power.h"
#include "prefilter/texel_kernel.h"
#include "prefilter/zonal.h"

namespace ibl {

SpotSplit find_spots(const EnvMap& map, int max_spots, double ratio) {
  if (max_spots < 0 || !(ratio >= 1.0)) {
    throw Error(ErrorCode::kInvalidArgument, "split_spots: max_spots must be >= 0 and ratio >= 1");
  }
  SpotSplit out;
  out.spot_energy = Rgb(0, 0, 0);
  if (max_spots == 0) return out;
  // Each texel's luminance, rounded to float as the comparisons below take it.
  const auto lum_at = [&](int x, int y) { return static_cast<float>(luminance(map.at(x, y))); };
  double mean = 0;
  for (int y = 0; y < map.height(); ++y) {
    double row = 0;
    for (int x = 0; x < map.width(); ++x) row += luminance(map.at(x, y));
    mean += row * map.texel_solid_angle(y);
  }
  mean /= kFourPi;
  double clamp = ratio * mean;
  // The (max_spots + 1)-th brightest texel matters only when it is above ratio x mean, so
  // only the texels above that are ranked.
  std::vector<float> above;
  for (int y = 0; y < map.height(); ++y) {
    for (int x = 0; x < map.width(); ++x) {
      const float l = lum_at(x, y);
      if (l > clamp) above.push_back(l);
    }
  }
  if (above.size() > static_cast<std::size_t>(max_spots)) {
    std::nth_element(above.begin(), above.begin() + max_spots, above.end(), std::greater<float>());
    clamp = std::max(clamp, static_cast<double>(above[static_cast<std::size_t>(max_spots)]));
  }
  std::vector<float>().swap(above);
  out.clamp_luminance = clamp;
  if (!(clamp > 0.0)) return out;  // a black map has no spots

  double energy[3] = {0, 0, 0};
  for (int y = 0; y < map.height(); ++y) {
    const double omega = map.texel_solid_angle(y);
    for (int x = 0; x < map.width(); ++x) {
      const double l = lum_at(x, y);
      if (l <= clamp || static_cast<int>(out.spots.size()) >= max_spots) continue;
      const Rgb c = map.at(x, y);
      const Rgb kept = c * static_cast<float>(clamp / l);
      const Rgb excess = c - kept;
      out.spots.push_back({x, y, excess, kept, c});
      for (int k = 0; k < 3; ++k) energy[k] += excess[k] * omega;
    }
  }
  out.spot_energy = Rgb(static_cast<float>(energy[0]), static_cast<float>(energy[1]),
                        static_cast<float>(energy[2]));
  return out;
}

SpotSplit split_spots(const EnvMap& map, int max_spots, double ratio) {
  SpotSplit out = find_spots(map, max_spots, ratio);
  out.residual = map;
  to_spot_free(out.residual, out.spots);
  return out;
}

void to_spot_free(EnvMap& map, const std::vector<Spot>& spots) {
  for (const Spot& s : spots) map.set(s.x, s.y, s.kept);
}

void to_source(EnvMap& map, const std::vector<Spot>& spots) {
  for (const Spot& s : spots) map.set(s.x, s.y, s.source);
}

int default_spot_cap(const EnvMap& map) {
  return static_cast<int>(std::clamp<std::size_t>(map.texel_count() / 256, 1, std::size_t(1) << 30));
}

namespace {

// Cells of the clustering grid are at most this fraction of the lobe's angular radius. A
// cluster stands for its spots as one point at their power-weighted mean direction, so the
// first-order term of the kernel's Taylor expansion cancels and the error is the second-
// order one, about (cell / radius)^2 / 12 of the cluster's contribution: 0.03% at 1/16.
constexpr double kClusterCell = 1.0 / 16.0;

// Rows of the clustering grid for `lobe` on a source of `sh` rows: the fewest rows whose
// cells are at most kClusterCell of the lobe's radius, never more than the source's (then
// every spot is its own point at its texel centre, which is the m = 1 texel sum exactly).
int cluster_rows_for_cell(double cell, int sh) {
  const int rows = static_cast<int>(std::ceil(kPi / cell));
  return std::clamp(rows, 1, sh);
}
int cluster_rows(const Lobe& lobe, int sh) { return cluster_rows_for_cell(kClusterCell * lobe.angular_radius(), sh); }

// Two scales for lobes whose tail is far wider than their peak (GGX: its weight falls as
// alpha^2 / x^2, so the cone holding all but 1e-5 of a roughness 0.1 lobe is the hemisphere
// while its peak is 0.8 degrees wide; summing every spot over it at every output texel took
// 34 s for one 2048-wide map of sunrise.exr). The kernel is split by a smooth partition,
//   k = k (1 - w) + k w,  w(t) = S((t_half - t) / (t_half - t_near)),  S(u) = u^2 (3 - 2u),
// with t_near = cos(near), t_half = cos(near / 2) and near = kNearRadii lobe radii: the near
// part is summed as before within the cone `near`; the far part k w is smooth on the scale
// near / 2, so it is summed on a coarser grid (texels at most near / kFarTexels) from coarser
// clusters (cells of near / 16: each cluster is at least near / 2 from where it is summed,
// where the kernel bends on the scale of that distance) and read back bilinearly. Lobes
// whose support is within twice `near` keep one scale.
constexpr double kNearRadii = 8.0;
constexpr double kFarTexels = 12.0;

struct Partition {
  double t_half = 1.0, t_near = 1.0;
  // w(t): 0 inside the cone near / 2, 1 outside the cone near.
  double far(double t) const {
    const double u = std::clamp((t_half - t) / (t_half - t_near), 0.0, 1.0);
    return u * u * (3.0 - 2.0 * u);
  }
};

std::vector<PointSpot> point_spots(const std::vector<Spot>& spots, int sw, int sh, Convention c,
                                   int rows) {
  const int cols = rows == sh ? sw : 2 * rows;
  struct Cell {
    std::size_t index = 0;  // in the rows x cols grid
    Vec3 dir{0, 0, 0};
    double power[3] = {0, 0, 0};
  };
  // Only the cells that hold a spot, in the order they were first used (deterministic): a
  // dense grid took 290 MB for the narrow lobes of an 8k map, for a few thousand spots.
  std::vector<Cell> cells;
  std::unordered_map<std::size_t, std::size_t> slot;  // grid index -> position in cells
  for (const Spot& s : spots) {
    const int cy = rows == sh ? s.y : std::min(rows - 1, static_cast<int>((s.y + 0.5) * rows / sh));
    const int cx = rows == sh ? s.x : std::min(cols - 1, static_cast<int>((s.x + 0.5) * cols / sw));
    const std::size_t i = static_cast<std::size_t>(cy) * cols + cx;
    const auto found = slot.emplace(i, cells.size());
    if (found.second) {
      cells.emplace_back();
      cells.back().index = i;
    }
    Cell& cell = cells[found.first->second];
    const double omega = texel_solid_angle(sw, sh, s.y);
    const Vec3 d = texel_direction(c, sw, sh, s.x, s.y);
    cell.dir += d * (luminance(s.excess) * omega);
    for (int k = 0; k < 3; ++k) cell.power[k] += s.excess[k] * omega;
  }
  std::vector<PointSpot> out;
  out.reserve(cells.size());
  for (const Cell& cell : cells) {
    const std::size_t i = cell.index;
    // A cell is far smaller than a hemisphere, so the weighted sum of its unit directions
    // cannot cancel; a cell of spots with zero luminance (pure chroma) keeps its first one.
    Vec3 d = cell.dir;
    if (!(d.length() > 0.0)) {
      const int cy = static_cast<int>(i / static_cast<std::size_t>(cols));
      const int cx = static_cast<int>(i % static_cast<std::size_t>(cols));
      d = texel_direction(c, cols, rows, cx, cy);
    }
    d.normalize();
    out.push_back({d.z, std::hypot(d.x, d.y), std::atan2(d.y, d.x),
                   Rgb(static_cast<float>(cell.power[0]), static_cast<float>(cell.power[1]),
                       static_cast<float>(cell.power[2]))});
  }
  return out;
}

struct SpotGeometry {
  double theta, cos_t, sin_t, phi, omega;
};

SpotGeometry spot_geometry(const Spot& s, int w, int h, Convention c) {
  SpotGeometry g;
  g.theta = kPi * (s.y + 0.5) / h;
  g.cos_t = std::cos(g.theta);
  g.sin_t = std::sin(g.theta);
  g.phi = detail::column_azimuth(c == Convention::kBlender, (s.x + 0.5) / w);
  g.omega = texel_solid_angle(w, h, s.y);
  return g;
}

// The integral of the far part, int k w dw: the weight outside the cone `near` in closed form
// plus 2 pi int k(t) w(t) dt over the partition's slope by 32 Gauss-Legendre points.
double far_part_weight(const Lobe& lobe, const Partition& part) {
  double sum = lobe.weight_outside(1.0 - part.t_near);
  const GaussLegendreRule rule = gauss_legendre(32, part.t_near, part.t_half);
  for (std::size_t i = 0; i < rule.nodes.size(); ++i) {
    sum += kTwoPi * rule.weights[i] * lobe.kernel(rule.nodes[i]) * part.far(rule.nodes[i]);
  }
  return sum;
}

// The far part of two_scales (above): the spots clustered in cells of near / 16, each summed
// as a point with the kernel k w (no discrete normalisation: the far part is wider than any
// source texel) on a grid of texels at most near / kFarTexels wide and added to `out` by
// bilinear reads of that grid, or directly where the output is no finer.
// The far part's clusters again grouped, in cells of near / 2 (Barnes & Hut 1986, one level):
// from an output direction more than kFarGroupRatio group extents from a group's centre, the
// group is summed as one point, else its clusters one by one. With the power-weighted mean
// direction as the centre the first-order term cancels; the second order, half the
// kernel's Laplacian times the spread's variance, is 2 (extent / distance)^2 of the group's
// far part for a tail k ~ theta^-4 (GGX's) and spots spread evenly over a disk: 3% of it at
// 8 extents, where the far part itself is a few % of the lobe. On studio.exr's
// softboxes (thousands of clusters) every output texel had summed every cluster: 2.4-3.3 s
// for a roughness 0.1 map.
constexpr double kFarGroupRatio = 8.0;

struct FarGroup {
  Vec3 dir;               // power-weighted mean direction
  double power[3] = {0, 0, 0};
  double cos_limit = 1;   // an output below this cosine to dir takes the group as one point
  std::vector<std::size_t> members;
};

std::vector<FarGroup> far_groups(const std::vector<Vec3>& dirs, const std::vector<PointSpot>& points, double cell) {
  const int rows = std::max(1, static_cast<int>(std::ceil(kPi / cell)));
  const int cols = 2 * rows;
  std::vector<FarGroup> groups;
  std::unordered_map<std::size_t, std::size_t> slot;
  for (std::size_t j = 0; j < points.size(); ++j) {
    const double theta = std::acos(std::clamp(points[j].cos_t, -1.0, 1.0));
    double u = points[j].phi / kTwoPi;
    u -= std::floor(u);
    const int cy = std::min(rows - 1, static_cast<int>(theta / kPi * rows));
    const int cx = std::min(cols - 1, static_cast<int>(u * cols));
    const auto found = slot.emplace(static_cast<std::size_t>(cy) * cols + cx, groups.size());
    if (found.second) groups.emplace_back();
    FarGroup& g = groups[found.first->second];
    g.members.push_back(j);
    const double lum = luminance(points[j].power);
    g.dir += dirs[j] * (lum > 0 ? lum : 1e-30);
    for (int c = 0; c < 3; ++c) g.power[c] += points[j].power[c];
  }
  for (FarGroup& g : groups) {
    g.dir = g.dir.length() > 0 ? g.dir * (1.0 / g.dir.length()) : dirs[g.members.front()];
    double extent = 0;
    for (std::size_t j : g.members) extent = std::max(extent, std::acos(std::clamp(g.dir.dot(dirs[j]), -1.0, 1.0)));
    g.cos_limit = extent > 0 ? std::cos(std::min(kPi, kFarGroupRatio * extent)) : 1.0;
  }
  return groups;
}

// The far part of two_scales (above): the spots clustered in cells of near / 16, each summed
// as a point with the kernel k w (no discrete normalisation: the far part is wider than any
// source texel) on a grid of texels at most near / kFarTexels wide and added to `out` by
// bilinear reads of that grid, or directly where the output is no finer; clusters far from
// an output texel are summed by group (far_groups).
void add_far_part(EnvMap& out, const std::vector<Spot>& spots, int sw, int sh, const Lobe& lobe,
                  const Partition& part, double near, const std::function<bool()>& keep_going) {
  const std::vector<PointSpot> points =
      point_spots(spots, sw, sh, out.convention(), cluster_rows_for_cell(near / 16.0, sh));
  std::vector<Vec3> dirs;
  for (const PointSpot& p : points) dirs.emplace_back(p.sin_t * std::cos(p.phi), p.sin_t * std::sin(p.phi), p.cos_t);
  const std::vector<FarGroup> groups = far_groups(dirs, points, 0.5 * near);
  int wc = 16;
  while (wc < out.width() && kTwoPi / wc > near / kFarTexels) wc *= 2;
  const bool direct = wc >= out.width();
  EnvMap coarse = direct ? EnvMap() : EnvMap(wc, std::max(1, wc / 2), out.convention());
  EnvMap& grid = direct ? out : coarse;
  for (int y0 = 0; y0 < grid.height(); y0 += 32) {
    if (keep_going && !keep_going()) throw Error(ErrorCode::kCancelled, "cancelled by the progress callback");
    tbb::parallel_for(y0, std::min(grid.height(), y0 + 32), [&](int y) {
      for (int x = 0; x < grid.width(); ++x) {
        const Vec3 o = grid.texel_direction(x, y);
        double acc[3] = {0, 0, 0};
        const auto add = [&](double t, const auto& power) {
          if (!(t > 0.0) || t > part.t_half) return;
          const double k = lobe.kernel(t) * part.far(t);
          for (int c = 0; c < 3; ++c) acc[c] += k * power[c];
        };
        for (const FarGroup& g : groups) {
          const double tg = o.dot(g.dir);
          if (tg < g.cos_limit) {
            add(tg, g.power);
            continue;
          }
          for (std::size_t j : g.members) add(o.dot(dirs[j]), points[j].power);
        }
        grid.set(x, y, grid.at(x, y) + Rgb(static_cast<float>(acc[0]), static_cast<float>(acc[1]), static_cast<float>(acc[2])));
      }
    });
  }
  if (direct) return;
  tbb::parallel_for(0, out.height(), [&](int y) {
    for (int x = 0; x < out.width(); ++x) out.set(x, y, out.at(x, y) + coarse.lookup(out.texel_direction(x, y)));
  });
}

}  // namespace

void add_spots(EnvMap& out, const std::vector<Spot>& spots, int sw, int sh, const Lobe& lobe,
               double fraction, const std::function<bool()>& keep_going) {
  if (spots.empty()) return;
  if (lobe.kind == Lobe::Kind::kMirror) {
    throw Error(ErrorCode::kInvalidArgument, "add_spots: the mirror lobe has no spread");
  }
  const int wo = out.width(), ho = out.height();
  const int m = std::max(1, detail::subsamples_for(lobe, sh));
  const double t_sub = detail::subsample_cos(lobe);
  const bool blender = out.convention() == Convention::kBlender;
  const double omc = lobe.support_one_minus_cos(fraction);
  const double full_support = std::acos(std::clamp(1.0 - omc, -1.0, 1.0));
  const double near = kNearRadii * lobe.angular_radius();
  const bool two_scales = full_support > 2.0 * near;
  const double support = two_scales ? near : full_support;
  Partition part;
  if (two_scales) {
    part.t_near = std::cos(near);
    part.t_half = std::cos(0.5 * near);
  }
  constexpr int kBand = 32;
  if (two_scales) add_far_part(out, spots, sw, sh, lobe, part, near, keep_going);
  // The exact sum's discrete kernel weight at an output direction (exact.h). With two scales,
  // the texels of the near cone only, plus the weight outside it in closed form: the sum
  // strays from the integral at the peak, not in the tail, and a hemisphere per output row
  // took most of a roughness 0.1 map's time.
  const double far_weight = two_scales ? far_part_weight(lobe, part) : 0.0;
  const std::function<double(double)> near_keep = [&](double t) { return 1.0 - part.far(t); };
  const auto weight_sum_at = [&](const Vec3& dir) {
    if (!two_scales) return kernel_weight_sum_at(sw, sh, out.convention(), lobe, fraction, dir);
    return kernel_weight_sum_near(sw, sh, out.convention(), lobe, near_keep, part.t_near, dir) + far_weight;
  };

  // Parallel over output rows: each row visits every spot whose cone reaches it. Bands of
  // 32 rows, so a cancel is seen between them (a full-resolution map with hundreds of spots
  // takes seconds).
  auto for_rows = [&](auto&& row) {
    for (int y0 = 0; y0 < ho; y0 += kBand) {
      if (keep_going && !keep_going()) throw Error(ErrorCode::kCancelled, "cancelled by the progress callback");
      tbb::parallel_for(y0, std::min(ho, y0 + kBand), row);
    }
  };
  // The image position of a spot's azimuth, in [0, 1).
  auto spot_column = [&](double phi) {
    double s = blender ? 0.5 - phi / kTwoPi : phi / kTwoPi;
    return s - std::floor(s);
  };
  // The output columns of row (cos_o, sin_o) within the cone of cos t_c around a spot at
  // (cos_t, sin_t, phi): calls f(x, phi_o) for each.
  auto for_columns = [&](double cos_o, double sin_o, double cos_t, double sin_t, double phi,
                         double t_c, auto&& f) {
    const double half = detail::cone_half_width(cos_o, sin_o, cos_t, sin_t, t_c);
    if (half < 0.0) return;
    // Output column whose azimuth is the spot's, then the columns within `half` of it.
    const detail::ColumnRun run = detail::column_run(spot_column(phi), half, wo);
    for (int i = 0, x = run.first; i < run.count; ++i, x = x + 1 == wo ? 0 : x + 1) {
      f(x, detail::column_azimuth(blender, (x + 0.5) / wo));
    }
  };

  if (m == 1) {
    // The lobe spans two source texels or more, so a spot's texel weight is its centre
    // value times its solid angle (texel_kernel.h, m = 1): the spot is a point. Spots closer
    // together than a small fraction of the lobe are summed as one (point_spots), which
    // keeps the cost at the number of clusters, not of texels, for wide lobes.
    const std::vector<PointSpot> points =
        point_spots(spots, sw, sh, out.convention(), cluster_rows(lobe, sh));
    // The support widened by one output texel (output centres are tested, not their areas).
    // Divided by the exact sum's discrete kernel weight (see the narrow lobes below): it is 1
    // to 1e-5 for wide lobes, but strays by 1% near the poles for a lobe of 2.5 texels
    // (n = 2048 on a 512-wide map, a sun at 89 degrees: the spot sum erred by 1% of the peak).
    // Lobes wider than 8 source texels skip it (a whole-sphere sum per output row and phase,
    // for a weight within 1e-4 of 1 there).
    const bool normalise = lobe.angular_radius() < 8.0 * kPi / sh;
    const double t_c = std::cos(std::min(kPi, support + std::hypot(kPi / ho, kTwoPi / wo)));
    const int phases = wo / std::gcd(wo, sw);
    // The kernel's argument a + b cos(phi_s - phi_o) as a + b (cos phi_s cos phi_o +
    // sin phi_s sin phi_o), from a table per output column and per point, and the kernel over
    // each point's run of columns in a row at once (kernel_power.h vectorises t^n): std::pow
    // and std::cos per (spot, texel) pair took half of a seven-lobe chain on forest.exr.
    std::vector<double> col_cos(static_cast<std::size_t>(wo)), col_sin(static_cast<std::size_t>(wo));
    for (int x = 0; x < wo; ++x) {
      const double phi = detail::column_azimuth(blender, (x + 0.5) / wo);
      col_cos[static_cast<std::size_t>(x)] = std::cos(phi);
      col_sin[static_cast<std::size_t>(x)] = std::sin(phi);
    }
    std::vector<double> point_cos, point_sin;
    for (const PointSpot& p : points) {
      point_cos.push_back(std::cos(p.phi));
      point_sin.push_back(std::sin(p.phi));
    }
    // k(t) = k(1) shape(t) for every lobe with spread (Phong: max(0, t)^n; diffuse: n = 1).
    const double scale = lobe.kernel(1.0);
    for_rows([&](int yo) {
      const double theta_o = kPi * (yo + 0.5) / ho;
      const double cos_o = std::cos(theta_o), sin_o = std::sin(theta_o);
      std::vector<double> weight(static_cast<std::size_t>(phases), 0.0);
      std::vector<double> ks, ts;
      for (std::size_t j = 0; j < points.size(); ++j) {
        const PointSpot& p = points[j];
        const double half = detail::cone_half_width(cos_o, sin_o, p.cos_t, p.sin_t, t_c);
        if (half < 0.0) continue;
        const double a = cos_o * p.cos_t, b = sin_o * p.sin_t;
        const double bc = b * point_cos[j], bs = b * point_sin[j];
        // The columns for_columns visits, as at most two contiguous runs, [x0, wo) and
        // [0, rest), so the kernel's argument is one pass over the column tables and the
        // phase a counter (no division per column).
        const detail::ColumnRun run = detail::column_run(spot_column(p.phi), half, wo);
        const int x0 = run.first, count = run.count;
        ks.resize(static_cast<std::size_t>(count));
        for (int i = 0, x = x0; i < count; ++i, x = x + 1 == wo ? 0 : x + 1) {
          ks[static_cast<std::size_t>(i)] =
              a + bc * col_cos[static_cast<std::size_t>(x)] + bs * col_sin[static_cast<std::size_t>(x)];
        }
        if (two_scales) {
          ts.assign(ks.begin(), ks.end());
          lobe.shape_in_place(ks.data(), count);
          for (int i = 0; i < count; ++i) ks[static_cast<std::size_t>(i)] *= 1.0 - part.far(ts[static_cast<std::size_t>(i)]);
        } else {
          lobe.shape_in_place(ks.data(), count);
        }
        int phase = x0 % phases;
        for (int i = 0, x = x0; i < count; ++i) {
          const double k = scale * ks[static_cast<std::size_t>(i)];
          if (k > 0.0) {
            double& wsum = weight[static_cast<std::size_t>(phase)];
            if (wsum == 0.0) {
              wsum = normalise ? weight_sum_at(out.texel_direction(x, yo)) : 1.0;
            }
            if (wsum > 0.0) out.set(x, yo, out.at(x, yo) + p.power * static_cast<float>(k / wsum));
          }
          if (++x == wo) x = 0;
          if (++phase == phases) phase = 0;
        }
      }
    });
    return;
  }
  // Narrow lobes: each spot's texel is integrated by sub-samples, and the sum is divided by
  // the same discrete kernel weight the exact sum divides by (exact.h), which strays from 1
  // for these lobes (by up to 1% near the poles). That weight depends on the output row and
  // on the column's phase against the source columns: output columns p = wo / gcd(wo, sw)
  // apart see the source grid alike, so each row computes it once per phase, when needed.
  // The support widened by one source texel (the spot is a texel, not a point) and by one
  // output texel.
  const double t_c = std::cos(std::min(kPi, support + std::hypot(kPi / sh, kTwoPi / sw) +
                                                std::hypot(kPi / ho, kTwoPi / wo)));
  const int phases = wo / std::gcd(wo, sw);
  for_rows([&](int yo) {
    const double theta_o = kPi * (yo + 0.5) / ho;
    const double cos_o = std::cos(theta_o), sin_o = std::sin(theta_o);
    std::vector<double> weight(static_cast<std::size_t>(phases), 0.0);
    for (const Spot& s : spots) {
      const SpotGeometry g = spot_geometry(s, sw, sh, out.convention());
      for_columns(cos_o, sin_o, g.cos_t, g.sin_t, g.phi, t_c, [&](int x, double phi_o) {
        // The spot texel's kernel weight seen from output direction (theta_o, phi_o).
        double k = detail::texel_weight(lobe, g.theta, kPi / sh, g.phi - phi_o, kTwoPi / sw,
                                        cos_o, sin_o, m, g.omega, t_sub);
        // The near part by the partition at the texel's centre, as add_far_part takes it.
        if (two_scales) k *= 1.0 - part.far(cos_o * g.cos_t + sin_o * g.sin_t * std::cos(g.phi - phi_o));
        if (k <= 0.0) return;
        double& wsum = weight[static_cast<std::size_t>(x % phases)];
        if (wsum == 0.0) {
          wsum = weight_sum_at(out.texel_direction(x, yo));
        }
        if (wsum > 0.0) out.set(x, yo, out.at(x, yo) + s.excess * static_cast<float>(k / wsum));
      });
    }
  });
}

}  // namespace ibl
