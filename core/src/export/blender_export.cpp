#include "ibl/blender_export.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "ibl/error.h"
#include "ibl/lobe.h"
#include "ibl/shape.h"
#include "export/blender_scene_template.h"
#include "render/mesh.h"

namespace ibl {

namespace {

[[noreturn]] void invalid(const std::string& what) {
  throw Error(ErrorCode::kInvalidArgument, "export-blender: " + what);
}

// A Python float literal that reads back to the same double.
std::string num(double v) {
  if (!std::isfinite(v)) invalid("a non-finite number cannot be exported");
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s = buf;
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string vec(const Vec3& v) { return "[" + num(v.x) + ", " + num(v.y) + ", " + num(v.z) + "]"; }
// A colour: floats, so 9 digits read back exactly.
std::string rgb(const Rgb& c) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%.9g, %.9g, %.9g]", static_cast<double>(c.x), static_cast<double>(c.y),
                static_cast<double>(c.z));
  return buf;
}

// A Python string literal (the script is UTF-8: only quotes, backslashes and control
// characters need escapes).
std::string str(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (ch == '\\' || ch == '"') {
      out += '\\';
      out += ch;
    } else if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

// A comment line: no newline can end it early.
std::string comment(const std::string& s) {
  std::string out;
  for (char ch : s) out += (ch == '\n' || ch == '\r') ? ' ' : ch;
  return out;
}

// The world matrix of a Blender camera (looking along its local -Z, +Y up) at the scene's
// camera, as rows.
std::string camera_matrix(const Camera& c) {
  const Vec3 f = (c.look_at - c.position).normalized();
  const Vec3 side = f.cross(c.up);
  if (!(side.length() > 1e-9)) invalid("camera: up must not be parallel to the view");
  const Vec3 r = side / side.length();
  const Vec3 u = r.cross(f);
  const Vec3& p = c.position;
  return "[[" + num(r.x) + ", " + num(u.x) + ", " + num(-f.x) + ", " + num(p.x) + "],\n               [" +
         num(r.y) + ", " + num(u.y) + ", " + num(-f.y) + ", " + num(p.y) + "],\n               [" +
         num(r.z) + ", " + num(u.z) + ", " + num(-f.z) + ", " + num(p.z) +
         "],\n               [0.0, 0.0, 0.0, 1.0]]";
}

// How far the scene reaches from the camera, for the clip distances.
double scene_extent(const Scene& s, double far_size) {
  double extent = 10;
  for (const SceneObject& o : s.objects) {
    const Bounds b = o.shape->bounds();
    if (b.empty()) continue;
    for (const Vec3& q : {b.lo, b.hi}) {
      if (std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z)) {
        extent = std::max(extent, (q - s.camera.position).length());
      }
    }
  }
  return std::max(extent, 2 * far_size) * 2;
}

// The mesh's triangles (as the tracer has them: loaded, moved and scaled) and, if every corner
// has one, the OBJ's vertex normals as loop normals.
std::string mesh_entry(const TriangleMesh& mesh) {
  std::ostringstream out;
  out << "vertices=[";
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) out << (i ? ", " : "") << vec(mesh.positions[i]);
  out << "],\n         triangles=[";
  bool all_normals = !mesh.normal_ids.empty();
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    const auto& t = mesh.triangles[i];
    out << (i ? ", " : "") << "(" << t[0] << ", " << t[1] << ", " << t[2] << ")";
    if (i >= mesh.normal_ids.size() || mesh.normal_ids[i][0] < 0 || mesh.normal_ids[i][1] < 0 ||
        mesh.normal_ids[i][2] < 0) {
      all_normals = false;
    }
  }
  out << "]";
  if (all_normals) {
    out << ",\n         loop_normals=[";
    for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
      for (int k = 0; k < 3; ++k) {
        out << (i || k ? ", " : "") << vec(mesh.normals[static_cast<std::size_t>(mesh.normal_ids[i][k])]);
      }
    }
    out << "]";
  }
  return out.str();
}

}  // namespace

std::string export_blender_script(const Scene& scene, const BlenderExportSettings& settings) {
  scene.validate();
  const BlenderExportSettings& st = settings;
  if (st.map_path.empty()) invalid("no map path for the world");
  if (st.map_path.rfind("builtin:", 0) == 0) {
    invalid("the map '" + st.map_path + "' is built in: write it to a file first (ibl sky)");
  }
  if (st.samples < 1) invalid("samples must be >= 1");
  if (st.width < 0 || st.height < 0 || st.width > 16384 || st.height > 16384) {
    invalid("width and height must lie in [1, 16384] (0: the camera's)");
  }
  if (st.sphere_segments < 3 || st.sphere_rings < 2) invalid("a UV sphere needs >= 3 segments and >= 2 rings");
  if (st.max_bounces < 0 || st.diffuse_bounces < 0 || st.glossy_bounces < 0) invalid("bounces must be >= 0");
  if (!(st.far_size > 0) || !std::isfinite(st.far_size)) invalid("far_size must be finite and > 0");
  const int width = st.width > 0 ? st.width : scene.camera.width;
  const int height = st.height > 0 ? st.height : scene.camera.height;

  std::ostringstream s;
  s << "# Generated by `ibl export-blender` (core/src/export/blender_export.cpp) for Blender Cycles (3.4 to 5.0).\n"
       "#   blender -b --factory-startup --python-exit-code 1 --python THIS.py -- [--output OUT.exr]\n"
       "#       [--samples N] [--seed S] [--no-objects] [--black-objects] [--no-render] [--save-blend F]\n"
       "# Builds the ibl scene: see core/include/ibl/blender_export.h for what differs from ibl's tracer.\n"
       "# The Phong lobes are approximated by multiscatter GGX of roughness (1 / (2n + 1))^(1/4).\n";
  s << "CAMERA = dict(matrix=" << camera_matrix(scene.camera) << ",\n"
    << "              fov_y=" << num(scene.camera.vertical_fov) << ", width=" << width
    << ", height=" << height << ",\n"
    << "              clip_start=0.001, clip_end=" << num(scene_extent(scene, st.far_size)) << ")\n";
  s << "WORLD = dict(map=" << str(st.map_path) << ",\n"
    << "             rotation=" << num(scene.environment.rotation) << ", intensity="
    << num(scene.environment.intensity) << ")\n";
  s << "MATERIALS = [\n";
  for (const Material& m : scene.materials) {
    if (m.is_principled()) {
      s << "    dict(name=" << str(m.name) << ", principled=True, base_color=" << rgb(m.albedo)
        << ", metallic=" << num(m.metallic) << ", roughness=" << num(m.roughness) << ", ior=" << num(m.ior)
        << "),\n";
      continue;
    }
    s << "    dict(name=" << str(m.name) << ", albedo=" << rgb(m.albedo) << ", specular=" << rgb(m.specular)
      << ", mix=" << num(m.mix) << ", mirror=" << (m.is_mirror() ? "True" : "False")
      << ", roughness=" << num(roughness_for_phong_exponent(m.exponent));
    if (!m.is_mirror()) s << ", exponent=" << num(m.exponent);
    s << "),\n";
  }
  s << "]\n";
  std::vector<std::string> skipped;
  s << "OBJECTS = [\n";
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& o = scene.objects[i];
    const std::string head = "    dict(name=" + str(o.name.empty() ? "object " + std::to_string(i) : o.name) +
                             ", material=" + std::to_string(o.material) + ", ";
    const Shape& shape = *o.shape;
    switch (shape.kind()) {
      case ShapeKind::kSphere: {
        const Sphere& sp = static_cast<const SphereShape&>(shape).sphere();
        s << head << "type=\"sphere\", center=" << vec(sp.center) << ", radius=" << num(sp.radius) << "),\n";
        break;
      }
      case ShapeKind::kBox: {
        const Box& bx = static_cast<const BoxShape&>(shape).box();
        s << head << "type=\"box\", min=" << vec(bx.lo) << ", max=" << vec(bx.hi) << "),\n";
        break;
      }
      case ShapeKind::kPlane: {
        const auto& pl = static_cast<const PlaneShape&>(shape);
        const bool infinite = std::isinf(pl.half_size());
        s << head << "type=\"plane\", point=" << vec(pl.point()) << ", normal=" << vec(pl.normal())
          << ", u=" << vec(pl.u()) << ", v=" << vec(pl.v()) << ", size=" << num(infinite ? st.far_size : pl.half_size())
          << ")," << (infinite ? "  # infinite in the scene" : "") << "\n";
        break;
      }
      case ShapeKind::kMesh: {
        const auto& me = static_cast<const MeshShape&>(shape);
        const MeshSource& from = me.source();
        if (!from.file.empty()) {
          s << "    # " << comment(from.file) << " x " << num(from.scale) << " + " << vec(from.translate) << "\n";
        }
        s << head << "type=\"mesh\",\n         " << mesh_entry(me.mesh()) << "),\n";
        break;
      }
      case ShapeKind::kMandelbulb:
        s << "    # skipped: '" << comment(o.name) << "' is a Mandelbulb, which has no mesh to give Cycles\n";
        skipped.push_back(o.name);
        break;
      case ShapeKind::kOther:
        invalid("object " + std::to_string(i) + " ('" + o.name + "') has a shape the exporter does not know");
    }
  }
  s << "]\n";
  s << "SKIPPED = [";
  for (std::size_t i = 0; i < skipped.size(); ++i) s << (i ? ", " : "") << str(skipped[i]);
  s << "]\n";
  s << "FLOOR = dict(enabled=" << (scene.floor.enabled ? "True" : "False") << ", height=" << num(scene.floor.height)
    << ", size=" << num(st.far_size) << ")\n";
  s << "RENDER = dict(samples=" << st.samples << ", seed=" << st.seed << ", output=" << str(st.output) << ",\n"
    << "              max_bounces=" << st.max_bounces << ", diffuse_bounces=" << st.diffuse_bounces
    << ", glossy_bounces=" << st.glossy_bounces << ",\n"
    << "              sphere_mode=" << (st.exact_spheres ? "\"points\"" : "\"uv\"")
    << ", segments=" << st.sphere_segments << ", rings=" << st.sphere_rings
    << ", black_objects=" << (st.black_objects ? "True" : "False") << ")\n\n";
  s << blender_scene_template();
  return s.str();
}

}  // namespace ibl
