// `ibl analyze MAP [-o DIR] [--force] [--json] [--sibl FILE.ibl] [--compare-sibl FILE.ibl]`:
// the dominant light of a map (ibl/sun.h), the residual without it, and its sIBL [Sun].
//
// sIBL (HDRLabs' "smart IBL" .ibl files, http://www.hdrlabs.com/sibl/formatspecs.html): the
// [Sun] section holds SUNcolor = R,G,B (0-255), SUNmulti (an intensity multiplier), and SUNu,
// SUNv, the sun's position in the image. Our reading: u is the fraction of the image width
// from the left edge and v the fraction of the height from the top edge (the spec's examples
// put day suns at v < 0.5, above the middle row), in the map's own equirect convention: u, v
// are convention.h's (s, t). We write SUNcolor as the sun's hue, 255 x E / max(E) per
// channel, and SUNmulti as max(E): colour / 255 x multi = E_sun, as a Blender Sun lamp's
// colour x strength (DESIGN.md section 3).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "output_files.h"
#include "ibl/error.h"
#include "ibl/input_file.h"
#include "ibl/image_io.h"
#include "ibl/median_cut.h"
#include "ibl/sun.h"
#include "map_options.h"
#include "progress_bar.h"

namespace fs = std::filesystem;

namespace ibl_cli {

namespace {

constexpr double kDeg = ibl::kPi / 180.0;

struct AnalyzeArgs {
  std::string source;
  std::string convention;
  std::string output;
  std::string sibl;
  std::string compare_sibl;
  bool force = false;
  bool json = false;
  double min_share = 0.2;
  double max_half_angle_deg = 15.0;
  double seed_contrast = 64.0;
  double grow_contrast = 8.0;
  double lights_tolerance = 0;  // > 0: median-cut lights of the residual (Debevec 2005)
  MapSourceOptions map;
};

double azimuth_deg(const ibl::Vec3& d) { return std::atan2(d.y, d.x) / kDeg; }
double elevation_deg(const ibl::Vec3& d) { return std::asin(std::clamp(d.z, -1.0, 1.0)) / kDeg; }
double angle_deg(const ibl::Vec3& a, const ibl::Vec3& b) {
  return std::atan2(a.cross(b).length(), a.dot(b)) / kDeg;
}

nlohmann::json rgb_json(const ibl::Rgb& c) { return {c.x, c.y, c.z}; }
nlohmann::json vec_json(const ibl::Vec3& v) { return {v.x, v.y, v.z}; }

struct SiblSun {
  double u = 0, v = 0;
  int color[3] = {255, 255, 255};
  double multi = 0;
};

// The sIBL [Sun] of a light, positioned in the map's convention.
SiblSun sibl_of(const ibl::DiskLight& light, ibl::Convention convention) {
  SiblSun s;
  const ibl::Vec2 st = ibl::direction_to_image(convention, light.direction);
  s.u = st.x;
  s.v = st.y;
  const float m = std::max({light.irradiance.x, light.irradiance.y, light.irradiance.z});
  s.multi = m;
  for (int k = 0; k < 3; ++k) {
    const double c = m > 0 ? 255.0 * std::max(0.0f, light.irradiance[k]) / m : 0.0;
    s.color[k] = static_cast<int>(std::lround(std::clamp(c, 0.0, 255.0)));
  }
  return s;
}

// Reads SUNu and SUNv (and SUNcolor, SUNmulti if present) from the [Sun] section of an .ibl
// file: "key = value" lines, "--" comments, sections in brackets.
SiblSun read_sibl_sun(const std::string& path) {
  // A regular file of at most 1 MB (an .ibl is a few hundred bytes): never /dev/zero or a FIFO.
  std::istringstream f(ibl::read_input_file(path, 1 << 20, "sIBL file"));
  SiblSun s;
  bool in_sun = false, have_u = false, have_v = false;
  std::string line;
  const auto trim = [](std::string t) {
    const auto b = t.find_first_not_of(" \t\r\n");
    const auto e = t.find_last_not_of(" \t\r\n");
    return b == std::string::npos ? std::string() : t.substr(b, e - b + 1);
  };
  while (std::getline(f, line)) {
    line = trim(line);
    if (line.empty() || line.rfind("--", 0) == 0) continue;
    if (line.front() == '[') {
      const auto close = line.find(']');
      in_sun = close != std::string::npos && trim(line.substr(1, close - 1)) == "Sun";
      continue;
    }
    if (!in_sun) continue;
    const auto eq = line.find('=');
    if (eq == std::string::npos) continue;
    const std::string key = trim(line.substr(0, eq)), value = trim(line.substr(eq + 1));
    char* end = nullptr;
    if (key == "SUNu" || key == "SUNv" || key == "SUNmulti") {
      const double x = std::strtod(value.c_str(), &end);
      if (end == value.c_str()) {
        throw ibl::Error(ibl::ErrorCode::kInvalidArgument, "'" + path + "': " + key + " = '" + value + "' is not a number");
      }
      if (key == "SUNu") s.u = x, have_u = true;
      if (key == "SUNv") s.v = x, have_v = true;
      if (key == "SUNmulti") s.multi = x;
    } else if (key == "SUNcolor") {
      std::stringstream ss(value);
      std::string item;
      for (int k = 0; k < 3 && std::getline(ss, item, ','); ++k) s.color[k] = std::atoi(trim(item).c_str());
    }
  }
  if (!have_u || !have_v) {
    throw ibl::Error(ibl::ErrorCode::kInvalidArgument, "'" + path + "': no [Sun] section with SUNu and SUNv");
  }
  if (!(s.u >= 0.0 && s.u <= 1.0 && s.v >= 0.0 && s.v <= 1.0)) {
    throw ibl::Error(ibl::ErrorCode::kInvalidArgument, "'" + path + "': SUNu and SUNv must be in [0, 1]");
  }
  return s;
}

nlohmann::json region_json(const ibl::BrightRegion& r, ibl::Convention convention) {
  const ibl::Vec2 st = ibl::direction_to_image(convention, r.light.direction);
  return {{"direction", vec_json(r.light.direction)},
          {"azimuth_deg", azimuth_deg(r.light.direction)},
          {"elevation_deg", elevation_deg(r.light.direction)},
          {"image_st", {st.x, st.y}},
          {"half_angle_deg", r.light.half_angle / kDeg},
          {"spread_half_angle_deg", r.spread_half_angle / kDeg},
          {"extent", r.light.extent},
          {"irradiance", rgb_json(r.light.irradiance)},
          {"share", r.share},
          {"solid_angle", r.solid_angle},
          {"max_radius_deg", r.max_radius / kDeg},
          {"texels", r.texels},
          {"peak_texel", {r.peak_x, r.peak_y}},
          {"peak_luminance", r.peak_luminance},
          {"peak_contrast", r.peak_contrast},
          {"background_luminance", r.background},
          {"fill", rgb_json(r.fill)}};
}

void run_analyze(const AnalyzeArgs& a) {
  MapSourceOptions opt = a.map;
  opt.load.convention = ibl::parse_convention(a.convention);
  ibl::SunSettings settings;
  settings.min_share = a.min_share;
  settings.max_half_angle = a.max_half_angle_deg * kDeg;
  settings.seed_contrast = a.seed_contrast;
  settings.grow_contrast = a.grow_contrast;

  // Refuse before any work if an output would be replaced.
  std::string json_path, residual_path;
  if (!a.output.empty()) {
    std::error_code ec;
    fs::create_directories(a.output, ec);
    if (ec) throw ibl::Error(ibl::ErrorCode::kWriteFailed, "cannot create '" + a.output + "': " + ec.message());
    json_path = (fs::path(a.output) / "analysis.json").string();
    residual_path = (fs::path(a.output) / "residual.exr").string();
  }
  refuse_existing({json_path, residual_path, a.sibl}, a.force);
  const SiblSun theirs = a.compare_sibl.empty() ? SiblSun() : read_sibl_sun(a.compare_sibl);

  const auto t0 = std::chrono::steady_clock::now();
  const ibl::LoadedMap loaded = load_map_source(a.source, opt);
  for (const std::string& w : loaded.report.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  ibl::SunAnalysis an;
  {
    ProgressBar bar("analyze");
    an = ibl::analyze_sun(loaded.map, settings, bar.callback());
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!a.sibl.empty() && !an.has_sun) {
    throw ibl::Error(ibl::ErrorCode::kInvalidArgument,
                     "--sibl: no dominant light to write as [Sun] (" + an.reason + ")");
  }
  const ibl::Convention conv = loaded.map.convention();

  nlohmann::json j;
  j["file"] = loaded.report.path;
  j["width"] = loaded.map.width();
  j["height"] = loaded.map.height();
  j["convention"] = ibl::convention_name(conv);
  j["units"] = "irradiance E = integral of L dw over the region (W/m^2 for radiance in W/m^2/sr)";
  j["settings"] = {{"seed_contrast", settings.seed_contrast},
                   {"grow_contrast", settings.grow_contrast},
                   {"background_radius_deg", settings.background_radius / kDeg},
                   {"rim_texels", settings.rim_texels},
                   {"ring_texels", settings.ring_texels},
                   {"min_share", settings.min_share},
                   {"max_half_angle_deg", settings.max_half_angle / kDeg}};
  j["has_sun"] = an.has_sun;
  j["reason"] = an.reason;
  j["sun_index"] = an.sun_index;
  if (an.has_sun) {
    nlohmann::json s = region_json(an.regions[static_cast<std::size_t>(an.sun_index)], conv);
    const float strength = std::max({an.sun.irradiance.x, an.sun.irradiance.y, an.sun.irradiance.z});
    const ibl::Rgb colour = strength > 0 ? an.sun.irradiance * (1.0f / strength) : ibl::Rgb(0, 0, 0);
    s["blender_sun_lamp"] = {{"strength", strength}, {"color", rgb_json(colour)},
                             {"angle_deg", 2.0 * an.sun.half_angle / kDeg}};
    j["sun"] = s;
  } else {
    j["sun"] = nullptr;
  }
  j["regions_found"] = an.regions_found;
  j["regions"] = nlohmann::json::array();
  for (const ibl::BrightRegion& r : an.regions) j["regions"].push_back(region_json(r, conv));
  j["power"] = {{"input", rgb_json(an.input_power)},
                {"residual", rgb_json(an.residual_power)},
                {"sun", rgb_json(an.sun.irradiance)}};
  if (!residual_path.empty()) j["residual"] = "residual.exr";
  ibl::LightCountChoice lights;
  if (a.lights_tolerance > 0) {
    // Area lights (softboxes) left in the residual: the fewest median-cut lights whose
    // diffuse lighting is within the tolerance of the residual's exact diffuse map.
    lights = ibl::choose_light_count(an.residual, a.lights_tolerance);
    nlohmann::json lj;
    lj["tolerance"] = a.lights_tolerance;
    lj["count"] = lights.count;
    lj["met"] = lights.met;
    lj["max_error"] = lights.max_error;
    lj["mean_error"] = lights.mean_error;
    lj["lights"] = nlohmann::json::array();
    for (const ibl::PointLight& l : lights.lights) {
      lj["lights"].push_back({{"direction", {l.direction.x, l.direction.y, l.direction.z}},
                              {"irradiance", rgb_json(l.energy)}});
    }
    j["median_cut"] = lj;
  }
  if (!a.compare_sibl.empty()) {
    const ibl::Vec3 d = ibl::image_to_direction(conv, theirs.u, theirs.v);
    nlohmann::json c = {{"file", a.compare_sibl}, {"sun_u", theirs.u}, {"sun_v", theirs.v},
                        {"direction", vec_json(d)}};
    if (an.has_sun) c["angle_deg"] = angle_deg(d, an.sun.direction);
    j["compare_sibl"] = c;
  }
  j["seconds"] = seconds;

  // Outputs: the residual, the sIBL file and the JSON, in place together or not at all.
  OutputSet outputs(a.force);
  if (!residual_path.empty()) {
    ibl::SaveOptions save;
    save.overwrite = a.force;
    save.pixel_type = ibl::PixelType::kFloat;
    outputs.add_map(residual_path, an.residual, save);
  }
  if (!a.sibl.empty()) {
    const SiblSun s = sibl_of(an.sun, conv);
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "[Header]\nName = \"%s\"\nComment = \"sun found by ibl analyze: E = (%.6g, %.6g, %.6g), "
                  "half-angle %.4f deg\"\n\n[Sun]\n--the dominant light; SUNcolor / 255 x SUNmulti = E_sun\n"
                  "SUNcolor = %d,%d,%d\nSUNmulti = %.6f\nSUNu = %.6f\nSUNv = %.6f\n",
                  fs::path(a.source).stem().string().c_str(), an.sun.irradiance.x, an.sun.irradiance.y,
                  an.sun.irradiance.z, an.sun.half_angle / kDeg, s.color[0], s.color[1], s.color[2], s.multi,
                  s.u, s.v);
    outputs.add_text(a.sibl, buf);
  }
  if (!json_path.empty()) outputs.add_text(json_path, j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
  outputs.commit();

  if (a.json) {
    std::cout << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
    return;
  }
  std::printf("file:        %s (%d x %d, %s)\n", loaded.report.path.c_str(), loaded.map.width(),
              loaded.map.height(), ibl::convention_name(conv));
  std::printf("decision:    %s (%s)\n", an.has_sun ? "yes" : "no", an.reason.c_str());
  if (an.has_sun) {
    const ibl::BrightRegion& r = an.regions[static_cast<std::size_t>(an.sun_index)];
    const ibl::Vec3 d = an.sun.direction;
    std::printf("direction:   (%.5f, %.5f, %.5f), azimuth %.3f deg from +X toward +Y, elevation %.3f deg\n",
                d.x, d.y, d.z, azimuth_deg(d), elevation_deg(d));
    std::printf("half-angle:  %.4f deg (spread %.4f deg), extent 1 - cos = %.6g\n", an.sun.half_angle / kDeg,
                r.spread_half_angle / kDeg, an.sun.extent);
    std::printf("E_sun:       (%.6g, %.6g, %.6g), share %.3f of the irradiance at its normal\n",
                an.sun.irradiance.x, an.sun.irradiance.y, an.sun.irradiance.z, r.share);
  }
  std::printf("power:       input (%.6g, %.6g, %.6g) = residual (%.6g, %.6g, %.6g) + sun\n", an.input_power.x,
              an.input_power.y, an.input_power.z, an.residual_power.x, an.residual_power.y, an.residual_power.z);
  std::printf("regions:     %d found%s\n", an.regions_found,
              an.regions_found > static_cast<int>(an.regions.size()) ? " (the most energetic measured)" : "");
  for (std::size_t i = 0; i < an.regions.size(); ++i) {
    const ibl::BrightRegion& r = an.regions[i];
    std::printf("  %c%2zu  az %8.3f  el %7.3f  alpha %7.3f deg  spread %7.3f deg  E (%.4g, %.4g, %.4g)  share %.3f\n",
                static_cast<int>(i) == an.sun_index ? '*' : ' ', i, azimuth_deg(r.light.direction),
                elevation_deg(r.light.direction), r.light.half_angle / kDeg, r.spread_half_angle / kDeg,
                r.light.irradiance.x, r.light.irradiance.y, r.light.irradiance.z, r.share);
  }
  if (!a.compare_sibl.empty()) {
    const ibl::Vec3 d = ibl::image_to_direction(conv, theirs.u, theirs.v);
    if (an.has_sun) {
      std::printf("sIBL:        %s: SUNu %.6f SUNv %.6f is %.3f deg from our sun\n", a.compare_sibl.c_str(),
                  theirs.u, theirs.v, angle_deg(d, an.sun.direction));
    } else {
      std::printf("sIBL:        %s: SUNu %.6f SUNv %.6f (azimuth %.3f, elevation %.3f deg); we found no sun\n",
                  a.compare_sibl.c_str(), theirs.u, theirs.v, azimuth_deg(d), elevation_deg(d));
    }
  }
  if (a.lights_tolerance > 0) {
    std::printf("lights:      %d median-cut lights of the residual reproduce its diffuse lighting within "
                "%.3f%% max, %.3f%% mean of the peak%s\n",
                lights.count, 100 * lights.max_error, 100 * lights.mean_error,
                lights.met ? "" : " (the tolerance was not met)");
  }
  if (!residual_path.empty()) std::printf("wrote:       %s, %s\n", residual_path.c_str(), json_path.c_str());
  if (!a.sibl.empty()) std::printf("wrote:       %s\n", a.sibl.c_str());
  std::printf("time:        %.2f s (load + analysis)\n", seconds);
}

}  // namespace

void add_analyze_command(CLI::App& app) {
  auto args = std::make_shared<AnalyzeArgs>();
  CLI::App* cmd = app.add_subcommand("analyze", "Find the dominant light (sun), write the residual map and its JSON");
  cmd->add_option("map", args->source, "An .hdr/.exr/LDR file, or builtin:sky")->required();
  cmd->add_option("-o,--output", args->output, "Folder for analysis.json and residual.exr");
  cmd->add_flag("--force", args->force, "Replace existing outputs");
  cmd->add_flag("--json", args->json, "Print JSON instead of the summary");
  cmd->add_option("--sibl", args->sibl, "Write an sIBL .ibl file with the sun as its [Sun]");
  cmd->add_option("--compare-sibl", args->compare_sibl, "Print the angle between this .ibl's [Sun] and ours")
      ->check(CLI::ExistingFile);
  cmd->add_option("--min-share", args->min_share, "Decision: least share of the irradiance at its normal")
      ->default_val(args->min_share)
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--max-half-angle", args->max_half_angle_deg, "Decision: largest half-angle and spread, degrees")
      ->default_val(args->max_half_angle_deg)
      ->check(CLI::Range(0.001, 90.0));
  cmd->add_option("--seed-contrast", args->seed_contrast, "A region's peak over its background")
      ->default_val(args->seed_contrast)
      ->check(CLI::Range(1.0, 1e12));
  cmd->add_option("--grow-contrast", args->grow_contrast, "A region's texels over their background")
      ->default_val(args->grow_contrast)
      ->check(CLI::Range(1.0, 1e12));
  cmd->add_option("--lights-tolerance", args->lights_tolerance,
                  "Also fit the fewest median-cut lights to the residual within this fraction of the peak")
      ->default_val(0.0)
      ->check(CLI::Range(0.0, 1.0));
  add_map_options(*cmd, args->map, args->convention);
  cmd->callback([args] { run_analyze(*args); });
}

}  // namespace ibl_cli
