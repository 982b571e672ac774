// The split sum's own error, by n.v: how far the product of a prefiltered map and the
// directional albedo (Karis 2013) is from the full GGX integral of the same map, with no
// map or read-back error in it (both are exact texel sums of one source).
//
//   ibl_bench_splitsum OUT.csv [--width W] [--pairs N] MAP...
//
// For each map (box-filtered to W x W/2, default 512), each roughness of 0.1, 0.2, ..., 1 and
// each n.v bin [0, 0.1), [0.1, 0.2), ..., [0.9, 1], N pairs (n, v) (default 24): n uniform on
// the sphere, v at n.v uniform in the bin and a uniform azimuth about n. Then
//   full(F0)  = sum over texels of L(l) int_texel f(l, v) (n.l) dl,   f = D G2 F / (4 n.l n.v)
//               (ggx.h: Cycles' BRDF from Blender 4.0), F = F0 + (1 - F0)(1 - v.h)^5, split
//               into its F0 and its 1 parts; each part divided by its own sum for L = 1 and
//               multiplied by the quadrature's A or B (dfg.h), so a constant map is exact in
//               both (as exact.h normalises the kernel by its discrete sum). Texels within 16
//               lobe radii of the mirror direction are sub-sampled (m x m, m = 4 texels per
//               radius), the rest taken at their centres.
//   split(F0) = Lpre(d) (F0 A + B), Lpre the exact GGX prefiltered radiance (exact.h) at the
//               fetch direction d: the mirror direction r = 2 (n.v) n - v ("reflect"), or
//               Frostbite's dominant direction (Lagarde & de Rousiers 2014, section 4.9.3:
//               d = lerp(n, r, s (sqrt(s) + alpha)), s = 1 - alpha) ("frostbite").
// Luminance only. One CSV row per pair: the map, roughness, n.v, the full integral's F0 and 1
// parts, A and B, and Lpre at Frostbite's direction and at lerp(n, r, lambda) for lambda = 0,
// 0.1, ..., 1, from which scripts/splitsum_table.py makes the tables, fits a fetch direction
// on half the maps and measures it on the other half.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "ibl/dfg.h"
#include "ibl/error.h"
#include "ibl/ggx.h"
#include "ibl/image_io.h"
#include "ibl/lobe.h"
#include "prefilter/exact.h"
#include "prefilter/pyramid.h"
#include "sphere/frame.h"
#include "sphere/rng.h"
#include "sphere/sampling.h"

namespace {

using namespace ibl;

struct Texels {
  int w = 0, h = 0;
  std::vector<Vec3> dir;
  std::vector<double> lum, omega;
};

Texels texels_of(const EnvMap& m) {
  Texels t;
  t.w = m.width();
  t.h = m.height();
  for (int y = 0; y < t.h; ++y)
    for (int x = 0; x < t.w; ++x) {
      t.dir.push_back(m.texel_direction(x, y));
      t.lum.push_back(luminance(m.at(x, y)));
      t.omega.push_back(m.texel_solid_angle(y));
    }
  return t;
}

struct Full {
  double a = 0, b = 0;  // the F0 and the 1 parts
};

// The full integral's two parts at (n, v), normalised as described at the top.
Full full_integral(const EnvMap& m, const Texels& t, double alpha, double radius, const Vec3& n, const Vec3& v,
                   const DirectionalAlbedo& ab) {
  const Vec3 r = n * (2.0 * n.dot(v)) - v;
  const double texel = kPi / t.h;
  const int sub = std::clamp(static_cast<int>(std::ceil(4.0 * texel / radius)), 1, 8);
  const double near = std::cos(std::min(kPi, 16.0 * radius));
  double ia = 0, ib = 0, wa = 0, wb = 0;
  std::vector<std::pair<Vec3, double>> pts;  // a texel's sub-samples (reused)
  const auto add = [&](const Vec3& l, double lum, double w) {
    const double nl = n.dot(l);
    if (nl <= 0.0) return;
    const double f = ggx_brdf_no_fresnel(alpha, n, l, v) * nl * w;
    if (f <= 0.0) return;
    const Vec3 h = (l + v).normalized();
    const double c = 1.0 - std::clamp(v.dot(h), 0.0, 1.0);
    const double fc = c * c * c * c * c;
    ia += lum * f * (1.0 - fc);
    ib += lum * f * fc;
    wa += f * (1.0 - fc);
    wb += f * fc;
  };
  for (int y = 0; y < t.h; ++y) {
    for (int x = 0; x < t.w; ++x) {
      const std::size_t k = static_cast<std::size_t>(y) * t.w + x;
      const Vec3& d = t.dir[k];
      if (n.dot(d) < -2.0 * texel) continue;
      if (sub == 1 || d.dot(r) < near) {
        add(d, t.lum[k], t.omega[k]);
        continue;
      }
      // m x m sub-samples of the texel, weighted by their sin(theta) (solid angle).
      double st_sum = 0;
      pts.clear();
      for (int i = 0; i < sub; ++i) {
        for (int j = 0; j < sub; ++j) {
          const double u = (x + (j + 0.5) / sub) / t.w, vv = (y + (i + 0.5) / sub) / t.h;
          const Vec3 l = image_to_direction(m.convention(), u, vv);
          const double st = std::sin(kPi * vv);
          pts.emplace_back(l, st);
          st_sum += st;
        }
      }
      for (const auto& p : pts) add(p.first, t.lum[k], t.omega[k] * p.second / st_sum);
    }
  }
  Full out;
  out.a = wa > 0.0 ? ia / wa * ab.scale : 0.0;
  out.b = wb > 0.0 ? ib / wb * ab.bias : 0.0;
  return out;
}

Vec3 frostbite_direction(const Vec3& n, const Vec3& r, double alpha) {
  const double s = 1.0 - alpha;
  const double f = s * (std::sqrt(s) + alpha);
  return (n * (1.0 - f) + r * f).normalized();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s OUT.csv [--width W] [--pairs N] MAP...\n", argv[0]);
    return 2;
  }
  const std::string out_path = argv[1];
  int width = 512, pairs = 24;
  std::vector<std::string> maps;
  for (int i = 2; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--width") && i + 1 < argc) width = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--pairs") && i + 1 < argc) pairs = std::atoi(argv[++i]);
    else maps.push_back(argv[i]);
  }
  FILE* out = std::fopen(out_path.c_str(), "w");
  if (!out) {
    std::fprintf(stderr, "cannot write %s\n", out_path.c_str());
    return 1;
  }
  std::fprintf(out, "map,roughness,nv,full_a,full_b,A,B,pre_frostbite");
  for (int k = 0; k <= 10; ++k) std::fprintf(out, ",pre_lerp_%d", k);
  std::fprintf(out, "\n");
  const std::vector<double> roughness{0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0};
  try {
    for (const std::string& path : maps) {
      LoadOptions lo;
      EnvMap src = load_envmap(path, lo).map;
      for (const EnvMap& level : coarser_levels(src, 4)) {
        if (level.width() == width) {
          src = level;
          break;
        }
      }
      const Texels t = texels_of(src);
      const std::string name = path.substr(path.find_last_of('/') + 1);
      for (double rough : roughness) {
        const double alpha = rough * rough;
        const Lobe lobe = Lobe::ggx(rough);
        const double radius = lobe.angular_radius();
        for (int bin = 0; bin < 10; ++bin) {
          // The pairs, drawn first so every run draws the same.
          Pcg32 rng(static_cast<std::uint64_t>(1000 * rough) * 16 + bin, 5);
          std::vector<Vec3> ns, vs;
          for (int p = 0; p < pairs; ++p) {
            const Vec3 n = sample_uniform_sphere(Vec2(rng.next_double(), rng.next_double()));
            const double mu = std::max(1e-3, (bin + rng.next_double()) / 10.0);
            const double phi = kTwoPi * rng.next_double();
            const Frame f = make_frame(n);
            const double s = std::sqrt(std::max(0.0, 1.0 - mu * mu));
            ns.push_back(n);
            vs.push_back(f.to_world(Vec3(s * std::cos(phi), s * std::sin(phi), mu)));
          }
          std::vector<std::string> lines(static_cast<std::size_t>(pairs));
          tbb::parallel_for(0, pairs, [&](int p) {
            const Vec3& n = ns[static_cast<std::size_t>(p)];
            const Vec3& v = vs[static_cast<std::size_t>(p)];
            const double mu = n.dot(v);
            const DirectionalAlbedo ab = ggx_directional_albedo(mu, rough);
            const Full full = full_integral(src, t, alpha, radius, n, v, ab);
            const Vec3 r = n * (2.0 * mu) - v;
            char buf[128];
            std::snprintf(buf, sizeof buf, "%s,%.1f,%.6f,%.8g,%.8g,%.8g,%.8g", name.c_str(), rough, mu, full.a, full.b,
                          ab.scale, ab.bias);
            std::string line = buf;
            // The prefiltered radiance at Frostbite's direction, then at lerp(n, r, lambda) for
            // lambda = 0, 0.1, ..., 1 (1: the mirror direction).
            std::snprintf(buf, sizeof buf, ",%.8g", luminance(convolve_exact_at(src, lobe, frostbite_direction(n, r, alpha))));
            line += buf;
            for (int k = 0; k <= 10; ++k) {
              const double lambda = k / 10.0;
              const Vec3 d = (n * (1.0 - lambda) + r * lambda).normalized();
              std::snprintf(buf, sizeof buf, ",%.8g", luminance(convolve_exact_at(src, lobe, d)));
              line += buf;
            }
            lines[static_cast<std::size_t>(p)] = line;
          });
          for (const std::string& l : lines) std::fprintf(out, "%s\n", l.c_str());
          std::fflush(out);
        }
        std::fprintf(stderr, "%s roughness %.1f done\n", name.c_str(), rough);
      }
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  std::fclose(out);
  return 0;
}
