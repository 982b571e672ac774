#include "prefilter/readback_model.h"

#include <algorithm>
#include <cmath>

#include "ibl/bspline_map.h"
#include "ibl/equirect.h"
#include "sphere/frame.h"

namespace ibl {

PointMap::PointMap(const Lobe& lobe, Convention c, int width, int height, const Vec3& s, Reader reader)
    : lobe_(lobe), c_(c), w_(width), h_(height), s_(s), k1_(lobe.kernel(1.0)), reader_(reader) {}

double PointMap::max_error(const std::vector<Vec3>& dirs) {
  if (reader_ == Reader::kCubic && w_ % 2 == 0 && h_ >= 2) return max_cubic_error(dirs);
  double worst = 0;
  for (const Vec3& r : dirs) worst = std::max(worst, error(r));
  return worst;
}

// The cubic reader of the point's map, on a patch of it: the coefficients are global (each
// depends on every sample of its row and meridian circle), but their dependence falls as
// |z|^d with z = sqrt(3) - 2 (bspline_map.h), so a margin of 12 texels around the probes
// gives them within 2e-7 of the samples' range. The patch lives on the map's double cover,
// the torus of W columns by 2H rows (row y >= H is row 2H - 1 - y half a turn round), where
// the solve is periodic in both axes, as BsplineMap's: a patch spanning every column or all
// 2H rows is solved periodically there, a smaller one as if it were periodic, its
// wrap-around falling in the margin.
double PointMap::max_cubic_error(const std::vector<Vec3>& dirs) const {
  if (dirs.empty()) return 0.0;
  constexpr int kMargin = 12;
  const int rows2 = 2 * h_;
  std::vector<double> fx(dirs.size()), fy(dirs.size());
  const double ref_x = direction_to_image(c_, s_).x * w_ - 0.5;
  double xlo = 1e300, xhi = -1e300, ylo = 1e300, yhi = -1e300;
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    const Vec2 st = direction_to_image(c_, dirs[i]);
    double x = st.x * w_ - 0.5;
    x += w_ * std::round((ref_x - x) / w_);  // the copy nearest s's column
    fx[i] = x;
    fy[i] = st.y * h_ - 0.5;
    xlo = std::min(xlo, x), xhi = std::max(xhi, x);
    ylo = std::min(ylo, fy[i]), yhi = std::max(yhi, fy[i]);
  }
  int x0 = static_cast<int>(std::floor(xlo)) - 1 - kMargin, x1 = static_cast<int>(std::floor(xhi)) + 2 + kMargin;
  int y0 = static_cast<int>(std::floor(ylo)) - 1 - kMargin, y1 = static_cast<int>(std::floor(yhi)) + 2 + kMargin;
  if (x1 - x0 + 1 >= w_) x0 = 0, x1 = w_ - 1;
  if (y1 - y0 + 1 >= rows2) y0 = 0, y1 = rows2 - 1;
  const int nx = x1 - x0 + 1, ny = y1 - y0 + 1;
  auto wrap = [](int v, int n) { return ((v % n) + n) % n; };
  std::vector<double> c(static_cast<std::size_t>(nx) * ny);
  for (int j = 0; j < ny; ++j) {
    const int yt = wrap(y0 + j, rows2);
    const bool across = yt >= h_;
    const int row = across ? rows2 - 1 - yt : yt;
    for (int i = 0; i < nx; ++i) {
      const int col = wrap(x0 + i + (across ? w_ / 2 : 0), w_);
      c[static_cast<std::size_t>(j) * nx + i] = texel(col, row);
    }
  }
  for (int j = 0; j < ny; ++j) bspline_line_coefficients(&c[static_cast<std::size_t>(j) * nx], nx);
  std::vector<double> line(static_cast<std::size_t>(ny));
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) line[static_cast<std::size_t>(j)] = c[static_cast<std::size_t>(j) * nx + i];
    bspline_line_coefficients(line.data(), ny);
    for (int j = 0; j < ny; ++j) c[static_cast<std::size_t>(j) * nx + i] = line[static_cast<std::size_t>(j)];
  }
  double worst = 0;
  for (std::size_t k = 0; k < dirs.size(); ++k) {
    // Rows above the first (fy < 0) are the torus's last rows: the rows across the pole.
    const double px = fx[k] - x0, py = fy[k] - y0;
    const double ix = std::floor(px), iy = std::floor(py);
    double wx[4], wy[4];
    bspline_weights(px - ix, wx);
    bspline_weights(py - iy, wy);
    double v = 0;
    for (int b = 0; b < 4; ++b) {
      const int j = wrap(static_cast<int>(iy) - 1 + b, ny);
      for (int a = 0; a < 4; ++a) {
        const int i = wrap(static_cast<int>(ix) - 1 + a, nx);
        v += wy[b] * wx[a] * c[static_cast<std::size_t>(j) * nx + i];
      }
    }
    worst = std::max(worst, std::fabs(v - exact(dirs[k])));
  }
  return worst;
}

double PointMap::read(const Vec3& r) {
  const LookupFootprint f = lookup_footprint(c_, w_, h_, r);
  return row(f, f.row_a, f.pole_a) * (1.0 - f.b) + row(f, f.row_b, f.pole_b) * f.b;
}

double PointMap::shape(double t) const { return k1_ > 0 ? lobe_.kernel(std::clamp(t, -1.0, 1.0)) / k1_ : 0.0; }

double PointMap::texel(int x, int y) const { return shape(texel_direction(c_, w_, h_, x, y).dot(s_)); }

double PointMap::row(const LookupFootprint& f, int y, bool pole) {
  if (!pole) return texel(f.x0, y) * (1.0 - f.ax) + texel(f.x1, y) * f.ax;
  // The rows next to the poles are read as their means there, computed once when a probe
  // first needs them.
  double& mean = y == 0 ? top_ : bottom_;
  if (mean < 0) {
    double sum = 0;
    for (int x = 0; x < w_; ++x) sum += texel(x, y);
    mean = sum / w_;
  }
  return mean;
}

namespace {

// The read-back error of a smooth map whose texels are h radians, for a lobe of angular
// radius sigma, relative to its peak: the empirical model the project had before this one,
// fitted on sunrise.exr's probes: linear interpolation errs as C (h / sigma)^2 on a lobe
// smooth across texels (C = 0.2 to 0.45 measured for n = 20 to 2048), and as C h / sigma
// where a lobe of n < 4 has a kink at its horizon (C = 0.075 to 0.085 for diffuse). It
// stands for the spot-free rest, whose bright sky or walls are no points: on courtyard.exr
// (a bright sky and no sun, c < 0.07 for every lobe) the point term alone predicted 0.07%
// where Phong 20.2 erred by 0.42% (docs/accuracy.md).
// The cubic reader interpolates with error (5/384) h^4 max|f^(4)| per axis (the cubic
// spline's bound, de Boor 1978), 3 / sigma^4 for a Gaussian of width sigma: 0.04 (h/sigma)^4,
// twice that over two axes, and 1.8x for the margin bilinear's fit found over its own bound
// (0.45 against (1/8) x 2): 0.15 (h/sigma)^4. Across a kink no reader does better than O(h):
// the bilinear's constant stands there (not fitted for cubic; the check measures).
double smooth_readback_error(const Lobe& lobe, int width, Reader reader) {
  const double ratio = (kTwoPi / width) / lobe.angular_radius();
  if (lobe.exponent < 4.0) return 0.09 * ratio;
  return reader == Reader::kCubic ? 0.15 * ratio * ratio * ratio * ratio : 0.45 * ratio * ratio;
}

// The clusters the predicted error looks at: the brightest few carry the peak.
constexpr int kClusters = 8;

double max_error_near(PointMap& pm, const Vec3& s, double step, int half) {
  // A grid of (2 half + 1)^2 probes, `step` apart in s's tangent plane: sub-texel phases
  // around the peak, where a smooth lobe's curvature (and so the bilinear error) is largest.
  const Frame f = make_frame(s);
  std::vector<Vec3> dirs;
  for (int i = -half; i <= half; ++i) {
    for (int j = -half; j <= half; ++j) dirs.push_back((s + f.t * (i * step) + f.b * (j * step)).normalized());
  }
  return pm.max_error(dirs);
}

double max_error_on_horizon(PointMap& pm, const Vec3& s, double step) {
  // Across the great circle r . s = 0 where max(0, t)^n has its kink (n < 4): the error of
  // linear interpolation across a kink of slope n is about n h / 4, only there.
  const Frame f = make_frame(s);
  std::vector<Vec3> dirs;
  constexpr int kAround = 64;
  for (int a = 0; a < kAround; ++a) {
    const double phi = kTwoPi * (a + 0.5) / kAround;
    const Vec3 out = f.t * std::cos(phi) + f.b * std::sin(phi);
    for (int i = -2; i <= 2; ++i) {
      // A map of one or two rows has a texel of pi or pi / 2: the probe's offset stops at
      // the pole (the fuzzer's 16x8 PNG reached a 2x1 level, and sqrt of a negative).
      const double t = std::clamp(i * 0.25 * step, -1.0, 1.0);
      dirs.push_back((out * std::sqrt(std::max(0.0, 1.0 - t * t)) + s * t).normalized());
    }
  }
  return pm.max_error(dirs);
}

}  // namespace

std::vector<PointSource> spot_clusters(const std::vector<Spot>& spots, int sw, int sh, Convention c,
                                       double radius, int max_clusters) {
  struct Item {
    Vec3 dir;
    double power;
  };
  std::vector<Item> items;
  items.reserve(spots.size());
  for (const Spot& s : spots) {
    const double p = luminance(s.excess) * texel_solid_angle(sw, sh, s.y);
    if (p > 0) items.push_back({texel_direction(c, sw, sh, s.x, s.y), p});
  }
  std::sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.power > b.power; });
  const double cos_r = std::cos(std::min(radius, kPi));
  std::vector<bool> taken(items.size(), false);
  std::vector<PointSource> out;
  std::size_t next = 0;
  while (static_cast<int>(out.size()) < max_clusters) {
    while (next < items.size() && taken[next]) ++next;
    if (next == items.size()) break;
    const Vec3 seed = items[next].dir;
    Vec3 sum(0, 0, 0);
    double power = 0;
    for (std::size_t i = next; i < items.size(); ++i) {
      if (taken[i] || items[i].dir.dot(seed) < cos_r) continue;
      taken[i] = true;
      sum += items[i].dir * items[i].power;
      power += items[i].power;
    }
    // Within a radius below a hemisphere the weighted sum cannot cancel; keep the seed if
    // it somehow does.
    out.push_back({sum.length() > 0 ? sum.normalized() : seed, power});
  }
  return out;
}

double point_readback_error(const Lobe& lobe, Convention c, int width, int height, const Vec3& s, Reader reader) {
  if (lobe.kind == Lobe::Kind::kMirror || width < 1 || height < 1) return 0.0;
  const double texel = kPi / height;
  const double radius = lobe.angular_radius();
  // The actual placement, and the one half a texel off in both axes, which puts the peak
  // between four texel centres (a sun's disk spans several placements).
  const Vec2 st = direction_to_image(c, s);
  const Vec3 corner = image_to_direction(c, std::round(st.x * width) / width,
                                         std::clamp(std::round(st.y * height) / height, 0.0, 1.0));
  double worst = 0;
  for (const Vec3& p : {s, corner}) {
    PointMap pm(lobe, c, width, height, p, reader);
    // Probes a quarter texel apart out to one texel (a bump's curvature, and so its
    // bilinear error, is largest at its peak), and a coarser grid out to two lobe radii
    // (the flanks, for lobes many texels wide).
    worst = std::max(worst, max_error_near(pm, p, 0.25 * texel, 4));
    worst = std::max(worst, max_error_near(pm, p, std::max(0.25 * texel, radius / 2.0), 4));
    if (lobe.exponent < 4.0) worst = std::max(worst, max_error_on_horizon(pm, p, texel));
  }
  return worst;
}

ReadbackModel make_readback_model(const EnvMap& residual, const SpotSplit& split, Reader reader) {
  ReadbackModel m;
  m.reader = reader;
  m.spots = split.spots;
  m.source_width = residual.width();
  m.source_height = residual.height();
  m.convention = residual.convention();
  const EnvMap& r = residual;
  double sum = 0;
  for (int y = 0; y < r.height(); ++y) {
    double row = 0;
    for (int x = 0; x < r.width(); ++x) row += luminance(r.at(x, y));
    sum += row * r.texel_solid_angle(y);
  }
  m.residual_mean = sum / (4.0 * kPi);
  return m;
}

ReadbackPrediction predict_readback(const ReadbackModel& model, const Lobe& lobe, int width, double peak) {
  ReadbackPrediction out;
  if (lobe.kind == Lobe::Kind::kMirror) return out;
  const int height = std::max(1, width / 2);
  const double k1 = lobe.kernel(1.0);
  // Spots closer than this act as one point for the error: half the lobe's radius for a
  // bump (their curvatures add), two output texels for a kink (kinks add only where they
  // coincide within the interpolation's reach).
  const double texel = kPi / height;
  const double merge = lobe.exponent < 4.0 ? 2.0 * texel : 0.5 * lobe.angular_radius();
  // Each cluster's power and E: the same for every peak, so kept for the map's own peak
  // after auto's width choice asked with an estimate.
  const std::pair<std::string, int> key(lobe.name(), width);
  auto found = model.cache.find(key);
  if (found == model.cache.end()) {
    std::vector<std::pair<double, double>> terms;
    for (const PointSource& p : spot_clusters(model.spots, model.source_width, model.source_height,
                                              model.convention, merge, kClusters)) {
      terms.emplace_back(p.power * k1, point_readback_error(lobe, model.convention, width, height, p.dir, model.reader));
    }
    found = model.cache.emplace(key, std::move(terms)).first;
  }
  const std::vector<std::pair<double, double>>& terms = found->second;
  double brightest = 0;
  for (const auto& t : terms) brightest = std::max(brightest, t.first);
  const double ref_peak = peak > 0 ? peak : brightest + model.residual_mean;
  if (!(ref_peak > 0)) {
    out.rest = smooth_readback_error(lobe, width, model.reader);
    return out;
  }
  for (const auto& t : terms) {
    const double c = std::min(1.0, t.first / ref_peak);
    out.concentration = std::max(out.concentration, c);
    out.spots = std::max(out.spots, c * t.second);
  }
  // The rest: the share of the peak the brightest cluster does not make, at the smooth
  // map's error.
  out.rest = (1.0 - out.concentration) * smooth_readback_error(lobe, width, model.reader);
  return out;
}

}  // namespace ibl
