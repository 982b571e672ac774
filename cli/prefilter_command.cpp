// `ibl prefilter MAP -o DIR`: the diffuse map, Phong maps and a manifest.
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <sstream>

#include "commands.h"
#include "ibl/content_hash.h"
#include "ibl/error.h"
#include "ibl/lobe.h"
#include "ibl/prefilter.h"
#include "ibl/prefilter_set.h"
#include "map_options.h"
#include "output_files.h"
#include "progress_bar.h"

namespace ibl_cli {

namespace {

// "1,4,16,64,256,1024,4096,mirror": the default chain, as --exponents takes it.
std::string default_exponent_list() {
  std::string list;
  for (double n : ibl::default_phong_exponents()) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g,", n);
    list += buf;
  }
  return list + "mirror";
}

struct PrefilterArgs {
  std::string source;
  std::string convention;
  std::string output;
  std::string exponents = default_exponent_list();
  std::string roughness;
  std::string method = "auto";
  std::string reader = "bilinear";
  bool force = false;
  bool reuse = false;
  bool no_verify = false;
  bool half = false;
  ibl::PrefilterSettings settings;
  MapSourceOptions map;
};

// Diffuse, then the Phong lobes of --exponents ("none" for none), then the GGX lobes of
// --roughness.
std::vector<ibl::Lobe> parse_lobes(const std::string& list, const std::string& roughness) {
  std::vector<ibl::Lobe> lobes{ibl::Lobe::diffuse()};
  std::stringstream ss(list == "none" ? std::string() : list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    if (item == "mirror") {
      lobes.push_back(ibl::Lobe::mirror());
      continue;
    }
    char* end = nullptr;
    const double n = std::strtod(item.c_str(), &end);
    if (end == item.c_str() || *end != '\0') {
      throw ibl::Error(ibl::ErrorCode::kInvalidArgument,
                       "--exponents: '" + item + "' is not a number or 'mirror'");
    }
    try {
      lobes.push_back(ibl::Lobe::phong(n));
    } catch (const ibl::Error& e) {
      throw ibl::Error(e.code(), std::string("--exponents: ") + e.what());
    }
  }
  std::stringstream rs(roughness);
  while (std::getline(rs, item, ',')) {
    if (item.empty()) continue;
    char* end = nullptr;
    const double r = std::strtod(item.c_str(), &end);
    if (end == item.c_str() || *end != '\0') {
      throw ibl::Error(ibl::ErrorCode::kInvalidArgument, "--roughness: '" + item + "' is not a number");
    }
    try {
      lobes.push_back(ibl::Lobe::ggx(r));
    } catch (const ibl::Error& e) {
      throw ibl::Error(e.code(), std::string("--roughness: ") + e.what());
    }
  }
  return lobes;
}

void run_prefilter(PrefilterArgs& a) {
  MapSourceOptions opt = a.map;
  opt.load.convention = ibl::parse_convention(a.convention);
  a.settings.method = ibl::parse_method(a.method);
  a.settings.reader = ibl::parse_reader(a.reader);
  a.settings.verify = !a.no_verify;
  a.settings.max_pixels = opt.load.max_pixels;  // the same budget for the maps it writes
  const std::vector<ibl::Lobe> lobes = parse_lobes(a.exponents, a.roughness);

  ibl::LoadedMap loaded = load_map_source(a.source, opt);
  for (const std::string& w : loaded.report.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  ibl::PrefilterSource source;
  source.path = a.source;
  source.hash = a.source == kBuiltinSky ? ibl::map_content_hash(loaded.map)
                                        : ibl::file_content_hash(a.source);
  source.width = loaded.map.width();
  source.height = loaded.map.height();
  ibl::PrefilterFolderOptions fo;
  fo.reuse = a.reuse;
  fo.read_reused = false;
  fo.overwrite = a.force;
  fo.pixel_type = a.half ? ibl::PixelType::kHalf : ibl::PixelType::kFloat;
  ibl::PrefilterFolderResult result;
  with_force_hint([&] {
    ProgressBar bar("prefilter");
    result = ibl::prefilter_into_folder(std::move(loaded.map), lobes, a.settings, a.output, source, fo, bar.callback());
  });
  const std::vector<ibl::PrefilteredMap>& maps = result.maps;

  double total_seconds = 0;
  for (const ibl::PrefilteredMap& m : maps) {
    const ibl::AccuracyReport& r = m.report;
    const bool reused = result.reused[static_cast<std::size_t>(&m - maps.data())];
    if (reused) {
      std::printf("%-12s %4dx%-4d reused (made from the same input)\n", m.lobe.name().c_str(), r.width, r.height);
      continue;
    }
    total_seconds += r.seconds;
    if (r.verified) {
      std::printf("%-12s %4dx%-4d %-8s %.2f ms  error mean %.3f%% max %.3f%% of peak, worst at %s of %d probes (expected <= %.3f%%)\n",
                  m.lobe.name().c_str(), r.width, r.height, ibl::method_name(r.method),
                  r.seconds * 1e3, 100 * r.measured_mean, 100 * r.measured_max,
                  r.worst_site.empty() ? "?" : r.worst_site.c_str(), r.probes, 100 * r.expected_error);
    } else {
      std::printf("%-12s %4dx%-4d %-8s %.2f ms  (expected error <= %.3f%% of peak)\n",
                  m.lobe.name().c_str(), r.width, r.height, ibl::method_name(r.method),
                  r.seconds * 1e3, 100 * r.expected_error);
    }
  }
  for (const ibl::PrefilteredMap& m : maps) {
    if (!m.report.tolerance_met) {
      const std::string& why = m.report.reason;
      const std::size_t at = why.rfind("; the tolerance");
      std::fprintf(stderr, "warning: %s: %s\n", m.lobe.name().c_str(),
                   at == std::string::npos ? "the tolerance is not met" : why.substr(at + 2).c_str());
    }
  }
  std::printf("wrote %zu maps and %s in %.3f s (without the accuracy check)\n", result.made_count(),
              ibl::prefilter_manifest_path(a.output).c_str(), total_seconds);
}

}  // namespace

void add_prefilter_command(CLI::App& app) {
  auto args = std::make_shared<PrefilterArgs>();
  CLI::App* cmd = app.add_subcommand("prefilter", "Write diffuse, Phong and GGX maps with an accuracy report");
  cmd->add_option("map", args->source, "An .hdr/.exr/LDR file, or builtin:sky")->required();
  cmd->add_option("-o,--output", args->output, "Output folder")->required();
  cmd->add_option("--exponents", args->exponents, "Phong exponents (and 'mirror'), comma separated; 'none' for none")
      ->default_val(args->exponents);
  cmd->add_option("--roughness", args->roughness,
                  "GGX roughness levels (Principled BSDF roughness, 0.02-1), comma separated: the split sum's "
                  "prefiltered radiance, n = v = r (Karis 2013)");
  cmd->add_option("--method", args->method, "auto, exact, pyramid, sh or sampled")->default_val("auto");
  cmd->add_option("--reader", args->reader,
                  "How the maps will be read: bilinear (samples; POV-Ray, the tracer, Blender's Environment "
                  "Texture), or cubic (B-spline coefficients with the rows across the poles, for Blender's "
                  "'Cubic' interpolation as the addon's node group reads them: the same error at 4-64x fewer texels)")
      ->default_val("bilinear")
      ->check(CLI::IsMember({"bilinear", "cubic"}));
  cmd->add_option("--tolerance", args->settings.tolerance, "Largest error as a fraction of the peak")
      ->default_val(0.005)
      ->check(CLI::Range(1e-6, 1.0));
  cmd->add_option("--width", args->settings.width, "Output width (0 = from the tolerance)")
      ->default_val(0)
      ->check(CLI::Range(0, 65536));
  cmd->add_option("--max-work", args->settings.max_work,
                  "Refuse maps whose texel sums are estimated above this many multiply-adds in all (1e12 is about 6 minutes on 2 cores)")
      ->default_val(args->settings.max_work)
      ->check(CLI::PositiveNumber);
  cmd->add_option("--samples", args->settings.samples, "Samples per texel for sampled")
      ->default_val(256)
      ->check(CLI::Range(2, 1 << 20));
  cmd->add_option("--probes", args->settings.probes, "Probe directions for the accuracy check")
      ->default_val(256)
      ->check(CLI::Range(1, 100000));
  cmd->add_flag("--no-verify", args->no_verify, "Skip the accuracy check against the exact sum");
  cmd->add_flag("--half", args->half, "Write half-float EXR");
  cmd->add_flag("--force", args->force, "Replace existing outputs");
  cmd->add_flag("--reuse", args->reuse,
                "Keep the maps already in the folder that were made from this input at this tolerance or tighter");
  add_map_options(*cmd, args->map, args->convention);
  cmd->callback([args] { run_prefilter(*args); });
}

}  // namespace ibl_cli
