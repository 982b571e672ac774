// Speed and accuracy of the tracer on the five-sphere scene, against the brute-force path
// tracer (reference_tracer.h) of the same scene.
//
//   ibl_bench_render OUT.csv EXAMPLES_DIR [MAP...]     (no MAP: the built-in sky)
//
// For each map: the reference at 320x180 (1024 paths per pixel, 3 bounces; the floor's ratio
// from 512 samples per strategy), then the tracer at several settings, each timed (including
// the lighting: sun split and prefiltering) and compared on masked regions: sphere pixels
// whose 3x3 neighbourhood is the same sphere (mean |L - L_ref| / L_ref of luminance, all
// spheres and each one), and floor pixels (mean |ratio - ratio_ref|, ratio = pixel /
// background). The 1280x720 render is timed only. One CSV row per run; the 320x180
// pictures (reference and ours) are written as EXR beside the CSV.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "ibl/error.h"
#include "ibl/image_io.h"
#include "ibl/reference_tracer.h"
#include "ibl/scene_file.h"
#include "ibl/sky.h"
#include "ibl/tracer.h"

namespace {

using namespace ibl;

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

struct Errors {
  double spheres = 0;              // all spheres' interior pixels
  std::vector<double> per_sphere;  // each sphere's
  int sphere_pixels = 0;
};

Errors compare(const std::vector<Rgb>& ours, const ReferenceResult& ref, const Scene& scene) {
  Errors e;
  RegionError all;
  for (std::size_t k = 0; k < scene.objects.size(); ++k) {
    const RegionError r = region_error(ours, ref, static_cast<int>(k));
    e.per_sphere.push_back(r.relative());
    all.abs_diff += r.abs_diff;
    all.reference += r.reference;
    all.pixels += r.pixels;
  }
  e.spheres = all.relative();
  e.sphere_pixels = all.pixels;
  return e;
}

// The linear picture as EXR beside the CSV, for a look at where the errors are.
void save_image(const std::string& path, int w, int h, const std::vector<Rgb>& px) {
  EnvMap img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) img.set(x, y, px[static_cast<std::size_t>(y) * w + x]);
  SaveOptions so;
  so.overwrite = true;
  save_envmap(path, img, so);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s OUT.csv EXAMPLES_DIR [MAP...]\n", argv[0]);
    return 2;
  }
  try {
    const std::string csv = argv[1];
    const std::string examples = argv[2];
    std::vector<std::string> maps;
    for (int i = 3; i < argc; ++i) maps.push_back(argv[i]);
    if (maps.empty()) maps.push_back("builtin:sky");
    FILE* out = std::fopen(csv.c_str(), "w");
    if (!out) {
      std::fprintf(stderr, "cannot write %s\n", csv.c_str());
      return 1;
    }
    std::fprintf(out, "map,config,width,height,samples,secondary,seconds,lighting_seconds,"
                      "sphere_mean_rel_error,floor_mean_abs_ratio_error,per_sphere\n");
    const Scene base = load_scene(examples + "/five_spheres.json");
    for (const std::string& map_path : maps) {
      const EnvMap input = map_path == "builtin:sky" ? make_sky(1024, 512) : load_envmap(map_path).map;
      std::string name = std::filesystem::path(map_path).stem().string();
      for (char& ch : name) if (ch == ':') ch = '_';  // builtin:sky -> builtin_sky, a plain file name
      Scene scene = base;
      scene.environment.map = map_path;
      scene.camera.width = 320;
      scene.camera.height = 180;
      ReferenceSettings rs;
      rs.samples = 1024;
      rs.floor_samples = 512;
      const ReferenceResult ref = render_reference(scene, input, rs);
      // The reference's floor ratio: its pixel over the background, which an empty scene's
      // reference gives exactly (no objects: the background itself).
      Scene empty = scene;
      empty.objects.clear();
      empty.floor.enabled = false;
      const ReferenceResult bg = render_reference(empty, input, rs);
      std::printf("%s: reference %.1f s\n", name.c_str(), ref.seconds);
      const std::string stem = (std::filesystem::path(csv).parent_path() /
                                std::filesystem::path(csv).stem()).string() + "_" + name;
      save_image(stem + "_reference.exr", ref.width, ref.height, ref.linear);
      std::fflush(stdout);
      struct Run { const char* label; int w, h, samples; bool secondary; };
      const Run runs[] = {{"1 sample", 320, 180, 1, false}, {"4 samples (default)", 320, 180, 4, false},
                          {"16 samples", 320, 180, 16, false}, {"4 samples + secondary rays", 320, 180, 4, true},
                          {"4 samples 1280x720", 1280, 720, 4, false}};
      for (const Run& run : runs) {
        Scene s = scene;
        s.camera.width = run.w;
        s.camera.height = run.h;
        s.render.samples = run.samples;
        s.render.secondary_rays = run.secondary;
        LightingOptions lo;
        lo.verify = false;
        lo.tolerance = s.render.tolerance;
        const auto t0 = std::chrono::steady_clock::now();
        const Lighting light = prepare_lighting(input, s, lo);
        const double lighting_seconds = seconds_since(t0);
        const RenderResult r = render(s, light);
        const double total = seconds_since(t0);
        if (run.w == 320) {
          save_image(stem + "_" + std::to_string(run.samples) + (run.secondary ? "_secondary" : "") + ".exr",
                     r.width, r.height, r.linear);
        }
        double sphere_err = -1, floor_err = -1;
        std::string per;
        if (run.w == 320) {
          const Errors e = compare(r.linear, ref, s);
          sphere_err = e.spheres;
          for (double v : e.per_sphere) per += (per.empty() ? "" : " ") + std::to_string(v);
          // Floor: mean |ratio - ratio_ref| over interior floor pixels.
          double sum = 0;
          int count = 0;
          for (int y = 1; y + 1 < 180; ++y)
            for (int x = 1; x + 1 < 320; ++x) {
              const std::size_t i = static_cast<std::size_t>(y) * 320 + x;
              bool interior = true;
              for (int dy = -1; dy <= 1 && interior; ++dy)
                for (int dx = -1; dx <= 1; ++dx)
                  if (ref.object[(y + dy) * 320 + x + dx] != ReferenceResult::kFloor) interior = false;
              if (!interior) continue;
              const double b = luminance(bg.linear[i]);
              if (b <= 0) continue;
              sum += std::abs(luminance(r.linear[i]) / b - luminance(ref.linear[i]) / b);
              ++count;
            }
          floor_err = count ? sum / count : 0;
        }
        std::fprintf(out, "%s,%s,%d,%d,%d,%d,%.4f,%.4f,%.6f,%.6f,%s\n", name.c_str(), run.label, run.w,
                     run.h, run.samples, run.secondary ? 1 : 0, total, lighting_seconds, sphere_err,
                     floor_err, per.c_str());
        std::fflush(out);
        std::printf("  %-28s %5dx%-4d %7.2f s (lighting %.2f s)  spheres %.2f%%  floor ratio %.4f  [%s]\n",
                    run.label, run.w, run.h, total, lighting_seconds, 100 * sphere_err, floor_err, per.c_str());
        std::fflush(stdout);
      }
    }
    std::fclose(out);
  } catch (const ibl::Error& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}
