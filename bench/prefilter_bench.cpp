// Speed against accuracy of every prefilter method and setting on a set of maps.
//
//   ibl_bench_prefilter [--ggx] OUT.csv MAP...
//
// For each map, lobe (diffuse and Phong n = 2, 6.35, 20.2, 64, 203, 645, 2048; with --ggx
// the GGX chain of roughness 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1 instead, cubic reader) and
// method/setting: the time to make the map (without the check) and its error against the
// exact texel sum, read back by bilinear (GGX: cubic) lookup at 256 probe directions (half uniform, half
// around the brightest texels), as mean and max relative to the peak. One CSV row each;
// scripts/chart_prefilter.py draws the chart.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "ibl/error.h"
#include "ibl/image_io.h"
#include "ibl/prefilter.h"

namespace {

struct Config {
  std::string label;
  ibl::PrefilterSettings settings;
};

std::vector<Config> configs(bool ggx) {
  std::vector<Config> out;
  auto add = [&](const std::string& label, ibl::Method m, double tol, int width, int samples) {
    Config c;
    c.label = label;
    c.settings.method = m;
    c.settings.tolerance = tol;
    c.settings.width = width;
    c.settings.samples = samples;
    // GGX 0.1's peak is Phong 10^4's, five times sharper than the Phong chain's sharpest: its
    // maps are read back by the cubic B-spline and may be twice the source's width.
    c.settings.max_width = ggx ? 2048 : 1024;
    if (ggx) c.settings.reader = ibl::Reader::kCubic;
    c.settings.probes = 256;
    out.push_back(c);
  };
  for (double tol : {0.02, 0.01, 0.005}) {
    char label[64];
    std::snprintf(label, sizeof label, "auto tol %.2f%%", tol * 100);
    add(label, ibl::Method::kAuto, tol, 0, 256);
  }
  // GGX's tail makes an exact sum cover the hemisphere: only the smallest width for it.
  for (int w : {64, 128}) {
    if (!ggx || w == 64) add("exact " + std::to_string(w), ibl::Method::kExact, 0.005, w, 256);
  }
  for (int w : {128, 256, 512}) add("pyramid " + std::to_string(w), ibl::Method::kPyramid, 0.005, w, 256);
  for (int spp : {64, 256}) add("sampled " + std::to_string(spp) + " spp", ibl::Method::kSampled, 0.01, 128, spp);
  for (double tol : {0.01, 0.005}) {
    char label[64];
    std::snprintf(label, sizeof label, "sh tol %.2f%%", tol * 100);
    add(label, ibl::Method::kSh, tol, 0, 256);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  const bool ggx = argc > 1 && std::string(argv[1]) == "--ggx";
  if (ggx) {
    --argc;
    ++argv;
  }
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s [--ggx] OUT.csv MAP...\n", argv[0]);
    return 2;
  }
  const std::string csv_path = argv[1];
  if (std::filesystem::exists(csv_path)) {  // never replace a user's file
    std::fprintf(stderr, "%s exists; not replacing it\n", csv_path.c_str());
    return 1;
  }
  std::FILE* csv = std::fopen(csv_path.c_str(), "w");
  if (!csv) {
    std::fprintf(stderr, "cannot write %s\n", csv_path.c_str());
    return 1;
  }
  std::fprintf(csv, "map,lobe,exponent,config,method,width,source_width,seconds,mean_error,max_error,expected_error,probes\n");
  std::vector<ibl::Lobe> lobes;
  if (ggx) {
    for (double r : {0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0}) lobes.push_back(ibl::Lobe::ggx(r));
  } else {
    lobes.push_back(ibl::Lobe::diffuse());
    for (double n : {2.0, 6.35, 20.2, 64.0, 203.0, 645.0, 2048.0}) lobes.push_back(ibl::Lobe::phong(n));
  }
  for (int i = 2; i < argc; ++i) {
    ibl::LoadOptions lo;
    ibl::EnvMap map;
    try {
      map = ibl::load_envmap(argv[i], lo).map;
    } catch (const ibl::Error& e) {
      std::fprintf(stderr, "skipping %s: %s\n", argv[i], e.what());
      continue;
    }
    const std::string name = std::filesystem::path(argv[i]).stem().string();
    for (const Config& c : configs(ggx)) {
      for (const ibl::Lobe& lobe : lobes) {
        try {
          const ibl::PrefilteredMap pm = ibl::prefilter(map, {lobe}, c.settings).front();
          const ibl::AccuracyReport& r = pm.report;
          std::fprintf(csv, "%s,%s,%g,%s,%s,%d,%d,%.6f,%.6g,%.6g,%.6g,%d\n", name.c_str(),
                       lobe.name().c_str(), lobe.exponent, c.label.c_str(), ibl::method_name(r.method),
                       r.width, r.source_width, r.seconds, r.measured_mean, r.measured_max,
                       r.expected_error, r.probes);
          std::fflush(csv);
          std::fprintf(stderr, "%-10s %-12s %-16s %5d  %8.1f ms  mean %.3f%%  max %.3f%%\n", name.c_str(),
                       lobe.name().c_str(), c.label.c_str(), r.width, r.seconds * 1e3,
                       100 * r.measured_mean, 100 * r.measured_max);
        } catch (const ibl::Error& e) {
          std::fprintf(stderr, "%s %s %s: %s\n", name.c_str(), lobe.name().c_str(), c.label.c_str(), e.what());
        }
      }
    }
  }
  std::fclose(csv);
  return 0;
}
