// Fuzzes the scene file parser, ibl::parse_scene (core/include/ibl/scene_file.h), with JSON
// text. Relative paths resolve against the harness's private folder, which holds one small OBJ
// as "mesh.obj" (the seeds name it), so "mesh" objects reach the OBJ reader and the BVH build
// too; the environment map is only named by a scene, never loaded by the parser.
//
// Checks what scene_file.h and scene.h promise: only ibl::Error escapes, with kInvalidArgument
// or the mesh reader's codes, and a parsed scene passes its own validation (objects have a
// shape and a material in range), which the renderer relies on.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <fstream>
#include <string>

#include "fuzz_support.h"
#include "ibl/error.h"
#include "ibl/scene.h"
#include "ibl/scene_file.h"

namespace {

// A unit quad with normals, written once; corpus/scene_file seeds use it by name.
void write_mesh() {
  std::ofstream out(ibl_fuzz::folder() + "/mesh.obj");
  out << "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1 4//1\n";
  if (!out) ibl_fuzz::fail("cannot write mesh.obj");
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  ibl_fuzz::init();
  write_mesh();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const ibl::Scene scene = ibl::parse_scene(text, "fuzz.json", ibl_fuzz::folder());
    // What validate() promised, asked again through the public surface a renderer uses.
    for (const ibl::SceneObject& o : scene.objects) {
      if (!o.shape) ibl_fuzz::fail("object without a shape");
      if (o.material < 0 || o.material >= static_cast<int>(scene.materials.size())) {
        ibl_fuzz::fail("material index out of range");
      }
      (void)o.shape->bounds();
    }
    const std::vector<double> exponents = ibl::scene_exponents(scene);
    if (!std::is_sorted(exponents.begin(), exponents.end()) ||
        std::adjacent_find(exponents.begin(), exponents.end()) != exponents.end()) {
      ibl_fuzz::fail("scene_exponents not sorted and unique");
    }
    for (double n : exponents) {
      if (!std::isfinite(n) || n < 0) ibl_fuzz::fail("scene_exponents holds " + std::to_string(n));
    }
    (void)ibl::scene_needs_diffuse(scene);
    (void)ibl::resolve_scene_path(scene, scene.environment.map);
  } catch (const ibl::Error& e) {
    // The parser's own errors and the OBJ reader's (a missing file, an unreadable one).
    const ibl::ErrorCode c = e.code();
    if (c != ibl::ErrorCode::kInvalidArgument && c != ibl::ErrorCode::kFileNotFound &&
        c != ibl::ErrorCode::kFileUnreadable) {
      ibl_fuzz::fail(std::string("undocumented code ") + ibl::error_code_name(c) + ": " + e.what());
    }
  } catch (const std::exception& e) {
    ibl_fuzz::fail(std::string("an exception other than ibl::Error: ") + e.what());
  }
  return 0;
}
