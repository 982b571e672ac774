// A scene for the standalone tracer: camera, environment, objects with materials, the
// shadow-catcher floor and the render settings. scene_file.h reads it from JSON.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "ibl/limits.h"
#include "ibl/shape.h"
#include "ibl/types.h"

namespace ibl {

// A material is one of two models.
//
// Phong (the seed's): a diffuse colour, a Phong lobe, and the mix between them,
//   radiance = (1 - mix) albedo D(n) + mix specular P_n(r)
// with D the diffuse map (E / pi) at the normal and P_n the Phong map of the exponent at the
// reflection vector (DESIGN.md section 3 units); an infinite exponent is the mirror (a direct
// lookup of the map).
//
// Principled: Blender 4.x's Principled BSDF without transmission, coat, sheen or
// subsurface (what tracer.h and reference_tracer.h state): base colour (`albedo`), metallic,
// roughness r (GGX, alpha = r^2, ggx.h) and IOR. F0 = mix(((ior - 1) / (ior + 1))^2, base,
// metallic) with Schlick's Fresnel; the specular lobe is energy-compensated as Cycles does
// (dfg.h), and the diffuse (Lambert, (1 - metallic) base) lies under the dielectric
// specular, weighted by 1 - its albedo at n.v. Roughness below kMinGgxRoughness is a mirror.
struct Material {
  enum class Model : int { kPhong = 0, kPrincipled = 1 };
  std::string name;
  Model model = Model::kPhong;
  Rgb albedo{0.8f, 0.8f, 0.8f};  // Phong: the diffuse colour; Principled: the base colour
  // Phong only.
  Rgb specular{1, 1, 1};
  double exponent = 64;  // Phong n >= 0; +inf = mirror
  double mix = 0;        // 0 pure diffuse ... 1 pure specular
  // Principled only.
  double metallic = 0;    // [0, 1]
  double roughness = 0.5; // [0, 1]
  double ior = 1.5;       // [1, 10]

  bool is_principled() const { return model == Model::kPrincipled; }
  // Phong: an infinite exponent; Principled: roughness below kMinGgxRoughness.
  bool is_mirror() const;
  // Whether its radiance has a diffuse part (Phong mix < 1; Principled metallic < 1), and a
  // specular one (Phong mix > 0; Principled always).
  bool has_diffuse() const { return is_principled() ? metallic < 1 : mix < 1; }
  bool has_specular() const { return is_principled() || mix > 0; }
};

struct Camera {
  Vec3 position{0, -6, 1.5};
  Vec3 look_at{0, 0, 0.8};
  Vec3 up{0, 0, 1};
  double vertical_fov = 0.7;  // full angle, radians
  int width = 320;
  int height = 180;
};

struct EnvironmentSpec {
  std::string map = "builtin:sky";  // a file path (relative to the scene file) or builtin:sky
  double rotation = 0;     // radians about +Z: a map direction d appears at Rz(rotation) d
  double intensity = 1;    // multiplies every map value
  bool split_sun = true;   // find the dominant light and render it analytically (sun.h)
};

// The invisible ground: it shows background * ratio (shadow_catcher.h), nothing else, and
// secondary rays do not see it.
struct FloorSpec {
  bool enabled = true;
  double height = 0;       // the plane z = height
  bool shadows = true;     // the sun's shadow
  bool occlusion = true;   // the environment's occlusion (ambient occlusion of the sky)
  double occlusion_distance = std::numeric_limits<double>::infinity();
  int sun_samples = 32;    // per pixel, spread over its sub-pixel samples
  int env_samples = 128;   // per pixel and strategy, spread over its sub-pixel samples
};

enum class Tonemap : int { kClamp = 0, kReinhard = 1, kAces = 2 };

struct RenderSettings {
  int samples = 4;             // sub-pixel samples per pixel (stratified on a k x k grid)
  bool jitter = true;          // false: every sample at the pixel centre (tests, references)
  int sun_samples = 16;        // cone samples of the sun per sub-pixel sample, for shadows
  bool secondary_rays = false; // one traced bounce, prefiltered light at the secondary hit
  int secondary_samples = 16;  // rays per sub-pixel sample for the bounce and bent normals
  // Bounces traced with secondary_rays, in [1, 4]: 1 shades the secondary hit from the maps
  // alone; each further bounce traces one ray a lobe from the hit (the same control variates
  // with one sample), so light passed between objects (a mirror showing a glossy sphere
  // that shows the mirror) is followed that much further.
  int secondary_depth = 1;
  bool bent_normals = false;   // the diffuse lookup by the bent normal, scaled by AO
  // Ray cones (render/footprint.h): mirrors show the map's mean over each sample's reflected
  // footprint, and the sun's highlight on glossy lobes is widened by it.
  bool footprints = true;
  double specular_clamp = std::numeric_limits<double>::infinity();  // max luminance
  bool tonemap_before_average = false;  // the PNG averages tonemapped samples
  Tonemap tonemap = Tonemap::kAces;
  double exposure = 0;         // stops, applied before the tonemap (PNG only)
  double tolerance = 0.005;    // the prefilter's accuracy target (max error / peak)
  std::uint32_t seed = 1;
  // Refuse (Scene::validate()) a render whose estimated_work() is larger, or whose image has
  // more pixels than max_pixels (limits.h).
  double max_work = kDefaultMaxRenderWork;
  std::int64_t max_pixels = kDefaultMaxPixels;
};

struct SceneObject {
  std::string name;
  std::shared_ptr<const Shape> shape;
  int material = 0;  // index into Scene::materials
};

struct Scene {
  Camera camera;
  EnvironmentSpec environment;
  std::vector<Material> materials;
  std::vector<SceneObject> objects;
  FloorSpec floor;
  RenderSettings render;
  std::string base_dir;  // folder relative paths are resolved against

  // The nearest object hit in (t_min, t_max); `object` gets its index.
  bool intersect(const Ray& ray, double t_min, double t_max, SurfaceHit* hit, int* object) const;
  // Whether any object blocks (t_min, t_max).
  bool occluded(const Ray& ray, double t_min, double t_max) const;
  // Checks indices and values; throws Error(kInvalidArgument) naming the problem.
  void validate() const;

  // The render's work in sphere-test equivalents: pixels x samples x rays per sample (the
  // primary ray, the sun's cone samples, the bounce or bent-normal rays, the floor's catcher
  // samples) x the summed ray_cost() of the objects (each ray is tested against every one).
  double estimated_work() const;
};

// The Phong exponents the Phong materials of the scene's objects use (finite, mix > 0),
// sorted, no duplicates: the only Phong maps a render needs.
std::vector<double> scene_exponents(const Scene& scene);
// The GGX roughness values the Principled materials of the scene's objects use (those that
// are not mirrors), sorted, no duplicates: the only GGX maps a render needs.
std::vector<double> scene_roughnesses(const Scene& scene);
// Whether any object's material has a diffuse part (Material::has_diffuse).
bool scene_needs_diffuse(const Scene& scene);
// Whether any object's material is Principled (the render then needs the DFG table).
bool scene_has_principled(const Scene& scene);

}  // namespace ibl
