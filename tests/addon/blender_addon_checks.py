"""Runs inside headless Blender: installs the addon zip, clicks through the panel, renders, checks.

    blender -b --factory-startup --python-exit-code 1 --python blender_addon_checks.py -- JOB.json

JOB.json: {"case": "sun" | "nosun" | "errors", "zip": ..., "map": ..., "out": ..., "samples": N,
           "size": N}. Writes OUT/results.json: {"checks": [{"name", "ok", "value", "limit",
           "detail"}], ...}; the caller (test_blender_addon.py) prints it and fails on any
"ok": false. Numbers, never pictures by eye: every render is a float EXR read back here.
"""
import filecmp
import importlib
import json
import math
import os
import sys
import traceback

import addon_utils
import bpy
import numpy as np
import OpenImageIO as oiio
from mathutils import Matrix, Vector

ADDON = "prefiltered_ibl"
# 4.2+: installed as an Extension, the package is bl_ext.<repository>.prefiltered_ibl
EXTENSION_REPO = "user_default"
PACKAGE = ("bl_ext.%s.%s" % (EXTENSION_REPO, ADDON)) if bpy.app.version >= (4, 2, 0) else ADDON
JOB = json.load(open(sys.argv[sys.argv.index("--") + 1]))
OUT = JOB["out"]
CHECKS = []
RESULTS = {"case": JOB["case"], "checks": CHECKS}


def check(name, ok, value=None, limit=None, detail=""):
    CHECKS.append({"name": name, "ok": bool(ok), "value": value, "limit": limit, "detail": detail})
    print("%s %s value=%s limit=%s %s" % ("PASS" if ok else "FAIL", name, value, limit, detail))


def addon(*names):
    """The installed addon's modules by name (the package's own copies, not a second import)."""
    mods = [importlib.import_module(PACKAGE + "." + n) for n in names]
    return mods[0] if len(mods) == 1 else mods


def install_addon():
    """Install the zip the way this version installs it: 3.x as a legacy add-on (bl_info),
    4.2+ as an Extension from disk (blender_manifest.toml) into the user repository."""
    if bpy.app.version >= (4, 2, 0):
        res = bpy.ops.extensions.package_install_files(filepath=JOB["zip"], repo=EXTENSION_REPO,
                                                       enable_on_install=True)
        how = "Extension (%s)" % EXTENSION_REPO
    else:
        bpy.ops.preferences.addon_install(filepath=JOB["zip"], overwrite=True)
        res = addon_utils.enable(ADDON, default_set=True, handle_error=None) and {"FINISHED"}
        how = "legacy add-on"
    mod = sys.modules.get(PACKAGE)
    check("addon installed as %s and enabled" % how,
          res == {"FINISHED"} and mod is not None and hasattr(bpy.types.World, "prefiltered_ibl")
          and PACKAGE in bpy.context.preferences.addons.keys(),
          detail=getattr(mod, "__file__", ""))
    lib = os.path.join(os.path.dirname(mod.__file__), "lib", "libibl_c.so")
    check("zip carries lib/libibl_c.so", os.path.isfile(lib), detail=lib)
    oiio = os.path.join(os.path.dirname(lib), "libibl_oiio.so")
    check("zip carries lib/libibl_oiio.so beside it", os.path.isfile(oiio), detail=oiio)
    return mod


# --- a recording stand-in for UILayout, so the panel's draw() runs headless ------------------

# The icon names of this Blender version (icons come and go between releases; a name that is
# not there makes the real draw() raise).
ICONS = set(bpy.types.UILayout.bl_rna.functions["label"].parameters["icon"].enum_items.keys())


class FakeLayout:
    def __init__(self, log):
        self.log = log
        self.alert = False
        self.enabled = True

    def _child(self, *a, **k):
        return FakeLayout(self.log)

    row = column = box = split = column_flow = grid_flow = _child

    def _icon(self, icon):
        if icon not in ICONS:
            self.log.append(("bad_icon", icon))

    def label(self, text="", icon="NONE", **k):
        self._icon(icon)
        self.log.append(("label", text, icon))

    def prop(self, data, prop, icon="NONE", **k):
        self._icon(icon)
        getattr(data, prop)  # the property must exist
        self.log.append(("prop", prop))

    def operator(self, idname, icon="NONE", **k):
        self._icon(icon)
        mod, name = idname.split(".")
        getattr(getattr(bpy.ops, mod), name).get_rna_type()  # the operator must exist
        self.log.append(("operator", idname))
        return type("Props", (), {})()

    def separator(self, **k):
        pass

    def template_icon(self, icon_value=0, scale=1.0):
        self.log.append(("icon_image", icon_value))


class FakeContext:
    def __init__(self):
        self.scene = bpy.context.scene
        self.world = bpy.context.scene.world


def draw_panel():
    """Every panel of the addon (the main one and its sub-panels), in order, into one log."""
    panels = addon("panels")
    log = []
    for cls in panels.CLASSES:
        cls.draw(type("Self", (), {"layout": FakeLayout(log)})(), FakeContext())
    return log


def labels(log):
    return [x[1] for x in log if x[0] == "label"]


def call(op, **kw):
    """An operator's result set, or the error text it reported (bpy raises on ERROR reports)."""
    mod, name = op.split(".")
    try:
        return getattr(getattr(bpy.ops, mod), name)(**kw), ""
    except RuntimeError as e:
        return {"ERROR"}, str(e)


# --- scene ----------------------------------------------------------------------------------

def empty_scene():
    scene = bpy.context.scene
    for obj in list(scene.objects):
        bpy.data.objects.remove(obj, do_unlink=True)
    return scene


def make_world(map_path, rotation=(0.0, 0.0, 0.0), tex_rotation=(0.0, 0.0, 0.0)):
    world = bpy.data.worlds.new("hdri")
    bpy.context.scene.world = world
    nt = addon("compat").enable_nodes(world)
    nt.nodes.clear()
    tc = nt.nodes.new("ShaderNodeTexCoord")
    mp = nt.nodes.new("ShaderNodeMapping")
    mp.name = "Mapping"
    mp.vector_type = "POINT"
    mp.inputs["Rotation"].default_value = rotation
    env = nt.nodes.new("ShaderNodeTexEnvironment")
    env.image = bpy.data.images.load(map_path, check_existing=True)
    env.texture_mapping.rotation = tex_rotation
    bg = nt.nodes.new("ShaderNodeBackground")
    out = nt.nodes.new("ShaderNodeOutputWorld")
    nt.links.new(tc.outputs["Generated"], mp.inputs["Vector"])
    nt.links.new(mp.outputs["Vector"], env.inputs["Vector"])
    nt.links.new(env.outputs["Color"], bg.inputs["Color"])
    nt.links.new(bg.outputs["Background"], out.inputs["Surface"])
    # Measured on sunrise.exr, 256 samples: AUTOMATIC finds the sun; MANUAL at resolution 1024
    # leaves fireflies (pixels up to 30x the mean)
    world.cycles.sampling_method = "AUTOMATIC"
    return world


def env_node(world):
    """The world's own Environment Texture (not the camera-background copy Apply adds)."""
    return next(n for n in world.node_tree.nodes
                if n.type == "TEX_ENVIRONMENT" and not n.name.startswith("IBL Camera"))


def setup_render(scene, size, samples, transparent=False, seed=1):
    scene.render.engine = "CYCLES"
    c = scene.cycles
    c.device = "CPU"
    c.samples = samples
    c.use_adaptive_sampling = False
    c.use_denoising = False  # Debian's Blender has no OpenImageDenoise
    c.seed = seed
    c.max_bounces = 1
    c.diffuse_bounces = 1
    c.caustics_reflective = False
    c.caustics_refractive = False
    c.sample_clamp_direct = 0.0
    c.sample_clamp_indirect = 0.0
    scene.render.resolution_x = size
    scene.render.resolution_y = size
    scene.render.resolution_percentage = 100
    scene.render.film_transparent = transparent
    scene.render.use_compositing = False
    scene.render.use_sequencer = False
    v = scene.view_settings
    v.view_transform = "Standard"
    v.look = "None"
    v.exposure = 0.0
    v.gamma = 1.0
    s = scene.render.image_settings
    addon("compat").set_exr_multilayer(s)
    s.color_depth = "32"
    s.exr_codec = "ZIP"


def render(scene, name):
    path = os.path.join(OUT, name + ".exr")
    if os.path.exists(path):
        os.remove(path)
    scene.render.filepath = path
    bpy.ops.render.render(write_still=True)
    inp = oiio.ImageInput.open(path)
    spec = inp.spec()
    px = inp.read_image(format=oiio.FLOAT).reshape(spec.height, spec.width, spec.nchannels)
    inp.close()
    names = list(spec.channelnames)

    def chans(prefix, comps):
        idx = []
        for c in comps:
            full = [i for i, n in enumerate(names) if n.endswith(prefix + "." + c)]
            idx.append(full[0])
        return px[:, :, idx]
    return {"rgb": chans("Combined", "RGB"), "alpha": chans("Combined", "A")[:, :, 0]}


def look_matrix(position, forward):
    f = Vector(forward).normalized()
    hint = Vector((0, 0, 1)) if abs(f.z) < 0.99 else Vector((0, 1, 0))
    right = f.cross(hint).normalized()
    up = right.cross(f)
    back = -f
    m = Matrix(((right.x, up.x, back.x, position[0]), (right.y, up.y, back.y, position[1]),
                (right.z, up.z, back.z, position[2]), (0, 0, 0, 1)))
    return m


def camera(scene, name="cam"):
    cam = bpy.data.objects.get(name)
    if cam is None:
        cam = bpy.data.objects.new(name, bpy.data.cameras.new(name))
        scene.collection.objects.link(cam)
    scene.camera = cam
    return cam


def luminance(rgb):
    return 0.2126 * rgb[..., 0] + 0.7152 * rgb[..., 1] + 0.0722 * rgb[..., 2]


# --- the checks -----------------------------------------------------------------------------

def sun_in_render(scene, world, lamp, label, size=64, swap=True):
    """Render the ORIGINAL world along the lamp's direction toward the sun; the sun's
    luminance centroid must be at the image centre. Returns the angle off-centre in degrees."""
    fov_deg = max(8.0, 4.0 * math.degrees(lamp.data.angle))
    s = world.prefiltered_ibl
    env = env_node(world)
    shown = env.image
    original = bpy.data.images[s.original_image] if s.original_image else shown
    if swap:
        env.image = original
    hidden = []
    for obj in scene.objects:
        if obj.type != "CAMERA" and not obj.hide_render:
            obj.hide_render = True
            hidden.append(obj)
    setup_render(scene, size, 1)
    scene.cycles.filter_width = 0.01
    scene.cycles.max_bounces = 0
    sampling = world.cycles.sampling_method
    world.cycles.sampling_method = "NONE"  # camera rays only: skip the importance map (seconds)
    cam = camera(scene, "sun_cam")
    cam.data.type = "PERSP"
    cam.data.sensor_fit = "HORIZONTAL"
    cam.data.angle = math.radians(fov_deg)
    toward_sun = lamp.matrix_world.to_3x3() @ Vector((0, 0, 1))
    cam.matrix_world = look_matrix((0, 0, 0), toward_sun)
    img = render(scene, "sun_view_" + label)
    world.cycles.sampling_method = sampling
    env.image = shown
    for obj in hidden:
        obj.hide_render = False
    # The light's direction in the render as the analysis defines it: the energy-weighted
    # mean direction of the excess over the surrounding sky (here the median of the image's
    # border), each pixel weighted by its solid angle.
    lum = luminance(img["rgb"]).astype(np.float64)
    peak = float(lum.max())
    border = np.concatenate([lum[0], lum[-1], lum[:, 0], lum[:, -1]])
    excess = np.maximum(lum - np.median(border), 0.0)
    t = math.tan(math.radians(fov_deg) / 2.0)
    c = (np.arange(size) + 0.5) / size * 2.0 - 1.0
    px, py = np.meshgrid(c * t, -c * t)  # image x right, y up (rows from the top)
    v = np.stack([px, py, -np.ones_like(px)], axis=-1)
    r = np.linalg.norm(v, axis=-1)
    w = excess / r ** 3  # solid angle of a pixel of the image plane at distance 1
    mean = (v / r[..., None] * w[..., None]).sum(axis=(0, 1))
    off = math.degrees(math.acos(min(1.0, -mean[2] / np.linalg.norm(mean))))
    return off, peak


def sphere(scene, name, material, radius=1.0):
    mesh = bpy.data.meshes.new(name)
    import bmesh
    bm = bmesh.new()
    bmesh.ops.create_uvsphere(bm, u_segments=128, v_segments=64, radius=radius)
    bm.to_mesh(mesh)
    bm.free()
    for p in mesh.polygons:
        p.use_smooth = True
    obj = bpy.data.objects.new(name, mesh)
    scene.collection.objects.link(obj)
    obj.data.materials.append(material)
    return obj


def white_diffuse():
    mat = bpy.data.materials.new("white_diffuse")
    nt = addon("compat").enable_nodes(mat)
    nt.nodes.clear()
    d = nt.nodes.new("ShaderNodeBsdfDiffuse")
    d.inputs["Color"].default_value = (1, 1, 1, 1)
    d.inputs["Roughness"].default_value = 0.0
    o = nt.nodes.new("ShaderNodeOutputMaterial")
    nt.links.new(d.outputs["BSDF"], o.inputs["Surface"])
    return mat


def ortho_camera(scene, direction):
    cam = camera(scene, "ortho_cam")
    cam.data.type = "ORTHO"
    cam.data.ortho_scale = 2.2
    d = Vector(direction).normalized()
    cam.matrix_world = look_matrix(tuple(5 * d), -d)
    return cam


def block_compare(a, b, mask, block=8):
    """Max and mean relative difference of block means (blocks wholly on the sphere)."""
    h, w = mask.shape
    rel = []
    for y in range(0, h - block + 1, block):
        for x in range(0, w - block + 1, block):
            m = mask[y:y + block, x:x + block]
            if not m.all():
                continue
            la = luminance(a[y:y + block, x:x + block]).mean()
            lb = luminance(b[y:y + block, x:x + block]).mean()
            rel.append(abs(lb - la) / max(la, 1e-9))
    rel = np.array(rel)
    return float(rel.max()), float(rel.mean()), len(rel)


def read_map(path):
    inp = oiio.ImageInput.open(path)
    spec = inp.spec()
    px = inp.read_image(format=oiio.FLOAT).reshape(spec.height, spec.width, spec.nchannels)[:, :, :3]
    inp.close()
    return px


def bilinear_lookup(px, dirs):
    """The core's EnvMap::lookup (core/include/ibl/envmap.h) of an equirect map (Blender
    convention) along unit dirs (N,3): bilinear between texel centres, wrapping in longitude;
    between the first (last) row's centres and the pole, blended toward that row's mean. (Not
    what a plain Environment Texture does there: it wraps vertically.)"""
    h, w, _ = px.shape
    x, y, z = dirs[:, 0], dirs[:, 1], dirs[:, 2]
    u = 0.5 - np.arctan2(y, x) / (2 * np.pi)
    v = 0.5 + np.arcsin(np.clip(z / np.linalg.norm(dirs, axis=1), -1, 1)) / np.pi
    fx = u * w - 0.5
    fy = (1.0 - v) * h - 0.5  # rows from the top
    x0 = np.floor(fx).astype(int)
    y0 = np.floor(fy).astype(int)
    tx = (fx - x0)[:, None]
    ty = (fy - y0)[:, None]

    def row(iy):
        iy = np.clip(iy, 0, h - 1)
        return (1 - tx) * px[iy, np.mod(x0, w)] + tx * px[iy, np.mod(x0 + 1, w)]
    out = (1 - ty) * row(y0) + ty * row(y0 + 1)
    top, bottom = y0 < 0, y0 >= h - 1
    b = np.clip(2 * ty - 1, 0, 1)
    out[top] = ((1 - b) * px[0].mean(axis=0) + b * row(np.zeros_like(y0)))[top]
    b = np.clip(2 * ty, 0, 1)
    out[bottom] = ((1 - b) * row(np.full_like(y0, h - 1)) + b * px[h - 1].mean(axis=0))[bottom]
    return out


def bspline_weights(t):
    """The uniform cubic B-spline's weights of the 4 texels around t in [0, 1) past the second."""
    t2, t3 = t * t, t * t * t
    return [(1 - t) ** 3 / 6, (3 * t3 - 6 * t2 + 4) / 6, (-3 * t3 + 3 * t2 + 3 * t + 1) / 6, t3 / 6]


def cubic_lookup(coef, dirs, height, pad):
    """The cubic reader (core bspline_map.h) of a file of B-spline coefficients (height rows
    with pad rows across each pole above and below) along unit dirs (N,3), written here from
    the spline's definition, independently of the core and of the node group."""
    hp, w, _ = coef.shape
    assert hp == height + 2 * pad, (hp, height, pad)
    x, y, z = dirs[:, 0], dirs[:, 1], dirs[:, 2]
    u = 0.5 - np.arctan2(y, x) / (2 * np.pi)
    theta = np.arccos(np.clip(z / np.linalg.norm(dirs, axis=1), -1, 1))
    fx = u * w - 0.5
    fy = theta / np.pi * height + pad - 0.5  # padded rows from the top
    x0, y0 = np.floor(fx).astype(int), np.floor(fy).astype(int)
    wx, wy = bspline_weights((fx - x0)[:, None]), bspline_weights((fy - y0)[:, None])
    out = np.zeros((len(dirs), 3))
    for j in range(4):
        rows = np.clip(y0 - 1 + j, 0, hp - 1)
        for i in range(4):
            out += wy[j] * wx[i] * coef[rows, np.mod(x0 - 1 + i, w)]
    return out


def map_entry(path):
    """The manifest entry of a map file, from the manifest.json beside it."""
    with open(os.path.join(os.path.dirname(path), "manifest.json")) as f:
        m = json.load(f)
    name = os.path.basename(path)
    return next((e for e in m.get("maps", ()) if e.get("file") == name), None)


def map_lookup(px, entry, dirs):
    """A map file read as its manifest entry says its reader reads it."""
    if (entry or {}).get("reader") == "cubic":
        return cubic_lookup(px, dirs, entry["height"], entry["rows_across_each_pole"])
    return bilinear_lookup(px, dirs)


def pole_check(scene, world, label, mix, roughness, up):
    """A plane facing the zenith (up) or the nadir, shaded by the group: its normal, and seen
    along it, its reflection vector, is the pole, where a plain Environment Texture reads half
    the first row and half the last. Returns the largest relative error of its pixels
    against the core's lookup there (the row's mean), with the world unrotated."""
    lobes, paths, scene_setup = addon("lobes", "paths", "scene_setup")
    s = world.prefiltered_ibl
    a = s.analysis()
    p = s.prefilter_result()
    group = bpy.data.node_groups[scene_setup.GROUP_NAME]
    mat = scene_setup.make_preview_material("ibl_pole_" + label, group, albedo=(1, 1, 1),
                                           specular=(1, 1, 1), roughness=roughness, mix=mix)
    sign = 1.0 if up else -1.0
    mesh = bpy.data.meshes.new("pole_plane_" + label)
    verts = [(-1.0, -1.0, 0.0), (1.0, -1.0, 0.0), (1.0, 1.0, 0.0), (-1.0, 1.0, 0.0)]
    mesh.from_pydata(verts, [], [(0, 1, 2, 3) if up else (3, 2, 1, 0)])
    obj = bpy.data.objects.new("pole_plane_" + label, mesh)
    scene.collection.objects.link(obj)
    obj.data.materials.append(mat)
    setup_render(scene, 16, 1, transparent=True)
    scene.cycles.filter_width = 0.01
    ortho_camera(scene, (0.0, 0.0, sign))
    sampling = world.cycles.sampling_method
    world.cycles.sampling_method = "NONE"
    # the catcher and anything else in the scene would stand between camera and plane
    others = [o for o in scene.objects if o is not obj and o.type == "MESH" and not o.hide_render]
    for o in others:
        o.hide_render = True
    img = render(scene, "pole_" + label)
    for o in others:
        o.hide_render = False
    world.cycles.sampling_method = sampling
    bpy.data.objects.remove(obj, do_unlink=True)
    mask = img["alpha"] > 0.999
    lobe = "diffuse" if mix == 0.0 else lobes.lobe_name(lobes.lobe_for_roughness(roughness))
    map_file = paths.from_blender_path(p["maps"][lobe], bpy.data.filepath)
    mp = read_map(map_file)
    entry = map_entry(map_file)
    expected = a["strength"] * map_lookup(mp, entry, np.array([[0.0, 0.0, sign]]))[0]
    got = img["rgb"][mask]
    rel = float(np.abs(got - expected).max() / np.abs(expected).max())
    # what a plain Environment Texture reads there: half the first row, half the last (of
    # the samples: for a cubic map, its spline at the rows' centres)
    if (entry or {}).get("reader") == "cubic":
        n_rows = entry["height"]
        t0 = (np.arange(2) * (n_rows - 1) + 0.5) / n_rows * np.pi
        ring = np.linspace(0, 2 * np.pi, 64, endpoint=False)
        means = [map_lookup(mp, entry, np.stack([np.sin(t) * np.cos(ring), np.sin(t) * np.sin(ring),
                                                 np.full_like(ring, np.cos(t))], axis=1)).mean(axis=0) for t in t0]
        wrapped = a["strength"] * 0.5 * (means[0] + means[1])
    else:
        wrapped = a["strength"] * 0.5 * (mp[0].mean(axis=0) + mp[-1].mean(axis=0))
    return {"pixels": int(mask.sum()), "max_rel": rel,
            "wrap_rel": float(np.abs(wrapped - expected).max() / np.abs(expected).max())}


def normal_material():
    """Emits the world normal as colour, 0.5 N + 0.5 (a float render keeps it exact).

    Used instead of the Normal pass: 5.0.1 wrote no Normal pass into the multilayer EXR with
    use_pass_normal set (it does write the Shadow Catcher pass; the cause was not found), and
    this reads the same on every version.
    """
    mat = bpy.data.materials.get("ibl_test_normal")
    if mat is not None:
        return mat
    mat = bpy.data.materials.new("ibl_test_normal")
    nt = addon("compat").enable_nodes(mat)
    nt.nodes.clear()
    geo = nt.nodes.new("ShaderNodeNewGeometry")
    enc = nt.nodes.new("ShaderNodeVectorMath")
    enc.operation = "MULTIPLY_ADD"
    enc.inputs[1].default_value = (0.5, 0.5, 0.5)
    enc.inputs[2].default_value = (0.5, 0.5, 0.5)
    emit = nt.nodes.new("ShaderNodeEmission")
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    nt.links.new(geo.outputs["Normal"], enc.inputs[0])
    nt.links.new(enc.outputs["Vector"], emit.inputs["Color"])
    nt.links.new(emit.outputs["Emission"], out.inputs["Surface"])
    return mat


def render_normals(scene, obj, name):
    """The world normal at each pixel of `obj`, from the same camera, samples and seed (so the
    same sub-pixel positions) as the render it goes with."""
    mat = obj.data.materials[0]
    obj.data.materials[0] = normal_material()
    img = render(scene, name)
    obj.data.materials[0] = mat
    return img["rgb"] * 2.0 - 1.0


def node_group_check(scene, world, label, mix, roughness, view_dir, ibl):
    """Render a sphere shaded by the "Prefiltered IBL" group (1 sample, Emission) and compare
    each pixel with the core's maps looked up at that pixel's world normal / reflection,
    through the world's rotation."""
    lobes, paths, rotation, scene_setup = addon("lobes", "paths", "rotation", "scene_setup")
    s = world.prefiltered_ibl
    a = s.analysis()
    p = s.prefilter_result()
    stages = a["stages"]
    strength = a["strength"]
    group = bpy.data.node_groups[scene_setup.GROUP_NAME]
    mat = scene_setup.make_preview_material("ibl_preview_" + label, group, albedo=(1, 1, 1),
                                           specular=(1, 1, 1), roughness=roughness, mix=mix)
    obj = sphere(scene, "group_sphere_" + label, mat)
    setup_render(scene, JOB.get("size", 64), 1, transparent=True)
    scene.cycles.filter_width = 0.01
    ortho_camera(scene, view_dir)
    sampling = world.cycles.sampling_method
    world.cycles.sampling_method = "NONE"  # an Emission shader: no light is sampled
    img = render(scene, "group_" + label)
    normals = render_normals(scene, obj, "group_normal_" + label)
    world.cycles.sampling_method = sampling
    bpy.data.objects.remove(obj, do_unlink=True)
    mask = img["alpha"] > 0.999
    n = normals[mask].astype(np.float64)
    n /= np.linalg.norm(n, axis=1)[:, None]
    blend = bpy.data.filepath
    if mix == 0.0:
        lookup = n
        lobe = "diffuse"
    else:
        vdir = np.array(view_dir, dtype=np.float64) / np.linalg.norm(view_dir)  # toward the camera
        lookup = 2 * (n @ vdir)[:, None] * n - vdir
        lobe = lobes.lobe_name(lobes.lobe_for_roughness(roughness))
    map_file = paths.from_blender_path(p["maps"][lobe], blend)
    mp = read_map(map_file)
    mapped = np.array([rotation.world_to_map(stages, tuple(d)) for d in lookup])
    expected = strength * map_lookup(mp, map_entry(map_file), mapped)
    got = img["rgb"][mask]
    err = np.abs(got - expected)
    scale = float(np.abs(expected).max())
    rel = err / np.maximum(np.abs(expected), 1e-3 * scale)
    # the 1-texel silhouette interpolates normals across the rim: judge its pixels apart
    return {"pixels": int(mask.sum()), "max_rel": float(np.percentile(rel, 99)),
            "mean_rel": float(rel.mean()), "max_abs_of_peak": float(err.max() / scale),
            "mean_value": float(luminance(got).mean()), "render": img, "mask": mask}


def sphere_compare(scene, world, view_dir, samples, label, group_img=None):
    """White diffuse sphere: Cycles with the original world vs residual world + Sun lamp."""
    s = world.prefiltered_ibl
    env = env_node(world)
    residual_img = env.image
    lamp = bpy.data.objects.get("IBL Sun")
    ground = bpy.data.objects.get("IBL Ground")
    if ground is not None:
        ground.hide_render = True
    obj = sphere(scene, "diffuse_sphere_" + label, white_diffuse())
    setup_render(scene, JOB.get("size", 64), samples, transparent=True)
    scene.cycles.filter_width = 1.5
    ortho_camera(scene, view_dir)
    # A: the original map lights it, in a world of its own (Cycles builds the world's
    # importance map per world: swapping the image in place would keep the residual's)
    original_world = world.copy()
    if s.original_image:
        env_node(original_world).image = bpy.data.images[s.original_image]
    scene.world = original_world
    if lamp is not None:
        lamp.hide_render = True
    a = render(scene, "sphere_original_" + label)
    # B: the residual and the lamp
    scene.world = world
    bpy.data.worlds.remove(original_world)
    if lamp is not None:
        lamp.hide_render = False
    scene.cycles.seed = 2
    b = render(scene, "sphere_split_" + label)
    bpy.data.objects.remove(obj, do_unlink=True)
    if ground is not None:
        ground.hide_render = False
    mask = (a["alpha"] > 0.999) & (b["alpha"] > 0.999)
    mx, mean, nblocks = block_compare(a["rgb"], b["rgb"], mask)
    la, lb = luminance(a["rgb"])[mask].mean(), luminance(b["rgb"])[mask].mean()
    return {"block_max": mx, "block_mean": mean, "blocks": nblocks,
            "mean_original": float(la), "mean_split": float(lb),
            "mean_rel": float(abs(lb - la) / la), "original": a}


def case_click_through(map_path, sun_expected):
    install_addon()
    scene = empty_scene()
    world = make_world(map_path)
    s = world.prefiltered_ibl
    blend = os.path.join(OUT, "scene.blend")
    bpy.ops.wm.save_as_mainfile(filepath=blend)
    # a material whose roughness asks for a Phong map (0.3 -> exponent 61 -> 64)
    mat = bpy.data.materials.new("shiny")
    addon("compat").enable_nodes(mat)
    mat.node_tree.nodes["Principled BSDF"].inputs["Roughness"].default_value = 0.3
    holder = sphere(scene, "shiny_sphere", mat, radius=0.5)
    holder.location = (0, 0, -20)
    holder.hide_render = True  # it only asks for its lobe
    s.extra_roughness = "0.5"

    log = draw_panel()
    check("panel draws before Analyze", any(x == ("operator", "prefiltered_ibl.analyze") for x in log),
          detail="; ".join(labels(log))[:300])
    bad = sorted({x[1] for x in log if x[0] == "bad_icon"})
    check("every icon the panel uses exists in this Blender", not bad, detail=str(bad))

    res, err = call("prefiltered_ibl.analyze")
    check("Analyze finished", res == {"FINISHED"}, detail=err)
    a = s.analysis()
    check("Analyze: dominant light %s" % ("yes" if sun_expected else "no"),
          a is not None and a["has_sun"] == sun_expected,
          value=None if a is None else a["share"], detail=None if a is None else a["reason"])
    log = draw_panel()
    bad = sorted({x[1] for x in log if x[0] == "bad_icon"})
    check("every icon of the panel after Analyze exists in this Blender", not bad, detail=str(bad))
    want = "of the light" if sun_expected else "none found"
    check("panel shows the analysis", any(t.endswith(want) for t in labels(log)),
          detail="; ".join(labels(log))[:400])

    res, err = call("prefiltered_ibl.prefilter")
    check("Prefilter finished", res == {"FINISHED"}, detail=err)
    p = s.prefilter_result()
    check("Prefilter made diffuse, phong_4, phong_64",
          p is not None and sorted(p["maps"]) == ["diffuse", "phong_4", "phong_64"],
          value=None if p is None else sorted(p["maps"]))
    check("map paths are relative to the .blend",
          p is not None and all(v.startswith("//") for v in p["maps"].values()),
          detail=str(p and list(p["maps"].values())))
    res, err = call("prefiltered_ibl.prefilter")
    p2 = s.prefilter_result()
    check("Prefilter again reuses every map (content hash)",
          res == {"FINISHED"} and p2["made"] == [] and len(p2["reused"]) == 3,
          value={"made": p2["made"], "reused": p2["reused"]})

    res, err = call("prefiltered_ibl.apply")
    check("Apply finished", res == {"FINISHED"}, detail=err)
    lamp = bpy.data.objects.get("IBL Sun")
    env = env_node(world)
    ground = bpy.data.objects.get("IBL Ground")
    overlay = bpy.data.objects.get("IBL Floor Overlay")
    check("ground plane is a shadow catcher", ground is not None and ground.is_shadow_catcher)
    s.ground_height = -1.0
    check("ground height follows the setting", ground is not None and abs(ground.location.z + 1.0) < 1e-6,
          value=None if ground is None else ground.location.z)
    s.ground_height = 0.0
    s.show_floor_overlay = False
    hidden = overlay is not None and overlay.hide_viewport
    s.show_floor_overlay = True
    check("floor overlay toggles and never renders",
          overlay is not None and hidden and not overlay.hide_viewport and overlay.hide_render)
    check("node group exists", "Prefiltered IBL" in bpy.data.node_groups)
    if sun_expected:
        check("Sun lamp exists", lamp is not None and lamp.data.type == "SUN")
        check("world uses the residual, by a relative path",
              env.image.name == s.residual_image and env.image.filepath.startswith("//"),
              detail=env.image.filepath)
        scale = addon("compat").light_scale(lamp.data)  # 4.5+: 2^exposure, which Apply sets to 0
        e = [lamp.data.energy * scale * c for c in lamp.data.color]
        err = max(abs(x - y) / y for x, y in zip(e, a["irradiance"]))
        check("lamp strength * colour = E_sun", err < 1e-5, value=err, limit=1e-5)
        check("lamp angle = 2 half-angle", abs(lamp.data.angle - 2 * a["half_angle"]) < 1e-6,
              value=math.degrees(lamp.data.angle))
    else:
        check("no Sun lamp without a dominant light", lamp is None)
        shown = bpy.path.abspath(env.image.filepath)
        check("no sun: the world shows the map's copy in the maps folder (farm-safe)",
              env.image.filepath.startswith("//scene_ibl/") and os.path.isfile(shown)
              and open(shown, "rb").read() == open(map_path, "rb").read(), detail=env.image.filepath)
    bpy.ops.wm.save_mainfile()
    return scene, world, s, a, lamp


SUN_LIMIT_DEG = 0.1


def sun_lamp_checks(scene, world, s, a, lamp):
    """The lamp's record and the render along it: returns the sun's peak in that render."""
    RESULTS["lamp"] = {"energy": lamp.data.energy, "color": list(lamp.data.color),
                       "angle_deg": math.degrees(lamp.data.angle),
                       "direction": list(s.sun_world_direction)}
    RESULTS["analysis"] = {k: a[k] for k in ("direction", "half_angle", "irradiance", "share")}
    # the light found in a render along the lamp (see sun_in_render) against the analysis's
    # energy-weighted direction, to a tenth of a degree (a texel of the 1024-wide map is 0.35)
    ang, peak = sun_in_render(scene, world, lamp, "plain")
    RESULTS["sun_direction_error_deg"] = ang
    check("Sun lamp points at the map's sun (render along it)", ang < SUN_LIMIT_DEG, value=ang,
          limit=SUN_LIMIT_DEG, detail="degrees off the image centre; sun peak %.3g" % peak)
    return peak


def side_view(s):
    """From the side of the sun, so lit side, terminator and shadowed side are all seen."""
    sun = Vector(s.sun_world_direction)
    return (sun + Vector((0, 0, 0.3)).cross(sun).normalized() * 1.2).normalized()


def diffuse_sphere_check(scene, world, s, view):
    cmp_ = sphere_compare(scene, world, tuple(view), JOB["samples"], "sun")
    RESULTS["sphere_compare"] = {k: v for k, v in cmp_.items() if k != "original"}
    check("diffuse sphere: sun + residual within 2% of the original world (8x8-pixel blocks)",
          cmp_["block_max"] <= 0.02, value=cmp_["block_max"], limit=0.02,
          detail="mean of blocks %.4f over %d blocks, whole-sphere mean %.4f" % (
              cmp_["block_mean"], cmp_["blocks"], cmp_["mean_rel"]))
    return cmp_


def case_smoke():
    """Install, Analyze / Prefilter / Apply, the lamp along the sun, one small render."""
    scene, world, s, a, lamp = case_click_through(JOB["map"], True)
    sun_lamp_checks(scene, world, s, a, lamp)
    diffuse_sphere_check(scene, world, s, side_view(s))


def case_sun():
    scene, world, s, a, lamp = case_click_through(JOB["map"], True)
    limit = SUN_LIMIT_DEG
    peak = sun_lamp_checks(scene, world, s, a, lamp)
    # Sun in Background: camera rays see the original map, so the sun is in the visible sky
    ang2, peak2 = sun_in_render(scene, world, lamp, "as_applied", swap=False)
    check("camera rays see the original map's sun after Apply", abs(peak2 / peak - 1) < 1e-3 and ang2 < limit,
          value=peak2 / peak, detail="peak as applied / peak of the original map; %.4f deg off" % ang2)

    view = side_view(s)
    cmp_ = diffuse_sphere_check(scene, world, s, view)

    g = node_group_check(scene, world, "diffuse", 0.0, 0.5, tuple(view), None)
    check("node group diffuse = core's diffuse map at the world normal", g["max_rel"] < 0.005,
          value=g["max_rel"], limit=0.005,
          detail="99th percentile of relative error over %d pixels, mean %.2e, max %.2e of peak" % (
              g["pixels"], g["mean_rel"], g["max_abs_of_peak"]))
    # the noise-free group against Cycles' many-sample render of the original world
    cmp_g = block_compare(cmp_["original"]["rgb"], g["render"]["rgb"],
                          (cmp_["original"]["alpha"] > 0.999) & g["mask"])
    check("node group diffuse within 2% of Cycles lit by the original world", cmp_g[0] <= 0.02,
          value=cmp_g[0], limit=0.02, detail="block mean %.4f" % cmp_g[1])

    # the poles: a floor and a ceiling shaded by the group, diffuse and Phong 64
    for up in (True, False):
        for mix, rough, what in ((0.0, 0.5, "diffuse"),
                                 (1.0, addon("lobes").exponent_to_roughness(64.0), "Phong 64")):
            label = "%s_%s" % ("zenith" if up else "nadir", what.replace(" ", ""))
            g = pole_check(scene, world, label, mix, rough, up)
            check("node group %s at the %s = core's lookup there" % (what, "zenith" if up else "nadir"),
                  g["pixels"] > 100 and g["max_rel"] < 0.002, value=g["max_rel"], limit=0.002,
                  detail="%d pixels; a plain Environment Texture would err by %.1f%%" % (
                      g["pixels"], 100 * g["wrap_rel"]))

    # a rotation in the world's Mapping node (and the texture's own mapping) moves the lamp
    mp = world.node_tree.nodes["Mapping"]
    mp.inputs["Rotation"].default_value = (math.radians(20), math.radians(-15), math.radians(100))
    env_node(world).texture_mapping.rotation = (0.0, 0.0, math.radians(30))
    before = Vector(s.sun_world_direction)
    res, err = call("prefiltered_ibl.apply")
    check("Apply after rotating the world", res == {"FINISHED"}, detail=err)
    after = Vector(s.sun_world_direction)
    moved = math.degrees(before.angle(after))
    ang, _ = sun_in_render(scene, world, lamp, "rotated")
    check("rotated world: Sun lamp points at the map's sun", ang < limit and moved > 10, value=ang,
          limit=limit, detail="the lamp moved %.1f degrees" % moved)
    lobes = addon("lobes")
    # exactly on the exponent-64 grid point, so the group uses that map alone
    g = node_group_check(scene, world, "rotated_phong", 1.0, lobes.exponent_to_roughness(64.0),
                         tuple(view), None)
    check("rotated world: node group Phong 64 = core's map at the reflection vector",
          g["max_rel"] < 0.01, value=g["max_rel"], limit=0.01,
          detail="99th percentile over %d pixels, mean %.2e, max %.2e of peak" % (
              g["pixels"], g["mean_rel"], g["max_abs_of_peak"]))
    g = node_group_check(scene, world, "rotated_diffuse", 0.0, 0.5, tuple(view), None)
    check("rotated world: node group diffuse = core's map at the world normal",
          g["max_rel"] < 0.005, value=g["max_rel"], limit=0.005,
          detail="99th percentile over %d pixels, mean %.2e" % (g["pixels"], g["mean_rel"]))

    res, err = call("prefiltered_ibl.restore")
    env = env_node(world)
    check("Restore: original map back, lamp, ground, overlay and camera nodes gone",
          res == {"FINISHED"} and env.image.name == s.original_image
          and not any(n.name.startswith("IBL Camera") for n in world.node_tree.nodes)
          and all(bpy.data.objects.get(n) is None for n in ("IBL Sun", "IBL Ground", "IBL Floor Overlay"))
          and next(n for n in world.node_tree.nodes if n.type == "OUTPUT_WORLD").inputs["Surface"]
          .links[0].from_node.type == "BACKGROUND",
          detail=err)


def case_nosun():
    scene, world, s, a, lamp = case_click_through(JOB["map"], False)
    view = (0.6, -0.7, 0.4)
    g = node_group_check(scene, world, "diffuse", 0.0, 0.5, view, None)
    check("node group diffuse = core's diffuse map at the world normal", g["max_rel"] < 0.005,
          value=g["max_rel"], limit=0.005,
          detail="99th percentile over %d pixels, mean %.2e" % (g["pixels"], g["mean_rel"]))
    lobes = addon("lobes")
    g = node_group_check(scene, world, "phong4", 1.0, lobes.exponent_to_roughness(4.0), view, None)
    check("node group Phong 4 = core's map at the reflection vector", g["max_rel"] < 0.005,
          value=g["max_rel"], limit=0.005,
          detail="99th percentile over %d pixels, mean %.2e" % (g["pixels"], g["mean_rel"]))

    # Source "File" on a world without nodes: Apply builds the world from the file
    bare = bpy.data.worlds.new("bare")
    scene.world = bare
    bare.prefiltered_ibl.source = "FILE"
    bare.prefiltered_ibl.filepath = JOB["map"]
    bare.prefiltered_ibl.extra_roughness = "0.5"
    res, err = call("prefiltered_ibl.apply")
    env = next((n for n in bare.node_tree.nodes if n.type == "TEX_ENVIRONMENT"), None)
    check("File source: Apply builds the world's Environment Texture",
          res == {"FINISHED"} and env is not None and env.image is not None
          and filecmp.cmp(bpy.path.abspath(env.image.filepath), JOB["map"], shallow=False),
          detail="%s %s" % (env and env.image and env.image.filepath, err))
    p = bare.prefiltered_ibl.prefilter_result()
    check("File source: the maps made for the world texture are reused (same content hash)",
          p is not None and p["made"] == [], value=None if p is None else p["reused"])
    scene.world = world


def case_errors():
    """A missing or mismatched library, an unreadable image, an unsaved .blend: reports, no crash."""
    mod = install_addon()
    operators = addon("operators")
    scene = empty_scene()
    world = make_world(JOB["map"])
    for label, path in (("missing", os.path.join(OUT, "no_such_dir", "libibl_c.so")),
                        ("mismatched", JOB["wrong_library"])):
        os.environ["IBL_C_LIBRARY"] = path
        operators.reset_library()
        log = draw_panel()
        check("%s library: panel says so" % label,
              any(t == "Native library unavailable" for t in labels(log)),
              detail="; ".join(labels(log))[:300])
        res, err = call("prefiltered_ibl.analyze")
        check("%s library: Analyze reports it" % label,
              res == {"ERROR"} and "library" in err.lower(), detail=err[:300])
    del os.environ["IBL_C_LIBRARY"]
    operators.reset_library()
    ok, text = operators.library_status()
    check("real library loads again", ok, detail=text)
    res, err = call("prefiltered_ibl.prefilter")
    check("unsaved .blend: Prefilter reports it", res == {"ERROR"} and "save" in err.lower(), detail=err)
    bad = os.path.join(OUT, "not_an_image.exr")
    with open(bad, "w") as f:
        f.write("this is not an EXR file\n")
    env_node(world).image = bpy.data.images.load(bad, check_existing=True)
    res, err = call("prefiltered_ibl.analyze")
    check("unreadable image: Analyze reports it", res == {"ERROR"} and len(err) > 0, detail=err[:300])
    s = world.prefiltered_ibl
    s.source = "FILE"
    s.filepath = os.path.join(OUT, "missing.exr")
    res, err = call("prefiltered_ibl.analyze")
    check("missing file: Analyze reports it", res == {"ERROR"} and "does not exist" in err, detail=err[:300])
    log = draw_panel()
    check("panel draws after the errors", len(log) > 5)


def run_and_write(run):
    """Runs a case (an exception is a failed check) and writes OUT/results.json."""
    os.makedirs(OUT, exist_ok=True)
    try:
        run()
    except Exception:
        check("no exception", False, detail=traceback.format_exc()[-2000:])
    with open(os.path.join(OUT, "results.json"), "w") as f:
        json.dump(RESULTS, f, indent=2, default=str)


def main():
    run_and_write({"sun": case_sun, "nosun": case_nosun, "errors": case_errors,
                   "smoke": case_smoke}[JOB["case"]])


if __name__ == "__main__":
    main()
