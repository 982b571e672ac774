// The tracer's scene file: JSON, documented in docs/scene_format.md. Every key is checked
// (an unknown key is an error, so a typo is not silently ignored) and every error names the
// file and the key.
#pragma once

#include <string>

#include "ibl/scene.h"

namespace ibl {

// Reads and validates a scene. Relative paths inside (the map, OBJ meshes) are resolved
// against the scene file's folder (Scene::base_dir). Throws Error: kFileNotFound /
// kFileUnreadable for the file, kInvalidArgument for bad JSON or values (with the key path,
// e.g. "objects[2].radius"), and the mesh loader's errors for OBJ files.
Scene load_scene(const std::string& path);

// The same from JSON text; `origin` names it in messages, `base_dir` resolves paths.
Scene parse_scene(const std::string& text, const std::string& origin, const std::string& base_dir);

// The environment map path with base_dir applied ("builtin:..." unchanged).
std::string resolve_scene_path(const Scene& scene, const std::string& path);

}  // namespace ibl
