#include "ibl/scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ibl/error.h"
#include "ibl/limits.h"
#include "ibl/lobe.h"

namespace ibl {

bool Scene::intersect(const Ray& ray, double t_min, double t_max, SurfaceHit* hit,
                      int* object) const {
  bool found = false;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    SurfaceHit h;
    if (objects[i].shape->intersect(ray, t_min, t_max, &h)) {
      t_max = h.t;
      *hit = h;
      *object = static_cast<int>(i);
      found = true;
    }
  }
  return found;
}

bool Scene::occluded(const Ray& ray, double t_min, double t_max) const {
  for (const SceneObject& o : objects) {
    if (o.shape->occludes(ray, t_min, t_max)) return true;
  }
  return false;
}

namespace {
bool finite3(const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
bool finite_rgb(const Rgb& c) { return std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z); }
[[noreturn]] void bad(const std::string& what) { throw Error(ErrorCode::kInvalidArgument, what); }
}  // namespace

void Scene::validate() const {
  const Camera& c = camera;
  if (!finite3(c.position) || !finite3(c.look_at) || !finite3(c.up)) bad("camera: non-finite vector");
  const Vec3 f = c.look_at - c.position;
  if (f.length() == 0) bad("camera: look_at equals position");
  if (f.cross(c.up).length() <= 1e-12 * f.length() * c.up.length()) bad("camera: up is parallel to the view");
  if (!(c.vertical_fov > 0 && c.vertical_fov < kPi)) bad("camera: fov must be in (0, 180) degrees");
  if (c.width < 1 || c.height < 1 || c.width > 16384 || c.height > 16384) {
    bad("camera: width and height must be in [1, 16384]");
  }
  if (std::int64_t{c.width} * c.height > render.max_pixels) {
    bad("camera: " + std::to_string(c.width) + "x" + std::to_string(c.height) + " is " +
        std::to_string(std::int64_t{c.width} * c.height) + " pixels, over the limit of " +
        std::to_string(render.max_pixels) + " (raise it with --max-pixels)");
  }
  for (const Vec3* v : {&c.position, &c.look_at}) {
    if (std::max({std::fabs(v->x), std::fabs(v->y), std::fabs(v->z)}) > kMaxCoordinate) {
      bad("camera: position and look_at must lie within 1e12 of the origin");
    }
  }
  if (!std::isfinite(environment.rotation)) bad("environment: non-finite rotation");
  if (!(environment.intensity >= 0) || !std::isfinite(environment.intensity) ||
      environment.intensity > kMaxEnvironmentIntensity) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%g", environment.intensity);
    bad(std::string("environment: intensity must be in [0, 1e12], got ") + buf);
  }
  if (objects.size() > static_cast<std::size_t>(kMaxSceneObjects)) {
    bad("objects: " + std::to_string(objects.size()) + " objects, over the limit of " +
        std::to_string(kMaxSceneObjects) + " (merge them into a mesh)");
  }
  for (const Material& m : materials) {
    if (!finite_rgb(m.albedo) || !finite_rgb(m.specular) || m.albedo.x < 0 || m.albedo.y < 0 ||
        m.albedo.z < 0 || m.specular.x < 0 || m.specular.y < 0 || m.specular.z < 0) {
      bad("material '" + m.name + "': colours must be finite and >= 0");
    }
    if (!(m.exponent >= 0)) bad("material '" + m.name + "': exponent must be >= 0 (or \"mirror\")");
    if (!m.is_mirror() && m.exponent > kMaxPhongExponent) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%g", m.exponent);
      bad("material '" + m.name + "': exponent " + buf + " is above the limit 1e7 (use \"mirror\")");
    }
    if (!(m.mix >= 0 && m.mix <= 1)) bad("material '" + m.name + "': mix must be in [0, 1]");
    if (!(m.metallic >= 0 && m.metallic <= 1)) bad("material '" + m.name + "': metallic must be in [0, 1]");
    if (!(m.roughness >= 0 && m.roughness <= 1)) bad("material '" + m.name + "': roughness must be in [0, 1]");
    if (!(m.ior >= 1 && m.ior <= 10)) bad("material '" + m.name + "': ior must be in [1, 10]");
  }
  for (const SceneObject& o : objects) {
    if (!o.shape) bad("object '" + o.name + "': no shape");
    if (o.material < 0 || o.material >= static_cast<int>(materials.size())) {
      bad("object '" + o.name + "': material index out of range");
    }
    // Unbounded planes have infinite bounds; a bounded shape must lie within kMaxCoordinate.
    const Bounds b = o.shape->bounds();
    if (o.shape->kind() != ShapeKind::kPlane) {
      for (const Vec3* v : {&b.lo, &b.hi}) {
        if (!(std::max({std::fabs(v->x), std::fabs(v->y), std::fabs(v->z)}) <= kMaxCoordinate)) {
          bad("object '" + o.name + "': extends beyond 1e12 from the origin");
        }
      }
    }
  }
  if (!std::isfinite(floor.height)) bad("floor: non-finite height");
  if (!(floor.occlusion_distance > 0)) bad("floor: occlusion_distance must be > 0");
  if (floor.sun_samples < 1 || floor.env_samples < 1 || floor.sun_samples > 1 << 20 ||
      floor.env_samples > 1 << 20) {
    bad("floor: sample counts must be in [1, 2^20]");
  }
  const RenderSettings& r = render;
  if (r.samples < 1 || r.samples > 1 << 16) bad("render: samples must be in [1, 65536]");
  if (r.sun_samples < 1 || r.sun_samples > 1 << 16) bad("render: sun_samples must be in [1, 65536]");
  if (r.secondary_samples < 1 || r.secondary_samples > 1 << 16) {
    bad("render: secondary_samples must be in [1, 65536]");
  }
  if (r.secondary_depth < 1 || r.secondary_depth > kMaxSecondaryDepth) {
    bad("render: secondary_depth must be in [1, " + std::to_string(kMaxSecondaryDepth) + "]");
  }
  if (!(r.specular_clamp > 0)) bad("render: specular_clamp must be > 0");
  if (!std::isfinite(r.exposure)) bad("render: non-finite exposure");
  if (!(r.tolerance > 0 && r.tolerance < 1)) bad("render: tolerance must be in (0, 1)");
  const double work = estimated_work();
  if (!(work <= r.max_work)) {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "render: the estimated work is %.3g sphere tests (%dx%d pixels, %d samples, %zu "
                  "objects), over the limit of %.3g (lower the size or samples, or raise the limit "
                  "with --max-work)",
                  work, c.width, c.height, r.samples, objects.size(), r.max_work);
    bad(buf);
  }
}

double Scene::estimated_work() const {
  const RenderSettings& r = render;
  double rays = 1.0 + r.sun_samples;
  // Each bounce past the first can fork in two (a diffuse and a glossy lobe's ray).
  if (r.secondary_rays || r.bent_normals) rays += 2.0 * r.secondary_samples * ((1 << r.secondary_depth) - 1);
  // The catcher's samples are shared among a pixel's sub-pixel samples (tracer.cpp).
  if (floor.enabled) rays += static_cast<double>(floor.sun_samples + floor.env_samples) / r.samples;
  double cost = 1.0;  // the floor plane and the environment lookup
  for (const SceneObject& o : objects) cost += o.shape ? o.shape->ray_cost() : 1.0;
  return static_cast<double>(camera.width) * camera.height * r.samples * rays * cost;
}

namespace {

// The sorted, distinct values `pick` gives for the materials some object uses (an unused
// material costs no map); pick returns false to skip one.
template <class Pick>
std::vector<double> used_values(const Scene& scene, Pick pick) {
  std::vector<double> out;
  for (const SceneObject& o : scene.objects) {
    double v = 0;
    if (pick(scene.materials.at(o.material), &v)) out.push_back(v);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace

bool Material::is_mirror() const {
  return is_principled() ? roughness < kMinGgxRoughness : std::isinf(exponent);
}

std::vector<double> scene_exponents(const Scene& scene) {
  return used_values(scene, [](const Material& m, double* v) {
    *v = m.exponent;
    return !m.is_principled() && m.mix > 0 && !m.is_mirror();
  });
}

std::vector<double> scene_roughnesses(const Scene& scene) {
  return used_values(scene, [](const Material& m, double* v) {
    *v = m.roughness;
    return m.is_principled() && !m.is_mirror();
  });
}

bool scene_needs_diffuse(const Scene& scene) {
  for (const SceneObject& o : scene.objects) {
    if (scene.materials.at(o.material).has_diffuse()) return true;
  }
  return false;
}

bool scene_has_principled(const Scene& scene) {
  for (const SceneObject& o : scene.objects) {
    if (scene.materials.at(o.material).is_principled()) return true;
  }
  return false;
}

}  // namespace ibl
