import math
import os
import sys

import bpy
from mathutils import Matrix, Vector

# The Blender releases differ in a few calls this script makes; it runs standalone, so the
# branches are here (the addon keeps the same facts in addon/prefiltered_ibl/compat.py).
VERSION = tuple(bpy.app.version)


def node_tree(idblock):
    """The world's or material's node tree (5.0 deprecated use_nodes: always nodes)."""
    if VERSION < (5, 0, 0):
        idblock.use_nodes = True
    return idblock.node_tree


def new_group_socket(group, in_out, socket_type, name):
    """4.0 moved node-group sockets to NodeTree.interface."""
    if VERSION >= (4, 0, 0):
        return group.interface.new_socket(name, in_out=in_out, socket_type=socket_type)
    return (group.inputs if in_out == "INPUT" else group.outputs).new(socket_type, name)


# 4.0's OCIO config renamed "Linear" to "Linear Rec.709"
LINEAR = "Linear Rec.709" if VERSION >= (4, 0, 0) else "Linear"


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
    nt = node_tree(world)
    nt.nodes.clear()
    coords = nt.nodes.new("ShaderNodeTexCoord")
    mapping = nt.nodes.new("ShaderNodeMapping")
    # ibl: world direction w sees the map at Rz(-rotation) w. A TEXTURE-type Mapping applies
    # the inverse of its rotation: the same thing.
    mapping.vector_type = "TEXTURE"
    mapping.inputs["Rotation"].default_value = (0.0, 0.0, WORLD["rotation"])
    env = nt.nodes.new("ShaderNodeTexEnvironment")
    image = bpy.data.images.load(WORLD["map"], check_existing=True)
    image.colorspace_settings.name = LINEAR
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


def make_principled(spec, black):
    """A Principled BSDF as the tracer's Principled material (core/src/render/principled.h):
    base colour, metallic, roughness, IOR; everything else off. 4.x reads F0 from the IOR
    (Specular IOR Level 0.5 leaves it as is); 3.x reads F0 = 0.08 Specular, so Specular is set
    to the IOR's F0 / 0.08. What differs on 3.x (its separable G, no energy compensation, the
    diffuse beside the specular, Burley's diffuse) stays: the Principled BSDF is the version's."""
    mat = bpy.data.materials.new(spec["name"])
    nt = node_tree(mat)
    nt.nodes.clear()
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    bsdf = nt.nodes.new("ShaderNodeBsdfPrincipled")
    base = [0.0, 0.0, 0.0] if black else spec["base_color"]
    bsdf.inputs["Base Color"].default_value = tuple(base) + (1.0,)
    bsdf.inputs["Metallic"].default_value = 0.0 if black else spec["metallic"]
    bsdf.inputs["Roughness"].default_value = spec["roughness"]
    bsdf.inputs["IOR"].default_value = spec["ior"]
    f0 = ((spec["ior"] - 1.0) / (spec["ior"] + 1.0)) ** 2
    if VERSION >= (4, 0, 0):
        bsdf.inputs["Specular IOR Level"].default_value = 0.0 if black else 0.5
    else:
        bsdf.distribution = "GGX"
        bsdf.inputs["Specular"].default_value = 0.0 if black else min(1.0, f0 / 0.08)
    nt.links.new(bsdf.outputs["BSDF"], out.inputs["Surface"])
    return mat


def make_material(spec, black):
    if spec.get("principled"):
        return make_principled(spec, black)
    if black:  # only shadows and occlusion: the objects reflect nothing
        spec = dict(spec, albedo=[0.0, 0.0, 0.0], specular=[0.0, 0.0, 0.0])
    mat = bpy.data.materials.new(spec["name"])
    nt = node_tree(mat)
    nt.nodes.clear()
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    diffuse = nt.nodes.new("ShaderNodeBsdfDiffuse")
    diffuse.inputs["Color"].default_value = tuple(spec["albedo"]) + (1.0,)
    diffuse.inputs["Roughness"].default_value = 0.0  # Lambert
    glossy = nt.nodes.new("ShaderNodeBsdfGlossy")
    # Multiple-scattering GGX keeps the energy a rough lobe would lose, like the seed's
    # normalised Phong lobe (a constant map stays constant).
    # A mirror: SHARP before 4.0, which removed it (GGX at roughness 0 is the same delta lobe).
    if spec["mirror"]:
        glossy.distribution = "SHARP" if VERSION < (4, 0, 0) else "GGX"
    else:
        glossy.distribution = "MULTI_GGX"
    glossy.inputs["Color"].default_value = tuple(spec["specular"]) + (1.0,)
    glossy.inputs["Roughness"].default_value = 0.0 if spec["mirror"] else spec["roughness"]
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
    new_group_socket(group, "INPUT", "NodeSocketGeometry", "Geometry")
    new_group_socket(group, "OUTPUT", "NodeSocketGeometry", "Geometry")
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
        if VERSION < (4, 1, 0):  # 4.1 removed auto smooth: custom normals apply as they are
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
    nt = node_tree(mat)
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
    if VERSION >= (5, 0, 0):  # 5.0: multilayer EXR is a media type of its own
        s.media_type = "MULTI_LAYER_IMAGE"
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
