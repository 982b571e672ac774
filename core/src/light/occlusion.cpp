#include "ibl/occlusion.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "ibl/error.h"

namespace ibl {

namespace {

bool finite(const Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// The lower end of the segment that may be blocked: see SimpleScene::epsilon.
double guard(const SimpleScene& scene, const Vec3& origin) {
  const double scale = std::max({std::abs(origin.x), std::abs(origin.y), std::abs(origin.z)});
  return scene.epsilon * (1.0 + scale);
}

// A solid occupying [t_near, t_far] of the line blocks the segment [lo, hi] if they overlap.
bool overlaps(double t_near, double t_far, double lo, double hi) {
  return t_near <= hi && t_far >= lo;
}

}  // namespace

bool intersect_sphere(const Sphere& sphere, const Vec3& origin, const Vec3& direction,
                      double* t_near, double* t_far) {
  const Vec3 f = origin - sphere.center;
  const double a = direction.dot(direction);
  const double b = f.dot(direction);
  const double c = f.dot(f) - sphere.radius * sphere.radius;
  // |f - (b/a) d| is the distance from the centre to the line: no cancellation in b^2 - ac.
  const Vec3 closest = f - direction * (b / a);
  const double disc = a * (sphere.radius * sphere.radius - closest.dot(closest));
  if (!(disc >= 0.0)) return false;  // also rejects NaN from a zero direction
  const double q = -(b + std::copysign(std::sqrt(disc), b));
  double t0, t1;
  if (q == 0.0) {
    // b = 0 and disc = 0: the line touches the sphere at the origin itself (c = 0).
    t0 = t1 = 0.0;
  } else {
    t0 = q / a;
    t1 = c / q;
  }
  if (t0 > t1) std::swap(t0, t1);
  *t_near = t0;
  *t_far = t1;
  return true;
}

bool intersect_box(const Box& box, const Vec3& origin, const Vec3& direction, double* t_near,
                   double* t_far) {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    const double o = origin[i];
    const double d = direction[i];
    if (d == 0.0) {
      // Parallel to the slab: inside it for all t, or for none.
      if (o < box.lo[i] || o > box.hi[i]) return false;
      continue;
    }
    double ta = (box.lo[i] - o) / d;
    double tb = (box.hi[i] - o) / d;
    if (ta > tb) std::swap(ta, tb);
    lo = std::max(lo, ta);
    hi = std::min(hi, tb);
    if (lo > hi) return false;
  }
  *t_near = lo;
  *t_far = hi;
  return true;
}

bool scene_occludes(const SimpleScene& scene, const Vec3& origin, const Vec3& direction,
                    double t_max) {
  const double t_min = guard(scene, origin);
  if (!(t_max >= t_min)) return false;  // an empty segment blocks nothing
  double t_near = 0, t_far = 0;
  for (const Sphere& s : scene.spheres) {
    if (intersect_sphere(s, origin, direction, &t_near, &t_far) &&
        overlaps(t_near, t_far, t_min, t_max)) {
      return true;
    }
  }
  for (const Box& b : scene.boxes) {
    if (intersect_box(b, origin, direction, &t_near, &t_far) &&
        overlaps(t_near, t_far, t_min, t_max)) {
      return true;
    }
  }
  return false;
}

OcclusionFn make_occlusion(const SimpleScene& scene) {
  if (!std::isfinite(scene.epsilon) || scene.epsilon < 0.0) {
    throw Error(ErrorCode::kInvalidArgument, "make_occlusion: epsilon must be finite and >= 0");
  }
  for (std::size_t i = 0; i < scene.spheres.size(); ++i) {
    const Sphere& s = scene.spheres[i];
    if (!finite(s.center) || !std::isfinite(s.radius) || !(s.radius > 0.0)) {
      throw Error(ErrorCode::kInvalidArgument,
                  "make_occlusion: sphere " + std::to_string(i) +
                      " needs a finite centre and a finite radius > 0");
    }
  }
  for (std::size_t i = 0; i < scene.boxes.size(); ++i) {
    const Box& b = scene.boxes[i];
    if (!finite(b.lo) || !finite(b.hi) || b.lo.x > b.hi.x || b.lo.y > b.hi.y || b.lo.z > b.hi.z) {
      throw Error(ErrorCode::kInvalidArgument,
                  "make_occlusion: box " + std::to_string(i) +
                      " needs finite corners with lo <= hi on every axis");
    }
  }
  return [scene](const Vec3& origin, const Vec3& direction, double t_max) {
    return scene_occludes(scene, origin, direction, t_max);
  };
}

}  // namespace ibl
