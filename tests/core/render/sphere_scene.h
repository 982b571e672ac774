// The render tests' common set-up: a constant map, one sphere of radius 1 at the origin seen
// from 4 units away (every sample at the pixel centre, no floor), and the centre ray of a
// pixel with its hit.
#pragma once

#include <cmath>
#include <memory>

#include "ibl/envmap.h"
#include "ibl/scene.h"
#include "ibl/shadow_catcher.h"
#include "ibl/shape.h"
#include "ibl/tracer.h"

namespace ibl::test {

inline EnvMap constant_map(int w, int h, const Rgb& c) {
  EnvMap m(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) m.set(x, y, c);
  return m;
}

// The camera at elevation `elevation` (radians) above the sphere's equator, looking at it.
inline Scene sphere_scene(const Material& m, int size = 24, double elevation = 0.0) {
  Scene s;
  s.camera.position = Vec3(0, -4 * std::cos(elevation), 4 * std::sin(elevation));
  s.camera.look_at = Vec3(0, 0, 0);
  s.camera.up = Vec3(0, 0, 1);
  s.camera.vertical_fov = 0.6;
  s.camera.width = size;
  s.camera.height = size;
  s.materials = {m};
  s.objects.push_back({m.name.empty() ? "ball" : m.name, std::make_shared<SphereShape>(Sphere{Vec3(0, 0, 0), 1.0}), 0});
  s.floor.enabled = false;
  s.render.samples = 1;
  s.render.jitter = false;
  return s;
}

// The centre ray of pixel (x, y) (always) and its hit with the scene's object 0, if any.
inline bool pixel_hit(const Scene& s, int x, int y, Vec3* p, Vec3* n, Vec3* dir) {
  const Vec3 d = camera_ray(catcher_camera(s.camera), x + 0.5, y + 0.5).normalized();
  *dir = d;
  SurfaceHit h;
  if (!s.objects[0].shape->intersect(Ray{s.camera.position, d}, 0, 1e30, &h)) return false;
  *p = s.camera.position + d * h.t;
  *n = h.normal;
  return true;
}

}  // namespace ibl::test
