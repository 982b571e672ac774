// The surfaces the tracer renders: a common interface and the analytic shapes (sphere, box,
// plane). Meshes are in mesh.h, the Mandelbulb in mandelbulb.h.
#pragma once

#include <limits>
#include <memory>

#include "ibl/occlusion.h"
#include "ibl/types.h"

namespace ibl {

struct Ray {
  Vec3 origin{0, 0, 0};
  Vec3 direction{0, 0, 1};  // unit
};

struct SurfaceHit {
  double t = std::numeric_limits<double>::infinity();
  Vec3 normal{0, 0, 1};  // unit, the shading normal, on the side the ray came from
  // How far to lift the origin of a ray leaving this point along its normal so that it
  // cannot hit the same surface again at t ~ 0: a few ulps of the position for analytic
  // shapes, a few times the hit threshold for a sphere-traced fractal.
  double offset = 0;
  // The surface's curvature at the hit (1 / R for a sphere: > 0 where it bulges toward the
  // ray, < 0 seen from inside), for the ray cones of render/footprint.h; 0 for planes and
  // boxes, and for meshes and the Mandelbulb, whose footprints are then not widened.
  double curvature = 0;
};

// Axis-aligned bounds of a shape (for the scene's culling and the BVH of meshes).
struct Bounds {
  Vec3 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
          std::numeric_limits<double>::infinity()};
  Vec3 hi{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
          -std::numeric_limits<double>::infinity()};
  void extend(const Vec3& p);
  void extend(const Bounds& b);
  bool empty() const { return lo.x > hi.x; }
  Vec3 center() const { return (lo + hi) * 0.5; }
  double surface_area() const;
};

// The part [t0, t1] of the ray inside the bounds (slab test), or false.
bool ray_bounds(const Bounds& b, const Ray& ray, const Vec3& inv_direction, double t_min,
                double t_max, double* t0, double* t1);

// What a shape is, so that a consumer (the exporters) can write each kind in its own terms and
// reach its parameters through the concrete class: kSphere is a SphereShape (sphere()), kBox a
// BoxShape (box()), kPlane a PlaneShape (point(), normal(), half_size(), u(), v()), kMesh a
// MeshShape (mesh(), source(); render/mesh.h), kMandelbulb a MandelbulbShape (params();
// render/mandelbulb.h). These classes are final; a shape defined outside the library keeps the
// default kOther, so a kind always names the concrete class.
enum class ShapeKind : int { kSphere, kBox, kPlane, kMesh, kMandelbulb, kOther };

class Shape {
 public:
  virtual ~Shape() = default;
  virtual ShapeKind kind() const { return ShapeKind::kOther; }
  // The nearest intersection with t in (t_min, t_max), or false. Safe for concurrent calls.
  virtual bool intersect(const Ray& ray, double t_min, double t_max, SurfaceHit* hit) const = 0;
  // Whether any intersection lies in (t_min, t_max); may stop at the first one found.
  virtual bool occludes(const Ray& ray, double t_min, double t_max) const {
    SurfaceHit h;
    return intersect(ray, t_min, t_max, &h);
  }
  // Bounds of the shape (infinite for an unbounded plane).
  virtual Bounds bounds() const = 0;
  // The cost of one ray test relative to a sphere's, for Scene::estimated_work().
  virtual double ray_cost() const { return 1.0; }
};

// A ray-sphere test with the precise roots of occlusion.h (Haines et al. 2019).
class SphereShape final : public Shape {
 public:
  explicit SphereShape(const Sphere& s);  // throws Error(kInvalidArgument) for a bad radius
  bool intersect(const Ray& ray, double t_min, double t_max, SurfaceHit* hit) const override;
  Bounds bounds() const override;
  ShapeKind kind() const override { return ShapeKind::kSphere; }
  const Sphere& sphere() const { return sphere_; }

 private:
  Sphere sphere_;
};

// An axis-aligned box (slab test, Kay and Kajiya 1986); the normal is that of the face hit.
class BoxShape final : public Shape {
 public:
  explicit BoxShape(const Box& b);  // throws Error(kInvalidArgument) for lo > hi
  bool intersect(const Ray& ray, double t_min, double t_max, SurfaceHit* hit) const override;
  Bounds bounds() const override;
  ShapeKind kind() const override { return ShapeKind::kBox; }
  const Box& box() const { return box_; }

 private:
  Box box_;
};

// A plane through `point` with `normal`, two-sided; half_size > 0 bounds it to the square
// |u|, |v| <= half_size in the frame make_frame(normal) (infinite if +inf).
class PlaneShape final : public Shape {
 public:
  PlaneShape(const Vec3& point, const Vec3& normal,
             double half_size = std::numeric_limits<double>::infinity());
  bool intersect(const Ray& ray, double t_min, double t_max, SurfaceHit* hit) const override;
  Bounds bounds() const override;
  ShapeKind kind() const override { return ShapeKind::kPlane; }
  const Vec3& point() const { return point_; }
  const Vec3& normal() const { return normal_; }  // unit
  double half_size() const { return half_size_; }
  // The square's frame (make_frame(normal)): its corners are point +- u h +- v h.
  const Vec3& u() const { return u_; }
  const Vec3& v() const { return v_; }

 private:
  Vec3 point_;
  Vec3 normal_;
  Vec3 u_, v_;
  double half_size_;
};

// A lift of a point's origin that clears rounding: 1e-9 (1 + max |p_i|), as SimpleScene.
double position_offset(const Vec3& p);

}  // namespace ibl
