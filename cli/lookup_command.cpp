// `ibl lookup MAP --dir X,Y,Z`: where a direction lands in a map and what it reads there.
// Used by the convention tests against Blender and POV-Ray, and handy for debugging.
#include <cmath>
#include <iostream>
#include <memory>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "ibl/equirect.h"
#include "ibl/error.h"
#include "map_options.h"

namespace ibl_cli {

namespace {

struct LookupArgs {
  std::string source;
  std::string convention;
  std::vector<double> dir;
  MapSourceOptions map;
};

void run_lookup(const LookupArgs& a) {
  MapSourceOptions opt = a.map;
  opt.load.convention = ibl::parse_convention(a.convention);
  const ibl::Vec3 d(a.dir[0], a.dir[1], a.dir[2]);
  if (!std::isfinite(d.x) || !std::isfinite(d.y) || !std::isfinite(d.z) || !(d.length() > 0.0) ||
      !std::isfinite(d.length())) {
    throw ibl::Error(ibl::ErrorCode::kInvalidArgument,
                     "--dir must be three finite numbers, not all zero (got " + std::to_string(a.dir[0]) +
                         "," + std::to_string(a.dir[1]) + "," + std::to_string(a.dir[2]) + ")");
  }
  const ibl::LoadedMap loaded = load_map_source(a.source, opt);
  const ibl::EnvMap& m = loaded.map;
  const ibl::Vec2 st = ibl::direction_to_image(m.convention(), d);
  const ibl::TexelIndex t = ibl::direction_to_texel(m.convention(), m.width(), m.height(), d);
  const ibl::Rgb bil = m.lookup(d);
  const ibl::Rgb near = m.at(t.x, t.y);
  nlohmann::json j;
  j["direction"] = {d.x, d.y, d.z};
  j["convention"] = ibl::convention_name(m.convention());
  j["s"] = st.x;
  j["t"] = st.y;
  j["texel"] = {t.x, t.y};
  j["bilinear"] = {bil.x, bil.y, bil.z};
  j["nearest"] = {near.x, near.y, near.z};
  std::cout << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
}

}  // namespace

void add_lookup_command(CLI::App& app) {
  auto args = std::make_shared<LookupArgs>();
  CLI::App* cmd = app.add_subcommand("lookup", "Print the image position, texel and value a direction maps to (JSON)");
  cmd->add_option("map", args->source, "An .hdr/.exr/LDR file, or builtin:sky")->required();
  cmd->add_option("--dir", args->dir, "World direction x,y,z (Z up)")->required()->expected(3)->delimiter(',');
  add_map_options(*cmd, args->map, args->convention);
  cmd->callback([args] { run_lookup(*args); });
}

}  // namespace ibl_cli
