#include "prefilter/readback_model.h"

#include <algorithm>
#include <cmath>

#include "ibl/equirect.h"
#include "sphere/frame.h"

namespace ibl {

PointMap::PointMap(const Lobe& lobe, Convention c, int width, int height, const Vec3& s)
    : lobe_(lobe), c_(c), w_(width), h_(height), s_(s), k1_(lobe.kernel(1.0)) {}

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
double smooth_readback_error(const Lobe& lobe, int width) {
  const double ratio = (kTwoPi / width) / lobe.angular_radius();
  return lobe.exponent < 4.0 ? 0.09 * ratio : 0.45 * ratio * ratio;
}

// The clusters the predicted error looks at: the brightest few carry the peak.
constexpr int kClusters = 8;

double max_error_near(PointMap& pm, const Vec3& s, double step, int half) {
  // A grid of (2 half + 1)^2 probes, `step` apart in s's tangent plane: sub-texel phases
  // around the peak, where a smooth lobe's curvature (and so the bilinear error) is largest.
  const Frame f = make_frame(s);
  double worst = 0;
  for (int i = -half; i <= half; ++i) {
    for (int j = -half; j <= half; ++j) {
      const Vec3 r = (s + f.t * (i * step) + f.b * (j * step)).normalized();
      worst = std::max(worst, pm.error(r));
    }
  }
  return worst;
}

double max_error_on_horizon(PointMap& pm, const Vec3& s, double step) {
  // Across the great circle r . s = 0 where max(0, t)^n has its kink (n < 4): the error of
  // linear interpolation across a kink of slope n is about n h / 4, only there.
  const Frame f = make_frame(s);
  double worst = 0;
  constexpr int kAround = 64;
  for (int a = 0; a < kAround; ++a) {
    const double phi = kTwoPi * (a + 0.5) / kAround;
    const Vec3 out = f.t * std::cos(phi) + f.b * std::sin(phi);
    for (int i = -2; i <= 2; ++i) {
      const double t = i * 0.25 * step;
      const Vec3 r = (out * std::sqrt(1.0 - t * t) + s * t).normalized();
      worst = std::max(worst, pm.error(r));
    }
  }
  return worst;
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

double point_readback_error(const Lobe& lobe, Convention c, int width, int height, const Vec3& s) {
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
    PointMap pm(lobe, c, width, height, p);
    // Probes a quarter texel apart out to one texel (a bump's curvature, and so its
    // bilinear error, is largest at its peak), and a coarser grid out to two lobe radii
    // (the flanks, for lobes many texels wide).
    worst = std::max(worst, max_error_near(pm, p, 0.25 * texel, 4));
    worst = std::max(worst, max_error_near(pm, p, std::max(0.25 * texel, radius / 2.0), 4));
    if (lobe.exponent < 4.0) worst = std::max(worst, max_error_on_horizon(pm, p, texel));
  }
  return worst;
}

ReadbackModel make_readback_model(const EnvMap& residual, const SpotSplit& split) {
  ReadbackModel m;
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
  const std::pair<double, int> key(lobe.exponent, width);
  auto found = model.cache.find(key);
  if (found == model.cache.end()) {
    std::vector<std::pair<double, double>> terms;
    for (const PointSource& p : spot_clusters(model.spots, model.source_width, model.source_height,
                                              model.convention, merge, kClusters)) {
      terms.emplace_back(p.power * k1, point_readback_error(lobe, model.convention, width, height, p.dir));
    }
    found = model.cache.emplace(key, std::move(terms)).first;
  }
  const std::vector<std::pair<double, double>>& terms = found->second;
  double brightest = 0;
  for (const auto& t : terms) brightest = std::max(brightest, t.first);
  const double ref_peak = peak > 0 ? peak : brightest + model.residual_mean;
  if (!(ref_peak > 0)) {
    out.rest = smooth_readback_error(lobe, width);
    return out;
  }
  for (const auto& t : terms) {
    const double c = std::min(1.0, t.first / ref_peak);
    out.concentration = std::max(out.concentration, c);
    out.spots = std::max(out.spots, c * t.second);
  }
  // The rest: the share of the peak the brightest cluster does not make, at the smooth
  // map's error.
  out.rest = (1.0 - out.concentration) * smooth_readback_error(lobe, width);
  return out;
}

}  // namespace ibl
