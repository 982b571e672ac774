// `ibl export-pov SCENE -o DIR`: the scene for POV-Ray 3.7 (ibl/pov_export.h). Writes
// DIR/residual.exr (the map without its sun, float), DIR/scene.pov, DIR/scene_empty.pov
// (no objects: the "without" render of the differential floor) and DIR/scene_occluders.pov
// (the objects black: the floor's ratio as the shadow catcher defines it). Render from DIR:
//   cd DIR && povray -D -A +FE +W.. +H.. +Oscene.exr scene.pov
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "output_files.h"
#include "ibl/error.h"
#include "ibl/image_io.h"
#include "ibl/pov_export.h"
#include "ibl/scene_file.h"
#include "ibl/sun.h"
#include "map_source.h"
#include "progress_bar.h"

namespace ibl_cli {

namespace {

namespace fs = std::filesystem;

struct ExportPovArgs {
  std::string scene;
  std::string output;
  int width = 0;
  int height = 0;
  int radiosity_count = 0;
  int area_light_size = 0;
  int radiosity_recursion = 0;
  bool no_radiosity = false;
  bool force = false;
};

void run_export(const ExportPovArgs& a) {
  const auto start = std::chrono::steady_clock::now();
  ibl::Scene scene = ibl::load_scene(a.scene);
  if (a.width > 0) scene.camera.width = a.width;
  if (a.height > 0) scene.camera.height = a.height;
  scene.validate();

  const fs::path dir(a.output);
  const std::string residual = (dir / "residual.exr").string();
  const std::string pov = (dir / "scene.pov").string();
  const std::string pov_empty = (dir / "scene_empty.pov").string();
  const std::string pov_occluders = (dir / "scene_occluders.pov").string();
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
    throw ibl::Error(ibl::ErrorCode::kFileExists, "'" + a.output + "' exists and is not a folder");
  }
  refuse_existing({residual, pov, pov_empty, pov_occluders}, a.force);
  fs::create_directories(dir, ec);
  if (ec) throw ibl::Error(ibl::ErrorCode::kWriteFailed, "cannot create '" + a.output + "': " + ec.message());

  const std::string map_path = ibl::resolve_scene_path(scene, scene.environment.map);
  MapSourceOptions mo;
  mo.load.replace_nonfinite = true;  // as `ibl render`
  ibl::LoadedMap loaded = load_map_source(map_path, mo);
  for (const std::string& w : loaded.report.warnings) std::fprintf(stderr, "ibl: warning: %s\n", w.c_str());

  // The same split as the tracer's prepare_lighting: default SunSettings, only if asked.
  ibl::DiskLight sun;
  bool has_sun = false;
  ibl::EnvMap sky = loaded.map;
  if (scene.environment.split_sun) {
    ibl::SunAnalysis an;
    {
      ProgressBar bar("sun");
      an = ibl::analyze_sun(loaded.map, ibl::SunSettings{}, bar.callback());
    }
    if (an.has_sun) {
      has_sun = true;
      sun = an.sun;
      sky = std::move(an.residual);
      std::printf("sun: toward (%.4f, %.4f, %.4f) in the map, half-angle %.3f deg, E (%.4g, %.4g, %.4g)\n",
                  sun.direction.x, sun.direction.y, sun.direction.z, sun.half_angle * 180 / ibl::kPi,
                  sun.irradiance.x, sun.irradiance.y, sun.irradiance.z);
    } else {
      std::printf("sun: none split off (%s)\n", an.reason.c_str());
    }
  }

  ibl::PovExportSettings ps;
  if (a.radiosity_count > 0) ps.radiosity.count = a.radiosity_count;
  if (a.area_light_size > 0) ps.area_light_size = a.area_light_size;
  if (a.radiosity_recursion > 0) ps.radiosity.recursion_limit = a.radiosity_recursion;
  ps.radiosity.enabled = !a.no_radiosity;
  ps.comment = "scene '" + a.scene + "', map '" + map_path + "'";
  std::vector<std::string> notes;
  const std::string text = ibl::export_povray(scene, has_sun ? &sun : nullptr, "residual.exr", ps, &notes);
  ps.black_objects = true;
  const std::string text_occluders = ibl::export_povray(scene, has_sun ? &sun : nullptr, "residual.exr", ps);
  ps.black_objects = false;
  ps.objects = false;
  const std::string text_empty = ibl::export_povray(scene, has_sun ? &sun : nullptr, "residual.exr", ps);

  ibl::SaveOptions so;
  so.pixel_type = ibl::PixelType::kFloat;
  so.overwrite = a.force;
  OutputSet outputs(a.force);
  outputs.add_map(residual, sky, so);
  outputs.add_text(pov, text);
  outputs.add_text(pov_empty, text_empty);
  outputs.add_text(pov_occluders, text_occluders);
  outputs.commit();
  for (const std::string& n : notes) std::fprintf(stderr, "ibl: warning: %s\n", n.c_str());
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("wrote %s, %s, %s and %s in %.2f s\nrender: cd %s && povray -D -A +FE +W%d +H%d +Oscene.exr scene.pov\n",
              residual.c_str(), pov.c_str(), pov_empty.c_str(), pov_occluders.c_str(), total, a.output.c_str(), scene.camera.width,
              scene.camera.height);
}

}  // namespace

void add_export_pov_command(CLI::App& app) {
  auto args = std::make_shared<ExportPovArgs>();
  CLI::App* cmd = app.add_subcommand(
      "export-pov", "Export a scene file to POV-Ray 3.7 (residual.exr, scene.pov, scene_empty.pov, scene_occluders.pov)");
  cmd->add_option("scene", args->scene, "Scene file (.json, see docs/scene_format.md)")->required();
  cmd->add_option("-o,--output", args->output, "Output folder")->required();
  cmd->add_option("--width", args->width, "Override the camera's width")->check(CLI::Range(1, 16384));
  cmd->add_option("--height", args->height, "Override the camera's height")->check(CLI::Range(1, 16384));
  cmd->add_option("--radiosity-count", args->radiosity_count, "Radiosity samples (default 10000, DESIGN.md 6)")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--radiosity-recursion", args->radiosity_recursion,
                  "Radiosity bounces (default 1, DESIGN.md 6; 2 adds light between objects)")
      ->check(CLI::Range(1, 20));
  cmd->add_flag("--no-radiosity", args->no_radiosity, "Leave radiosity off (the sun and mirrors only)");
  cmd->add_option("--area-light-size", args->area_light_size, "Elements per side of the sun's area light (9)")
      ->check(CLI::Range(2, 64));
  cmd->add_flag("--force", args->force, "Replace existing output files");
  cmd->callback([args] { run_export(*args); });
}

}  // namespace ibl_cli
