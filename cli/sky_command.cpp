// `ibl sky -o FILE`: write the built-in sky.
#include <cstdio>
#include <memory>

#include "commands.h"
#include "ibl/image_io.h"
#include "ibl/sky.h"
#include "output_files.h"

namespace ibl_cli {

namespace {

struct SkyArgs {
  std::string output;
  int width = 1024;
  bool half = false;
  bool force = false;
};

void run_sky(const SkyArgs& a) {
  const ibl::EnvMap sky = ibl::make_sky(a.width, a.width / 2);
  ibl::SaveOptions save;
  save.pixel_type = a.half ? ibl::PixelType::kHalf : ibl::PixelType::kFloat;
  save.overwrite = a.force;
  OutputSet outputs(a.force);
  outputs.add_map(a.output, sky, save);
  outputs.commit();
  const ibl::SkyParams p = ibl::default_sky_params();
  std::printf("wrote %s (%d x %d, Blender convention); sun toward (%.5f, %.5f, %.5f), "
              "half-angle %.3f deg, E_sun (%.4g, %.4g, %.4g)\n",
              a.output.c_str(), sky.width(), sky.height(), p.sun_direction.x, p.sun_direction.y,
              p.sun_direction.z, p.sun_half_angle * 180.0 / ibl::kPi, p.sun_irradiance.x,
              p.sun_irradiance.y, p.sun_irradiance.z);
}

}  // namespace

void add_sky_command(CLI::App& app) {
  auto args = std::make_shared<SkyArgs>();
  CLI::App* cmd = app.add_subcommand("sky", "Write the built-in procedural sky (sun of known energy) to a file");
  cmd->add_option("-o,--output", args->output, "Output .exr or .hdr")->required();
  cmd->add_option("--width", args->width, "Width in texels (height is half)")
      ->default_val(1024)
      ->check(CLI::Range(2, 32768));
  cmd->add_flag("--half", args->half, "Write half-float EXR");
  cmd->add_flag("--force", args->force, "Replace an existing file");
  cmd->callback([args] { run_sky(*args); });
}

}  // namespace ibl_cli
