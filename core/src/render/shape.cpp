#include "ibl/shape.h"

#include <algorithm>
#include <cmath>

#include "ibl/error.h"
#include "sphere/frame.h"

namespace ibl {

namespace {

bool finite(const Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// The normal facing the incoming ray (two-sided shading).
Vec3 facing(const Vec3& n, const Vec3& direction) { return n.dot(direction) > 0 ? -n : n; }

}  // namespace

double position_offset(const Vec3& p) {
  // Analytic roots are accurate to a few ulps of the position; 1e-8 relative clears them by
  // orders of magnitude and is far below any distance that matters in a scene.
  return 1e-8 * (1.0 + std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)}));
}

void Bounds::extend(const Vec3& p) {
  lo = Vec3(std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z));
  hi = Vec3(std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z));
}

void Bounds::extend(const Bounds& b) {
  if (b.empty()) return;
  extend(b.lo);
  extend(b.hi);
}

double Bounds::surface_area() const {
  if (empty()) return 0;
  const Vec3 d = hi - lo;
  return 2.0 * (d.x * d.y + d.y * d.z + d.z * d.x);
}

bool ray_bounds(const Bounds& b, const Ray& ray, const Vec3& inv, double t_min, double t_max,
                double* t0, double* t1) {
  double lo = t_min, hi = t_max;
  for (int i = 0; i < 3; ++i) {
    double a = (b.lo[i] - ray.origin[i]) * inv[i];
    double c = (b.hi[i] - ray.origin[i]) * inv[i];
    if (a > c) std::swap(a, c);
    // NaN (0 * inf for an origin on a slab plane of a parallel ray) must not shrink the
    // interval: max/min with the NaN second keep the first operand.
    lo = a > lo ? a : lo;
    hi = c < hi ? c : hi;
    if (lo > hi) return false;
  }
  *t0 = lo;
  *t1 = hi;
  return true;
}

SphereShape::SphereShape(const Sphere& s) : sphere_(s) {
  if (!(s.radius > 0) || !std::isfinite(s.radius) || !finite(s.center)) {
    throw Error(ErrorCode::kInvalidArgument, "sphere: radius must be finite and > 0");
  }
}

bool SphereShape::intersect(const Ray& ray, double t_min, double t_max, SurfaceHit* hit) const {
  double t0, t1;
  if (!intersect_sphere(sphere_, ray.origin, ray.direction, &t0, &t1)) return false;
  double t = t0 > t_min ? t0 : t1;
  if (!(t > t_min && t < t_max)) return false;
  const Vec3 p = ray.origin + ray.direction * t;
  hit->t = t;
  hit->normal = facing((p - sphere_.center) / sphere_.radius, ray.direction).normalized();
  hit->offset = position_offset(p) + 1e-12 * sphere_.radius;
  hit->curvature = (t == t0 ? 1.0 : -1.0) / sphere_.radius;
  return true;
}

Bounds SphereShape::bounds() const {
  Bounds b;
  const Vec3 r(sphere_.radius, sphere_.radius, sphere_.radius);
  b.extend(sphere_.center - r);
  b.extend(sphere_.center + r);
  return b;
}

BoxShape::BoxShape(const Box& b) : box_(b) {
  if (!finite(b.lo) || !finite(b.hi) || b.lo.x > b.hi.x || b.lo.y > b.hi.y || b.lo.z > b.hi.z) {
    throw Error(ErrorCode::kInvalidArgument, "box: corners must be finite with lo <= hi");
  }
}

bool BoxShape::intersect(const Ray& ray, double t_min, double t_max, SurfaceHit* hit) const {
  double t0, t1;
  if (!intersect_box(box_, ray.origin, ray.direction, &t0, &t1)) return false;
  const double t = t0 > t_min ? t0 : t1;
  if (!(t > t_min && t < t_max)) return false;
  const Vec3 p = ray.origin + ray.direction * t;
  // The face hit: the axis where p is closest to a face, relative to the box's size.
  const Vec3 size = box_.hi - box_.lo;
  double best = std::numeric_limits<double>::infinity();
  Vec3 n(0, 0, 0);
  for (int i = 0; i < 3; ++i) {
    const double scale = size[i] > 0 ? size[i] : 1.0;
    const double dlo = std::abs(p[i] - box_.lo[i]) / scale;
    const double dhi = std::abs(p[i] - box_.hi[i]) / scale;
    if (dlo < best) { best = dlo; n = Vec3(0, 0, 0); n[i] = -1; }
    if (dhi < best) { best = dhi; n = Vec3(0, 0, 0); n[i] = 1; }
  }
  hit->t = t;
  hit->normal = facing(n, ray.direction);
  hit->offset = position_offset(p);
  return true;
}

Bounds BoxShape::bounds() const {
  Bounds b;
  b.extend(box_.lo);
  b.extend(box_.hi);
  return b;
}

PlaneShape::PlaneShape(const Vec3& point, const Vec3& normal, double half_size)
    : point_(point), half_size_(half_size) {
  if (!finite(point) || !finite(normal) || normal.length() == 0 || !(half_size > 0)) {
    throw Error(ErrorCode::kInvalidArgument,
                "plane: point and normal must be finite, the normal non-zero, the size > 0");
  }
  normal_ = normal.normalized();
  const Frame f = make_frame(normal_);
  u_ = f.t;
  v_ = f.b;
}

bool PlaneShape::intersect(const Ray& ray, double t_min, double t_max, SurfaceHit* hit) const {
  const double denom = ray.direction.dot(normal_);
  if (denom == 0) return false;
  const double t = (point_ - ray.origin).dot(normal_) / denom;
  if (!(t > t_min && t < t_max)) return false;
  const Vec3 p = ray.origin + ray.direction * t;
  if (std::isfinite(half_size_)) {
    const Vec3 d = p - point_;
    if (std::abs(d.dot(u_)) > half_size_ || std::abs(d.dot(v_)) > half_size_) return false;
  }
  hit->t = t;
  hit->normal = facing(normal_, ray.direction);
  hit->offset = position_offset(p);
  return true;
}

Bounds PlaneShape::bounds() const {
  Bounds b;
  if (!std::isfinite(half_size_)) {
    const double inf = std::numeric_limits<double>::infinity();
    b.lo = Vec3(-inf, -inf, -inf);
    b.hi = Vec3(inf, inf, inf);
    return b;
  }
  for (int i = -1; i <= 1; i += 2) {
    for (int j = -1; j <= 1; j += 2) b.extend(point_ + u_ * (i * half_size_) + v_ * (j * half_size_));
  }
  return b;
}

}  // namespace ibl
