// Where the CLI's maps come from: a file, or the built-in sky ("builtin:sky").
#pragma once

#include <cstdint>
#include <string>

#include "ibl/image_io.h"

namespace ibl_cli {

constexpr const char* kBuiltinSky = "builtin:sky";

struct MapSourceOptions {
  ibl::LoadOptions load;
  int builtin_width = 1024;  // size of the built-in sky (height is half)
  // The memory available when the command started (ibl/memory_budget.h), from which the
  // default --max-pixels came; -1 if unknown.
  std::int64_t available_memory = -1;
};

// Loads `source`: a file through ibl::load_envmap, or builtin:sky made at builtin_width.
ibl::LoadedMap load_map_source(const std::string& source, const MapSourceOptions& options);

}  // namespace ibl_cli
