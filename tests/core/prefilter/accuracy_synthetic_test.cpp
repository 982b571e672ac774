// The stated error must hold on every input (issue 18): synthetic suns (synthetic_sun.h, a
// 0.5-degree disk ~20,000x the sky) at every elevation from the horizon to the pole, on the
// seam, and on maps from 512 to 2048 wide. Each map of the default chain is read back at a
// dense set of probes placed independently of the library's check (random, around the sun
// out to three lobe radii, at the output texel corners next to the sun where bilinear
// reconstruction errs most, on the diffuse lobe's horizon, at both poles and on the seam)
// and compared with a brute-force texel integral written out here. Asserted: the real error
// is within the tolerance, and within 1.5x what the check states in the report.
#include <gtest/gtest.h>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "ibl/equirect.h"
#include "ibl/map_reader.h"
#include "ibl/prefilter.h"
#include "sphere/frame.h"
#include "sphere/rng.h"
#include "sphere/sampling.h"
#include "synthetic_sun.h"

namespace ibl {
namespace {

// A lobe as the brute force sees it: Phong exponent n (1 = diffuse), or GGX width alpha > 0
// (then n = 1 / alpha^2, the exponent of its peak's curvature, sets the sub-samples).
struct K {
  double n = 1.0;
  double alpha = 0.0;
};

// The lobe's kernel written out (lobe.h's formulas), up to the constant the normalisation by
// the kernel's own sum removes. GGX: D(h) t / 4 with n.h = sqrt((1 + t) / 2) (Karis 2013's
// split-sum lobe, n = v = r), D = alpha^2 / (pi ((alpha^2 - 1) (n.h)^2 + 1)^2).
double kernel(const K& k, double t) {
  if (t <= 0.0) return 0.0;
  if (k.alpha > 0.0) {
    const double a2 = k.alpha * k.alpha;
    const double q = (a2 - 1.0) * 0.5 * (1.0 + t) + 1.0;
    return a2 / (kPi * q * q) * t / 4.0;
  }
  const double n = k.n;
  return n == 1.0 ? t / kPi : (n + 1.0) / kTwoPi * std::pow(t, n);
}

// The map as the brute force sees it: per row the polar angle, per column the azimuth in
// Blender's convention (u = 0.5 - phi / 2pi, written out, not the library's), luminances.
struct Grid {
  int w = 0, h = 0;
  std::vector<double> col_phi, lum;
};

Grid grid_of(const EnvMap& m) {
  Grid g;
  g.w = m.width();
  g.h = m.height();
  for (int x = 0; x < g.w; ++x) g.col_phi.push_back((0.5 - (x + 0.5) / g.w) * kTwoPi);
  for (int y = 0; y < g.h; ++y)
    for (int x = 0; x < g.w; ++x) g.lum.push_back(luminance(m.at(x, y)));
  return g;
}

// The filtered luminance at r: the integral over the sphere of the piecewise-constant map
// times the kernel, each texel integrated by s x s midpoint sub-samples (s from the lobe's
// width: three or more per lobe radius), divided by the kernel's integral by the same rule
// (as exact.h normalises). Texels where the kernel is below 1e-12 of its peak are skipped.
double brute_force(const Grid& g, const K& kern, const Vec3& r) {
  const double n = kern.n;
  const double radius = std::acos(1.0 - 1.0 / (n + 2.0));
  const double texel = kPi / g.h;
  const int s = std::clamp(static_cast<int>(std::ceil(3.0 * texel / radius)), 1, 24);
  // GGX's tail reaches the horizon (its weight falls only as 1 / x^2): the whole hemisphere.
  const double t_min = n == 1.0 || kern.alpha > 0.0 ? 0.0 : std::pow(1e-12, 1.0 / n);
  const double reach = std::acos(t_min) + 2.0 * texel;
  const double cos_reach = std::cos(std::min(kPi, reach + std::hypot(texel, kTwoPi / g.w)));
  const double cos_r = std::clamp(r.z, -1.0, 1.0);
  const double sin_r = std::sqrt(std::max(0.0, 1.0 - cos_r * cos_r));
  const double phi_r = std::atan2(r.y, r.x);
  const double theta_r = std::acos(cos_r);
  double acc = 0, wsum = 0;
  std::vector<double> ct(s), st(s), cdp(s);
  for (int y = 0; y < g.h; ++y) {
    const double th_c = kPi * (y + 0.5) / g.h;
    if (std::fabs(th_c - theta_r) > reach + texel) continue;
    for (int a = 0; a < s; ++a) {
      const double th = kPi * (y + (a + 0.5) / s) / g.h;
      ct[a] = std::cos(th);
      st[a] = std::sin(th);
    }
    const double cos_c = std::cos(th_c), sin_c = std::sin(th_c);
    for (int x = 0; x < g.w; ++x) {
      const double dphi = g.col_phi[static_cast<std::size_t>(x)] - phi_r;
      const double cd = std::cos(dphi);
      // Every sub-sample lies within a texel diagonal of the centre: skip texels whose
      // centre is farther than that beyond the kernel's reach.
      if (cos_c * cos_r + sin_c * sin_r * cd < cos_reach) continue;
      double k_sum = 0;
      if (s == 1) {
        k_sum = st[0] * kernel(kern, ct[0] * cos_r + st[0] * sin_r * cd);
      } else {
        for (int b = 0; b < s; ++b) cdp[b] = std::cos(dphi + ((b + 0.5) / s - 0.5) * kTwoPi / g.w);
        for (int a = 0; a < s; ++a)
          for (int b = 0; b < s; ++b) k_sum += st[a] * kernel(kern, ct[a] * cos_r + st[a] * sin_r * cdp[b]);
      }
      acc += k_sum * g.lum[static_cast<std::size_t>(y) * g.w + x];
      wsum += k_sum;
    }
  }
  return wsum > 0 ? acc / wsum : 0.0;
}

Vec3 sun_direction(const EnvMap& m) {
  int bx = 0, by = 0;
  double best = -1;
  for (int y = 0; y < m.height(); ++y)
    for (int x = 0; x < m.width(); ++x)
      if (luminance(m.at(x, y)) > best) {
        best = luminance(m.at(x, y));
        bx = x;
        by = y;
      }
  return m.texel_direction(bx, by);
}

// Dense probes for the map `out` of exponent n (1 = diffuse) on a source with its sun at
// `sun`, placed by this test's own rules.
std::vector<Vec3> dense_probes(const EnvMap& out, double n, const Vec3& sun) {
  std::vector<Vec3> p;
  Pcg32 rng(2024, 7);
  auto u2 = [&]() { return Vec2(rng.next_double(), rng.next_double()); };
  for (int i = 0; i < 200; ++i) p.push_back(sample_uniform_sphere(u2()));
  const double radius = std::acos(1.0 - 1.0 / (n + 2.0));
  for (int i = 0; i < 200; ++i) p.push_back(sample_uniform_cone(sun, 1.0 - std::cos(std::min(kPi, 3.0 * radius)), u2()));
  // The corners of the output texels around the sun, out to two lobe radii (at most 24 x 24
  // texels), in Blender's convention: u = x / W, v = y / H at texel corners.
  const int w = out.width(), h = out.height();
  const double su = 0.5 - std::atan2(sun.y, sun.x) / kTwoPi;
  const double st = std::acos(std::clamp(sun.z, -1.0, 1.0)) / kPi;
  const int span = std::clamp(static_cast<int>(2.0 * radius / (kTwoPi / w)), 2, 12);
  const int cx = static_cast<int>(std::round(su * w)), cy = static_cast<int>(std::round(st * h));
  for (int dy = -span; dy <= span; ++dy) {
    for (int dx = -span; dx <= span; ++dx) {
      const int yy = cy + dy;
      if (yy < 0 || yy > h) continue;
      const double u = (cx + dx) / static_cast<double>(w);
      const double t = static_cast<double>(yy) / h;
      p.push_back(image_to_direction(Convention::kBlender, u - std::floor(u), t));
    }
  }
  if (n < 4.0) {  // the horizon of the sun, where the kernel's kink crosses the texels
    const Frame f = make_frame(sun);
    for (int i = 0; i < 200; ++i) {
      const double phi = kTwoPi * rng.next_double();
      const double t = std::sin((rng.next_double() - 0.5) * 2.0 * kPi / w);
      const double s = std::sqrt(1.0 - t * t);
      p.push_back(f.to_world(Vec3(s * std::cos(phi), s * std::sin(phi), t)));
    }
  }
  for (int i = 0; i < 100; ++i) {  // both polar caps, out to one output row
    const double t = rng.next_double() / h, u = rng.next_double();
    p.push_back(image_to_direction(Convention::kBlender, u, t));
    p.push_back(image_to_direction(Convention::kBlender, u, 1.0 - t));
  }
  for (int i = 0; i < 100; ++i) {  // the seam, within one output texel
    const double u = (rng.next_double() - 0.5) * 2.0 / w;
    p.push_back(image_to_direction(Convention::kBlender, u - std::floor(u), rng.next_double()));
  }
  return p;
}

struct Case {
  int width;
  double elevation;
  double azimuth;  // < -360: on the seam
  std::vector<double> exponents;
  Reader reader = Reader::kBilinear;
  std::vector<double> roughness = {};  // GGX lobes after the Phong ones
};

void check_case(const Case& c) {
  const EnvMap src = synthetic_sun(c.width, c.elevation, c.azimuth);
  const Grid g = grid_of(src);
  const Vec3 sun = sun_direction(src);
  std::vector<Lobe> lobes;
  std::vector<K> kernels;
  for (double n : c.exponents) {
    lobes.push_back(n == 1.0 ? Lobe::diffuse() : Lobe::phong(n));
    kernels.push_back({n, 0.0});
  }
  for (double r : c.roughness) {
    lobes.push_back(Lobe::ggx(r));
    kernels.push_back({1.0 / (r * r * r * r), r * r});
  }
  PrefilterSettings settings;  // the defaults: auto, 0.5%, the check on
  settings.reader = c.reader;
  const std::vector<PrefilteredMap> maps = prefilter(src, lobes, settings);
  for (std::size_t k = 0; k < maps.size(); ++k) {
    const PrefilteredMap& pm = maps[k];
    const K& kern = kernels[k];
    const std::vector<Vec3> probes = dense_probes(pm.map, kern.n, sun);
    std::vector<double> ref(probes.size()), err(probes.size());
    const MapReader read(pm.map, c.reader);  // as the renderer will read the map
    tbb::parallel_for(std::size_t(0), probes.size(), [&](std::size_t i) {
      ref[i] = brute_force(g, kern, probes[i]);
      err[i] = std::fabs(luminance(read.lookup(probes[i])) - ref[i]);
    });
    double peak = 0;
    for (double r : ref) peak = std::max(peak, r);
    for (int y = 0; y < pm.map.height(); ++y)
      for (int x = 0; x < pm.map.width(); ++x) peak = std::max(peak, luminance(pm.map.at(x, y)));
    const double real = *std::max_element(err.begin(), err.end()) / peak;
    const AccuracyReport& r = pm.report;
    EXPECT_EQ(pm.report.reader, c.reader);
    std::printf("[ measured ] %s, %4d wide, sun at %4.1f deg%s: %-11s %-7s %4dx%-4d stated %.4f%% (at %s) model %.4f%% real %.4f%% (%zu probes)\n",
                reader_name(c.reader), c.width, c.elevation, c.azimuth < -360 ? " on the seam" : "", pm.lobe.name().c_str(),
                method_name(r.method), r.width, r.height, 100 * r.measured_max, r.worst_site.c_str(),
                100 * r.expected_error, 100 * real, probes.size());
    EXPECT_LE(real, settings.tolerance) << pm.lobe.name() << " on " << c.width << " wide, sun at " << c.elevation;
    EXPECT_LE(real, 1.5 * r.measured_max) << pm.lobe.name() << " on " << c.width << " wide, sun at "
                                          << c.elevation << ": the check stated " << r.measured_max;
    // The error model (readback_model.h), what the manifest states when the check is off.
    EXPECT_LE(real, 1.5 * r.expected_error) << pm.lobe.name() << " on " << c.width << " wide, sun at "
                                            << c.elevation << ": the model predicted " << r.expected_error;
    EXPECT_TRUE(r.tolerance_met) << r.reason;
  }
}

const std::vector<double> kChain = {1.0, 2.0, 6.35, 20.2, 64.0, 203.0, 645.0, 2048.0};

TEST(AccuracySynthetic, SunOnTheHorizon) { check_case({1024, 0.0, 60.0, kChain}); }
TEST(AccuracySynthetic, SunAt30Degrees) { check_case({1024, 30.0, 60.0, kChain}); }
TEST(AccuracySynthetic, SunAt60DegreesOn2048) { check_case({2048, 60.0, 60.0, {1.0, 6.35, 20.2, 64.0, 645.0}}); }
TEST(AccuracySynthetic, SunAt85Degrees) { check_case({1024, 85.0, 60.0, kChain}); }
TEST(AccuracySynthetic, SunAt89DegreesOn512) { check_case({512, 89.0, 60.0, kChain}); }
TEST(AccuracySynthetic, SunOnTheSeam) { check_case({1024, 10.0, -1000.0, kChain}); }
// The cubic reader (bspline_map.h), read back here by the spline of the file's coefficients:
// its smaller maps, its reach across the poles and the seam.
TEST(AccuracySynthetic, CubicSunAt30Degrees) { check_case({1024, 30.0, 60.0, kChain, Reader::kCubic}); }
TEST(AccuracySynthetic, CubicSunAt85Degrees) { check_case({1024, 85.0, 60.0, kChain, Reader::kCubic}); }
TEST(AccuracySynthetic, CubicSunAt89DegreesOn512) { check_case({512, 89.0, 60.0, kChain, Reader::kCubic}); }
// GGX lobes (the split sum's first factor), whose tails reach the horizon: the brute force
// sums the whole hemisphere.
TEST(AccuracySynthetic, GgxSunAt30Degrees) { check_case({1024, 30.0, 60.0, {}, Reader::kBilinear, {0.1, 0.2, 0.4, 0.7, 1.0}}); }
TEST(AccuracySynthetic, CubicGgxSunAt85Degrees) { check_case({1024, 85.0, 60.0, {}, Reader::kCubic, {0.1, 0.2, 0.4, 0.7, 1.0}}); }
TEST(AccuracySynthetic, CubicGgxSunOnTheSeam) { check_case({512, 10.0, -1000.0, {}, Reader::kCubic, {0.15, 0.3, 0.6}}); }

TEST(AccuracySynthetic, CubicSunOnTheSeam) { check_case({1024, 10.0, -1000.0, kChain, Reader::kCubic}); }
// 4096 wide is measured by bench/accuracy_audit.cpp, not here: its prefilter and brute-force
// sums take over ten minutes on 2 cores.

}  // namespace
}  // namespace ibl
