// Where methods are known to fail, measured: writes a markdown report (docs/stability.md).
//
//   ibl_bench_stability OUT.md EXAMPLES_DIR SUNRISE.exr
//
//  1. The concave open box: plain IBL against secondary rays against the brute-force path
//     tracer (reference_tracer.h), on the box and on the ball inside it.
//  2. The Mandelbulb under small, very bright spots: the spread between seeds against the
//     sub-pixel samples, with and without the specular clamp and tonemapping before
//     averaging, and with secondary rays (Monte Carlo over the spotty map).
//  3. SH ringing: SH9 irradiance (bands 0-2, no spot split) of sunrise.exr against the
//     exact sum, and the same after the sun split (SH9 of the residual + the sun's disk).
//  4. Seams, poles, frames, tiny maps and extreme exponents.
//  5. What "model no more than a scene needs" saves: auto against always-exact at the same
//     output size, time and the memory of the maps.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "ibl/error.h"
#include "prefilter/exact.h"
#include "sphere/frame.h"
#include "light/hybrid.h"
#include "ibl/image_io.h"
#include "ibl/prefilter.h"
#include "ibl/reference_tracer.h"
#include "sphere/rng.h"
#include "sphere/sampling.h"
#include "ibl/scene_file.h"
#include "ibl/sky.h"
#include "ibl/sun.h"
#include "ibl/tracer.h"

namespace {

using namespace ibl;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

void concave_box(FILE* md, const std::string& examples) {
  Scene s = load_scene(examples + "/open_box.json");
  s.camera.width = 160;
  s.camera.height = 90;
  const EnvMap sky = make_sky(512, 256);
  ReferenceSettings rs;
  rs.samples = 512;
  rs.floor_samples = 64;
  const ReferenceResult ref = render_reference(s, sky, rs);
  std::fprintf(md, "## 1. The concave open box\n\n`examples/open_box.json` at 160×90 on the built-in sky, "
                   "against the brute-force path tracer (%d paths per pixel, 3 bounces, %.0f s). "
                   "Mean |L − L_ref| / L_ref of luminance over interior pixels.\n\n"
                   "| method | time | box (walls, inside and out) | ball inside |\n|---|---|---|---|\n",
               rs.samples, ref.seconds);
  struct V { const char* name; bool secondary; bool bent; int k; };
  for (const V& v : {V{"plain IBL (the seed)", false, false, 16}, V{"bent normals", false, true, 32},
                     V{"secondary rays, 16", true, false, 16}, V{"secondary rays, 64", true, false, 64}}) {
    Scene t = s;
    t.render.secondary_rays = v.secondary;
    t.render.bent_normals = v.bent;
    t.render.secondary_samples = v.k;
    t.render.samples = 4;
    LightingOptions lo;
    lo.verify = false;
    const auto t0 = Clock::now();
    const Lighting light = prepare_lighting(sky, t, lo);
    const RenderResult r = render(t, light);
    const double box = region_error(r.linear, ref, 0).relative();
    const double ball = region_error(r.linear, ref, 1).relative();
    std::fprintf(md, "| %s | %.2f s | %.2f%% | %.2f%% |\n", v.name, since(t0), 100 * box, 100 * ball);
    std::fflush(md);
  }
  std::fprintf(md, "\nPlain IBL lights the inner walls and the ball with the whole sky, which the walls "
                   "hide; secondary rays replace the blocked directions by the walls' own shading.\n\n");
}

void spots(FILE* md, const std::string& examples) {
  Scene s = load_scene(examples + "/mandelbulb.json");
  s.camera.width = 64;
  s.camera.height = 36;
  s.floor.enabled = false;
  const EnvMap map = load_envmap(resolve_scene_path(s, s.environment.map)).map;
  LightingOptions lo;
  lo.verify = false;
  const Lighting light = prepare_lighting(map, s, lo);
  std::fprintf(md, "## 2. Small, very bright spots over a Mandelbulb\n\n`examples/mandelbulb.json` at 64×36 "
                   "(`maps/spots.exr`: three single texels 10⁴ times the sky; the brightest is split off "
                   "as the sun: %s). Spread between 8 seeds: the mean over bulb pixels of the standard "
                   "deviation of a pixel's linear luminance, relative to its mean; and of its 8-bit PNG "
                   "value (0-255).\n\n| sub-pixel samples | variant | time | spread, linear | spread, PNG |\n"
                   "|---|---|---|---|---|\n",
               light.has_sun ? "yes" : "no");
  struct V { const char* name; double clamp; bool tm_first; bool secondary; };
  for (int spp : {1, 4, 16}) {
    for (const V& v : {V{"plain", std::numeric_limits<double>::infinity(), false, false},
                       V{"specular clamp 1", 1.0, false, false},
                       V{"tonemap before averaging", std::numeric_limits<double>::infinity(), true, false},
                       V{"secondary rays (8)", std::numeric_limits<double>::infinity(), false, true}}) {
      std::vector<std::vector<double>> lum, png;
      double seconds = 0;
      for (std::uint32_t seed = 1; seed <= 8; ++seed) {
        Scene t = s;
        t.render.samples = spp;
        t.render.specular_clamp = v.clamp;
        t.render.tonemap_before_average = v.tm_first;
        t.render.secondary_rays = v.secondary;
        t.render.secondary_samples = 8;
        t.render.seed = seed;
        const RenderResult r = render(t, light);
        seconds += r.seconds;
        std::vector<double> l, p;
        for (std::size_t i = 0; i < r.linear.size(); ++i) {
          l.push_back(luminance(r.linear[i]));
          p.push_back(0.2126 * r.display[3 * i] + 0.7152 * r.display[3 * i + 1] + 0.0722 * r.display[3 * i + 2]);
        }
        lum.push_back(l);
        png.push_back(p);
      }
      double rel = 0, abs_png = 0;
      int n = 0;
      for (std::size_t i = 0; i < lum[0].size(); ++i) {
        double m = 0, m2 = 0, q = 0, q2 = 0;
        for (std::size_t k = 0; k < lum.size(); ++k) {
          m += lum[k][i];
          m2 += lum[k][i] * lum[k][i];
          q += png[k][i];
          q2 += png[k][i] * png[k][i];
        }
        const double k = static_cast<double>(lum.size());
        m /= k;
        q /= k;
        if (m <= 0.02) continue;  // background and dark gaps
        rel += std::sqrt(std::max(0.0, m2 / k - m * m)) / m;
        abs_png += std::sqrt(std::max(0.0, q2 / k - q * q));
        ++n;
      }
      std::fprintf(md, "| %d | %s | %.2f s | %.2f%% | %.2f |\n", spp, v.name, seconds / 8, 100 * rel / std::max(1, n),
                   abs_png / std::max(1, n));
      std::fflush(md);
    }
  }
  std::fprintf(md, "\nThe prefiltered lookups carry no noise at all; what varies is the sub-pixel position on "
                   "fractal detail, the sun's cone samples, and (with secondary rays) the Monte Carlo over a "
                   "map whose spots the residual still holds.\n\n");
}

void sh_ringing(FILE* md, const std::string& sunrise) {
  const EnvMap map = load_envmap(sunrise).map;
  const SunAnalysis a = analyze_sun(map);
  PrefilterSettings ps;
  ps.method = Method::kSh;
  ps.sh_bands = 2;
  ps.max_spots = 0;  // pure SH9, no spot split
  ps.verify = false;
  ps.width = 64;
  const EnvMap sh9 = prefilter(map, {Lobe::diffuse()}, ps)[0].map;
  const EnvMap sh9_res = prefilter(a.residual, {Lobe::diffuse()}, ps)[0].map;
  // Probes: a Fibonacci sphere of 400 directions; exact E/pi of the input there.
  double peak = 0, err_plain = 0, err_split = 0, mean_plain = 0, mean_split = 0, min_plain = 1e30;
  const int n = 400;
  std::vector<double> exact(n);
  std::vector<Vec3> dirs(n);
  for (int i = 0; i < n; ++i) {
    const double z = 1 - (2 * i + 1.0) / n, r = std::sqrt(1 - z * z), phi = i * 2.399963229728653;
    dirs[i] = Vec3(r * std::cos(phi), r * std::sin(phi), z);
    exact[i] = luminance(convolve_exact_at(map, Lobe::diffuse(), dirs[i]));
    peak = std::max(peak, exact[i]);
  }
  for (int i = 0; i < n; ++i) {
    const double plain = luminance(sh9.lookup(dirs[i]));
    const double split = luminance(sh9_res.lookup(dirs[i])) + luminance(disk_irradiance(a.sun, dirs[i])) / kPi;
    min_plain = std::min(min_plain, plain);
    err_plain = std::max(err_plain, std::abs(plain - exact[i]) / peak);
    err_split = std::max(err_split, std::abs(split - exact[i]) / peak);
    mean_plain += std::abs(plain - exact[i]) / peak / n;
    mean_split += std::abs(split - exact[i]) / peak / n;
  }
  std::fprintf(md, "## 3. SH ringing on a sunny map, and the sun split\n\nDiffuse E/π of `sunrise.exr` (the sun carries "
                   "%.0f%% of the power) at 400 directions against the exact texel sum, relative to the peak.\n\n"
                   "| method | mean error | max error | lowest value |\n|---|---|---|---|\n"
                   "| SH9 (bands 0-2) of the map | %.2f%% | %.2f%% | %.4f (peak %.4f) |\n"
                   "| SH9 of the residual + the sun's disk in closed form | %.3f%% | %.3f%% | — |\n\n",
               100 * luminance(a.sun.irradiance) / luminance(a.input_power), 100 * mean_plain, 100 * err_plain, min_plain, peak,
               100 * mean_split, 100 * err_split);
}

void edges(FILE* md, const std::string& sunrise) {
  std::fprintf(md, "## 4. Seams, poles, frames, tiny maps, extreme exponents\n\n| case | measured |\n|---|---|\n");
  // The seed's frame o1 = normalize(0, -d.z, d.y) against Duff et al. 2017 at d = (+-1, 0, 0).
  for (double sx : {1.0, -1.0}) {
    const Vec3 d(sx, 0, 0);
    const Vec3 o1(0, -d.z, d.y);
    const double len = o1.length();
    const Frame f = make_frame(d);
    const double ortho = std::max({std::abs(f.t.dot(f.b)), std::abs(f.t.dot(f.n)), std::abs(f.b.dot(f.n)),
                                   std::abs(f.t.length() - 1), std::abs(f.b.length() - 1)});
    std::fprintf(md, "| frame at d = (%+.0f, 0, 0) | seed: \\|o1\\| = %g (normalising divides by zero: NaN); Duff 2017: orthonormal to %.1e |\n",
                 sx, len, ortho);
  }
  const EnvMap map = load_envmap(sunrise).map;
  // The seam: bilinear lookups either side of phi = pi, against neighbouring texels' difference.
  double seam = 0, neighbour = 0;
  for (int i = 1; i < 100; ++i) {
    const double theta = kPi * i / 100;
    const double e = 1e-7;
    const Vec3 a(std::sin(theta) * std::cos(kPi - e), std::sin(theta) * std::sin(kPi - e), std::cos(theta));
    const Vec3 b(std::sin(theta) * std::cos(-kPi + e), std::sin(theta) * std::sin(-kPi + e), std::cos(theta));
    seam = std::max(seam, std::abs(luminance(map.lookup(a)) - luminance(map.lookup(b))));
    const Vec3 c(std::sin(theta) * std::cos(kPi - 0.01), std::sin(theta) * std::sin(kPi - 0.01), std::cos(theta));
    neighbour = std::max(neighbour, std::abs(luminance(map.lookup(a)) - luminance(map.lookup(c))));
  }
  std::fprintf(md, "| seam of `sunrise.exr`, bilinear lookups 2e-7 rad apart across φ = ±π | max jump %.2e (0.01 rad apart inside the map: %.2e) |\n",
               seam, neighbour);
  // The poles: lookups at the pole from many meridians give one value.
  double pole_spread = 0;
  for (double z : {1.0, -1.0}) {
    double lo = 1e30, hi = -1e30;
    for (int k = 0; k < 64; ++k) {
      const double phi = kTwoPi * k / 64, r = 1e-9;
      const double v = luminance(map.lookup(Vec3(r * std::cos(phi), r * std::sin(phi), z)));
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
    pole_spread = std::max(pole_spread, hi - lo);
  }
  std::fprintf(md, "| poles of `sunrise.exr`: lookups 1e-9 rad from each pole along 64 meridians | spread %.2e |\n", pole_spread);
  // A 4x2 map: every method against the exact sum.
  EnvMap tiny(4, 2);
  Pcg32 rng(3);
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 4; ++x) tiny.set(x, y, Rgb(rng.next_float() * 4, rng.next_float(), rng.next_float()));
  for (Method m : {Method::kAuto, Method::kExact, Method::kPyramid, Method::kSh}) {
    PrefilterSettings ps;
    ps.method = m;
    const PrefilteredMap pm = prefilter(tiny, {Lobe::diffuse()}, ps)[0];
    std::fprintf(md, "| 4×2 random map, diffuse, `%s` | %dx%d, measured max error %.3f%% of the peak |\n", method_name(m),
                 pm.report.width, pm.report.height, 100 * pm.report.measured_max);
  }
  // Exponents 0 and 1e6 on sunrise.
  for (double n : {0.0, 1e6}) {
    PrefilterSettings ps;
    const auto t0 = Clock::now();
    const PrefilteredMap pm = prefilter(map, {Lobe::phong(n)}, ps)[0];
    std::fprintf(md, "| Phong n = %g on `sunrise.exr`, `auto` | `%s` %dx%d in %.2f s, measured max error %.3f%% of the peak |\n", n,
                 method_name(pm.report.method), pm.report.width, pm.report.height, since(t0), 100 * pm.report.measured_max);
  }
  std::fprintf(md, "\nTwo failures this table exists to show. Phong n = 0 is the uniform hemisphere: its kernel "
                   "is a step at the horizon, so a sun crossing it makes a step in the output that no finite map "
                   "resolves; bilinear read-back errs by up to half the step next to it. n = 10⁶ is narrower "
                   "(0.08°) than a source texel (0.35°): its map is the source itself, and reading a 0.35° sun back "
                   "by bilinear lookup errs by a large fraction of its peak. In both cases `auto` reaches its size "
                   "cap (twice the source width) and reports the error it measured instead of claiming the "
                   "tolerance; doubling the width does not help here, and n = 0 paid 16 s for it (a known "
                   "limit: auto could stop when doubling stops paying).\n\n");
}

void economy(FILE* md, const std::string& sunrise) {
  const EnvMap map = load_envmap(sunrise).map;
  std::fprintf(md, "## 5. Modelling no more than a scene needs\n\nThe five-sphere scene needs diffuse and Phong 8, 32, "
                   "256 of `sunrise.exr`'s residual. `auto` at tolerance 0.5%% against the exact sum at the full "
                   "source size and at `auto`'s own sizes; memory is that of the output maps (float RGB).\n\n"
                   "| method | time | maps' memory | worst measured max error |\n|---|---|---|---|\n");
  const SunAnalysis a = analyze_sun(map);
  const std::vector<Lobe> lobes = {Lobe::diffuse(), Lobe::phong(8), Lobe::phong(32), Lobe::phong(256)};
  PrefilterSettings ps;
  ps.spot_ratio = 64;
  auto t0 = Clock::now();
  const auto maps = prefilter(a.residual, lobes, ps);
  double t_auto = 0, err_auto = 0, mem_auto = 0;
  for (const auto& pm : maps) {
    t_auto += pm.report.seconds;
    err_auto = std::max(err_auto, pm.report.measured_max);
    mem_auto += 12.0 * static_cast<double>(pm.map.texel_count());
  }
  (void)t0;
  std::fprintf(md, "| `auto` (sizes %dx%d … %dx%d) | %.2f s | %.1f MB | %.3f%% |\n", maps.front().report.width,
               maps.front().report.height, maps.back().report.width, maps.back().report.height, t_auto, mem_auto / 1e6,
               100 * err_auto);
  for (bool full : {false, true}) {
    double t = 0, err = 0, mem = 0;
    for (std::size_t i = 0; i < lobes.size(); ++i) {
      PrefilterSettings pe;
      pe.method = Method::kExact;
      pe.width = full ? a.residual.width() : maps[i].report.width;
      const auto pm = prefilter(a.residual, {lobes[i]}, pe)[0];
      t += pm.report.seconds;
      err = std::max(err, pm.report.measured_max);
      mem += 12.0 * static_cast<double>(pm.map.texel_count());
    }
    std::fprintf(md, "| `exact` at %s | %.2f s | %.1f MB | %.3f%% |\n", full ? "the source size 1024×512" : "`auto`'s sizes", t,
                 mem / 1e6, 100 * err);
    std::fflush(md);
  }
  std::fprintf(md, "\n");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s OUT.md EXAMPLES_DIR SUNRISE.exr\n", argv[0]);
    return 2;
  }
  FILE* md = std::fopen(argv[1], "w");
  if (!md) {
    std::fprintf(stderr, "cannot write %s\n", argv[1]);
    return 1;
  }
  try {
    std::fprintf(md, "# Stability where methods fail\n\nMeasured by `ibl_bench_stability` (`scripts/bench.sh`), "
                     "2 cores shared with other work; times are indicative.\n\n");
    concave_box(md, argv[2]);
    spots(md, argv[2]);
    sh_ringing(md, argv[3]);
    edges(md, argv[3]);
    economy(md, argv[3]);
  } catch (const ibl::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    std::fclose(md);
    return 1;
  }
  std::fclose(md);
  std::printf("wrote %s\n", argv[1]);
  return 0;
}
