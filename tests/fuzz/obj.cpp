// Fuzzes the Wavefront OBJ reader the scene file uses for meshes (ibl::load_obj, internal
// header render/mesh.h) and what is built from its result: the mesh shape's BVH and ray
// traversal. The reader takes only paths, so each input is written to a temporary .obj.
//
// Checks what mesh.h promises: only ibl::Error escapes (kInvalidArgument for bad content),
// every index the reader returns is in range, and on the built shape a ray that hits has a
// finite t inside the asked range and a finite unit normal, and the any-hit query agrees.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "fuzz_support.h"
#include "ibl/error.h"
#include "render/mesh.h"

namespace {

void check_indices(const ibl::TriangleMesh& mesh) {
  const int nv = static_cast<int>(mesh.positions.size());
  const int nn = static_cast<int>(mesh.normals.size());
  if (mesh.normal_ids.size() != mesh.triangles.size()) ibl_fuzz::fail("normal_ids size");
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      if (mesh.triangles[i][k] < 0 || mesh.triangles[i][k] >= nv) ibl_fuzz::fail("vertex index");
      const int n = mesh.normal_ids[i][k];
      if (n < -1 || n >= nn) ibl_fuzz::fail("normal index");
    }
  }
}

// Rays toward the centre of the bounds from outside along the axes and the diagonals, and
// out of the centre: they cross the tree's every level whatever the mesh's scale.
void trace(const ibl::MeshShape& shape) {
  const ibl::Bounds b = shape.bounds();
  const ibl::Vec3 centre = b.center();
  const double reach = (b.hi - b.lo).length() + 1;
  if (!std::isfinite(centre.x) || !std::isfinite(centre.y) || !std::isfinite(centre.z) ||
      !std::isfinite(reach)) {
    return;  // bounds beyond double range: no origin outside them to shoot from
  }
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dz = -1; dz <= 1; ++dz) {
        if (dx == 0 && dy == 0 && dz == 0) continue;
        const ibl::Vec3 d = ibl::Vec3(dx, dy, dz).normalized();
        for (const ibl::Ray& ray : {ibl::Ray{centre - d * reach, d}, ibl::Ray{centre, d}}) {
          ibl::SurfaceHit hit;
          const double t_max = 2 * reach;
          const bool hits = shape.intersect(ray, 0, t_max, &hit);
          if (hits != shape.occludes(ray, 0, t_max)) ibl_fuzz::fail("intersect and occludes disagree");
          if (!hits) continue;
          if (!(hit.t > 0 && hit.t < t_max)) ibl_fuzz::fail("hit t " + std::to_string(hit.t));
          const double len = hit.normal.length();
          if (!std::isfinite(len) || std::fabs(len - 1) > 1e-6) {
            ibl_fuzz::fail("hit normal of length " + std::to_string(len));
          }
        }
      }
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  ibl_fuzz::init();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const ibl_fuzz::TempInput input("input.obj", data, size);
  try {
    ibl::TriangleMesh mesh = ibl::load_obj(input.path());
    check_indices(mesh);
    const ibl::MeshShape shape(std::move(mesh));
    trace(shape);
  } catch (const ibl::Error& e) {
    if (e.code() != ibl::ErrorCode::kInvalidArgument) {
      ibl_fuzz::fail(std::string("unexpected code ") + ibl::error_code_name(e.code()) + ": " +
                     e.what());
    }
  } catch (const std::exception& e) {
    ibl_fuzz::fail(std::string("an exception other than ibl::Error: ") + e.what());
  }
  return 0;
}
