#include "render/sun_blocked.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "sphere/cap_moment.h"

namespace ibl {

SunBlockedMomentFn sun_blocked_by_spheres(const Scene& scene, const DiskLight& sun_map, double rotation) {
  if (!(sun_map.extent > 0.0)) return {};
  struct Ball {
    Vec3 centre;
    double radius;
    bool sphere;  // false: another shape's bounding sphere
  };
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
  const double cr = std::cos(rotation), sr = std::sin(rotation);
  const auto from_map = [cr, sr](const Vec3& m) { return Vec3(cr * m.x - sr * m.y, sr * m.x + cr * m.y, m.z); };
  const auto to_map = [cr, sr](const Vec3& w) { return Vec3(cr * w.x + sr * w.y, -sr * w.x + cr * w.y, w.z); };
  const Vec3 d = from_map(sun_map.direction).normalized();
  const double a = std::acos(std::clamp(1.0 - sun_map.extent, -1.0, 1.0));
  return [balls, d, a, from_map, to_map](const Vec3& p_map, Vec3* blocked) {
    const Vec3 p = from_map(p_map);
    Vec3 sum(0, 0, 0);
    std::vector<std::pair<Vec3, double>> caps;  // the blocking caps met so far
    for (const Ball& ball : balls) {
      if (!std::isfinite(ball.radius)) return false;
      const Vec3 to = ball.centre - p;
      const double dist = to.length();
      if (!(dist > ball.radius)) return false;
      const Vec3 c = to * (1.0 / dist);
      const double b = std::asin(ball.radius / dist);
      if (std::acos(std::clamp(c.dot(d), -1.0, 1.0)) >= a + b) continue;  // misses the disk
      if (!ball.sphere) return false;
      for (const auto& [other, ob] : caps) {
        if (std::acos(std::clamp(other.dot(c), -1.0, 1.0)) < ob + b) return false;  // overlap
      }
      caps.emplace_back(c, b);
      sum += lens_moment(d, a, c, b);
    }
    *blocked = to_map(sum);
    return true;
  };
}

}  // namespace ibl
