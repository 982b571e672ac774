// Options every command that reads a map shares.
#pragma once

#include <CLI/CLI.hpp>

#include "map_source.h"

namespace ibl_cli {

inline void add_map_options(CLI::App& cmd, MapSourceOptions& opt, std::string& convention) {
  cmd.add_option("--convention", convention, "How the file maps to directions: blender, povray, glsl")
      ->default_val("blender");
  cmd.add_flag("--replace-nonfinite", opt.load.replace_nonfinite,
               "Load maps with NaN/Inf pixels, replacing them by 0");
  cmd.add_flag("--any-aspect", opt.load.any_aspect,
               "Load images far from 2:1 (wider than 16:1 or taller than 1:4) instead of refusing them");
  cmd.add_option("--max-pixels", opt.load.max_pixels, "Refuse larger images")
      ->default_val(opt.load.max_pixels)
      ->check(CLI::PositiveNumber);
  cmd.add_option("--sky-width", opt.builtin_width, "Width of builtin:sky")
      ->default_val(opt.builtin_width)
      ->check(CLI::Range(2, 32768));
}

}  // namespace ibl_cli
