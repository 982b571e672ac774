// `ibl info MAP`: what a map holds, and whether it loaded cleanly.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "ibl/stats.h"
#include "map_options.h"

namespace ibl_cli {

namespace {

struct InfoArgs {
  std::string source;
  std::string convention;
  bool json = false;
  MapSourceOptions map;
};

nlohmann::json rgb_json(const ibl::Rgb& c) { return {c.x, c.y, c.z}; }

void run_info(const InfoArgs& args) {
  MapSourceOptions opt = args.map;
  opt.load.convention = ibl::parse_convention(args.convention);
  const auto t0 = std::chrono::steady_clock::now();
  const ibl::LoadedMap loaded = load_map_source(args.source, opt);
  const ibl::MapStats s = ibl::compute_stats(loaded.map);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  const ibl::Vec3 d = s.brightest_direction;
  const double azimuth = std::atan2(d.y, d.x) * 180.0 / ibl::kPi;
  const double elevation = std::asin(std::clamp(d.z, -1.0, 1.0)) * 180.0 / ibl::kPi;
  const ibl::LoadReport& r = loaded.report;

  if (args.json) {
    nlohmann::json j;
    j["file"] = r.path;
    j["width"] = loaded.map.width();
    j["height"] = loaded.map.height();
    j["format"] = r.format;
    j["pixel_type"] = r.pixel_type;
    j["channels"] = r.source_channels;
    j["srgb_decoded"] = r.srgb_decoded;
    j["convention"] = ibl::convention_name(loaded.map.convention());
    j["min"] = rgb_json(s.min);
    j["max"] = rgb_json(s.max);
    j["mean"] = rgb_json(s.mean);
    j["power"] = rgb_json(s.power);
    j["nonfinite_replaced"] = r.nonfinite_count;
    j["negative_clamped"] = r.negative_count;
    j["brightest"] = {{"texel", {s.brightest_x, s.brightest_y}},
                      {"luminance", s.peak_luminance},
                      {"direction", {d.x, d.y, d.z}},
                      {"azimuth_deg", azimuth},
                      {"elevation_deg", elevation}};
    j["warnings"] = r.warnings;
    j["seconds"] = ms / 1000.0;
    std::cout << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
    return;
  }
  std::printf("file:        %s\n", r.path.c_str());
  std::printf("size:        %d x %d%s\n", loaded.map.width(), loaded.map.height(),
              loaded.map.width() == 2 * loaded.map.height() ? " (2:1)" : " (not 2:1)");
  std::printf("format:      %s, %s, %d channel%s%s\n", r.format.c_str(), r.pixel_type.c_str(),
              r.source_channels, r.source_channels == 1 ? "" : "s",
              r.srgb_decoded ? ", sRGB decoded to linear" : "");
  std::printf("convention:  %s\n", ibl::convention_name(loaded.map.convention()));
  std::printf("radiance:    min (%.6g, %.6g, %.6g)  max (%.6g, %.6g, %.6g)\n", s.min.x, s.min.y,
              s.min.z, s.max.x, s.max.y, s.max.z);
  std::printf("             mean over the sphere (%.6g, %.6g, %.6g)\n", s.mean.x, s.mean.y, s.mean.z);
  std::printf("power:       integral of L dw = (%.6g, %.6g, %.6g)\n", s.power.x, s.power.y, s.power.z);
  std::printf("cleaned:     %lld NaN/Inf replaced, %lld negative clamped\n",
              static_cast<long long>(r.nonfinite_count), static_cast<long long>(r.negative_count));
  std::printf("brightest:   texel (%d, %d), luminance %.6g, direction (%.5f, %.5f, %.5f)\n",
              s.brightest_x, s.brightest_y, s.peak_luminance, d.x, d.y, d.z);
  std::printf("             azimuth %.2f deg from +X toward +Y, elevation %.2f deg\n", azimuth, elevation);
  for (const std::string& w : r.warnings) std::printf("warning:     %s\n", w.c_str());
  std::printf("time:        %.1f ms (load + statistics)\n", ms);
}

}  // namespace

void add_info_command(CLI::App& app) {
  auto args = std::make_shared<InfoArgs>();
  CLI::App* cmd = app.add_subcommand("info", "Print size, radiance range, power and brightest direction of a map");
  cmd->add_option("map", args->source, "An .hdr/.exr/LDR file, or builtin:sky")->required();
  cmd->add_flag("--json", args->json, "Print JSON");
  add_map_options(*cmd, args->map, args->convention);
  cmd->callback([args] { run_info(*args); });
}

}  // namespace ibl_cli
