// The real error of `ibl prefilter`'s maps against the stated one, with probes far denser
// than the accuracy check's and placed where read-back errors are largest.
//
//   ibl_bench_accuracy OUT.csv [--tolerance T] [--probes N] MAP...
//
// MAP is an image file, or synthetic:W:ELEV[:AZIM] (sky_test_map.h: a 0.5-degree sun
// 20,000 times the sky at ELEV degrees of elevation on a W x W/2 map). For each map, every
// lobe of the seven-level chain plus diffuse is prefiltered with the defaults (auto, the
// given tolerance, the check on) and then read back by bilinear lookup at N uniform
// directions plus dense sets at the poles (inside the last rows), along the seam, around the
// 16 brightest source texels (out to three lobe radii) and, for lobes wide enough to have a
// horizon kink (diffuse, low exponents), on the great circle 90 degrees from them. The
// reference is the exact texel sum at each probe (exact.h). One CSV row per map and lobe:
// stated (the manifest's max) against real max, and where the real max was found: a site of
// the check's own kinds (probe_set.h, sixteen times as many) or "dense ..." for the sets above.
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "ibl/error.h"
#include "ibl/image_io.h"
#include "ibl/prefilter.h"
#include "prefilter/exact.h"
#include "prefilter/probe_set.h"
#include "prefilter/readback_model.h"
#include "prefilter/spots.h"
#include "sphere/frame.h"
#include "sphere/rng.h"
#include "sphere/sampling.h"
#include "synthetic_sun.h"

namespace {

using namespace ibl;

struct Probe {
  Vec3 dir;
  const char* where;
};

std::vector<Probe> dense_probes(const EnvMap& src, const EnvMap& out_map, const Lobe& lobe, int uniform,
                                int copies, std::uint32_t seed) {
  std::vector<Probe> out;
  Pcg32 rng(seed, 0x9e3779b9u);
  for (int i = 0; i < uniform; ++i) {
    out.push_back({sample_uniform_sphere(Vec2(rng.next_double(), rng.next_double())), "dense uniform"});
  }
  // The check's own kinds of probe (probe_set.h), `copies` times as many, another seed.
  const ProbeSet check = accuracy_probes(src, out_map, lobe, copies * 256, seed + 1000);
  for (std::size_t i = 0; i < check.size(); ++i) out.push_back({check.dirs[i], probe_site_name(check.sites[i])});
  // Poles: rings between the pole and two source rows below it, where readers differ.
  const double cap = 2.0 * kPi / src.height();
  for (int pole = 0; pole < 2; ++pole) {
    for (int i = 0; i < 400; ++i) {
      const double theta = cap * rng.next_double();
      const double phi = kTwoPi * rng.next_double();
      const double z = pole == 0 ? std::cos(theta) : -std::cos(theta);
      out.push_back({Vec3(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), z), "dense pole"});
    }
  }
  // The seam: within one output texel of it, every latitude (the convention's seam is where
  // the image's x wraps; take it from a texel of the first column).
  const Vec3 first = src.texel_direction(0, src.height() / 2);
  const double seam_phi = std::atan2(first.y, first.x) + 0.5 * kTwoPi / src.width();
  for (int i = 0; i < 400; ++i) {
    const double z = 2.0 * rng.next_double() - 1.0;
    const double phi = seam_phi + (rng.next_double() - 0.5) * 4.0 * kTwoPi / src.width();
    const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
    out.push_back({Vec3(s * std::cos(phi), s * std::sin(phi), z), "dense seam"});
  }
  // Around the brightest source texels, and on their lobe's horizon.
  for (const Vec3& c : brightest_directions(src, 16, 2.0 * kPi / src.height())) {
    const double reach = std::min(kPi, 3.0 * lobe.angular_radius());
    for (int i = 0; i < 300; ++i) {
      out.push_back({sample_uniform_cone(c, 1.0 - std::cos(reach), Vec2(rng.next_double(), rng.next_double())), "dense spot"});
    }
    if (lobe.exponent < 4.0) {
      const Frame f = make_frame(c);
      for (int i = 0; i < 300; ++i) {
        const double phi = kTwoPi * rng.next_double();
        const double t = 0.1 * (rng.next_double() - 0.5);  // within ~3 degrees of it
        const double s = std::sqrt(1.0 - t * t);
        out.push_back({f.to_world(Vec3(s * std::cos(phi), s * std::sin(phi), t)), "dense horizon"});
      }
    }
  }
  return out;
}

struct Row {
  std::string map, lobe, method, where;
  int width = 0, probes = 0, dense = 0;
  double stated = 0, expected = 0, real = 0, seconds = 0, verify_seconds = 0, audit_seconds = 0;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s OUT.csv [--tolerance T] [--probes N] [--copies K] [--lobes diffuse,N,...] [--method M] [--width W] [--bands L] [--worst K] MAP...\n", argv[0]);
    return 2;
  }
  PrefilterSettings settings;
  int uniform = 3000;
  int show_worst = 0;
  int copies = 16;  // --copies K: the check's kinds K times over (fewer for 4096-wide maps)  // --worst K: print the K worst probes and where they lie
  std::vector<std::string> maps;
  std::vector<Lobe> lobes{Lobe::diffuse()};
  for (double n : {2.0, 6.35, 20.2, 64.0, 203.0, 645.0, 2048.0}) lobes.push_back(Lobe::phong(n));
  for (int i = 2; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--tolerance") && i + 1 < argc) {
      settings.tolerance = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--probes") && i + 1 < argc) {
      uniform = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--method") && i + 1 < argc) {
      settings.method = parse_method(argv[++i]);
    } else if (!std::strcmp(argv[i], "--width") && i + 1 < argc) {
      settings.width = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--level") && i + 1 < argc) {
      settings.source_level = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--bands") && i + 1 < argc) {
      settings.sh_bands = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--copies") && i + 1 < argc) {
      copies = std::max(1, std::atoi(argv[++i]));
    } else if (!std::strcmp(argv[i], "--worst") && i + 1 < argc) {
      show_worst = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--max-spots") && i + 1 < argc) {
      settings.max_spots = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--lobes") && i + 1 < argc) {
      lobes.clear();
      std::string list = argv[++i];
      for (std::size_t at = 0; at <= list.size();) {
        const std::size_t comma = std::min(list.find(',', at), list.size());
        const std::string item = list.substr(at, comma - at);
        lobes.push_back(item == "diffuse" ? Lobe::diffuse() : Lobe::phong(std::atof(item.c_str())));
        at = comma + 1;
      }
    } else {
      maps.push_back(argv[i]);
    }
  }
  std::FILE* csv = std::fopen(argv[1], "w");
  if (!csv) {
    std::fprintf(stderr, "cannot write %s\n", argv[1]);
    return 1;
  }
  std::fprintf(csv, "map,source_width,lobe,method,width,probes,stated_max,expected_max,real_max,real_over_stated,worst_at,worst_cos_to_brightest,worst_polar_deg,model_spots,model_rest,concentration,dense_probes,seconds,verify_seconds\n");
  try {
    for (const std::string& name : maps) {
      const EnvMap src = name.rfind("synthetic:", 0) == 0 ? synthetic_sun_map(name) : load_envmap(name).map;
      const auto t0 = std::chrono::steady_clock::now();
      const std::vector<PrefilteredMap> out = prefilter(src, lobes, settings);
      const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const LuminanceTable table(src, settings.neglect);
      // The error model's parts (readback_model.h), from the same split the prefilter makes.
      const SpotSplit split =
          split_spots(src, settings.max_spots >= 0 ? settings.max_spots : default_spot_cap(src), settings.spot_ratio);
      const ReadbackModel model = make_readback_model(split.residual, split);
      for (const PrefilteredMap& pm : out) {
        std::vector<Probe> probes = dense_probes(src, pm.map, pm.lobe, uniform, copies, 7);
        // And the check's own worst, summed again here: the real error is at least that.
        if (pm.report.verified) probes.push_back({pm.report.worst_direction, "check's worst"});
        std::vector<double> ref(probes.size()), err(probes.size());
        tbb::parallel_for(std::size_t(0), probes.size(), [&](std::size_t i) {
          ref[i] = convolve_exact_luminance_at(table, pm.lobe, probes[i].dir);
          err[i] = std::fabs(luminance(pm.map.lookup(probes[i].dir)) - ref[i]);
        });
        double peak = pm.report.peak;
        for (double r : ref) peak = std::max(peak, r);
        std::size_t worst = 0;
        for (std::size_t i = 0; i < err.size(); ++i) if (err[i] > err[worst]) worst = i;
        const double real = peak > 0 ? err[worst] / peak : 0;
        const AccuracyReport& r = pm.report;
        // Where the worst probe lies: its cosine to the brightest source texel (0 on that
        // texel's horizon) and its polar angle.
        const std::vector<Vec3> top = brightest_directions(src, 1, 0.0);
        const Vec3& wd = probes[worst].dir;
        const double worst_cos = top.empty() ? 0.0 : wd.dot(top[0]);
        const double worst_polar = std::acos(std::clamp(wd.z, -1.0, 1.0)) * 180.0 / kPi;
        const ReadbackPrediction parts = predict_readback(model, pm.lobe, r.width, r.peak);
        std::fprintf(csv, "%s,%d,%s,%s,%d,%d,%.6g,%.6g,%.6g,%.4g,%s,%.5f,%.3f,%.6g,%.6g,%.4f,%zu,%.4f,%.4f\n", name.c_str(),
                     src.width(), pm.lobe.name().c_str(), method_name(r.method), r.width, r.probes,
                     r.measured_max, r.expected_error, real, r.measured_max > 0 ? real / r.measured_max : 0.0,
                     probes[worst].where, worst_cos, worst_polar, parts.spots, parts.rest, parts.concentration, probes.size(), r.seconds, r.verify_seconds);
        std::printf("%-28s %-11s %-8s w=%-5d stated %.4f%% model %.4f%% real %.4f%% (%s)%s\n", name.c_str(),
                    pm.lobe.name().c_str(), method_name(r.method), r.width, 100 * r.measured_max,
                    100 * r.expected_error, 100 * real, probes[worst].where, real > settings.tolerance ? "  OVER" : "");
        if (show_worst > 0) {
          // Where the worst probes lie against the model's clusters: the angle to the nearest
          // one and the smallest |cos| to any (0 on a cluster's horizon), with its share c_i.
          const std::vector<PointSource> clusters =
              spot_clusters(model.spots, src.width(), src.height(), src.convention(),
                           pm.lobe.exponent < 4.0 ? 2.0 * kTwoPi / r.width : 0.5 * pm.lobe.angular_radius(), 8);
          std::vector<std::size_t> order(err.size());
          for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
          const std::size_t k = std::min(order.size(), static_cast<std::size_t>(show_worst));
          std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(k), order.end(),
                            [&](std::size_t a, std::size_t b) { return err[a] > err[b]; });
          std::vector<PointMap> points;
          for (const PointSource& c : clusters) points.emplace_back(pm.lobe, src.convention(), r.width, r.width / 2, c.dir);
          for (std::size_t j = 0; j < k; ++j) {
            const Vec3& d = probes[order[j]].dir;
            double spot_err = 0;  // the clusters' signed read-back error summed, / peak
            for (std::size_t c = 0; c < clusters.size(); ++c) {
              spot_err += clusters[c].power * pm.lobe.kernel(1.0) * (points[c].read(d) - points[c].exact(d));
            }
            double near = -2, horizon = 2;
            int near_i = -1, hor_i = -1;
            for (std::size_t c = 0; c < clusters.size(); ++c) {
              const double t = d.dot(clusters[c].dir);
              if (t > near) { near = t; near_i = static_cast<int>(c); }
              if (std::fabs(t) < horizon) { horizon = std::fabs(t); hor_i = static_cast<int>(c); }
            }
            std::printf("    %-14s err %.4f%% polar %7.3f azim %8.3f  nearest cluster %d at %.2f deg, horizon of %d |cos| %.4f spots' read-back %.4f%%\n",
                        probes[order[j]].where, 100 * err[order[j]] / peak,
                        std::acos(std::clamp(d.z, -1.0, 1.0)) * 180.0 / kPi, std::atan2(d.y, d.x) * 180.0 / kPi,
                        near_i, std::acos(std::clamp(near, -1.0, 1.0)) * 180.0 / kPi, hor_i, horizon, 100 * spot_err / peak);
          }
          for (std::size_t c = 0; c < clusters.size(); ++c) {
            const Vec3& d = clusters[c].dir;
            std::printf("    cluster %zu: polar %7.3f azim %8.3f power %.4g\n", c,
                        std::acos(std::clamp(d.z, -1.0, 1.0)) * 180.0 / kPi, std::atan2(d.y, d.x) * 180.0 / kPi,
                        clusters[c].power);
          }
        }
        std::fflush(stdout);
        std::fflush(csv);  // a long audit stopped early keeps its rows
      }
      std::printf("%s: prefilter with check %.2f s\n", name.c_str(), total);
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  std::fclose(csv);
  return 0;
}
