// Options every command that reads a map shares.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "ibl/memory_budget.h"
#include "map_source.h"

namespace ibl_cli {

inline void add_map_options(CLI::App& cmd, MapSourceOptions& opt, std::string& convention) {
  cmd.add_option("--convention", convention, "How the file maps to directions: blender, povray, glsl")
      ->default_val("blender");
  cmd.add_flag("--replace-nonfinite", opt.load.replace_nonfinite,
               "Load maps with NaN/Inf pixels, replacing them by 0");
  cmd.add_flag("--any-aspect", opt.load.any_aspect,
               "Load images far from 2:1 (wider than 16:1 or taller than 1:4) instead of refusing them");
  // The default budget follows the memory there is (issue 16): a map this machine cannot
  // prefilter is refused with a message, not killed by the kernel, and a 32k map is read
  // where it fits.
  opt.available_memory = ibl::available_memory_bytes();
  opt.load.max_pixels = ibl::memory_pixel_budget(opt.available_memory);
  cmd.add_option("--max-pixels", opt.load.max_pixels,
                 "Refuse larger images (default: what the available memory holds at " +
                     std::to_string(static_cast<int>(ibl::kPrefilterBytesPerTexel)) + " bytes a pixel)")
      ->default_val(opt.load.max_pixels)
      ->check(CLI::PositiveNumber);
  cmd.add_option("--sky-width", opt.builtin_width, "Width of builtin:sky")
      ->default_val(opt.builtin_width)
      ->check(CLI::Range(2, 32768));
}

}  // namespace ibl_cli
