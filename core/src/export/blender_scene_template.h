// The body of the script export_blender_script writes: blender_scene_template.py, embedded at
// build time (core/cmake/embed_text.cmake turns it into a generated source in the build
// folder). The exporter writes the scene's data first, as the module globals the template
// reads (CAMERA, WORLD, MATERIALS, OBJECTS, SKIPPED, FLOOR, RENDER), then this text verbatim.
#pragma once

#include <string_view>

namespace ibl {

// The template's bytes, exactly as in the file.
std::string_view blender_scene_template();

}  // namespace ibl
