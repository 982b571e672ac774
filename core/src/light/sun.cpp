#include "ibl/sun.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <string>
#include <utility>

#include "ibl/error.h"
#include "prefilter/exact.h"
#include "sphere/frame.h"
#include "ibl/lobe.h"

namespace ibl {

namespace {

constexpr double kDeg = kPi / 180.0;

// Angle between two unit vectors, accurate for tiny angles too (acos(dot) loses half the
// digits near 0): atan2(|a x b|, a . b).
double angle_between(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).length(), a.dot(b));
}

// cos of an angle clamped to [0, pi], for comparisons of dot products with angles.
double cos_clamped(double angle) { return std::cos(std::clamp(angle, 0.0, kPi)); }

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

// The texel grid of a map: centre directions, solid angles, the largest angle from a texel's
// centre to its boundary, and sub-sample tables for disk coverage.
class Grid {
 public:
  explicit Grid(const EnvMap& map) : w_(map.width()), h_(map.height()), conv_(map.convention()) {
    row_sin_.resize(h_);
    row_cos_.resize(h_);
    omega_.resize(h_);
    reach_.resize(h_);
    for (int y = 0; y < h_; ++y) {
      const double theta = kPi * (y + 0.5) / h_;
      row_sin_[y] = std::sin(theta);
      row_cos_[y] = std::cos(theta);
      omega_[y] = map.texel_solid_angle(y);
      // The farthest point of a texel from its centre is a corner: along an edge of constant
      // theta the distance grows with the azimuth offset, along an edge of constant azimuth
      // it is unimodal. The corners are at azimuth +-dphi/2 (symmetric) and the two edge rows.
      const Vec3 centre(row_sin_[y], 0.0, row_cos_[y]);
      const double half_dphi = kPi / w_;
      double r = 0;
      for (int edge = 0; edge <= 1; ++edge) {
        const double t = kPi * (y + edge) / h_;
        const Vec3 corner(std::sin(t) * std::cos(half_dphi), std::sin(t) * std::sin(half_dphi), std::cos(t));
        r = std::max(r, angle_between(centre, corner));
      }
      reach_[y] = r * (1.0 + 1e-9) + 1e-12;
    }
    col_cos_.resize(w_);
    col_sin_.resize(w_);
    for (int x = 0; x < w_; ++x) {
      // The convention's azimuth of the column centre, read off image_to_direction on the
      // equator so that this file holds no convention of its own.
      const Vec3 d = image_to_direction(conv_, (x + 0.5) / w_, 0.5);
      const double len = std::hypot(d.x, d.y);
      col_cos_[x] = d.x / len;
      col_sin_[x] = d.y / len;
    }
  }

  int width() const { return w_; }
  int height() const { return h_; }
  std::size_t size() const { return static_cast<std::size_t>(w_) * h_; }
  double omega(int y) const { return omega_[y]; }
  double reach(int y) const { return reach_[y]; }
  double max_reach() const { return *std::max_element(reach_.begin(), reach_.end()); }
  Vec3 dir(int x, int y) const {
    return Vec3(row_sin_[y] * col_cos_[x], row_sin_[y] * col_sin_[x], row_cos_[y]);
  }
  Vec3 dir(std::size_t i) const { return dir(static_cast<int>(i % w_), static_cast<int>(i / w_)); }

  // Sub-sample tables for m x m sub-samples per texel (built on first use of each m).
  struct Sub {
    int m = 0;
    std::vector<double> col_cos, col_sin;  // W * m
    std::vector<double> row_sin, row_cos;  // H * m
    std::vector<double> row_weight;        // H: m * sum of the row's sub-sample sin(theta)
    std::vector<double> row_inv_size;      // H * m: 1 / linear size of a sub-sample
    double max_size = 0;                   // the largest sub-sample diagonal (radians)
  };
  const Sub& sub(int m) {
    Sub& s = m <= 8 ? sub8_ : sub16_;
    if (s.m == m) return s;
    s.m = m;
    s.col_cos.resize(static_cast<std::size_t>(w_) * m);
    s.col_sin.resize(s.col_cos.size());
    for (int x = 0; x < w_; ++x) {
      for (int i = 0; i < m; ++i) {
        const Vec3 d = image_to_direction(conv_, (x + (i + 0.5) / m) / w_, 0.5);
        const double len = std::hypot(d.x, d.y);
        s.col_cos[static_cast<std::size_t>(x) * m + i] = d.x / len;
        s.col_sin[static_cast<std::size_t>(x) * m + i] = d.y / len;
      }
    }
    s.row_sin.resize(static_cast<std::size_t>(h_) * m);
    s.row_cos.resize(s.row_sin.size());
    s.row_inv_size.resize(s.row_sin.size());
    s.row_weight.assign(h_, 0.0);
    const double dtheta = kPi / h_ / m, dphi = kTwoPi / w_ / m;
    for (int y = 0; y < h_; ++y) {
      for (int j = 0; j < m; ++j) {
        const double theta = kPi * (y + (j + 0.5) / m) / h_;
        const std::size_t k = static_cast<std::size_t>(y) * m + j;
        s.row_sin[k] = std::sin(theta);
        s.row_cos[k] = std::cos(theta);
        s.row_weight[y] += m * std::sin(theta);
        // The geometric mean of the sub-sample's sides, dtheta and sin(theta) dphi.
        s.row_inv_size[k] = 1.0 / std::sqrt(dtheta * std::max(s.row_sin[k], 1e-300) * dphi);
      }
    }
    s.max_size = std::hypot(dtheta, dphi);
    return s;
  }

  // Fraction of texel (x, y)'s solid angle inside the cap {w : w . c >= cos_a}, from the
  // sin(theta)-weighted m x m sub-samples (the solid-angle density in image coordinates).
  // Each sub-sample counts the fraction of its own width inside the cap's edge, linearly
  // (0.5 + signed distance / size, clamped): the area of a small square cut by a straight
  // edge parallel to a side. Against an inside/outside test this makes the coverage, and so
  // the fit's objective, continuous in the disk's centre and radius, which a simplex search
  // needs; the signed distance alpha - angle is (w . c - cos alpha) / sin alpha to first order.
  static double sub_coverage(const Sub& s, int x, int y, const Vec3& c, double cos_a, double inv_sin_a) {
    const int m = s.m;
    double inside = 0;
    for (int j = 0; j < m; ++j) {
      const std::size_t rj = static_cast<std::size_t>(y) * m + j;
      const double st = s.row_sin[rj], ct = s.row_cos[rj];
      const double scale = inv_sin_a * s.row_inv_size[rj];
      double row = 0;
      for (int i = 0; i < m; ++i) {
        const std::size_t k = static_cast<std::size_t>(x) * m + i;
        const double dot = st * (s.col_cos[k] * c.x + s.col_sin[k] * c.y) + ct * c.z;
        row += std::clamp(0.5 + (dot - cos_a) * scale, 0.0, 1.0);
      }
      inside += st * row;
    }
    return s.row_weight[y] > 0.0 ? inside / s.row_weight[y] : 0.0;
  }

 private:
  int w_, h_;
  Convention conv_;
  std::vector<double> row_sin_, row_cos_, omega_, reach_, col_cos_, col_sin_;
  Sub sub8_, sub16_;
};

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

// Rules 2 and 3: connected sets of bright texels that hold a seed.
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

// Rule 4: layers of neighbours around a set of texels. layer[i] is 0 for the set, k for the
// k-th layer, -1 outside; `blocked` texels are neither entered nor walked through.
// `touched` collects every texel given a layer, to reset `layer` cheaply.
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

// Rule 8: the half-angle of the uniform disk whose texel rendering best matches the excess.
class DiskFit {
 public:
  struct Texel {
    int x, y;
    double omega;
    double excess;    // luminance excess; 0 outside the region
    double distance;  // angle from the centroid to the texel centre
  };

  DiskFit(Grid& g, const Vec3& centre, double region_radius, std::vector<Texel> window,
          double alpha_start)
      : g_(g), frame_(make_frame(centre)), window_(std::move(window)) {
    const double texel = kPi / g.height();
    limit_ = region_radius + g.max_reach();
    alpha_lo_ = 0.02 * texel;
    alpha_start_ = std::clamp(alpha_start, alpha_lo_, limit_);
    const int m = alpha_start_ > 4.0 * texel ? 8 : 16;
    sub_ = &g_.sub(m);
    // Nearest first: a disk can only touch the texels up to its offset + radius + a texel's
    // reach from the centroid, so each evaluation stops there (the covered texels are the
    // only ones that count in the objective).
    std::sort(window_.begin(), window_.end(),
              [](const Texel& a, const Texel& b) { return a.distance < b.distance; });
    max_reach_ = g.max_reach() + sub_->max_size;
    int y0 = g.height(), y1 = -1;
    for (const Texel& t : window_) {
      y0 = std::min(y0, t.y);
      y1 = std::max(y1, t.y);
    }
    row0_ = y0;
    cos_in_.assign(static_cast<std::size_t>(std::max(0, y1 - y0 + 1)), 0.0);
    cos_out_.assign(cos_in_.size(), 0.0);
  }

  // The fitted half-angle.
  double solve() {
    // A log-spaced scan of the radius with the disk at the centroid finds the right basin
    // (a real sun's core and halo can give several); Nelder-Mead then refines centre and
    // radius together, the radius as a log so it stays positive.
    constexpr int kScan = 32;
    double best_alpha = alpha_start_, best = objective(0, 0, alpha_start_);
    for (int k = 0; k < kScan; ++k) {
      const double a = alpha_lo_ * std::pow(limit_ / alpha_lo_, k / (kScan - 1.0));
      const double f = objective(0, 0, a);
      if (f < best) {
        best = f;
        best_alpha = a;
      }
    }
    // A disk of a texel or less is barely resolved: a slightly smaller disk at the centroid
    // renders almost like the true one a fraction of a texel away (their least-squares
    // residuals differ by 1e-4 of the fit), so each has its own basin. Such disks are
    // searched from a 3 x 3 grid of centres a quarter texel apart and two radii; a resolved
    // disk only from the scan's best.
    const double texel = kPi / g_.height();
    std::vector<std::array<double, 3>> starts;
    if (best_alpha < 3.0 * texel) {
      for (double scale : {1.0, 1.25}) {
        for (int i = -1; i <= 1; ++i) {
          for (int j = -1; j <= 1; ++j) {
            starts.push_back({0.25 * texel * i, 0.25 * texel * j, std::log(scale * best_alpha)});
          }
        }
      }
    } else {
      starts.push_back({0.0, 0.0, std::log(best_alpha)});
    }
    std::array<double, 3> at = starts.front();
    for (const std::array<double, 3>& start : starts) {
      double f_start = 0;
      const std::array<double, 3> found = refine(start, &f_start);
      if (f_start < best) {
        best = f_start;
        at = found;
      }
    }
    return std::exp(at[2]);
  }

 private:
  // Nelder-Mead from `start`, restarted from its best point with a fresh simplex while that
  // helps: the objective has kinks where sub-samples enter or leave the edge's ramp, and a
  // collapsed simplex can stall on one (the usual remedy, e.g. Press et al., Numerical
  // Recipes 3rd ed., section 10.5).
  std::array<double, 3> refine(const std::array<double, 3>& start, double* f_out) {
    std::array<double, 3> at = start;
    double best = eval(start);
    for (int restart = 0; restart < 4; ++restart) {
      const double step = 0.3 * std::max(std::exp(at[2]), kPi / g_.height());
      double f_new = 0;
      const std::array<double, 3> found = nelder_mead(at, step, 0.25, &f_new);
      if (!(f_new < best)) break;
      best = f_new;
      at = found;
    }
    *f_out = best;
    return at;
  }


  // Nelder-Mead (reflection 1, expansion 2, contraction 1/2, shrink 1/2) over (u, v, log alpha)
  // from `start`, until the simplex is below 1e-4 texel in the centre and 1e-5 in log alpha.
  std::array<double, 3> nelder_mead(const std::array<double, 3>& start, double step, double log_step,
                                    double* f_best) {
    std::array<std::array<double, 3>, 4> p{};
    p.fill(start);
    p[1][0] += step;
    p[2][1] += step;
    p[3][2] += log_step;
    std::array<double, 4> f{};
    for (int i = 0; i < 4; ++i) f[i] = eval(p[i]);
    const double tiny = 1e-4 * kPi / g_.height();
    for (int iter = 0; iter < 400; ++iter) {
      std::array<int, 4> order{0, 1, 2, 3};
      std::sort(order.begin(), order.end(), [&](int a, int b) { return f[a] < f[b]; });
      const int lo = order[0], hi = order[3], second = order[2];
      double size = 0;
      for (int i = 0; i < 4; ++i) {
        size = std::max({size, std::abs(p[i][0] - p[lo][0]) / tiny, std::abs(p[i][1] - p[lo][1]) / tiny,
                         std::abs(p[i][2] - p[lo][2]) / 1e-5});
      }
      if (size < 1.0) break;
      std::array<double, 3> mid{0, 0, 0};
      for (int i = 0; i < 4; ++i) {
        if (i == hi) continue;
        for (int k = 0; k < 3; ++k) mid[k] += p[i][k] / 3.0;
      }
      const auto along = [&](double t) {
        std::array<double, 3> q;
        for (int k = 0; k < 3; ++k) q[k] = mid[k] + t * (p[hi][k] - mid[k]);
        return q;
      };
      const std::array<double, 3> r = along(-1.0);
      const double fr = eval(r);
      if (fr < f[lo]) {
        const std::array<double, 3> e = along(-2.0);
        const double fe = eval(e);
        if (fe < fr) {
          p[hi] = e, f[hi] = fe;
        } else {
          p[hi] = r, f[hi] = fr;
        }
      } else if (fr < f[second]) {
        p[hi] = r, f[hi] = fr;
      } else {
        const std::array<double, 3> c = fr < f[hi] ? along(-0.5) : along(0.5);
        const double fc = eval(c);
        if (fc < std::min(fr, f[hi])) {
          p[hi] = c, f[hi] = fc;
        } else {
          for (int i = 0; i < 4; ++i) {  // shrink toward the best vertex
            if (i == lo) continue;
            for (int k = 0; k < 3; ++k) p[i][k] = p[lo][k] + 0.5 * (p[i][k] - p[lo][k]);
            f[i] = eval(p[i]);
          }
        }
      }
    }
    int lo = 0;
    for (int i = 1; i < 4; ++i) {
      if (f[i] < f[lo]) lo = i;
    }
    *f_best = f[lo];
    return p[lo];
  }

  double eval(const std::array<double, 3>& q) { return objective(q[0], q[1], std::exp(q[2])); }

  // Minus the squared correlation (sum w e c)^2 / sum w c^2 between the excess e and the
  // coverage c of the disk (offset u, v in the tangent plane, radius alpha), w the texel
  // solid angle: the least-squares residual sum w (e - s c)^2 minimised over the radiance s,
  // less the constant sum w e^2. A disk that leaves the window, or anticorrelates, scores 0.
  double objective(double u, double v, double alpha) {
    if (!(alpha >= alpha_lo_ && alpha <= limit_) || std::hypot(u, v) > limit_) {
      return std::numeric_limits<double>::max();
    }
    const Vec3 c = (frame_.n + frame_.t * u + frame_.b * v).normalized();
    const double cos_a = std::cos(alpha), inv_sin_a = 1.0 / std::sin(alpha);
    for (std::size_t r = 0; r < cos_in_.size(); ++r) {
      // A texel is surely all in (out) when its farthest point is a sub-sample's size inside
      // (outside) the edge: the linear ramp reaches that far.
      const double reach = g_.reach(row0_ + static_cast<int>(r)) + sub_->max_size;
      cos_in_[r] = alpha > reach ? std::cos(alpha - reach) : 2.0;  // 2: never fully inside
      cos_out_[r] = cos_clamped(alpha + reach);
    }
    double sec = 0, scc = 0;
    const double bound = angle_between(c, frame_.n) + alpha + max_reach_;
    for (const Texel& t : window_) {
      if (t.distance > bound) break;
      const double dot = g_.dir(t.x, t.y).dot(c);
      const std::size_t r = static_cast<std::size_t>(t.y - row0_);
      double cov;
      if (dot >= cos_in_[r]) {
        cov = 1.0;
      } else if (dot <= cos_out_[r]) {
        continue;
      } else {
        cov = Grid::sub_coverage(*sub_, t.x, t.y, c, cos_a, inv_sin_a);
        if (cov <= 0.0) continue;
      }
      sec += t.omega * t.excess * cov;
      scc += t.omega * cov * cov;
    }
    if (!(scc > 0.0) || sec <= 0.0) return 0.0;
    return -sec * sec / scc;
  }

  Grid& g_;
  Frame frame_;
  std::vector<Texel> window_;
  const Grid::Sub* sub_ = nullptr;
  double limit_ = 0, alpha_lo_ = 0, alpha_start_ = 0, max_reach_ = 0;
  int row0_ = 0;
  std::vector<double> cos_in_, cos_out_;
};

void check_settings(const SunSettings& s) {
  const auto bad = [](const std::string& what) {
    throw Error(ErrorCode::kInvalidArgument, "sun analysis: " + what);
  };
  if (!(s.grow_contrast > 1.0)) bad("grow_contrast must be > 1");
  if (!(s.seed_contrast >= s.grow_contrast)) bad("seed_contrast must be >= grow_contrast");
  if (!(s.background_radius > 0.0 && s.background_radius <= kPi)) bad("background_radius must be in (0, pi]");
  if (s.rim_texels < 0 || s.rim_texels > 64) bad("rim_texels must be in 0..64");
  if (s.ring_texels < 1 || s.ring_texels > 64) bad("ring_texels must be in 1..64");
  if (s.max_regions < 1) bad("max_regions must be >= 1");
  if (!(s.min_share >= 0.0 && s.min_share <= 1.0)) bad("min_share must be in [0, 1]");
  if (!(s.max_half_angle > 0.0 && s.max_half_angle <= kPi / 2)) bad("max_half_angle must be in (0, pi/2]");
}

Rgb power_of(const EnvMap& map) {
  double acc[3] = {0, 0, 0};
  for (int y = 0; y < map.height(); ++y) {
    double row[3] = {0, 0, 0};
    for (int x = 0; x < map.width(); ++x) {
      const Rgb c = map.at(x, y);
      for (int k = 0; k < 3; ++k) row[k] += c[k];
    }
    for (int k = 0; k < 3; ++k) acc[k] += row[k] * map.texel_solid_angle(y);
  }
  return Rgb(static_cast<float>(acc[0]), static_cast<float>(acc[1]), static_cast<float>(acc[2]));
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}
std::string degrees(double rad) { return number(rad / kDeg); }

}  // namespace

SunAnalysis analyze_sun(const EnvMap& map, const SunSettings& settings, const ProgressFn& progress) {
  if (map.empty()) throw Error(ErrorCode::kInvalidArgument, "sun analysis of an empty map");
  check_settings(settings);
  ProgressTracker tracker(progress, 3 + settings.max_regions);
  const auto step = [&] {
    tracker.advance();
    tracker.throw_if_cancelled();
  };

  Grid g(map);
  const int w = g.width(), h = g.height();
  std::vector<double> lum(g.size());
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const Rgb c = map.at(x, y);
      if (!std::isfinite(c.x) || !std::isfinite(c.y) || !std::isfinite(c.z)) {
        throw Error(ErrorCode::kNonFinite, "sun analysis: texel (" + std::to_string(x) + ", " +
                                               std::to_string(y) + ") is NaN or infinite");
      }
      lum[static_cast<std::size_t>(y) * w + x] = luminance(c);
    }
  }
  const std::vector<double> background = texel_background(map, g, lum, settings.background_radius);
  std::vector<char> bright(g.size());
  for (std::size_t i = 0; i < g.size(); ++i) bright[i] = lum[i] > settings.grow_contrast * background[i];
  step();

  std::vector<Component> comps = find_components(g, lum, background, bright, settings.seed_contrast);
  std::sort(comps.begin(), comps.end(),
            [](const Component& a, const Component& b) { return a.energy > b.energy; });
  step();

  SunAnalysis out;
  out.regions_found = static_cast<int>(comps.size());
  out.input_power = power_of(map);
  const std::size_t measured = std::min(comps.size(), static_cast<std::size_t>(settings.max_regions));

  // Per measured region: its texels (rim included) and their fill, kept for the residual.
  struct Measured {
    BrightRegion region;
    std::vector<std::size_t> texels;
    std::vector<Rgb> fill;
  };
  std::vector<Measured> all;
  std::vector<int> layer(g.size(), -1);
  std::vector<std::size_t> touched;
  std::vector<char> blocked(g.size(), 0);
  for (std::size_t ci = 0; ci < measured; ++ci) {
    const Component& comp = comps[ci];
    // Other regions' bright texels are walls for this one's rim and ring.
    for (std::size_t i = 0; i < g.size(); ++i) blocked[i] = bright[i];
    for (std::size_t i : comp.texels) blocked[i] = 0;
    grow_layers(g, comp.texels, settings.rim_texels + settings.ring_texels, blocked, layer, touched);
    Measured m;
    std::vector<std::size_t> ring;
    for (std::size_t i : touched) {
      if (layer[i] <= settings.rim_texels) {
        m.texels.push_back(i);
      } else {
        ring.push_back(i);
      }
    }
    for (std::size_t i : touched) layer[i] = -1;

    // The raw centroid (of L, not yet of the excess) places the fill's tangent plane.
    Vec3 raw(0, 0, 0);
    for (std::size_t i : comp.texels) raw += g.dir(i) * (lum[i] * g.omega(static_cast<int>(i / w)));
    raw = raw.length() > 0.0 ? raw.normalized() : g.dir(comp.peak);
    const Fill fill = fit_fill(map, g, raw, ring);

    double energy[3] = {0, 0, 0};
    Vec3 moment(0, 0, 0);
    double solid = 0;
    m.fill.reserve(m.texels.size());
    for (std::size_t i : m.texels) {
      const int x = static_cast<int>(i % w), y = static_cast<int>(i / w);
      const Rgb f = fill.at(g.dir(i));  // rounded to float: what the residual will hold
      m.fill.push_back(f);
      const Rgb l = map.at(x, y);
      double e[3];
      for (int k = 0; k < 3; ++k) {
        e[k] = static_cast<double>(l[k]) - static_cast<double>(f[k]);
        energy[k] += e[k] * g.omega(y);
      }
      const double el = 0.2126 * e[0] + 0.7152 * e[1] + 0.0722 * e[2];
      moment += g.dir(i) * (el * g.omega(y));
      solid += g.omega(y);
    }
    const double energy_lum = 0.2126 * energy[0] + 0.7152 * energy[1] + 0.0722 * energy[2];
    if (!(energy_lum > 0.0) || !(moment.length() > 0.0)) {
      step();
      continue;  // no light above its surroundings: not a region
    }
    const Vec3 d = moment.normalized();
    BrightRegion& r = m.region;
    r.light.direction = d;
    r.light.irradiance = Rgb(static_cast<float>(energy[0]), static_cast<float>(energy[1]),
                             static_cast<float>(energy[2]));
    r.solid_angle = solid;
    r.texels = static_cast<int>(m.texels.size());
    r.peak_x = static_cast<int>(comp.peak % w);
    r.peak_y = static_cast<int>(comp.peak / w);
    r.peak_luminance = lum[comp.peak];
    r.background = background[comp.peak];
    r.peak_contrast = lum[comp.peak] / background[comp.peak];
    r.fill = fill.at(d);
    for (std::size_t i : m.texels) r.max_radius = std::max(r.max_radius, angle_between(d, g.dir(i)));

    // The fit window: every texel a candidate disk (centre within `limit` of d, radius at
    // most `limit`) can touch, region texels carrying their excess, the others 0.
    std::vector<DiskFit::Texel> window;
    {
      const double limit = r.max_radius + g.max_reach();
      const double reach = 2.0 * limit + 2.0 * g.max_reach();
      const double cos_reach = cos_clamped(reach);
      const double theta_d = std::atan2(std::hypot(d.x, d.y), d.z);
      const int ya = std::max(0, static_cast<int>(std::floor((theta_d - reach) / kPi * h)) - 1);
      const int yb = std::min(h - 1, static_cast<int>(std::ceil((theta_d + reach) / kPi * h)) + 1);
      for (std::size_t k = 0; k < m.texels.size(); ++k) layer[m.texels[k]] = static_cast<int>(k);
      for (int y = ya; y <= yb; ++y) {
        for (int x = 0; x < w; ++x) {
          const std::size_t i = static_cast<std::size_t>(y) * w + x;
          if (layer[i] < 0 && g.dir(x, y).dot(d) < cos_reach) continue;
          double e = 0;
          if (layer[i] >= 0) {
            const Rgb l = map.at(x, y), f = m.fill[static_cast<std::size_t>(layer[i])];
            e = luminance(l) - luminance(f);
          }
          window.push_back({x, y, g.omega(y), e, angle_between(d, g.dir(x, y))});
        }
      }
      for (std::size_t i : m.texels) layer[i] = -1;
    }
    // The spread (rule 10's compactness, and the fit's start): the disk with the region's
    // mean (1 - cos) about the centroid, since E[1 - cos] = extent / 2 for a uniform disk.
    // The mean is 1 - |M| / E because d = M / |M|.
    const double mean_omc = std::max(0.0, 1.0 - moment.length() / energy_lum);
    const double spread = std::acos(std::clamp(1.0 - 2.0 * mean_omc, -1.0, 1.0));
    DiskFit fit(g, d, r.max_radius, std::move(window), spread);
    r.light.half_angle = fit.solve();
    r.light.extent = extent_of_half_angle(r.light.half_angle);
    r.spread_half_angle = spread;

    const Rgb diffuse = convolve_exact_at(map, Lobe::diffuse(), d);
    const double total = kPi * luminance(diffuse);
    r.share = total > 0.0 ? std::min(1.0, energy_lum / total) : 1.0;
    all.push_back(std::move(m));
    step();
  }

  std::sort(all.begin(), all.end(), [](const Measured& a, const Measured& b) {
    return luminance(a.region.light.irradiance) > luminance(b.region.light.irradiance);
  });
  for (const Measured& m : all) out.regions.push_back(m.region);

  // Rule 10.
  int candidate = -1;
  for (std::size_t i = 0; i < out.regions.size(); ++i) {
    const BrightRegion& r = out.regions[i];
    if (std::max(r.light.half_angle, r.spread_half_angle) <= settings.max_half_angle) {
      candidate = static_cast<int>(i);
      break;
    }
  }
  out.residual = map;
  if (candidate < 0) {
    out.reason = out.regions.empty()
                     ? "no region: no texel brighter than " + number(settings.seed_contrast) +
                           " x its background"
                     : "no region compact enough (every half-angle or spread above " +
                           degrees(settings.max_half_angle) + " deg)";
  } else {
    const BrightRegion& r = out.regions[static_cast<std::size_t>(candidate)];
    char buf[200];
    if (r.share >= settings.min_share) {
      std::snprintf(buf, sizeof buf,
                    "dominant light: share %.3f >= %.3g, half-angle %.3g deg and spread %.3g deg <= %.3g deg",
                    r.share, settings.min_share, r.light.half_angle / kDeg, r.spread_half_angle / kDeg,
                    settings.max_half_angle / kDeg);
      out.has_sun = true;
      out.sun_index = candidate;
      out.sun = r.light;
      const Measured& m = all[static_cast<std::size_t>(candidate)];
      for (std::size_t k = 0; k < m.texels.size(); ++k) {
        const std::size_t i = m.texels[k];
        out.residual.set(static_cast<int>(i % w), static_cast<int>(i / w), m.fill[k]);
      }
    } else {
      std::snprintf(buf, sizeof buf, "no dominant light: the most energetic compact region has share %.3f < %.3g",
                    r.share, settings.min_share);
    }
    out.reason = buf;
  }
  out.residual_power = power_of(out.residual);
  tracker.finish();
  return out;
}

}  // namespace ibl
