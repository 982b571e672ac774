// Triangle meshes: a Wavefront OBJ reader and a shape traced through a bounding volume
// hierarchy of our own (binned SAH, Wald 2007, "On fast Construction of SAH-based Bounding
// Volume Hierarchies"): simpler to ship than Embree and fast enough for the scenes here.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "ibl/shape.h"

namespace ibl {

struct TriangleMesh {
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;                   // optional per-vertex normals (OBJ vn)
  std::vector<std::array<int, 3>> triangles;   // indices into positions
  std::vector<std::array<int, 3>> normal_ids;  // per corner into normals, -1 = none
};

// Reads v, vn and f (polygons fan-triangulated; v, v/t, v//n, v/t/n; negative indices count
// from the end); other statements (o, g, s, usemtl, vt, ...) are ignored. Throws Error naming
// the file and the line: kFileNotFound / kFileUnreadable, kInvalidArgument for a malformed
// number, an index out of range, a face of fewer than 3 vertices, non-finite coordinates, or
// a file without faces.
TriangleMesh load_obj(const std::string& path);

// Moves and scales a mesh: p' = p * scale + translate (normals are unchanged by a uniform
// scale).
void transform_mesh(TriangleMesh* mesh, double scale, const Vec3& translate);

// Where a mesh came from, as the scene file describes it: the OBJ path as written there and
// the transform_mesh applied after loading. Only for the exporters' comments; an empty file
// means a mesh built in code.
struct MeshSource {
  std::string file;
  double scale = 1;
  Vec3 translate{0, 0, 0};
};

class MeshShape final : public Shape {
 public:
  // Builds the BVH. Degenerate (zero-area) triangles are dropped. Throws
  // Error(kInvalidArgument) for an empty mesh or indices out of range.
  explicit MeshShape(TriangleMesh mesh, MeshSource source = {});
  bool intersect(const Ray& ray, double t_min, double t_max, SurfaceHit* hit) const override;
  bool occludes(const Ray& ray, double t_min, double t_max) const override;
  Bounds bounds() const override { return nodes_.empty() ? Bounds{} : nodes_[0].bounds; }
  ShapeKind kind() const override { return ShapeKind::kMesh; }
  // A BVH descent: about two node tests per level and a few triangles at the leaf.
  double ray_cost() const override;

  // As given, transformed (degenerate triangles too); normal_ids has one entry per triangle.
  const TriangleMesh& mesh() const { return mesh_; }
  const MeshSource& source() const { return source_; }
  std::size_t triangle_count() const { return order_.size(); }
  std::size_t node_count() const { return nodes_.size(); }

 private:
  struct Node {
    Bounds bounds;
    int first = 0;  // leaf: first index in order_; inner: index of the left child
    int count = 0;  // leaf: triangles; inner: 0 (right child = left + 1)
  };
  template <bool kAnyHit>
  bool traverse(const Ray& ray, double t_min, double t_max, SurfaceHit* hit) const;
  int build(int begin, int end, std::vector<Bounds>& tri_bounds, std::vector<Vec3>& centroids);

  TriangleMesh mesh_;
  MeshSource source_;
  std::vector<int> order_;  // triangle indices, leaves reference ranges of it
  std::vector<Node> nodes_;
};

}  // namespace ibl
