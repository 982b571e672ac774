#include "render/sphere_occluders.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "sphere/cap_moment.h"

namespace ibl {

namespace {

// Every object as a ball: a sphere exactly, another shape by its bounding sphere (which may
// only ever send a point back to the samples).
struct Ball {
  Vec3 centre;
  double radius;
  bool sphere;
};

std::vector<Ball> balls_of(const Scene& scene) {
  std::vector<Ball> balls;
  for (const SceneObject& o : scene.objects) {
    if (o.shape->kind() == ShapeKind::kSphere) {
      const Sphere& sp = static_cast<const SphereShape&>(*o.shape).sphere();
      balls.push_back({sp.center, sp.radius, true});
    } else {
      const Bounds b = o.shape->bounds();
      balls.push_back({b.center(), (b.hi - b.lo).length() * 0.5, false});
    }
  }
  return balls;
}

// The map frame is the world turned by -rotation about +Z (tracer.h).
struct Rotation {
  double c = 1, s = 0;
  explicit Rotation(double angle) : c(std::cos(angle)), s(std::sin(angle)) {}
  Vec3 from_map(const Vec3& m) const { return Vec3(c * m.x - s * m.y, s * m.x + c * m.y, m.z); }
  Vec3 to_map(const Vec3& w) const { return Vec3(c * w.x + s * w.y, -s * w.x + c * w.y, w.z); }
};

double angle_between(const Vec3& a, const Vec3& b) { return std::acos(std::clamp(a.dot(b), -1.0, 1.0)); }

}  // namespace

SunBlockedMomentFn sun_blocked_by_spheres(const Scene& scene, const DiskLight& sun_map, double rotation) {
  if (!(sun_map.extent > 0.0)) return {};
  const std::vector<Ball> balls = balls_of(scene);
  const Rotation rot(rotation);
  const Vec3 d = rot.from_map(sun_map.direction).normalized();
  const double a = std::acos(std::clamp(1.0 - sun_map.extent, -1.0, 1.0));
  return [balls, d, a, rot](const Vec3& p_map, Vec3* blocked) {
    const Vec3 p = rot.from_map(p_map);
    Vec3 sum(0, 0, 0);
    std::vector<std::pair<Vec3, double>> caps;  // the blocking caps met so far
    for (const Ball& ball : balls) {
      if (!std::isfinite(ball.radius)) return false;
      const Vec3 to = ball.centre - p;
      const double dist = to.length();
      if (!(dist > ball.radius)) return false;
      const Vec3 c = to * (1.0 / dist);
      const double b = std::asin(ball.radius / dist);
      if (angle_between(c, d) >= a + b) continue;  // misses the disk
      if (!ball.sphere) return false;
      for (const auto& [other, ob] : caps) {
        if (angle_between(other, c) < ob + b) return false;  // two caps overlap
      }
      caps.emplace_back(c, b);
      sum += lens_moment(d, a, c, b);
    }
    *blocked = rot.to_map(sum);
    return true;
  };
}

EnvBlockedCapsFn sky_blocked_by_spheres(const Scene& scene, double occlusion_distance, double floor_height,
                                        double rotation) {
  const std::vector<Ball> balls = balls_of(scene);
  if (std::none_of(balls.begin(), balls.end(), [](const Ball& b) { return b.sphere; })) return {};
  const Rotation rot(rotation);
  const double D = occlusion_distance;
  return [balls, D, floor_height, rot](const Vec3& p_map, std::vector<BlockedCap>* caps) {
    const Vec3 p = rot.from_map(p_map);
    caps->clear();
    for (const Ball& ball : balls) {
      if (!std::isfinite(ball.radius)) return false;
      const Vec3 to = ball.centre - p;
      const double dist = to.length();
      if (dist - ball.radius >= D) continue;  // wholly beyond the occlusion distance
      if (!ball.sphere) return false;
      // Below the plane's top, the sphere would hide directions under the horizon too (and
      // the plane would cut it): the samples handle that.
      if (ball.centre.z - ball.radius < floor_height - 1e-9 || !(dist > ball.radius)) return false;
      const Vec3 c = to * (1.0 / dist);
      double b = std::asin(ball.radius / dist);
      // The near hit along a direction at angle theta from c is at
      //   t = dist cos theta - sqrt(R^2 - dist^2 sin^2 theta),
      // growing from dist - R at the centre to the tangent sqrt(dist^2 - R^2) at the rim, so
      // the directions blocked within D are the cap where t < D:
      //   cos theta > (D^2 + dist^2 - R^2) / (2 D dist).
      if (D * D < dist * dist - ball.radius * ball.radius) {
        b = std::acos(std::clamp((D * D + dist * dist - ball.radius * ball.radius) / (2 * D * dist), -1.0, 1.0));
      }
      caps->push_back({rot.to_map(c), b});
    }
    return true;
  };
}

}  // namespace ibl
