#include "ibl/scene_file.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "render/display.h"
#include "ibl/error.h"
#include "ibl/input_file.h"
#include "ibl/limits.h"
#include "render/mandelbulb.h"
#include "render/mesh.h"

namespace ibl {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// Reads one JSON object, remembering which keys were used so the rest can be reported.
class Reader {
 public:
  Reader(const json& j, std::string where, const std::string& origin)
      : j_(j), where_(std::move(where)), origin_(origin) {
    if (!j_.is_object()) fail("expected an object");
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw Error(ErrorCode::kInvalidArgument,
                "'" + origin_ + "': " + (where_.empty() ? std::string("scene") : where_) + ": " + what);
  }
  std::string key(const std::string& k) const { return where_.empty() ? k : where_ + "." + k; }
  bool has(const std::string& k) const { return j_.contains(k); }
  const json& raw(const std::string& k) {
    used_.insert(k);
    return j_.at(k);
  }

  double number(const std::string& k, double fallback) {
    if (!has(k)) return fallback;
    const json& v = raw(k);
    if (!v.is_number()) Reader(json::object(), key(k), origin_).fail("expected a number");
    const double d = v.get<double>();
    if (!std::isfinite(d)) Reader(json::object(), key(k), origin_).fail("not finite");
    return d;
  }
  // A number, or null / absent for +infinity.
  double number_or_inf(const std::string& k, double fallback) {
    if (has(k) && j_.at(k).is_null()) {
      used_.insert(k);
      return std::numeric_limits<double>::infinity();
    }
    return number(k, fallback);
  }
  int integer(const std::string& k, int fallback) {
    if (!has(k)) return fallback;
    const json& v = raw(k);
    if (!v.is_number_integer()) Reader(json::object(), key(k), origin_).fail("expected an integer");
    const long long i = v.get<long long>();
    if (i < -(1LL << 30) || i > (1LL << 30)) Reader(json::object(), key(k), origin_).fail("out of range");
    return static_cast<int>(i);
  }
  bool boolean(const std::string& k, bool fallback) {
    if (!has(k)) return fallback;
    const json& v = raw(k);
    if (!v.is_boolean()) Reader(json::object(), key(k), origin_).fail("expected true or false");
    return v.get<bool>();
  }
  std::string string(const std::string& k, const std::string& fallback) {
    if (!has(k)) return fallback;
    const json& v = raw(k);
    if (!v.is_string()) Reader(json::object(), key(k), origin_).fail("expected a string");
    return v.get<std::string>();
  }
  std::string required_string(const std::string& k) {
    if (!has(k)) fail("missing \"" + k + "\"");
    return string(k, "");
  }
  Vec3 vec3(const std::string& k, const Vec3& fallback) {
    if (!has(k)) return fallback;
    const json& v = raw(k);
    if (!v.is_array() || v.size() != 3) Reader(json::object(), key(k), origin_).fail("expected [x, y, z]");
    Vec3 out;
    for (int i = 0; i < 3; ++i) {
      if (!v[i].is_number()) Reader(json::object(), key(k), origin_).fail("expected numbers");
      out[i] = v[i].get<double>();
      if (!std::isfinite(out[i])) Reader(json::object(), key(k), origin_).fail("not finite");
    }
    return out;
  }
  Vec3 required_vec3(const std::string& k) {
    if (!has(k)) fail("missing \"" + k + "\"");
    return vec3(k, Vec3(0, 0, 0));
  }
  Rgb colour(const std::string& k, const Rgb& fallback) {
    if (!has(k)) return fallback;
    const json& v = j_.at(k);
    if (v.is_number()) {  // a grey
      const float g = static_cast<float>(number(k, 0));
      return Rgb(g, g, g);
    }
    const Vec3 c = vec3(k, Vec3(0, 0, 0));
    return Rgb(static_cast<float>(c.x), static_cast<float>(c.y), static_cast<float>(c.z));
  }
  // Fails on keys nobody read.
  void finish() const {
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      if (!used_.count(it.key())) fail("unknown key \"" + it.key() + "\"");
    }
  }

 private:
  const json& j_;
  std::string where_;
  const std::string& origin_;
  std::set<std::string> used_;
};

std::string resolve(const std::string& base_dir, const std::string& path) {
  if (path.rfind("builtin:", 0) == 0 || base_dir.empty()) return path;
  const fs::path p(path);
  return p.is_absolute() ? path : (fs::path(base_dir) / p).string();
}

}  // namespace

std::string resolve_scene_path(const Scene& scene, const std::string& path) {
  return resolve(scene.base_dir, path);
}

namespace {

void read_camera(Reader& top, const std::string& origin, Camera& c) {
  Reader r(top.raw("camera"), "camera", origin);
  c.position = r.vec3("position", c.position);
  c.look_at = r.vec3("look_at", c.look_at);
  c.up = r.vec3("up", c.up);
  c.vertical_fov = r.number("fov", c.vertical_fov * 180 / kPi) * kPi / 180;
  c.width = r.integer("width", c.width);
  c.height = r.integer("height", c.height);
  r.finish();
}

void read_environment(Reader& top, const std::string& origin, EnvironmentSpec& e) {
  Reader r(top.raw("environment"), "environment", origin);
  e.map = r.string("map", e.map);
  e.rotation = r.number("rotation", 0) * kPi / 180;
  e.intensity = r.number("intensity", e.intensity);
  e.split_sun = r.boolean("split_sun", e.split_sun);
  r.finish();
}

// The named materials, appended to scene.materials; returns each name's index.
std::map<std::string, int> read_materials(Reader& top, const std::string& origin, Scene& scene) {
  std::map<std::string, int> material_index;
  const json& mats = top.raw("materials");
  if (!mats.is_object()) Reader(json::object(), "materials", origin).fail("expected an object of named materials");
  for (auto it = mats.begin(); it != mats.end(); ++it) {
    Reader r(it.value(), "materials." + it.key(), origin);
    Material m;
    m.name = it.key();
    // A Principled material is one with any of its own keys; it takes none of Phong's.
    const bool principled = r.has("roughness") || r.has("metallic") || r.has("base_color") || r.has("ior");
    if (principled) {
      for (const char* key : {"albedo", "specular", "exponent", "mix"}) {
        if (r.has(key)) {
          r.fail(std::string("a Principled material (roughness, metallic, base_color, ior) takes no \"") +
                 key + "\" (a Phong material's key)");
        }
      }
      m.model = Material::Model::kPrincipled;
      m.albedo = r.colour("base_color", m.albedo);
      m.metallic = r.number("metallic", m.metallic);
      m.roughness = r.number("roughness", m.roughness);
      m.ior = r.number("ior", m.ior);
      r.finish();
      material_index[m.name] = static_cast<int>(scene.materials.size());
      scene.materials.push_back(m);
      continue;
    }
    m.albedo = r.colour("albedo", m.albedo);
    m.specular = r.colour("specular", m.specular);
    if (r.has("exponent") && it.value().at("exponent").is_string()) {
      if (r.string("exponent", "") != "mirror") r.fail("exponent: a number or \"mirror\"");
      m.exponent = std::numeric_limits<double>::infinity();
    } else {
      m.exponent = r.number("exponent", m.exponent);
    }
    m.mix = r.number("mix", m.mix);
    r.finish();
    material_index[m.name] = static_cast<int>(scene.materials.size());
    scene.materials.push_back(m);
  }
  return material_index;
}

// The shape of an object of the given type; the shapes' own argument errors are reported
// under the object's name.
std::shared_ptr<Shape> read_shape(Reader& r, const std::string& type, const std::string& origin,
                                  const std::string& base_dir) {
  std::shared_ptr<Shape> shape;
  try {
    if (type == "sphere") {
      shape = std::make_shared<SphereShape>(Sphere{r.required_vec3("center"), r.number("radius", 1)});
    } else if (type == "box") {
      shape = std::make_shared<BoxShape>(Box{r.required_vec3("min"), r.required_vec3("max")});
    } else if (type == "plane") {
      shape = std::make_shared<PlaneShape>(r.required_vec3("point"), r.vec3("normal", Vec3(0, 0, 1)),
                                           r.number_or_inf("size", std::numeric_limits<double>::infinity()));
    } else if (type == "mesh") {
      MeshSource source;
      source.file = r.required_string("file");
      TriangleMesh mesh = load_obj(resolve(base_dir, source.file));
      source.scale = r.number("scale", source.scale);
      source.translate = r.vec3("translate", source.translate);
      transform_mesh(&mesh, source.scale, source.translate);
      shape = std::make_shared<MeshShape>(std::move(mesh), std::move(source));
    } else if (type == "mandelbulb") {
      MandelbulbParams p;
      p.center = r.vec3("center", p.center);
      p.scale = r.number("scale", p.scale);
      p.power = r.number("power", p.power);
      p.iterations = r.integer("iterations", p.iterations);
      p.max_steps = r.integer("max_steps", p.max_steps);
      p.epsilon = r.number("epsilon", p.epsilon);
      shape = std::make_shared<MandelbulbShape>(p);
    } else {
      r.fail("unknown type \"" + type + "\" (sphere, box, plane, mesh, mandelbulb)");
    }
  } catch (const Error& e) {
    if (e.code() != ErrorCode::kInvalidArgument) throw;
    const std::string msg = e.what();
    if (msg.rfind("'" + origin + "'", 0) == 0) throw;  // already ours
    r.fail(msg);
  }
  return shape;
}

void read_objects(Reader& top, const std::string& origin, const std::string& base_dir,
                  const std::map<std::string, int>& material_index, Scene& scene) {
  const json& objs = top.raw("objects");
  if (!objs.is_array()) Reader(json::object(), "objects", origin).fail("expected an array");
  for (std::size_t i = 0; i < objs.size(); ++i) {
    const std::string where = "objects[" + std::to_string(i) + "]";
    Reader r(objs[i], where, origin);
    SceneObject o;
    const std::string type = r.required_string("type");
    o.name = r.string("name", type + " " + std::to_string(i));
    const std::string mat = r.required_string("material");
    auto found = material_index.find(mat);
    if (found == material_index.end()) r.fail("unknown material \"" + mat + "\"");
    o.material = found->second;
    o.shape = read_shape(r, type, origin, base_dir);
    r.finish();
    scene.objects.push_back(std::move(o));
  }
}

void read_floor(Reader& top, const std::string& origin, FloorSpec& f) {
  Reader r(top.raw("floor"), "floor", origin);
  f.enabled = r.boolean("enabled", f.enabled);
  f.height = r.number("height", f.height);
  f.shadows = r.boolean("shadows", f.shadows);
  f.occlusion = r.boolean("occlusion", f.occlusion);
  f.occlusion_distance = r.number_or_inf("occlusion_distance", f.occlusion_distance);
  f.sun_samples = r.integer("sun_samples", f.sun_samples);
  f.env_samples = r.integer("env_samples", f.env_samples);
  r.finish();
}

void read_render(Reader& top, const std::string& origin, RenderSettings& s) {
  Reader r(top.raw("render"), "render", origin);
  s.samples = r.integer("samples", s.samples);
  s.jitter = r.boolean("jitter", s.jitter);
  s.sun_samples = r.integer("sun_samples", s.sun_samples);
  s.secondary_rays = r.boolean("secondary_rays", s.secondary_rays);
  s.secondary_samples = r.integer("secondary_samples", s.secondary_samples);
  s.secondary_depth = r.integer("secondary_depth", s.secondary_depth);
  s.bent_normals = r.boolean("bent_normals", s.bent_normals);
  s.footprints = r.boolean("footprints", s.footprints);
  s.specular_clamp = r.number_or_inf("specular_clamp", s.specular_clamp);
  s.tonemap_before_average = r.boolean("tonemap_before_average", s.tonemap_before_average);
  try {
    s.tonemap = parse_tonemap(r.string("tonemap", tonemap_name(s.tonemap)).c_str());
  } catch (const Error& e) {
    r.fail(e.what());
  }
  s.exposure = r.number("exposure", s.exposure);
  s.tolerance = r.number("tolerance", s.tolerance);
  const int seed = r.integer("seed", static_cast<int>(s.seed));
  if (seed < 0) r.fail("seed must be >= 0");
  s.seed = static_cast<std::uint32_t>(seed);
  r.finish();
}

}  // namespace

Scene parse_scene(const std::string& text, const std::string& origin, const std::string& base_dir) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& e) {  // parse errors and number overflow (1e999)
    throw Error(ErrorCode::kInvalidArgument, "'" + origin + "': not valid JSON (" + e.what() + ")");
  }
  Scene scene;
  scene.base_dir = base_dir;
  Reader top(root, "", origin);
  if (top.has("camera")) read_camera(top, origin, scene.camera);
  if (top.has("environment")) read_environment(top, origin, scene.environment);
  std::map<std::string, int> material_index;
  if (top.has("materials")) material_index = read_materials(top, origin, scene);
  if (top.has("objects")) read_objects(top, origin, base_dir, material_index, scene);
  if (top.has("floor")) read_floor(top, origin, scene.floor);
  if (top.has("render")) read_render(top, origin, scene.render);
  top.string("comment", "");  // free text, ignored
  top.finish();
  try {
    scene.validate();
  } catch (const Error& e) {
    throw Error(e.code(), "'" + origin + "': " + e.what());
  }
  return scene;
}

Scene load_scene(const std::string& path) {
  const std::string text = read_input_file(path, kMaxSceneFileBytes, "scene file");
  const fs::path parent = fs::path(path).parent_path();
  return parse_scene(text, path, parent.empty() ? "." : parent.string());
}

}  // namespace ibl
