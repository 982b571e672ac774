#include "ibl/blender_export.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "ibl/error.h"
#include "ibl/shape.h"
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

const char* kBody = R"PY(import math
import os
import sys

import bpy
from mathutils import Matrix, Vector


def parse_args(argv):
    """Options after `--`: --output PATH.exr, --samples N, --seed S, --no-objects,
    --black-objects, --no-render, --save-blend PATH."""
    args = {"output": RENDER["output"], "samples": RENDER["samples"], "seed": RENDER["seed"],
            "no_objects": False, "black_objects": RENDER["black_objects"], "save_blend": "",
            "render": True}
    rest = argv[argv.index("--") + 1:] if "--" in argv else []
    i = 0
    while i < len(rest):
        key = rest[i]
        if key in ("--output", "--samples", "--seed", "--save-blend") and i + 1 < len(rest):
            value = rest[i + 1]
            if key == "--output":
                args["output"] = os.path.abspath(value)
            elif key == "--save-blend":
                args["save_blend"] = os.path.abspath(value)
            else:
                args[key[2:]] = int(value)
            i += 2
        elif key == "--no-objects":
            args["no_objects"] = True
            i += 1
        elif key == "--black-objects":
            args["black_objects"] = True
            i += 1
        elif key == "--no-render":
            args["render"] = False
            i += 1
        else:
            raise SystemExit("unknown option %r (known: --output, --samples, --seed, --no-objects, "
                             "--black-objects, --no-render, --save-blend)" % key)
    return args


def empty_scene():
    scene = bpy.context.scene
    for obj in list(scene.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    return scene


def make_world(scene):
    world = bpy.data.worlds.new("ibl_world")
    scene.world = world
    world.use_nodes = True
    nt = world.node_tree
    nt.nodes.clear()
    coords = nt.nodes.new("ShaderNodeTexCoord")
    mapping = nt.nodes.new("ShaderNodeMapping")
    # ibl: world direction w sees the map at Rz(-rotation) w. A TEXTURE-type Mapping applies
    # the inverse of its rotation: the same thing.
    mapping.vector_type = "TEXTURE"
    mapping.inputs["Rotation"].default_value = (0.0, 0.0, WORLD["rotation"])
    env = nt.nodes.new("ShaderNodeTexEnvironment")
    image = bpy.data.images.load(WORLD["map"], check_existing=True)
    image.colorspace_settings.name = "Linear"
    env.image = image
    env.interpolation = "Linear"
    env.projection = "EQUIRECTANGULAR"
    background = nt.nodes.new("ShaderNodeBackground")
    background.inputs["Strength"].default_value = WORLD["intensity"]
    out = nt.nodes.new("ShaderNodeOutputWorld")
    nt.links.new(coords.outputs["Generated"], mapping.inputs["Vector"])
    nt.links.new(mapping.outputs["Vector"], env.inputs["Vector"])
    nt.links.new(env.outputs["Color"], background.inputs["Color"])
    nt.links.new(background.outputs["Background"], out.inputs["Surface"])
    # Cycles importance-samples the map (and the sun in it). AUTOMATIC, measured on
    # sunrise.exr: MANUAL at 1024 leaves fireflies.
    world.cycles.sampling_method = "AUTOMATIC"
    return world


def make_material(spec, black):
    if black:  # only shadows and occlusion: the objects reflect nothing
        spec = dict(spec, albedo=[0.0, 0.0, 0.0], specular=[0.0, 0.0, 0.0])
    mat = bpy.data.materials.new(spec["name"])
    mat.use_nodes = True
    nt = mat.node_tree
    nt.nodes.clear()
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    diffuse = nt.nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Color"].default_value = tuple(spec["albedo"]) + (1.0,)
    diffuse.inputs["Roughness"].default_value = 0.0  # Lambert
    glossy = nt.nodes.new("ShaderNodeBsdfGlossy")
    # Multiple-scattering GGX keeps the energy a rough lobe would lose, like the seed's
    # normalised Phong lobe (a constant map stays constant).
    glossy.distribution = "SHARP" if spec["mirror"] else "MULTI_GGX"
    glossy.inputs["Color"].default_value = tuple(spec["specular"]) + (1.0,)
    glossy.inputs["Roughness"].default_value = spec["roughness"]
    mix = spec["mix"]
    if mix <= 0.0:
        nt.links.new(diffuse.outputs["BSDF"], out.inputs["Surface"])
    elif mix >= 1.0:
        nt.links.new(glossy.outputs["BSDF"], out.inputs["Surface"])
    else:
        node = nt.nodes.new("ShaderNodeMixShader")
        node.inputs["Fac"].default_value = mix
        nt.links.new(diffuse.outputs["BSDF"], node.inputs[1])
        nt.links.new(glossy.outputs["BSDF"], node.inputs[2])
        nt.links.new(node.outputs["Shader"], out.inputs["Surface"])
    return mat


def link(scene, obj, material):
    if material is not None:
        obj.data.materials.append(material)
    scene.collection.objects.link(obj)
    return obj


def point_sphere(scene, item, material):
    """A true sphere: Cycles renders a point-cloud point as an analytic sphere."""
    mesh = bpy.data.meshes.new(item["name"] + "_point")
    mesh.from_pydata([(0.0, 0.0, 0.0)], [], [])
    obj = bpy.data.objects.new(item["name"], mesh)
    obj.location = item["center"]
    group = bpy.data.node_groups.new(item["name"] + "_to_points", "GeometryNodeTree")
    group.inputs.new("NodeSocketGeometry", "Geometry")
    group.outputs.new("NodeSocketGeometry", "Geometry")
    gin = group.nodes.new("NodeGroupInput")
    gout = group.nodes.new("NodeGroupOutput")
    to_points = group.nodes.new("GeometryNodeMeshToPoints")
    to_points.mode = "VERTICES"
    to_points.inputs["Radius"].default_value = item["radius"]
    set_mat = group.nodes.new("GeometryNodeSetMaterial")
    set_mat.inputs["Material"].default_value = material
    group.links.new(gin.outputs["Geometry"], to_points.inputs["Mesh"])
    group.links.new(to_points.outputs["Points"], set_mat.inputs["Geometry"])
    group.links.new(set_mat.outputs["Geometry"], gout.inputs["Geometry"])
    modifier = obj.modifiers.new("to_points", "NODES")
    modifier.node_group = group
    return link(scene, obj, material)


def uv_sphere(scene, item, material):
    """A smooth-shaded UV sphere of RENDER["segments"] x RENDER["rings"] quads."""
    seg, rings = RENDER["segments"], RENDER["rings"]
    r = item["radius"]
    verts = [(0.0, 0.0, r)]
    for j in range(1, rings):
        theta = math.pi * j / rings
        for i in range(seg):
            phi = 2.0 * math.pi * i / seg
            verts.append((r * math.sin(theta) * math.cos(phi), r * math.sin(theta) * math.sin(phi),
                          r * math.cos(theta)))
    verts.append((0.0, 0.0, -r))
    south = len(verts) - 1
    faces = []
    for i in range(seg):
        faces.append((0, 1 + i, 1 + (i + 1) % seg))
    for j in range(rings - 2):
        a, b = 1 + j * seg, 1 + (j + 1) * seg
        for i in range(seg):
            k = (i + 1) % seg
            faces.append((a + i, b + i, b + k, a + k))
    last = 1 + (rings - 2) * seg
    for i in range(seg):
        faces.append((last + (i + 1) % seg, last + i, south))
    mesh = bpy.data.meshes.new(item["name"])
    mesh.from_pydata(verts, [], faces)
    mesh.polygons.foreach_set("use_smooth", [True] * len(mesh.polygons))
    mesh.update()
    obj = bpy.data.objects.new(item["name"], mesh)
    obj.location = item["center"]
    return link(scene, obj, material)


def box(scene, item, material):
    lo, hi = item["min"], item["max"]
    verts = [(x, y, z) for z in (lo[2], hi[2]) for y in (lo[1], hi[1]) for x in (lo[0], hi[0])]
    faces = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    mesh = bpy.data.meshes.new(item["name"])
    mesh.from_pydata(verts, [], faces)
    mesh.update()
    return link(scene, bpy.data.objects.new(item["name"], mesh), material)


def plane(scene, item, material):
    """A square of half-side `size` (an infinite plane: the exporter's far_size) through `point`."""
    n = Vector(item["normal"]).normalized()
    u = Vector(item["u"])
    v = Vector(item["v"])
    s = item["size"]
    p = Vector(item["point"])
    verts = [p + (u * a + v * b) * s for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
    mesh = bpy.data.meshes.new(item["name"])
    mesh.from_pydata([tuple(x) for x in verts], [], [(0, 1, 2, 3)])
    mesh.update()
    if mesh.polygons[0].normal.dot(n) < 0:
        mesh.flip_normals()
    return link(scene, bpy.data.objects.new(item["name"], mesh), material)


def mesh_object(scene, item, material):
    mesh = bpy.data.meshes.new(item["name"])
    mesh.from_pydata(item["vertices"], [], item["triangles"])
    mesh.update()
    if item.get("loop_normals"):
        mesh.polygons.foreach_set("use_smooth", [True] * len(mesh.polygons))
        mesh.use_auto_smooth = True
        mesh.normals_split_custom_set(item["loop_normals"])
    return link(scene, bpy.data.objects.new(item["name"], mesh), material)


def make_floor(scene):
    """The invisible ground as a Cycles shadow catcher seen only by the camera."""
    h, s = FLOOR["height"], FLOOR["size"]
    mesh = bpy.data.meshes.new("ibl_floor")
    mesh.from_pydata([(-s, -s, h), (s, -s, h), (s, s, h), (-s, s, h)], [], [(0, 1, 2, 3)])
    mesh.update()
    mat = bpy.data.materials.new("ibl_floor_white")
    mat.use_nodes = True
    nt = mat.node_tree
    nt.nodes.clear()
    d = nt.nodes.new("ShaderNodeBsdfDiffuse")
    d.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    nt.links.new(d.outputs["BSDF"], out.inputs["Surface"])
    obj = link(scene, bpy.data.objects.new("ibl_floor", mesh), mat)
    obj.is_shadow_catcher = True
    # ibl's floor is invisible to objects and secondary rays: only camera rays meet it.
    obj.visible_diffuse = False
    obj.visible_glossy = False
    obj.visible_transmission = False
    obj.visible_volume_scatter = False
    obj.visible_shadow = False
    return obj


def make_camera(scene):
    cam = bpy.data.cameras.new("ibl_camera")
    cam.type = "PERSP"
    cam.sensor_fit = "VERTICAL"
    cam.angle_y = CAMERA["fov_y"]
    cam.clip_start = CAMERA["clip_start"]
    cam.clip_end = CAMERA["clip_end"]
    obj = bpy.data.objects.new("ibl_camera", cam)
    obj.matrix_world = Matrix(CAMERA["matrix"])
    scene.collection.objects.link(obj)
    scene.camera = obj
    return obj


def setup_render(scene, args):
    scene.render.engine = "CYCLES"
    c = scene.cycles
    c.device = "CPU"
    c.samples = args["samples"]
    c.seed = args["seed"]
    c.use_adaptive_sampling = False
    c.use_denoising = False  # Debian's Blender has no OpenImageDenoise
    c.pixel_filter_type = "BOX"  # ibl averages samples spread uniformly over the pixel
    c.filter_width = 1.0
    c.max_bounces = RENDER["max_bounces"]
    c.diffuse_bounces = RENDER["diffuse_bounces"]
    c.glossy_bounces = RENDER["glossy_bounces"]
    c.transmission_bounces = 0
    c.volume_bounces = 0
    c.transparent_max_bounces = 0
    # No caustics (a sun seen through a mirror by a diffuse surface): ibl has none, and they
    # are fireflies at any affordable sample count.
    c.caustics_reflective = False
    c.caustics_refractive = False
    c.sample_clamp_direct = 0.0
    c.sample_clamp_indirect = 0.0
    scene.render.resolution_x = CAMERA["width"]
    scene.render.resolution_y = CAMERA["height"]
    scene.render.resolution_percentage = 100
    scene.render.film_transparent = False
    scene.render.use_compositing = False
    scene.render.use_sequencer = False
    v = scene.view_settings
    v.view_transform = "Standard"
    v.look = "None"
    v.exposure = 0.0
    v.gamma = 1.0
    s = scene.render.image_settings
    s.file_format = "OPEN_EXR_MULTILAYER"
    s.color_depth = "32"
    s.exr_codec = "ZIP"
    scene.view_layers[0].cycles.use_pass_shadow_catcher = FLOOR["enabled"]


def main():
    args = parse_args(sys.argv)
    scene = empty_scene()
    make_world(scene)
    make_camera(scene)
    if not args["no_objects"]:
        materials = [make_material(m, args["black_objects"]) for m in MATERIALS]
        for item in OBJECTS:
            mat = materials[item["material"]]
            kind = item["type"]
            if kind == "sphere":
                (point_sphere if RENDER["sphere_mode"] == "points" else uv_sphere)(scene, item, mat)
            elif kind == "box":
                box(scene, item, mat)
            elif kind == "plane":
                plane(scene, item, mat)
            elif kind == "mesh":
                mesh_object(scene, item, mat)
    if FLOOR["enabled"]:
        make_floor(scene)
    setup_render(scene, args)
    if args["save_blend"]:
        bpy.ops.wm.save_as_mainfile(filepath=args["save_blend"])
    if args["render"]:
        if not args["output"]:
            raise SystemExit("no output path: pass -- --output PATH.exr")
        scene.render.filepath = args["output"]
        bpy.ops.render.render(write_still=True)
        print("ibl_export: wrote %s" % args["output"])


main()
)PY";

}  // namespace

double phong_exponent_to_roughness(double n) {
  if (std::isinf(n) && n > 0) return 0.0;
  if (!(n > 0)) return 1.0;
  return std::pow(1.0 / (2.0 * n + 1.0), 0.25);
}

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
  s << "# Generated by `ibl export-blender` (core/src/blender_export.cpp) for Blender 3.4 Cycles.\n"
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
    s << "    dict(name=" << str(m.name) << ", albedo=" << rgb(m.albedo) << ", specular=" << rgb(m.specular)
      << ", mix=" << num(m.mix) << ", mirror=" << (m.is_mirror() ? "True" : "False")
      << ", roughness=" << num(phong_exponent_to_roughness(m.exponent));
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
  s << kBody;
  return s.str();
}

}  // namespace ibl
