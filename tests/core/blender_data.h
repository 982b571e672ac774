// The eight CC0 panoramas of Debian's blender-data package (1024 x 512 float EXR).
#pragma once

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "ibl/envmap.h"
#include "ibl/image_io.h"

namespace ibl::test {

inline const std::vector<std::string>& blender_data_maps() {
  static const std::vector<std::string> names = {"city", "courtyard", "forest", "interior",
                                                 "night", "studio", "sunrise", "sunset"};
  return names;
}

inline std::string blender_data_path(const std::string& name) {
  return std::string(IBL_BLENDER_DATA_DIR) + "/" + name + ".exr";
}

// The panorama's map; throws (and so fails the test, loudly) if it is not installed.
inline EnvMap load_blender_data(const std::string& name) {
  const std::string path = blender_data_path(name);
  if (!std::filesystem::exists(path)) {
    throw std::runtime_error(path + " not found: the blender-data tests need Debian's blender-data package "
                             "(or IBL_BLENDER_DATA_DIR pointing at its studiolights/world folder)");
  }
  return load_envmap(path).map;
}

}  // namespace ibl::test
