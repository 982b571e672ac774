// `ibl render SCENE -o OUT`: the standalone tracer. Writes OUT.exr (linear) and OUT.png
// (tonemapped sRGB); with --turntable N, the frames OUT_0000.png ... of the environment turned
// a full circle and, where ffmpeg is installed, OUT.mp4.
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands.h"
#include "output_files.h"
#include "ibl/limits.h"
#include "ibl/content_hash.h"
#include "ibl/error.h"
#include "ibl/image_io.h"
#include "ibl/prefilter_set.h"
#include "ibl/scene_file.h"
#include "ibl/tracer.h"
#include "map_source.h"
#include "progress_bar.h"

namespace ibl_cli {

namespace {

namespace fs = std::filesystem;

struct RenderArgs {
  std::string scene;
  std::string output;
  bool preview = false;
  int width = 0;
  int height = 0;
  int samples = 0;
  std::string maps;
  bool force = false;
  bool verify = false;
  int turntable = 0;
  int fps = 24;
  double max_work = ibl::kDefaultMaxRenderWork;
  std::int64_t max_pixels = ibl::kDefaultMaxPixels;
};

// OUT, OUT.exr or OUT.png all name the pair OUT.exr + OUT.png.
std::string output_stem(const std::string& out) {
  const fs::path p(out);
  const std::string ext = p.extension().string();
  if (ext == ".exr" || ext == ".png") return (p.parent_path() / p.stem()).string();
  return out;
}

// The preview: a quarter of the size, one sample, fewer floor samples, a looser prefilter.
void make_preview(ibl::Scene* s) {
  s->camera.width = std::max(16, s->camera.width / 4);
  s->camera.height = std::max(9, s->camera.height / 4);
  s->render.samples = 1;
  s->render.sun_samples = std::max(1, s->render.sun_samples / 4);
  s->render.secondary_samples = std::max(1, s->render.secondary_samples / 4);
  s->floor.sun_samples = std::max(1, s->floor.sun_samples / 4);
  s->floor.env_samples = std::max(1, s->floor.env_samples / 4);
  s->render.tolerance = std::max(s->render.tolerance, 0.02);
}

// Lighting with maps reused from `dir` when it holds them for this input, otherwise made and
// (when `dir` is given) written there for the next run.
ibl::Lighting lighting_for(const ibl::Scene& scene, const RenderArgs& a, const std::string& map_path) {
  MapSourceOptions mo;
  mo.load.replace_nonfinite = true;
  ibl::LoadedMap loaded = load_map_source(map_path, mo);
  for (const std::string& w : loaded.report.warnings) std::fprintf(stderr, "ibl: warning: %s\n", w.c_str());
  ibl::LightingOptions lo;
  lo.tolerance = scene.render.tolerance;
  lo.verify = a.verify;
  const std::vector<ibl::Lobe> lobes = ibl::scene_lobes(scene);
  if (a.maps.empty() || lobes.empty()) {
    ProgressBar bar("prefilter");
    return ibl::prepare_lighting(std::move(loaded.map), scene, lo, bar.callback());
  }
  const bool builtin = map_path.rfind("builtin:", 0) == 0;
  const std::string input_hash =
      builtin ? ibl::map_content_hash(loaded.map) : ibl::file_content_hash(map_path);
  const auto start = std::chrono::steady_clock::now();
  ibl::Lighting lighting = ibl::split_lighting(std::move(loaded.map), scene);
  // The maps depend on the input and on whether the sun was split off: the residual's set
  // carries the input's hash with a suffix, so `ibl prefilter` output of the plain map is
  // reused by scenes that do not split the sun.
  ibl::PrefilterSource src;
  src.path = map_path + (lighting.has_sun ? " (residual after the sun split)" : "");
  src.hash = input_hash + (lighting.has_sun ? "+residual" : "");
  src.width = lighting.background.width();
  src.height = lighting.background.height();
  ibl::PrefilterFolderOptions fo;
  fo.overwrite = a.force;
  ibl::PrefilterFolderResult result;
  {
    ProgressBar bar("prefilter");
    result = ibl::prefilter_into_folder(lighting.residual, lobes, ibl::lighting_prefilter_settings(lo),
                                        a.maps, src, fo, bar.callback());
  }
  const std::size_t made = result.made_count();
  if (made < lobes.size()) std::printf("reused %zu prefiltered maps from %s\n", lobes.size() - made, a.maps.c_str());
  if (made > 0) std::printf("wrote %zu prefiltered maps to %s\n", made, a.maps.c_str());
  lighting.add_maps(std::move(result.maps));
  lighting.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return lighting;
}

extern "C" char** environ;

// Runs argv[0] found on PATH with `argv`, waits; its exit status, or -1 if it could not start.
int run_program(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (const std::string& s : args) argv.push_back(const_cast<char*>(s.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  if (posix_spawnp(&pid, argv[0], nullptr, nullptr, argv.data(), environ) != 0) return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) < 0) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string frame_name(const std::string& stem, int k) {
  std::string digits = std::to_string(k);
  if (digits.size() < 4) digits.insert(0, 4 - digits.size(), '0');
  return stem + "_" + digits + ".png";
}

// The turntable (ibl::render_turntable): the lighting (sun split and maps) made once, the
// environment's rotation stepped by 360 / N degrees a frame (applied at lookup: the maps stay in
// the map's frame), the frames written together, then the video made from them.
void run_turntable(const RenderArgs& a, const ibl::Scene& scene, const ibl::Lighting& lighting, const std::string& stem,
                   std::chrono::steady_clock::time_point start) {
  const int n = a.turntable;
  OutputSet outputs(a.force);
  double render_seconds = 0;
  {
    ProgressBar bar("turntable");
    render_seconds = ibl::render_turntable(
        scene, lighting, n,
        [&](int k, const ibl::RenderResult& r) { outputs.add_png(frame_name(stem, k), r.width, r.height, r.display); },
        bar.callback());
  }
  outputs.commit();
  std::printf("rendered %d frames of %dx%d, %d samples/pixel, in %.2f s (%.3f s a frame; lighting %.2f s, once)\n"
              "wrote %s ... %s\n",
              n, scene.camera.width, scene.camera.height, scene.render.samples, render_seconds, render_seconds / n,
              lighting.seconds, frame_name(stem, 0).c_str(), frame_name(stem, n - 1).c_str());
  // The video: H.264 in yuv420p (what players and browsers take), its sides padded to even.
  const std::string mp4 = stem + ".mp4";
  const std::string tmp = stem + ".partial.mp4";
  const int rc = run_program({"ffmpeg", "-nostdin", "-loglevel", "error", "-y", "-framerate", std::to_string(a.fps), "-start_number", "0",
                              "-i", stem + "_%04d.png", "-c:v", "libx264", "-pix_fmt", "yuv420p", "-vf",
                              "pad=ceil(iw/2)*2:ceil(ih/2)*2", tmp});
  if (rc != 0) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw ibl::Error(ibl::ErrorCode::kWriteFailed,
                     "'" + mp4 + "': " + (rc < 0 ? std::string("ffmpeg could not be run (is it installed?)")
                                                 : "ffmpeg failed with status " + std::to_string(rc)) +
                         "; the frames are written");
  }
  fs::rename(tmp, mp4);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("wrote %s (%d fps); total %.2f s\n", mp4.c_str(), a.fps, total);
}

void run_render(const RenderArgs& a) {
  const auto start = std::chrono::steady_clock::now();
  ibl::Scene scene = ibl::load_scene(a.scene);
  if (a.preview) make_preview(&scene);
  if (a.width > 0) scene.camera.width = a.width;
  if (a.height > 0) scene.camera.height = a.height;
  if (a.samples > 0) scene.render.samples = a.samples;
  scene.render.max_work = a.max_work;
  scene.render.max_pixels = a.max_pixels;
  try {
    scene.validate();
  } catch (const ibl::Error& e) {
    throw ibl::Error(e.code(), "'" + a.scene + "': " + e.what());
  }
  // The output names are checked before any work: a bad name costs nothing.
  if (a.output.empty() || fs::path(a.output).filename().empty() || fs::is_directory(a.output)) {
    throw ibl::Error(ibl::ErrorCode::kInvalidArgument,
                     "-o '" + a.output + "': needs a file name (NAME, NAME.exr or NAME.png)");
  }
  const std::string stem = output_stem(a.output);
  const std::string exr = stem + ".exr", png = stem + ".png";
  if (a.turntable > 0) {
    std::vector<std::string> names{stem + ".mp4"};
    for (int k = 0; k < a.turntable; ++k) names.push_back(frame_name(stem, k));
    refuse_existing(names, a.force);
  } else {
    refuse_existing({exr, png}, a.force);
  }
  {
    const fs::path folder = fs::path(exr).has_parent_path() ? fs::path(exr).parent_path() : fs::path(".");
    if (!fs::is_directory(folder)) {
      throw ibl::Error(ibl::ErrorCode::kWriteFailed,
                       "'" + exr + "': the folder '" + folder.string() + "' does not exist");
    }
  }
  const std::string map_path = ibl::resolve_scene_path(scene, scene.environment.map);
  const ibl::Lighting lighting = lighting_for(scene, a, map_path);
  if (lighting.has_sun) {
    const ibl::DiskLight& s = lighting.sun;
    std::printf("sun: toward (%.4f, %.4f, %.4f) in the map, half-angle %.3f deg, E (%.4g, %.4g, %.4g)\n",
                s.direction.x, s.direction.y, s.direction.z, s.half_angle * 180 / ibl::kPi,
                s.irradiance.x, s.irradiance.y, s.irradiance.z);
  } else if (scene.environment.split_sun) {
    std::printf("sun: none split off (%s)\n", lighting.sun_reason.c_str());
  }
  for (std::size_t i = 0; i < lighting.reports.size(); ++i) {
    const ibl::AccuracyReport& r = lighting.reports[i];
    std::printf("  %-12s %-8s %5dx%-5d %7.3f s", lighting.report_names[i].c_str(), ibl::method_name(r.method),
                r.width, r.height, r.seconds);
    if (r.verified) std::printf("  error mean %.3f%% max %.3f%% of peak", 100 * r.measured_mean, 100 * r.measured_max);
    std::printf("\n");
  }
  if (a.turntable > 0) {
    run_turntable(a, scene, lighting, stem, start);
    return;
  }
  ibl::RenderResult result;
  {
    ProgressBar bar("render");
    result = ibl::render(scene, lighting, bar.callback());
  }
  ibl::EnvMap image(result.width, result.height);
  for (int y = 0; y < result.height; ++y) {
    for (int x = 0; x < result.width; ++x) image.set(x, y, result.linear[static_cast<std::size_t>(y) * result.width + x]);
  }
  ibl::SaveOptions so;
  so.overwrite = a.force;
  OutputSet outputs(a.force);
  outputs.add_map(exr, image, so);
  outputs.add_png(png, result.width, result.height, result.display);
  outputs.commit();
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("rendered %dx%d, %d samples/pixel, in %.2f s (lighting %.2f s); total %.2f s\n"
              "wrote %s and %s\n",
              result.width, result.height, scene.render.samples, result.seconds, lighting.seconds,
              total, exr.c_str(), png.c_str());
}

}  // namespace

void add_render_command(CLI::App& app) {
  auto args = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand("render", "Render a scene file with the prefiltered IBL tracer");
  cmd->add_option("scene", args->scene, "Scene file (.json, see docs/scene_format.md)")->required();
  cmd->add_option("-o,--output", args->output, "Output name: writes NAME.exr and NAME.png")->required();
  cmd->add_flag("--preview", args->preview, "A fast low-resolution look (1/4 size, 1 sample)");
  cmd->add_option("--width", args->width, "Override the camera's width")->check(CLI::Range(1, 16384));
  cmd->add_option("--height", args->height, "Override the camera's height")->check(CLI::Range(1, 16384));
  cmd->add_option("--samples", args->samples, "Override the sub-pixel samples")->check(CLI::Range(1, 65536));
  cmd->add_option("--max-work", args->max_work,
                  "Refuse a render estimated above this many sphere tests (about 1e12 an hour on 2 cores)")
      ->default_val(args->max_work)
      ->check(CLI::PositiveNumber);
  cmd->add_option("--max-pixels", args->max_pixels, "Refuse a larger image")
      ->default_val(args->max_pixels)
      ->check(CLI::PositiveNumber);
  cmd->add_option("--maps", args->maps,
                  "Folder of prefiltered maps: reused when made from the same input, else made and written there");
  cmd->add_flag("--verify", args->verify, "Measure each prefiltered map's error against the exact sum (slower)");
  cmd->add_flag("--force", args->force, "Replace existing output files");
  cmd->add_option("--turntable", args->turntable,
                  "Render N frames with the environment turned a full circle: NAME_0000.png ... and NAME.mp4 (ffmpeg)")
      ->check(CLI::Range(2, 3600));
  cmd->add_option("--fps", args->fps, "The turntable video's frame rate")->default_val(args->fps)->check(CLI::Range(1, 120));
  cmd->callback([args] { run_render(*args); });
}

}  // namespace ibl_cli
