// `ibl export-blender SCENE -o SCRIPT.py`: a Blender (3.4 to 5.0) script that builds the scene for
// Cycles (core/include/ibl/blender_export.h). builtin:sky is written as an EXR beside the
// script (SCRIPT_sky.exr) so that Blender can load it.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <system_error>

#include "commands.h"
#include "output_files.h"
#include "ibl/blender_export.h"
#include "ibl/error.h"
#include "ibl/image_io.h"
#include "ibl/scene_file.h"
#include "ibl/sky.h"

namespace ibl_cli {

namespace {

namespace fs = std::filesystem;

struct ExportBlenderArgs {
  std::string scene;
  std::string output;
  std::string render_output;
  int samples = 256;
  int width = 0;
  int height = 0;
  unsigned seed = 1;
  bool uv_spheres = false;
  bool black_objects = false;
  bool force = false;
};

void run_export_blender(const ExportBlenderArgs& a) {
  const ibl::Scene scene = ibl::load_scene(a.scene);
  refuse_existing({a.output}, a.force);
  const fs::path script(a.output);
  const fs::path stem = script.parent_path() / script.stem();

  ibl::BlenderExportSettings st;
  st.samples = a.samples;
  st.width = a.width;
  st.height = a.height;
  st.seed = a.seed;
  st.exact_spheres = !a.uv_spheres;
  st.black_objects = a.black_objects;
  st.output = fs::absolute(a.render_output.empty() ? stem.string() + ".exr" : a.render_output).string();

  std::string map = ibl::resolve_scene_path(scene, scene.environment.map);
  std::string sky_file;
  if (map == "builtin:sky") {
    // The tracer makes the built-in sky at 1024 x 512 (cli/map_source.h): the same map.
    sky_file = stem.string() + "_sky.exr";
    refuse_existing({sky_file}, a.force);
    map = sky_file;
  } else if (map.rfind("builtin:", 0) == 0) {
    throw ibl::Error(ibl::ErrorCode::kInvalidArgument,
                     "'" + a.scene + "': environment.map: unknown built-in map '" + map + "'");
  } else {
    // The script would hand Blender whatever is there: check it is an image first.
    try {
      ibl::check_image_file(map);
    } catch (const ibl::Error& e) {
      throw ibl::Error(e.code(), std::string(e.what()) + " (the environment.map of '" + a.scene + "')");
    }
  }
  st.map_path = fs::absolute(map).string();
  const std::string text = ibl::export_blender_script(scene, st);
  OutputSet outputs(a.force);
  if (!sky_file.empty()) {
    ibl::SaveOptions so;
    so.overwrite = a.force;
    outputs.add_map(sky_file, ibl::make_sky(1024, 512), so);
  }
  outputs.add_text(a.output, text);
  outputs.commit();
  if (!sky_file.empty()) std::printf("wrote %s (the built-in sky, 1024x512)\n", sky_file.c_str());
  std::printf("wrote %s: %d samples, renders %s\n"
              "  blender -b --factory-startup --python-exit-code 1 --python %s\n",
              a.output.c_str(), st.samples, st.output.c_str(), a.output.c_str());
}

}  // namespace

void add_export_blender_command(CLI::App& app) {
  auto args = std::make_shared<ExportBlenderArgs>();
  CLI::App* cmd = app.add_subcommand("export-blender", "Write a Blender (3.4 to 5.0) script that builds the scene for Cycles");
  cmd->add_option("scene", args->scene, "Scene file (.json, see docs/scene_format.md)")->required();
  cmd->add_option("-o,--output", args->output, "The Python script to write")->required();
  cmd->add_option("--render-output", args->render_output,
                  "The EXR the script renders to (default: the script's name with .exr)");
  cmd->add_option("--samples", args->samples, "Cycles samples per pixel")
      ->default_val(256)
      ->check(CLI::Range(1, 1 << 20));
  cmd->add_option("--width", args->width, "Override the camera's width")->check(CLI::Range(1, 16384));
  cmd->add_option("--height", args->height, "Override the camera's height")->check(CLI::Range(1, 16384));
  cmd->add_option("--seed", args->seed, "Cycles seed")->default_val(1);
  cmd->add_flag("--uv-spheres", args->uv_spheres,
                "Spheres as smooth UV spheres (128x64) instead of exact point-cloud spheres");
  cmd->add_flag("--black-objects", args->black_objects,
                "Every object black: the floor's ratio without the light objects reflect onto it");
  cmd->add_flag("--force", args->force, "Replace existing files");
  cmd->callback([args] { run_export_blender(*args); });
}

}  // namespace ibl_cli
