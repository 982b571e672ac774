#include "ibl/sun.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>

#include "ibl/error.h"
#include "ibl/lobe.h"
#include "light/disk_fit.h"
#include "light/sun_background.h"
#include "light/sun_fill.h"
#include "light/sun_grid.h"
#include "light/sun_regions.h"
#include "prefilter/exact.h"

namespace ibl {

namespace {

using sun_detail::angle_between;
using sun_detail::Component;
using sun_detail::Fill;
using sun_detail::Grid;

constexpr double kDeg = kPi / 180.0;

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

double luminance_of(const double c[3]) { return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]; }

// The luminance of every texel, row-major; a NaN or infinite texel throws.
std::vector<double> texel_luminance(const EnvMap& map) {
  const int w = map.width(), h = map.height();
  std::vector<double> lum(static_cast<std::size_t>(w) * h);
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
  return lum;
}

// What rules 1 and 2 found, read by the measurement of every region.
struct Found {
  std::vector<double> lum;         // texel luminance
  std::vector<double> background;  // rule 1
  std::vector<char> bright;        // rule 2
};

// A measured region: its texels (rim included) and their fill, kept for the residual.
struct Measured {
  BrightRegion region;
  std::vector<std::size_t> texels;
  std::vector<Rgb> fill;
};

// Scratch of the grid's size, reused from region to region: layer[] is all -1 between uses.
struct Scratch {
  explicit Scratch(std::size_t n) : layer(n, -1), blocked(n, 0) {}
  std::vector<int> layer;
  std::vector<std::size_t> touched;
  std::vector<char> blocked;
};

// Rule 4: the region (the component grown by the rim) and its ring. Other regions' bright
// texels are walls for this one's rim and ring.
void rim_and_ring(const Grid& g, const Found& found, const Component& comp, const SunSettings& settings,
                  Scratch& s, std::vector<std::size_t>& texels, std::vector<std::size_t>& ring) {
  for (std::size_t i = 0; i < g.size(); ++i) s.blocked[i] = found.bright[i];
  for (std::size_t i : comp.texels) s.blocked[i] = 0;
  sun_detail::grow_layers(g, comp.texels, settings.rim_texels + settings.ring_texels, s.blocked, s.layer,
                          s.touched);
  for (std::size_t i : s.touched) {
    if (s.layer[i] <= settings.rim_texels) {
      texels.push_back(i);
    } else {
      ring.push_back(i);
    }
  }
  for (std::size_t i : s.touched) s.layer[i] = -1;
}

// Rule 5: the fill, its tangent plane placed at the raw centroid (of L, not yet of the excess).
Fill region_fill(const EnvMap& map, const Grid& g, const Found& found, const Component& comp,
                 const std::vector<std::size_t>& ring) {
  Vec3 raw(0, 0, 0);
  for (std::size_t i : comp.texels) raw += g.dir(i) * (found.lum[i] * g.omega(static_cast<int>(i / g.width())));
  raw = raw.length() > 0.0 ? raw.normalized() : g.dir(comp.peak);
  return sun_detail::fit_fill(map, g, raw, ring);
}

// Rules 6 and 7's sums over the region's texels: the excess L - fill, per channel.
struct Excess {
  double energy[3] = {0, 0, 0};  // sum of (L - fill) x solid angle
  Vec3 moment{0, 0, 0};          // sum of lum(L - fill) x solid angle x w
  double solid = 0;              // sum of solid angle
  double energy_lum() const { return luminance_of(energy); }
};

// Rule 6 and the sums of rule 7. `m.fill` receives the fill of every texel, rounded to the
// float the residual stores, so E is exactly what the residual loses.
Excess measure_excess(const EnvMap& map, const Grid& g, const Fill& fill, Measured& m) {
  const int w = g.width();
  Excess ex;
  m.fill.reserve(m.texels.size());
  for (std::size_t i : m.texels) {
    const int x = static_cast<int>(i % w), y = static_cast<int>(i / w);
    const Rgb l = map.at(x, y);
    // Rounded to float: what the residual will hold. Never above the texel's own value in any
    // channel: where a channel is below the fitted fill (a green sun over a blue sky), the sun
    // carries none of it there, and a fill above it would make E negative and the residual
    // brighter than the input in that channel (found by fuzzing: E = (-0.003, 148.8, -0.030)).
    Rgb f = fill.at(g.dir(i));
    for (int k = 0; k < 3; ++k) f[k] = std::clamp(f[k], 0.0f, l[k]);
    m.fill.push_back(f);
    double e[3];
    for (int k = 0; k < 3; ++k) {
      e[k] = static_cast<double>(l[k]) - static_cast<double>(f[k]);
      ex.energy[k] += e[k] * g.omega(y);
    }
    ex.moment += g.dir(i) * (luminance_of(e) * g.omega(y));
    ex.solid += g.omega(y);
  }
  return ex;
}

// Rule 7 (the direction, the normalised moment) and the region's description around it.
void describe_region(const Grid& g, const Found& found, const Component& comp, const Fill& fill,
                     const Excess& ex, Measured& m) {
  const int w = g.width();
  const Vec3 d = ex.moment.normalized();
  BrightRegion& r = m.region;
  r.light.direction = d;
  r.light.irradiance = Rgb(static_cast<float>(ex.energy[0]), static_cast<float>(ex.energy[1]),
                           static_cast<float>(ex.energy[2]));
  r.solid_angle = ex.solid;
  r.texels = static_cast<int>(m.texels.size());
  r.peak_x = static_cast<int>(comp.peak % w);
  r.peak_y = static_cast<int>(comp.peak / w);
  r.peak_luminance = found.lum[comp.peak];
  r.background = found.background[comp.peak];
  r.peak_contrast = found.lum[comp.peak] / found.background[comp.peak];
  r.fill = fill.at(d);
  for (std::size_t i : m.texels) r.max_radius = std::max(r.max_radius, angle_between(d, g.dir(i)));
}

// Rule 10's spread, also the fit's start: the disk with the region's mean (1 - cos) about the
// centroid, since E[1 - cos] = extent / 2 for a uniform disk. The mean is 1 - |M| / E because
// d = M / |M|.
double spread_of(const Excess& ex) {
  const double mean_omc = std::max(0.0, 1.0 - ex.moment.length() / ex.energy_lum());
  return std::acos(std::clamp(1.0 - 2.0 * mean_omc, -1.0, 1.0));
}

// Rule 8: the half-angle of the best-matching uniform disk, and extent = 1 - cos(alpha).
void fit_half_angle(const EnvMap& map, Grid& g, double spread, Measured& m, Scratch& s) {
  BrightRegion& r = m.region;
  std::vector<sun_detail::DiskFit::Texel> window =
      sun_detail::fit_window(map, g, r.light.direction, r.max_radius, m.texels, m.fill, s.layer);
  sun_detail::DiskFit fit(g, r.light.direction, r.max_radius, std::move(window), spread);
  r.light.half_angle = fit.solve();
  r.light.extent = extent_of_half_angle(r.light.half_angle);
  r.spread_half_angle = spread;
}

// Rule 9: the share of the irradiance at the region's own direction that it delivers.
double share_of(const EnvMap& map, const Vec3& d, double energy_lum) {
  const Rgb diffuse = convolve_exact_at(map, Lobe::diffuse(), d);
  const double total = kPi * luminance(diffuse);
  return total > 0.0 ? std::min(1.0, energy_lum / total) : 1.0;
}

// Rules 4 to 9 for one seeded component; nothing if it holds no light above its surroundings.
std::optional<Measured> measure_region(const EnvMap& map, Grid& g, const Found& found, const Component& comp,
                                       const SunSettings& settings, Scratch& s) {
  Measured m;
  std::vector<std::size_t> ring;
  rim_and_ring(g, found, comp, settings, s, m.texels, ring);           // rule 4
  const Fill fill = region_fill(map, g, found, comp, ring);            // rule 5
  const Excess ex = measure_excess(map, g, fill, m);                   // rule 6
  if (!(ex.energy_lum() > 0.0) || !(ex.moment.length() > 0.0)) return std::nullopt;
  describe_region(g, found, comp, fill, ex, m);                        // rule 7
  fit_half_angle(map, g, spread_of(ex), m, s);                         // rule 8
  m.region.share = share_of(map, m.region.light.direction, ex.energy_lum());  // rule 9
  return m;
}

// Rule 10: the dominant light among the measured regions (by decreasing luminance of E), the
// reason in words, and the residual with the dominant region replaced by its fill.
void decide(const EnvMap& map, const std::vector<Measured>& all, const SunSettings& settings,
            SunAnalysis& out) {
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
    return;
  }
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
    const int w = map.width();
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

}  // namespace

// The ten rules of ibl/sun.h, in order.
SunAnalysis analyze_sun(const EnvMap& map, const SunSettings& settings, const ProgressFn& progress) {
  if (map.empty()) throw Error(ErrorCode::kInvalidArgument, "sun analysis of an empty map");
  check_settings(settings);
  ProgressTracker tracker(progress, 3 + settings.max_regions);
  const auto step = [&] {
    tracker.advance();
    tracker.throw_if_cancelled();
  };

  Grid g(map);
  Found found;
  found.lum = texel_luminance(map);
  found.background = sun_detail::texel_background(map, g, found.lum, settings.background_radius);  // 1
  found.bright = sun_detail::bright_texels(found.lum, found.background, settings.grow_contrast);   // 2
  step();

  std::vector<Component> comps =  // rules 2 and 3
      sun_detail::find_components(g, found.lum, found.background, found.bright, settings.seed_contrast);
  std::sort(comps.begin(), comps.end(),
            [](const Component& a, const Component& b) { return a.energy > b.energy; });
  step();

  SunAnalysis out;
  out.regions_found = static_cast<int>(comps.size());
  out.input_power = power_of(map);
  const std::size_t measured = std::min(comps.size(), static_cast<std::size_t>(settings.max_regions));
  std::vector<Measured> all;
  Scratch scratch(g.size());
  for (std::size_t ci = 0; ci < measured; ++ci) {  // rules 4 to 9
    std::optional<Measured> m = measure_region(map, g, found, comps[ci], settings, scratch);
    if (m) all.push_back(std::move(*m));
    step();
  }
  std::sort(all.begin(), all.end(), [](const Measured& a, const Measured& b) {
    return luminance(a.region.light.irradiance) > luminance(b.region.light.irradiance);
  });
  for (const Measured& m : all) out.regions.push_back(m.region);

  decide(map, all, settings, out);  // rule 10
  out.residual_power = power_of(out.residual);
  tracker.finish();
  return out;
}

}  // namespace ibl
