"""What Apply builds in the scene (bpy): residual world, Sun lamp, catcher plane, overlay, node group.

The numbers come from the bpy-free modules: rotation (where the map's sun lands in the world),
lobes (roughness -> exponent), paths (relative paths beside the .blend).
"""
import math
import os

import bpy

from . import compat
from . import lobes as lobes_mod
from . import paths
from . import rotation
from . import world_source

COLLECTION = "Prefiltered IBL"
SUN_NAME = "IBL Sun"
GROUND_NAME = "IBL Ground"
OVERLAY_NAME = "IBL Floor Overlay"
GROUP_NAME = "Prefiltered IBL"
PRINCIPLED_GROUP_NAME = "Prefiltered IBL (Principled)"
GROUP_NAMES = (GROUP_NAME, PRINCIPLED_GROUP_NAME)
GROUP_STRENGTH = "IBL Strength"    # the node group's Scale node that holds the world's strength
# World nodes Apply adds so camera rays see the original map (names start with this)
CAMERA_PREFIX = "IBL Camera"
CAMERA_MIX = CAMERA_PREFIX + " Mix"
GROUND_SIZE = 200.0       # metres across: far beyond what a camera usually frames
OVERLAY_SIZE = 20.0       # metres across, one line a metre
# The mirror lobe sits on the node group's roughness grid one step (log4) above the largest
# Phong exponent, where the roughness -> exponent mapping gives 4^7 = 16384.
MIRROR_LEVEL = 7.0


# --- describing the world's node tree as plain data -----------------------------------------

def _value(v):
    try:
        return tuple(float(x) for x in v)
    except TypeError:
        try:
            return float(v)
        except (TypeError, ValueError):
            return None


def describe(node_tree):
    """The node tree as the plain dict that world_source.find_environment reads."""
    nodes = {}
    for n in node_tree.nodes:
        d = {"type": n.type, "inputs": {}}
        for s in n.inputs:
            if hasattr(s, "default_value") and s.name not in d["inputs"]:
                d["inputs"][s.name] = _value(s.default_value)
        if n.type == "OUTPUT_WORLD":
            d["is_active_output"] = bool(n.is_active_output)
            d["target"] = n.target
        elif n.type == "TEX_ENVIRONMENT":
            img = n.image
            d["image"] = None if img is None else {
                "name": img.name, "filepath": bpy.path.abspath(img.filepath, library=img.library),
                "packed": img.packed_file is not None, "source": img.source}
            d["projection"] = n.projection
            tm = n.texture_mapping
            d["tex_mapping"] = {"type": tm.vector_type, "location": tuple(tm.translation),
                                "rotation": tuple(tm.rotation), "scale": tuple(tm.scale),
                                "mapping": (tm.mapping_x, tm.mapping_y, tm.mapping_z)}
        elif n.type == "MAPPING":
            d["vector_type"] = n.vector_type
        elif n.type == "VECT_ROTATE":
            d["rotation_type"] = n.rotation_type
            d["invert"] = bool(n.invert)
        nodes[n.name] = d
    # The camera-background nodes Apply adds are left out: the world is described as it
    # lights the scene (what fed the camera mix's first shader input feeds the output).
    mix = node_tree.nodes.get(CAMERA_MIX)
    upstream = None
    if mix is not None and mix.inputs[1].is_linked:
        upstream = mix.inputs[1].links[0]
    links = []
    for l in node_tree.links:
        if not l.is_valid or l.is_muted:
            continue
        fn, fs = l.from_node.name, l.from_socket.name
        if fn == CAMERA_MIX and upstream is not None:
            fn, fs = upstream.from_node.name, upstream.from_socket.name
        elif fn.startswith(CAMERA_PREFIX) or l.to_node.name.startswith(CAMERA_PREFIX):
            continue
        links.append([fn, fs, l.to_node.name, l.to_socket.name])
    for name in list(nodes):
        if name.startswith(CAMERA_PREFIX):
            del nodes[name]
    return {"nodes": nodes, "links": links}


def _image_info(img):
    return {"name": img.name, "filepath": bpy.path.abspath(img.filepath, library=img.library),
            "packed": img.packed_file is not None, "source": img.source}


PACKED_FOLDER = "packed"
_FORMAT_EXT = {"OPEN_EXR": ".exr", "OPEN_EXR_MULTILAYER": ".exr", "HDR": ".hdr", "PNG": ".png",
               "JPEG": ".jpg", "TIFF": ".tif", "TARGA": ".tga"}


def unpack_image(img, blend_path):
    """A packed image's bytes as a file in the .blend's maps folder (written only if changed).

    The packed data is what Blender renders, whatever file its path names, so that is what
    the analysis must read: <blend stem>_ibl/packed/<image name><ext>.
    """
    if not blend_path:
        raise world_source.SourceError("the image '%s' is packed in the .blend: save the .blend first, "
                                       "so it can be unpacked into the folder beside it" % img.name)
    data = bytes(img.packed_file.data)
    ext = os.path.splitext(img.filepath)[1].lower() or _FORMAT_EXT.get(img.file_format, ".exr")
    stem = os.path.splitext(os.path.basename(blend_path))[0]
    folder = os.path.join(paths.blend_folder(blend_path), paths.safe_name(stem, "scene") + paths.FOLDER_SUFFIX,
                          PACKED_FOLDER)
    import hashlib
    # the bytes' hash in the name: two packed images never share a file
    name = "%s_%s%s" % (paths.safe_name(os.path.splitext(img.name)[0], "image"),
                        hashlib.sha1(data).hexdigest()[:12], ext)
    return paths.write_if_changed(os.path.join(folder, name), data)


def discover(world, blend_path=None, unpack=False):
    """find_environment for a world, with the original map's absolute path in "path".

    After Apply the Environment Texture shows the residual: the original image, remembered in
    the world's settings, is the source again. A packed image is unpacked beside the .blend
    when `unpack` (the operators); otherwise (the panel) "path" is None for it.
    """
    if world is None:
        raise world_source.SourceError("the scene has no world")
    if not compat.uses_nodes(world):
        raise world_source.SourceError("the world does not use nodes")
    src = world_source.find_environment(describe(world.node_tree))
    settings = world.prefiltered_ibl
    img = src["image"]
    if settings.residual_image and img["name"] == settings.residual_image and settings.original_image:
        original = bpy.data.images.get(settings.original_image)
        if original is not None:
            img = _image_info(original)
            src["image"] = img
    if img.get("source") not in (None, "FILE"):
        raise world_source.SourceError("the image '%s' is not a file (%s)" % (img["name"], img["source"]))
    if img.get("packed"):
        src["path"] = unpack_image(bpy.data.images[img["name"]], blend_path) if unpack else None
        return src
    paths.check_map_file(img["filepath"], "the image '%s'" % img["name"])
    src["path"] = img["filepath"]
    return src


def source_for(world, blend_path=None, unpack=False):
    """The world's source as a dict: path, stages, strength, warnings, env_node (or None),
    background_node (or None), strength_linked."""
    settings = world.prefiltered_ibl
    if settings.source == "FILE":
        if not settings.filepath:
            raise world_source.SourceError("choose a map file")
        path = bpy.path.abspath(settings.filepath)
        paths.check_map_file(path, "the map file")
        # The rotation of an existing Environment Texture still applies to what Apply builds.
        try:
            src = world_source.find_environment(describe(world.node_tree)) if compat.uses_nodes(world) else None
        except world_source.SourceError:
            src = None
        if src is None:
            return {"path": path, "stages": [], "strength": 1.0, "warnings": [], "env_node": None,
                    "background_node": None, "strength_linked": False}
        src["path"] = path
        return src
    return discover(world, blend_path, unpack)


# --- what the scene's materials need --------------------------------------------------------

def principled_roughnesses(node):
    """The roughness of each glossy layer of a Principled BSDF that reflects anything.

    The base layer's specular reflects unless Specular (3.x; 4.0+: Specular IOR Level),
    Metallic and Transmission are all zero; the coat (3.x: Clearcoat) adds its own roughness
    when its weight is above zero. A linked input counts as non-zero (a texture decides it).
    """
    def value(key):
        v = compat.principled_input(node, key)
        return 1.0 if v is None else v
    out = []
    if value("specular") > 0 or value("metallic") > 0 or value("transmission") > 0:
        out.append(float(node.inputs["Roughness"].default_value))
    if value("coat") > 0:
        out.append(float(node.inputs[compat.principled_socket_name("coat_roughness")].default_value))
    return out


def scene_roughnesses(scene):
    """Roughness of every glossy layer of the Principled BSDFs and of every Prefiltered IBL group
    node in the scene's materials: the lobes they need (a purely diffuse material needs none)."""
    values = []
    seen = set()
    for obj in scene.objects:
        if obj.name in (GROUND_NAME, OVERLAY_NAME, SUN_NAME):
            continue  # what Apply made asks for no lobe
        for slot in getattr(obj, "material_slots", ()):
            mat = slot.material
            if mat is None or mat.name in seen or not compat.uses_nodes(mat):
                continue
            seen.add(mat.name)
            for n in mat.node_tree.nodes:
                if n.type == "BSDF_PRINCIPLED":
                    values.extend(principled_roughnesses(n))
                elif n.type == "GROUP" and n.node_tree is not None and n.node_tree.name.startswith(GROUP_NAME):
                    s = n.inputs.get("Roughness")
                    if s is not None:
                        values.append(float(s.default_value))
    return values


# --- small helpers ---------------------------------------------------------------------------

def _collection(scene):
    coll = bpy.data.collections.get(COLLECTION)
    if coll is None:
        coll = bpy.data.collections.new(COLLECTION)
    if coll.name not in scene.collection.children:
        scene.collection.children.link(coll)
    return coll


def _object(scene, name, data):
    obj = bpy.data.objects.get(name)
    if obj is not None and (obj.data is None or obj.data.__class__ is not data.__class__):
        bpy.data.objects.remove(obj, do_unlink=True)
        obj = None
    if obj is None:
        obj = bpy.data.objects.new(name, data)
    elif obj.data is not data:
        old = obj.data
        obj.data = data
        if old is not None and old.users == 0:
            if isinstance(old, bpy.types.Mesh):
                bpy.data.meshes.remove(old)
            elif isinstance(old, bpy.types.Light):
                bpy.data.lights.remove(old)
    coll = _collection(scene)
    if obj.name not in coll.objects:
        coll.objects.link(obj)
    return obj


def load_image(path, blend_path, reuse=None):
    """The image for a file, referenced by a path relative to the .blend, Linear (scene data).

    reuse: the name of an image datablock Apply made before; it is pointed at the new file
    instead of loading another datablock, so a re-Apply replaces rather than piles up.
    """
    rel = paths.to_blender_relative(path, blend_path)
    img = bpy.data.images.get(reuse) if reuse else None
    if img is None:
        for candidate in bpy.data.images:
            if candidate.packed_file is None and (candidate.filepath == rel or (
                    candidate.filepath and bpy.path.abspath(candidate.filepath) == os.path.abspath(path))):
                img = candidate
                break
    if img is not None:
        img.filepath = rel
        img.reload()
        img.colorspace_settings.name = compat.linear_colorspace()
        _full_precision(img)
        return img
    img = bpy.data.images.load(path, check_existing=False)
    img.filepath = rel
    img.colorspace_settings.name = compat.linear_colorspace()
    _full_precision(img)
    return img


def _full_precision(img):
    """EEVEE uploads float images as half floats unless told not to: a map of spline
    coefficients read that way lost up to 1% of a pixel's value against Cycles."""
    if hasattr(img, "use_half_precision"):
        img.use_half_precision = False


def _remove_image(name):
    img = bpy.data.images.get(name) if name else None
    if img is not None and img.users == 0:
        bpy.data.images.remove(img)


# --- Apply -----------------------------------------------------------------------------------

def sun_world_direction(stages, map_direction):
    return rotation.map_to_world(stages, map_direction)


def apply_world(world, residual_path, blend_path):
    """The world's Environment Texture shows the residual map (the sun taken out)."""
    settings = world.prefiltered_ibl
    src = world_source.find_environment(describe(world.node_tree))
    env = world.node_tree.nodes[src["env_node"]]
    current = env.image
    if current is not None and current.name != settings.residual_image:
        settings.original_image = current.name
        # keep the original in the .blend for Restore, which takes off the fake user Apply set
        # (and only that one: an image the user gave a fake user keeps it)
        if not current.use_fake_user:
            current.use_fake_user = True
            _note(world, "fake_user_set_on", current.name)
    img = load_image(residual_path, blend_path, reuse=settings.residual_image)
    env.image = img
    settings.residual_image = img.name


def _note(world, key, value, keep_first=False):
    """Record what Apply set in settings.applied_json (Restore and re-Apply read it)."""
    import json
    settings = world.prefiltered_ibl
    d = settings.applied() or {}
    if keep_first and key in d:
        return
    d[key] = value
    settings.applied_json = json.dumps(d)


def remove_camera_background(world):
    """Undo apply_camera_background: the output fed as before, the added nodes gone."""
    nt = world.node_tree
    if nt is None:
        return
    mix = nt.nodes.get(CAMERA_MIX)
    if mix is not None:
        upstream = mix.inputs[1].links[0].from_socket if mix.inputs[1].is_linked else None
        targets = [l.to_socket for l in mix.outputs[0].links]
        if upstream is not None:
            for t in targets:
                nt.links.new(upstream, t)
    _remove_drivers(nt, 'nodes["%s"].texture_mapping.rotation' % (CAMERA_PREFIX + " Texture"))
    for n in list(nt.nodes):
        if n.name.startswith(CAMERA_PREFIX):
            nt.nodes.remove(n)


def apply_camera_background(world, original):
    """Camera rays see `original` (the sun's disk in the sky); every other ray the residual.

    Adds an Environment Texture of the original image, fed by the same vector and with the
    same texture mapping as the world's, a Background of the same strength, and a Mix Shader
    on Light Path > Is Camera Ray in front of the World Output.
    """
    remove_camera_background(world)
    nt = world.node_tree
    g = describe(nt)
    src = world_source.find_environment(g)
    env = nt.nodes[src["env_node"]]
    bg = nt.nodes[src["background_node"]]
    out = nt.nodes[world_source.active_output(g)]
    surface = out.inputs["Surface"]
    if not surface.is_linked or original is None:
        return
    upstream = surface.links[0].from_socket
    cam_env = nt.nodes.new("ShaderNodeTexEnvironment")
    cam_env.name = cam_env.label = CAMERA_PREFIX + " Texture"
    cam_env.image = original
    cam_env.interpolation = env.interpolation
    cam_env.projection = env.projection
    tm, ctm = env.texture_mapping, cam_env.texture_mapping
    ctm.vector_type = tm.vector_type
    ctm.translation, ctm.rotation, ctm.scale = tm.translation, tm.rotation, tm.scale
    ctm.mapping_x, ctm.mapping_y, ctm.mapping_z = tm.mapping_x, tm.mapping_y, tm.mapping_z
    if env.inputs["Vector"].is_linked:
        nt.links.new(env.inputs["Vector"].links[0].from_socket, cam_env.inputs["Vector"])
    cam_bg = nt.nodes.new("ShaderNodeBackground")
    cam_bg.name = cam_bg.label = CAMERA_PREFIX + " Background"
    cam_bg.inputs["Strength"].default_value = bg.inputs["Strength"].default_value
    if bg.inputs["Strength"].is_linked:
        nt.links.new(bg.inputs["Strength"].links[0].from_socket, cam_bg.inputs["Strength"])
    path = nt.nodes.new("ShaderNodeLightPath")
    path.name = path.label = CAMERA_PREFIX + " Light Path"
    mix = nt.nodes.new("ShaderNodeMixShader")
    mix.name = mix.label = CAMERA_MIX
    x, y = out.location
    for i, n in enumerate((cam_env, cam_bg, path, mix)):
        n.location = (x - 600 + 150 * i, y - 300)
    # the texture's own rotation, live (a Mapping node before it is shared through the link)
    from . import live_link
    for i in range(3):
        _driver(nt, 'nodes["%s"].texture_mapping.rotation' % cam_env.name, i, world,
                "%s[%d]" % (live_link.tex_mapping_path(env.name), i), "var")
    nt.links.new(cam_env.outputs["Color"], cam_bg.inputs["Color"])
    nt.links.new(path.outputs["Is Camera Ray"], mix.inputs[0])
    nt.links.new(upstream, mix.inputs[1])
    nt.links.new(cam_bg.outputs["Background"], mix.inputs[2])
    nt.links.new(mix.outputs[0], surface)


def ensure_world_environment(world, path, blend_path):
    """For a file source: make the world an Environment Texture of that file if it has none."""
    if compat.uses_nodes(world):
        try:
            world_source.find_environment(describe(world.node_tree))
            env_name = world_source.find_environment(describe(world.node_tree))["env_node"]
            env = world.node_tree.nodes[env_name]
            if env.image is None or bpy.path.abspath(env.image.filepath) != os.path.abspath(path):
                env.image = load_image(path, blend_path)
            return
        except world_source.SourceError:
            pass
    nt = compat.enable_nodes(world)
    nt.nodes.clear()
    coord = nt.nodes.new("ShaderNodeTexCoord")
    coord.location = (-800, 0)
    mapping = nt.nodes.new("ShaderNodeMapping")
    mapping.location = (-600, 0)
    env = nt.nodes.new("ShaderNodeTexEnvironment")
    env.location = (-350, 0)
    env.image = load_image(path, blend_path)
    bg = nt.nodes.new("ShaderNodeBackground")
    bg.location = (-50, 0)
    out = nt.nodes.new("ShaderNodeOutputWorld")
    out.location = (150, 0)
    nt.links.new(coord.outputs["Generated"], mapping.inputs["Vector"])
    nt.links.new(mapping.outputs["Vector"], env.inputs["Vector"])
    nt.links.new(env.outputs["Color"], bg.inputs["Color"])
    nt.links.new(bg.outputs["Background"], out.inputs["Surface"])


PIVOT_PREFIX = "IBL Sun Pivot"


def _driver(id_block, path, index, world, source_path, expression):
    """A driver on id_block.path[index] reading world.source_path, with a simple expression."""
    fc = id_block.driver_add(path, index) if index >= 0 else id_block.driver_add(path)
    drv = fc.driver
    drv.type = "SCRIPTED"
    for v in list(drv.variables):
        drv.variables.remove(v)
    var = drv.variables.new()
    var.name = "var"
    var.type = "SINGLE_PROP"
    t = var.targets[0]
    t.id_type = "WORLD"
    t.id = world
    t.data_path = source_path
    drv.expression = expression
    return fc


def _remove_drivers(id_block, path):
    ad = getattr(id_block, "animation_data", None)
    if ad is None:
        return
    for fc in list(ad.drivers):
        if fc.data_path == path:
            ad.drivers.remove(fc)


def _remove_pivots():
    for obj in list(bpy.data.objects):
        if obj.name.startswith(PIVOT_PREFIX):
            bpy.data.objects.remove(obj, do_unlink=True)


def _pivot_chain(scene, world, pivots):
    """Empties for live_link's pivots, outermost first; returns the innermost (or None)."""
    _remove_pivots()
    parent = None
    for i, p in enumerate(pivots):
        obj = bpy.data.objects.new("%s %d" % (PIVOT_PREFIX, i + 1), None)
        _collection(scene).objects.link(obj)
        obj.empty_display_type = "ARROWS"
        obj.empty_display_size = 0.5
        obj.hide_render = True
        obj.hide_select = True
        obj.rotation_mode = p.mode
        if p.mode == "AXIS_ANGLE":
            obj.rotation_axis_angle = p.values
        else:
            obj.rotation_euler = p.values
        obj.parent = parent
        for c in p.channels:
            src = c.source if c.source_index < 0 else "%s[%d]" % (c.source, c.source_index)
            _driver(obj, c.target, c.index, world, src, c.expression)
        parent = obj
    return parent


def _lamp_edits(light, obj, before):
    """What the user changed on the lamp since the last Apply (names of the properties)."""
    if not before or "lamp" not in before:
        return []
    was = before["lamp"]
    edits = []
    if any(abs(a - b) > 1e-5 for a, b in zip(light.color, was["color"])):
        edits.append("colour")
    if abs(light.angle - was["angle"]) > 1e-6:
        edits.append("angle")
    if any(abs(a - b) > 1e-5 for a, b in zip(obj.rotation_euler, was["rotation"])):
        edits.append("rotation")
    return edits


def apply_sun(scene, world, analysis, src):
    """The Sun lamp bound live to the world (live_link), or None when there is no dominant light.

    Returns (lamp object or None, messages). A colour, angle or rotation the user gave the
    lamp since the last Apply is kept (and said so); Restore, then Apply, takes the map's.
    """
    from . import live_link
    settings = world.prefiltered_ibl
    before = settings.applied()
    if not analysis.get("has_sun"):
        obj = bpy.data.objects.get(SUN_NAME)
        if obj is not None:
            bpy.data.objects.remove(obj, do_unlink=True)
        _remove_pivots()
        return None, []
    light = bpy.data.lights.get(SUN_NAME)
    if light is None or light.type != "SUN":
        light = bpy.data.lights.new(SUN_NAME, "SUN")
    existing = bpy.data.objects.get(SUN_NAME)
    edits = _lamp_edits(light, existing, before) if existing is not None else []
    e = [float(x) for x in analysis["irradiance"]]
    peak = max(e)
    if "colour" not in edits:
        light.color = [x / peak for x in e] if peak > 0 else (1.0, 1.0, 1.0)
    if "angle" not in edits:
        light.angle = 2.0 * float(analysis["half_angle"])
    compat.set_light_exposure_neutral(light)
    compat.set_light_shadow(light, True)  # the sun's shadows are the point of the split
    obj = _object(scene, SUN_NAME, light)
    m = tuple(analysis["direction"])
    pivots, reason = live_link.plan(src["stages"], src.get("env_node"))
    messages = []
    obj.rotation_mode = "XYZ"
    if pivots is not None:
        # the lamp keeps the map's direction; the driven pivots turn it with the world
        obj.parent = _pivot_chain(scene, world, pivots)
        obj.matrix_parent_inverse.identity()
        local = m
    else:
        _remove_pivots()
        obj.parent = None
        local = sun_world_direction(src["stages"], m)
        messages.append("the lamp does not follow the world's rotation live: %s; Apply again after "
                        "changing it" % reason)
    obj.location = tuple(10.0 * x for x in local)
    if "rotation" not in edits:
        obj.rotation_euler = rotation.sun_lamp_euler(local)
    if edits:
        messages.append("kept your edit of the lamp's %s (Restore, then Apply, to take the map's)"
                        % " and ".join(edits))
    _note(world, "lamp", {"color": list(light.color), "angle": light.angle,
                          "rotation": list(obj.rotation_euler), "peak": peak,
                          "live_rotation": pivots is not None, "pivots": len(pivots or ())})
    return obj, messages


def strength_socket_path(src):
    from . import live_link
    return live_link.socket_path(src["background_node"], "Strength")


def apply_levels(world):
    """Exposure and sun/sky balance (balance.py) on what Apply made, and the live strength link.

    The world's Background strength becomes user strength x sky scale; the lamp's energy, the
    camera background's and the node group's strength are driven from it ("var*k"), so a
    change of the Background strength moves them all.
    """
    from . import balance
    from . import live_link
    settings = world.prefiltered_ibl
    applied = settings.applied()
    if not applied or "user_strength" not in applied or not compat.uses_nodes(world):
        return
    try:
        src = world_source.find_environment(describe(world.node_tree))
    except world_source.SourceError:
        return
    # the share of the analysis Apply used (a later Analyze does not change what Apply made)
    share = float(applied.get("share", 0.0))
    s_sun, s_sky = balance.scales(share, settings.sun_balance, settings.exposure)
    k = 2.0 ** float(settings.exposure)
    bg = world.node_tree.nodes[src["background_node"]]
    linked = src.get("strength_linked", False)
    if linked:
        # a linked Strength is the user's to drive: the sky is not scaled, the lamp is set once
        user = float(applied["user_strength"])
        s_sun, s_sky, k = s_sun / s_sky, 1.0, 1.0
    else:
        # the strength as it is now, the user's live edits included, without the last scale
        old = float(applied.get("sky_scale", 1.0))
        user = float(bg.inputs["Strength"].default_value) / old if old > 0 else float(applied["user_strength"])
        bg.inputs["Strength"].default_value = user * s_sky
    _note(world, "user_strength", user)
    _note(world, "sky_scale", s_sky)
    strength_now = float(bg.inputs["Strength"].default_value)
    path = strength_socket_path(src)
    cam_bg = world.node_tree.nodes.get(CAMERA_PREFIX + " Background")
    cam_path = 'nodes["%s"].inputs["Strength"].default_value' % (CAMERA_PREFIX + " Background")
    _remove_drivers(world.node_tree, cam_path)
    if cam_bg is not None:
        cam_bg.inputs["Strength"].default_value = user * k
        if not linked:
            _driver(world.node_tree, cam_path, -1, world, path, live_link.strength_expression(k / s_sky))
    lamp = bpy.data.objects.get(SUN_NAME)
    if lamp is not None and lamp.type == "LIGHT" and "lamp" in applied:
        peak = float(applied["lamp"]["peak"])
        _remove_drivers(lamp.data, "energy")
        lamp.data.energy = user * s_sun * peak  # W/m^2: strength * colour = E_sun (DESIGN.md section 3)
        if not linked:
            _driver(lamp.data, "energy", -1, world, path, live_link.strength_expression(peak * s_sun / s_sky))
    for group_name in GROUP_NAMES:
        group = bpy.data.node_groups.get(group_name)
        node = group.nodes.get(GROUP_STRENGTH) if group is not None else None
        if node is not None:
            gpath = 'nodes["%s"].inputs["Scale"].default_value' % GROUP_STRENGTH
            _remove_drivers(group, gpath)
            node.inputs["Scale"].default_value = user * k
            if not linked:
                _driver(group, gpath, -1, world, path, live_link.strength_expression(k / s_sky))
    return {"sun": s_sun, "sky": s_sky, "strength": strength_now}


def _plane_mesh(name, size, lines=0):
    """A square of `size` metres in z = 0; with lines > 0, a grid of lines (edges only)."""
    mesh = bpy.data.meshes.get(name)
    if mesh is not None:
        bpy.data.meshes.remove(mesh)
    mesh = bpy.data.meshes.new(name)
    h = size / 2.0
    if lines <= 0:
        mesh.from_pydata([(-h, -h, 0), (h, -h, 0), (h, h, 0), (-h, h, 0)], [], [(0, 1, 2, 3)])
    else:
        verts, edges = [], []
        for i in range(lines + 1):
            t = -h + size * i / lines
            verts += [(t, -h, 0), (t, h, 0), (-h, t, 0), (h, t, 0)]
            edges += [(4 * i, 4 * i + 1), (4 * i + 2, 4 * i + 3)]
        mesh.from_pydata(verts, edges, [])
    mesh.update()
    return mesh


def apply_ground(scene, height):
    """The invisible shadow-catcher ground plane (Cycles) at `height`."""
    obj = bpy.data.objects.get(GROUND_NAME)
    if obj is None or obj.type != "MESH":
        obj = _object(scene, GROUND_NAME, _plane_mesh(GROUND_NAME, GROUND_SIZE))
    else:
        _collection(scene)
    obj.location = (0.0, 0.0, float(height))
    obj.is_shadow_catcher = True
    # Seen by camera rays (where the catcher composites) and itself receiving shadow and
    # occlusion; invisible to every other ray, so objects reflect and are lit by the map's
    # own ground instead of a grey plane (Cycles' shadow-catcher workflow).
    obj.visible_camera = True
    obj.visible_shadow = True
    obj.visible_diffuse = False
    obj.visible_glossy = False
    obj.visible_transmission = False
    obj.visible_volume_scatter = False
    obj.display_type = "WIRE"
    mat = bpy.data.materials.get(GROUND_NAME)
    if mat is None:
        mat = bpy.data.materials.new(GROUND_NAME)
        mat.diffuse_color = (0.8, 0.8, 0.8, 1.0)
        # a plain diffuse catcher on every version (5.0 gives a new material a Principled BSDF,
        # whose specular the catcher would catch as well)
        nt = compat.enable_nodes(mat)
        nt.nodes.clear()
        d = nt.nodes.new("ShaderNodeBsdfDiffuse")
        d.inputs["Color"].default_value = (0.8, 0.8, 0.8, 1.0)
        o = nt.nodes.new("ShaderNodeOutputMaterial")
        o.location = (250, 0)
        nt.links.new(d.outputs["BSDF"], o.inputs["Surface"])
    if not obj.data.materials:
        obj.data.materials.append(mat)
    return obj


def apply_overlay(scene, height, visible):
    """A wire grid at the ground's height for lining up the map's floor; never rendered."""
    obj = bpy.data.objects.get(OVERLAY_NAME)
    if obj is None or obj.type != "MESH":
        obj = _object(scene, OVERLAY_NAME, _plane_mesh(OVERLAY_NAME, OVERLAY_SIZE, int(OVERLAY_SIZE)))
    obj.location = (0.0, 0.0, float(height))
    obj.display_type = "WIRE"
    obj.show_in_front = True
    obj.hide_render = True
    obj.hide_select = True
    obj.visible_camera = False
    obj.hide_viewport = not visible
    obj.hide_set(not visible)
    return obj


def set_overlay_visible(visible):
    obj = bpy.data.objects.get(OVERLAY_NAME)
    if obj is not None:
        obj.hide_viewport = not visible
        try:
            obj.hide_set(not visible)
        except RuntimeError:  # not in the current view layer
            pass


def set_ground_height(height):
    for name in (GROUND_NAME, OVERLAY_NAME):
        obj = bpy.data.objects.get(name)
        if obj is not None:
            obj.location.z = float(height)


# --- the node group --------------------------------------------------------------------------

def _copy_stage_node(nodes, stage, x):
    kind = stage["kind"]
    if kind == "mapping":
        n = nodes.new("ShaderNodeMapping")
        n.vector_type = stage.get("type", "POINT")
        n.inputs["Location"].default_value = stage.get("location", (0, 0, 0))
        n.inputs["Rotation"].default_value = stage.get("rotation", (0, 0, 0))
        n.inputs["Scale"].default_value = stage.get("scale", (1, 1, 1))
    elif kind == "vector_rotate":
        n = nodes.new("ShaderNodeVectorRotate")
        n.rotation_type = stage.get("type", "AXIS_ANGLE")
        n.invert = bool(stage.get("invert", False))
        n.inputs["Center"].default_value = stage.get("center", (0, 0, 0))
        n.inputs["Axis"].default_value = stage.get("axis", (0, 0, 1))
        n.inputs["Angle"].default_value = stage.get("angle", 0.0)
        n.inputs["Rotation"].default_value = stage.get("rotation", (0, 0, 0))
    else:
        return None
    n.location = (x, 0)
    return n


def _set_tex_mapping(env, stage):
    tm = env.texture_mapping
    tm.vector_type = stage.get("type", "POINT")
    tm.translation = stage.get("location", (0, 0, 0))
    tm.rotation = stage.get("rotation", (0, 0, 0))
    tm.scale = stage.get("scale", (1, 1, 1))
    mx, my, mz = stage.get("mapping", ("X", "Y", "Z"))
    tm.mapping_x, tm.mapping_y, tm.mapping_z = mx, my, mz


def _math(nodes, op, a=None, b=None, loc=(0, 0), use_clamp=False):
    """A Math node; each operand a number (its input's value) or a socket (linked to it)."""
    n = nodes.new("ShaderNodeMath")
    n.operation = op
    n.use_clamp = use_clamp
    n.location = loc
    for i, v in enumerate((a, b)):
        if hasattr(v, "is_linked"):
            nodes.id_data.links.new(v, n.inputs[i])
        elif v is not None:
            n.inputs[i].default_value = v
    return n


def _op(nodes, op, a=None, b=None, loc=(0, 0), clamp=False):
    """The value socket of _math."""
    return _math(nodes, op, a, b, loc, clamp).outputs[0]


def _vmath(nodes, op, loc=(0, 0)):
    n = nodes.new("ShaderNodeVectorMath")
    n.operation = op
    n.location = loc
    return n


def _vop(nodes, op, u, v, loc):
    """The vector socket of a Vector Math node on the sockets u and v."""
    n = _vmath(nodes, op, loc)
    nodes.id_data.links.new(u, n.inputs[0])
    nodes.id_data.links.new(v, n.inputs[1])
    return n.outputs["Vector"]


def _explicit_tex_mapping(nodes, links, vector, stage, y):
    """`vector` through an Environment Texture's texture_mapping `stage` as nodes (v -> A v + b,
    rotation.tex_mapping_affine, axis remapping included), so the direction the texture
    reads is known to the nodes after it; `vector` itself when there is no stage."""
    if stage is None:
        return vector
    a, b = rotation.tex_mapping_affine(stage)
    comb = nodes.new("ShaderNodeCombineXYZ")
    comb.location = (-1150, y - 100)
    for i, axis in enumerate("XYZ"):
        dot = _vmath(nodes, "DOT_PRODUCT", (-1300, y - 100 - 60 * i))
        dot.inputs[1].default_value = tuple(a[i])
        links.new(vector, dot.inputs[0])
        links.new(dot.outputs["Value"], comb.inputs[axis])
    add = _vmath(nodes, "ADD", (-1000, y - 100))
    add.inputs[1].default_value = tuple(b)
    links.new(comb.outputs["Vector"], add.inputs[0])
    return add.outputs["Vector"]


def _polar(nodes, links, vector, y):
    """(theta, h): the polar angle of `vector` from +Z and its unit horizontal part (0 at
    the poles), the pieces _pole_safe_lookup needs."""
    nrm = _vmath(nodes, "NORMALIZE", (-1000, y - 200))
    links.new(vector, nrm.inputs[0])
    sep = nodes.new("ShaderNodeSeparateXYZ")
    sep.location = (-850, y - 200)
    links.new(nrm.outputs["Vector"], sep.inputs[0])
    theta = _math(nodes, "ARCCOSINE", None, None, (-700, y - 200))
    links.new(sep.outputs["Z"], theta.inputs[0])
    flat = _vmath(nodes, "MULTIPLY", (-850, y - 260))
    flat.inputs[1].default_value = (1.0, 1.0, 0.0)
    links.new(nrm.outputs["Vector"], flat.inputs[0])
    rho = _vmath(nodes, "LENGTH", (-700, y - 260))
    links.new(flat.outputs["Vector"], rho.inputs[0])
    rmax = _math(nodes, "MAXIMUM", None, 1e-9, (-550, y - 260))
    links.new(rho.outputs["Value"], rmax.inputs[0])
    inv = _math(nodes, "DIVIDE", 1.0, None, (-400, y - 260))
    links.new(rmax.outputs[0], inv.inputs[1])
    h = _vmath(nodes, "SCALE", (-250, y - 260))
    links.new(flat.outputs["Vector"], h.inputs[0])
    links.new(inv.outputs[0], h.inputs["Scale"])
    return theta.outputs[0], h.outputs["Vector"]


def _direction_at(nodes, links, h, t, x0, y):
    """The unit direction h sin t + Z cos t: polar angle t (a socket) from +Z at the azimuth of
    the unit horizontal h."""
    sn = _math(nodes, "SINE", None, None, (x0, y))
    links.new(t, sn.inputs[0])
    cs = _math(nodes, "COSINE", None, None, (x0, y - 40))
    links.new(t, cs.inputs[0])
    hs = _vmath(nodes, "SCALE", (x0 + 100, y))
    links.new(h, hs.inputs[0])
    links.new(sn.outputs[0], hs.inputs["Scale"])
    zc = nodes.new("ShaderNodeCombineXYZ")
    zc.location = (x0 + 100, y - 40)
    links.new(cs.outputs[0], zc.inputs["Z"])
    d = _vmath(nodes, "ADD", (x0 + 200, y))
    links.new(hs.outputs["Vector"], d.inputs[0])
    links.new(zc.outputs["Vector"], d.inputs[1])
    return d.outputs["Vector"]


def _pole_safe_lookup(nodes, links, theta, h, height, means, y, make_env):
    """A map of `height` rows read as the core's EnvMap::lookup reads it (envmap.h).

    Blender's Environment Texture wraps vertically: between the first row's centres and the
    north pole it blends toward the last row (at the pole, half of each; measured in 3.4 to
    5.0, as POV-Ray's image_map does), so an upward normal read the mean of sky and ground.
    Here the texture is read at the polar angle clamped to the row centres,
    theta_c = clamp(theta, pi / 2H, pi - pi / 2H), where its vertical weights stay within
    the map, and the result is blended toward the row's mean, the value at the pole, with
    the core's weights: b_top = clamp(2H theta / pi), b_bottom = clamp(2H (pi - theta) / pi),
        colour = top + b_top (bottom + b_bottom (texture - bottom) - top)
    (for H >= 2 at most one weight is below 1)."""
    x0 = -550
    half = math.pi / (2.0 * height)
    lo = _math(nodes, "MAXIMUM", None, half, (x0, y))
    links.new(theta, lo.inputs[0])
    tc = _math(nodes, "MINIMUM", None, math.pi - half, (x0 + 100, y))
    links.new(lo.outputs[0], tc.inputs[0])
    texture = make_env(_direction_at(nodes, links, h, tc.outputs[0], x0 + 200, y)).outputs["Color"]
    k = 2.0 * height / math.pi
    b_top = _math(nodes, "MULTIPLY", None, k, (x0 + 500, y - 80), use_clamp=True)
    links.new(theta, b_top.inputs[0])
    b_bottom = _math(nodes, "MULTIPLY_ADD", None, -k, (x0 + 500, y - 120), use_clamp=True)
    b_bottom.inputs[2].default_value = 2.0 * height
    links.new(theta, b_bottom.inputs[0])
    top, bottom = (tuple(float(c) for c in m) for m in means)

    def toward(base, weight, value, dx):
        """base + weight (value - base)"""
        d = _vmath(nodes, "SUBTRACT", (x0 + 600 + dx, y - 60))
        links.new(value, d.inputs[0])
        d.inputs[1].default_value = base
        sc = _vmath(nodes, "SCALE", (x0 + 650 + dx, y - 60))
        links.new(d.outputs["Vector"], sc.inputs[0])
        links.new(weight, sc.inputs["Scale"])
        ad = _vmath(nodes, "ADD", (x0 + 700 + dx, y - 60))
        links.new(sc.outputs["Vector"], ad.inputs[0])
        ad.inputs[1].default_value = base
        return ad.outputs["Vector"]

    near_bottom = toward(bottom, b_bottom.outputs[0], texture, 0)
    return toward(top, b_top.outputs[0], near_bottom, 150)


def _cubic_lookup(nodes, links, theta, h, height, pad, y, make_env):
    """A map stored for the cubic reader (core bspline_map.h): the file holds the cubic
    B-spline's coefficients, `height` rows with `pad` rows across each pole above and below,
    and an Environment Texture with "Cubic" interpolation (a B-spline over 4 x 4 texels in
    Cycles and EEVEE) reproduces the spline the accuracy check measured, if it reads the
    padded rows: it maps a polar angle t to the row t / pi of the whole padded image, so it is
    given the direction of the same azimuth at
        theta' = (H theta + pad pi) / (H + 2 pad),
    the polar angle whose row is theta's row among the H stored between the pads. Its footprint
    then never reaches the texture's own vertical wrap. (An Image Texture at a computed UV
    reads the same in Cycles, but EEVEE picks a coarse mip level where u jumps from 1 to 0
    and drew the seam as a bright line.)"""
    rows = height + 2 * pad
    # At a pole itself h is 0 and the direction built below would collapse onto the pole (the
    # padded image's edge row); any azimuth is right there, so h is nudged toward +X (1e-6
    # rad of azimuth elsewhere) and renormalised.
    nudge = _vmath(nodes, "ADD", (-650, y - 340))
    nudge.inputs[1].default_value = (1e-6, 0.0, 0.0)
    links.new(h, nudge.inputs[0])
    hn = _vmath(nodes, "NORMALIZE", (-550, y - 340))
    links.new(nudge.outputs["Vector"], hn.inputs[0])
    h = hn.outputs["Vector"]
    tp = _math(nodes, "MULTIPLY_ADD", None, height / rows, (-550, y - 380))
    tp.inputs[2].default_value = pad * math.pi / rows
    links.new(theta, tp.inputs[0])
    return make_env(_direction_at(nodes, links, h, tp.outputs[0], -450, y - 360))


def _group_interface(group):
    compat.clear_group_interface(group)
    s = compat.new_group_socket(group, "INPUT", "NodeSocketColor", "Albedo")
    s.default_value = (0.8, 0.8, 0.8, 1.0)
    s = compat.new_group_socket(group, "INPUT", "NodeSocketColor", "Specular")
    s.default_value = (1.0, 1.0, 1.0, 1.0)
    s = compat.new_group_socket(group, "INPUT", "NodeSocketFloat", "Roughness", factor=True)
    s.default_value, s.min_value, s.max_value = 0.5, 0.0, 1.0
    s = compat.new_group_socket(group, "INPUT", "NodeSocketFloat", "Mix", factor=True)
    s.default_value, s.min_value, s.max_value = 0.0, 0.0, 1.0
    compat.new_group_socket(group, "OUTPUT", "NodeSocketShader", "Shader")


class _MapLookups:
    """What both node groups need to read the maps: the world's mapping stages before a
    lookup, Environment Texture nodes, and each prefiltered map read as its manifest entry
    says (cubic B-spline coefficients, pole-safe, or plain)."""

    def __init__(self, nodes, links, stages, blend_path, entries):
        self.nodes, self.links, self.blend_path, self.entries = nodes, links, blend_path, entries or {}
        self.tex_stage = next((s for s in stages if s["kind"] == "tex_mapping"), None)
        self.chain = [s for s in stages if s["kind"] != "tex_mapping"]
        self.polar_cache = {}

    def lookup_vector(self, socket, y):
        out = socket
        for i, st in enumerate(self.chain):
            n = _copy_stage_node(self.nodes, st, -1350 + 150 * i)
            n.location.y = y
            self.links.new(out, n.inputs["Vector"])
            out = n.outputs["Vector"]
        return out

    def env_node(self, path, vector, y, label, texture_mapping=True, interpolation="Linear"):
        n = self.nodes.new("ShaderNodeTexEnvironment")
        n.image = load_image(path, self.blend_path)
        n.interpolation = interpolation
        n.projection = "EQUIRECTANGULAR"
        n.label = label
        n.location = (-700, y)
        if self.tex_stage is not None and texture_mapping:
            _set_tex_mapping(n, self.tex_stage)
        self.links.new(vector, n.inputs["Vector"])
        return n

    def polar(self, vector, key, y):
        """(theta, h) of `vector` through the texture's mapping, shared by the maps read along
        the same vector."""
        if key not in self.polar_cache:
            self.polar_cache[key] = _polar(self.nodes, self.links,
                                           _explicit_tex_mapping(self.nodes, self.links, vector, self.tex_stage, y), y)
        return self.polar_cache[key]

    def lookup(self, path, vector, key, y, label):
        """The colour of a prefiltered map at `vector`: by the cubic B-spline of its
        coefficients when its entry says so, else pole-safe when the entry allows."""
        nodes, links, env_node = self.nodes, self.links, self.env_node
        e = self.entries.get(label) or {}
        height = e.get("height")
        pad = e.get("rows_across_each_pole")
        cubic = e.get("reader") == "cubic"
        if cubic and not (isinstance(height, int) and height >= 2 and isinstance(pad, int) and pad >= 0):
            # read any other way, a file of coefficients would show as a sharpened map
            raise ValueError("%s: the manifest says it holds cubic B-spline coefficients but gives no "
                             "valid height and rows_across_each_pole; run Prefilter again" % path)
        if cubic:
            theta, horizontal = self.polar(vector, key, y)

            def cubic_env(v):
                n = env_node(path, v, y, label, texture_mapping=False, interpolation="Cubic")
                if n.image is not None and tuple(n.image.size)[1:] not in ((height + 2 * pad,), (0,)):
                    raise ValueError("%s: %d rows, but the manifest says %d (%d and %d across the poles); "
                                     "run Prefilter again" % (path, n.image.size[1], height + 2 * pad, height, pad))
                return n
            return _cubic_lookup(nodes, links, theta, horizontal, height, pad, y, cubic_env).outputs["Color"]
        means = (e.get("first_row_mean"), e.get("last_row_mean"))
        if not isinstance(height, int) or height < 2 or not all(
                isinstance(m, (list, tuple)) and len(m) == 3 for m in means):
            return env_node(path, vector, y, label).outputs["Color"]
        theta, horizontal = self.polar(vector, key, y)
        return _pole_safe_lookup(nodes, links, theta, horizontal, height, means, y,
                                 lambda v: env_node(path, v, y, label, texture_mapping=False))


def _fresh_group(name, interface, x_in, x_out):
    """The shader node group `name`, emptied (made if missing) with a fake user (a group no
    material uses yet is still saved with the .blend), its sockets set by interface(group),
    and its Group Input / Output, Geometry and Texture Coordinate nodes; also the names of the
    images it read before (to remove once no node uses them)."""
    group = bpy.data.node_groups.get(name)
    if group is None or group.bl_idname != "ShaderNodeTree":
        group = bpy.data.node_groups.new(name, "ShaderNodeTree")
    group.use_fake_user = True
    old_images = [n.image.name for n in group.nodes if n.type in ("TEX_ENVIRONMENT", "TEX_IMAGE") and n.image]
    group.nodes.clear()
    interface(group)
    nodes = group.nodes
    gin = nodes.new("NodeGroupInput")
    gin.location = (x_in, 0)
    gout = nodes.new("NodeGroupOutput")
    gout.location = (x_out, 0)
    geo = nodes.new("ShaderNodeNewGeometry")
    geo.location = (x_in, 400)
    coord = nodes.new("ShaderNodeTexCoord")
    coord.location = (x_in, -400)
    return group, old_images, gin, gout, geo, coord


def _blend_levels(nodes, links, levels, t, read, x):
    """The maps of `levels` [(level, name, path)], ascending, blended linearly in the socket t:
    exactly the map at its level, between two levels the mix of both, clamped beyond the ends.
    read(path, name, y) gives a map's colour socket. None without levels."""
    color = None
    y = -300
    for i, (level, name, path) in enumerate(levels):
        c = read(path, name, y - 250 * i)
        if color is None:
            color = c
            continue
        rise = nodes.new("ShaderNodeMapRange")
        rise.location = (x, y - 250 * i)
        rise.clamp = True
        rise.inputs["From Min"].default_value = levels[i - 1][0]
        rise.inputs["From Max"].default_value = level
        rise.inputs["To Min"].default_value = 0.0
        rise.inputs["To Max"].default_value = 1.0
        links.new(t, rise.inputs["Value"])
        # color = color + rise * (c - color)
        d = _vmath(nodes, "SUBTRACT", (x + 150, y - 250 * i))
        links.new(c, d.inputs[0])
        links.new(color, d.inputs[1])
        sc = _vmath(nodes, "SCALE", (x + 300, y - 250 * i))
        links.new(d.outputs["Vector"], sc.inputs[0])
        links.new(rise.outputs["Result"], sc.inputs["Scale"])
        ad = _vmath(nodes, "ADD", (x + 450, y - 250 * i))
        links.new(color, ad.inputs[0])
        links.new(sc.outputs["Vector"], ad.inputs[1])
        color = ad.outputs["Vector"]
    return color


def _emit(group, colour, gout, strength, levels, old_images, x):
    """The group's output: an Emission shader of strength 1 whose colour is `colour` times the
    world's strength (the GROUP_STRENGTH node that apply_levels drives); records the levels
    and removes the images of an earlier Apply that no node uses now."""
    nodes, links = group.nodes, group.links
    k = _vmath(nodes, "SCALE", (x, 200))
    k.name = k.label = GROUP_STRENGTH
    k.inputs["Scale"].default_value = float(strength)
    links.new(colour, k.inputs[0])
    emit = nodes.new("ShaderNodeEmission")
    emit.location = (x + 150, 0)
    emit.inputs["Strength"].default_value = 1.0
    links.new(k.outputs["Vector"], emit.inputs["Color"])
    links.new(emit.outputs["Emission"], gout.inputs["Shader"])
    group["prefiltered_ibl_levels"] = [lv for lv, _, _ in levels]
    for name in old_images:
        _remove_image(name)


def build_node_group(maps, stages, strength, blend_path, name=GROUP_NAME, entries=None):
    """The "Prefiltered IBL" shader node group for one world's maps.

    maps: {lobe_name: absolute path} with "diffuse", any "phong_<n>" and optionally "mirror"
    (the source map itself). entries: {lobe_name: manifest entry} of the prefiltered maps;
    with an entry's height and row means, that map is read as the core reads it near the
    poles (_pole_safe_lookup), else by a plain Environment Texture.
    Inputs Albedo, Specular, Roughness, Mix; output an Emission shader of strength 1 whose
    colour is strength * ((1 - Mix) Albedo D(N) + Mix Specular P(R)), D the diffuse map at the
    world normal, P the Phong maps at the world reflection vector, interpolated linearly in
    log4(exponent) between the two maps that bracket the roughness's exponent.
    """
    group, old_images, gin, gout, geo, coord = _fresh_group(name, _group_interface, -1600, 900)
    nodes, links = group.nodes, group.links
    reader = _MapLookups(nodes, links, stages, blend_path, entries)
    lookup_vector, env_node, lookup = reader.lookup_vector, reader.env_node, reader.lookup

    normal_vec = lookup_vector(geo.outputs["Normal"], 400)
    refl_vec = lookup_vector(coord.outputs["Reflection"], -400)
    diffuse_color = lookup(maps["diffuse"], normal_vec, "normal", 500, "diffuse")

    # Phong maps on the log4(exponent) grid, mirror on top
    levels = []
    for lobe_name, path in maps.items():
        if lobe_name.startswith("phong_"):
            levels.append((math.log(float(lobes_mod.parse_lobe(lobe_name)), 4.0), lobe_name, path))
    levels.sort()
    if maps.get("mirror"):
        levels.append((MIRROR_LEVEL, "mirror", maps["mirror"]))
    spec_color = None
    if levels:
        # t = log4(max(1, (1/r^4 - 1)/2)) from the Roughness input (lobes.roughness_to_exponent)
        r = _math(nodes, "MAXIMUM", None, 1e-3, (-1350, -800))
        links.new(gin.outputs["Roughness"], r.inputs[0])
        r4 = _math(nodes, "POWER", None, 4.0, (-1200, -800))
        links.new(r.outputs[0], r4.inputs[0])
        inv = _math(nodes, "DIVIDE", 1.0, None, (-1050, -800))
        links.new(r4.outputs[0], inv.inputs[1])
        n = _math(nodes, "MULTIPLY_ADD", None, 0.5, (-900, -800))
        n.inputs[2].default_value = -0.5
        links.new(inv.outputs[0], n.inputs[0])
        n1 = _math(nodes, "MAXIMUM", None, 1.0, (-750, -800))
        links.new(n.outputs[0], n1.inputs[0])
        t = _math(nodes, "LOGARITHM", None, 4.0, (-600, -800))
        links.new(n1.outputs[0], t.inputs[0])
        # the mirror is the source map itself, read as Cycles reads the world
        spec_color = _blend_levels(nodes, links, levels, t.outputs[0], lambda path, name, y: (
            env_node(path, refl_vec, y, name).outputs["Color"] if name == "mirror"
            else lookup(path, refl_vec, "reflection", y, name)), -400)
    # colour = strength * (diff + Mix (spec - diff))
    diff = _vmath(nodes, "MULTIPLY", (200, 300))
    links.new(gin.outputs["Albedo"], diff.inputs[0])
    links.new(diffuse_color, diff.inputs[1])
    if spec_color is not None:
        spec = _vmath(nodes, "MULTIPLY", (200, -300))
        links.new(gin.outputs["Specular"], spec.inputs[0])
        links.new(spec_color, spec.inputs[1])
        dd = _vmath(nodes, "SUBTRACT", (350, 0))
        links.new(spec.outputs["Vector"], dd.inputs[0])
        links.new(diff.outputs["Vector"], dd.inputs[1])
        sc = _vmath(nodes, "SCALE", (500, 0))
        links.new(dd.outputs["Vector"], sc.inputs[0])
        links.new(gin.outputs["Mix"], sc.inputs["Scale"])
        total = _vmath(nodes, "ADD", (650, 0))
        links.new(diff.outputs["Vector"], total.inputs[0])
        links.new(sc.outputs["Vector"], total.inputs[1])
        colour = total.outputs["Vector"]
    else:
        colour = diff.outputs["Vector"]
    _emit(group, colour, gout, strength, levels, old_images, 700)
    return group


def _principled_interface(group):
    compat.clear_group_interface(group)
    s = compat.new_group_socket(group, "INPUT", "NodeSocketColor", "Base Color")
    s.default_value = (0.8, 0.8, 0.8, 1.0)
    for name, value, lo, hi, factor in (("Metallic", 0.0, 0.0, 1.0, True), ("Roughness", 0.5, 0.0, 1.0, True),
                                        ("IOR", 1.5, 1.0, 4.0, False),
                                        ("Specular IOR Level", 0.5, 0.0, 1.0, True)):
        s = compat.new_group_socket(group, "INPUT", "NodeSocketFloat", name, factor=factor)
        s.default_value, s.min_value, s.max_value = value, lo, hi
    compat.new_group_socket(group, "OUTPUT", "NodeSocketShader", "Shader")


def _specular_factor(nodes, links, f0, dfg, x, y, compensate=True):
    """(F0 A + B) (1 + F_ms (1 - E) / E) per channel of the vector socket f0, with A, B, E_avg
    the DFG table's R, G, B (dfg.h: Cycles' energy compensation, F_avg = F0 + (1 - F0) / 21,
    F_ms = F_avg E_avg / (1 - F_avg (1 - E_avg))), and the compensation alone (for the sun's
    closed form, _sun_term)."""
    sep = nodes.new("ShaderNodeSeparateXYZ")
    sep.location = (x, y)
    links.new(dfg, sep.inputs[0])
    a, b, e_avg = sep.outputs["X"], sep.outputs["Y"], sep.outputs["Z"]

    def vconst(value, loc):
        c = nodes.new("ShaderNodeCombineXYZ")
        c.location = loc
        if hasattr(value, "is_linked"):
            for axis in "XYZ":
                links.new(value, c.inputs[axis])
        else:
            for axis in "XYZ":
                c.inputs[axis].default_value = value
        return c.outputs["Vector"]

    def vop(op, u, v, loc):
        return _vop(nodes, op, u, v, loc)

    A, B, Eavg = vconst(a, (x + 150, y)), vconst(b, (x + 150, y - 120)), vconst(e_avg, (x + 150, y - 240))
    one = vconst(1.0, (x + 150, y - 360))
    single = vop("ADD", vop("MULTIPLY", f0, A, (x + 300, y)), B, (x + 450, y))
    e = vop("ADD", A, B, (x + 300, y - 120))
    # F_avg = F0 + (1 - F0) / 21
    favg = vop("ADD", f0, vop("DIVIDE", vop("SUBTRACT", one, f0, (x + 300, y - 240)), vconst(21.0, (x + 300, y - 300)),
                                (x + 450, y - 240)), (x + 600, y - 240))
    # F_ms = F_avg E_avg / (1 - F_avg (1 - E_avg))
    one_minus_eavg = vop("SUBTRACT", one, Eavg, (x + 450, y - 360))
    fms = vop("DIVIDE", vop("MULTIPLY", favg, Eavg, (x + 750, y - 240)),
              vop("SUBTRACT", one, vop("MULTIPLY", favg, one_minus_eavg, (x + 600, y - 360)), (x + 750, y - 360)),
              (x + 900, y - 240))
    # 1 + F_ms (1 - E) / E, with E at least 1e-4 (the table's E is 0.3 at worst)
    e_safe = _vmath(nodes, "MAXIMUM", (x + 450, y - 120))
    links.new(e, e_safe.inputs[0])
    e_safe.inputs[1].default_value = (1e-4, 1e-4, 1e-4)
    missing = vop("DIVIDE", vop("SUBTRACT", one, e_safe.outputs["Vector"], (x + 600, y - 120)), e_safe.outputs["Vector"],
                  (x + 750, y - 120))
    comp = vop("ADD", one, vop("MULTIPLY", fms, missing, (x + 1050, y - 200)), (x + 1200, y - 200))
    if not compensate:
        return single, one
    return vop("MULTIPLY", single, comp, (x + 1350, y)), comp


def build_principled_group(maps, stages, strength, blend_path, dfg_path, name=PRINCIPLED_GROUP_NAME, entries=None,
                           fetch="frostbite", sun=None):
    """The "Prefiltered IBL (Principled)" shader node group: the Principled BSDF's diffuse and
    GGX specular lit by the prefiltered maps, by the split sum (Karis 2013; docs/ggx.md).

    maps: {lobe_name: path} with "diffuse", any "ggx_<r>" and optionally "mirror" (roughness
    0, the source map itself); dfg_path: the table of ibl_dfg_write (R = A, G = B, B = E_avg;
    columns n.v, rows roughness, the smoothest at the top). Inputs Base Color, Metallic,
    Roughness, IOR, Specular IOR Level; output an Emission shader of strength 1 whose colour is
      strength * ((1 - Metallic) Base Color D(N) (1 - S(F0_d)) + P(d, r) S(F0)),
    D the diffuse map at the world normal, P the GGX maps blended linearly in roughness between
    the two levels around r and read at d (the mirror direction, or with fetch="frostbite"
    Lagarde & de Rousiers 2014's dominant direction), F0_d = ((IOR - 1) / (IOR + 1))^2 2 Level,
    F0 = mix(F0_d, Base Color, Metallic), S = _specular_factor (the DFG table at (n.v, r)).
    sun: None, or {"direction" (world, unit), "irradiance" (RGB), "half_angle" (radians)} of the
    split-off sun, added in closed form (_sun_term); the maps are then the residual's.
    """
    group, old_images, gin, gout, geo, coord = _fresh_group(name, _principled_interface, -2200, 1900)
    nodes, links = group.nodes, group.links
    reader = _MapLookups(nodes, links, stages, blend_path, entries)

    # r = clamp(Roughness), mu = clamp(N.V, 1e-4, 1)
    r = _math(nodes, "MAXIMUM", None, 0.0, (-2000, -700), use_clamp=True)
    links.new(gin.outputs["Roughness"], r.inputs[0])
    dot = _vmath(nodes, "DOT_PRODUCT", (-2000, 200))
    links.new(geo.outputs["Normal"], dot.inputs[0])
    links.new(geo.outputs["Incoming"], dot.inputs[1])
    mu = _math(nodes, "MAXIMUM", None, 1e-4, (-1850, 200), use_clamp=True)
    links.new(dot.outputs["Value"], mu.inputs[0])

    # the DFG table at (mu, 1 - r): row 0 of the file (the smoothest) is the image's top
    flip = _math(nodes, "SUBTRACT", 1.0, None, (-1850, -700))
    links.new(r.outputs[0], flip.inputs[1])
    uv = nodes.new("ShaderNodeCombineXYZ")
    uv.location = (-1700, 100)
    links.new(mu.outputs[0], uv.inputs["X"])
    links.new(flip.outputs[0], uv.inputs["Y"])
    tex = nodes.new("ShaderNodeTexImage")
    tex.location = (-1550, 100)
    tex.label = "DFG table"
    tex.image = load_image(dfg_path, blend_path)
    tex.image.colorspace_settings.name = "Non-Color"
    tex.interpolation = "Linear"
    tex.extension = "EXTEND"
    links.new(uv.outputs["Vector"], tex.inputs["Vector"])
    dfg = tex.outputs["Color"]

    # F0_d = min(1, ((IOR - 1) / (IOR + 1))^2 * 2 * Level); F0 = mix(F0_d, Base Color, Metallic)
    num = _math(nodes, "SUBTRACT", None, 1.0, (-2000, -900))
    links.new(gin.outputs["IOR"], num.inputs[0])
    den = _math(nodes, "ADD", None, 1.0, (-2000, -950))
    links.new(gin.outputs["IOR"], den.inputs[0])
    q = _math(nodes, "DIVIDE", None, None, (-1850, -900))
    links.new(num.outputs[0], q.inputs[0])
    links.new(den.outputs[0], q.inputs[1])
    q2 = _math(nodes, "POWER", None, 2.0, (-1700, -900))
    links.new(q.outputs[0], q2.inputs[0])
    lvl = _math(nodes, "MULTIPLY", None, 2.0, (-1700, -950))
    links.new(gin.outputs["Specular IOR Level"], lvl.inputs[0])
    fd0 = _math(nodes, "MULTIPLY", None, None, (-1550, -900), use_clamp=True)
    links.new(q2.outputs[0], fd0.inputs[0])
    links.new(lvl.outputs[0], fd0.inputs[1])
    fd0_vec = nodes.new("ShaderNodeCombineXYZ")
    fd0_vec.location = (-1400, -900)
    for axis in "XYZ":
        links.new(fd0.outputs[0], fd0_vec.inputs[axis])
    # fd0 + Metallic (Base Color - fd0)
    d = _vmath(nodes, "SUBTRACT", (-1250, -900))
    links.new(gin.outputs["Base Color"], d.inputs[0])
    links.new(fd0_vec.outputs["Vector"], d.inputs[1])
    sc = _vmath(nodes, "SCALE", (-1100, -900))
    links.new(d.outputs["Vector"], sc.inputs[0])
    links.new(gin.outputs["Metallic"], sc.inputs["Scale"])
    ad = _vmath(nodes, "ADD", (-950, -900))
    links.new(fd0_vec.outputs["Vector"], ad.inputs[0])
    links.new(sc.outputs["Vector"], ad.inputs[1])
    f0_out = ad.outputs["Vector"]
    # Cycles from Blender 4.0 (Principled v2) compensates single scattering's energy loss and
    # lays the diffuse under the dielectric specular (weighted by 1 - its albedo); 3.x does
    # neither (its GGX is single scattering, its diffuse added beside the specular)
    v4 = compat.at_least(4)
    spec_factor, spec_comp = _specular_factor(nodes, links, f0_out, dfg, -1100, -1200, compensate=v4)
    diel_factor, _ = _specular_factor(nodes, links, fd0_vec.outputs["Vector"], dfg, -1100, -1700, compensate=v4)
    if not v4:
        zero = nodes.new("ShaderNodeCombineXYZ")
        zero.location = (-1100, -1900)
        diel_factor = zero.outputs["Vector"]

    # the fetch direction: R, or normalize(N + f (R - N)), f = s (sqrt(s) + alpha), s = 1 - alpha
    refl = coord.outputs["Reflection"]
    if fetch == "frostbite":
        alpha = _math(nodes, "POWER", None, 2.0, (-1850, -500))
        links.new(r.outputs[0], alpha.inputs[0])
        s_ = _math(nodes, "SUBTRACT", 1.0, None, (-1700, -500))
        links.new(alpha.outputs[0], s_.inputs[1])
        rt = _math(nodes, "SQRT", None, None, (-1550, -500))
        links.new(s_.outputs[0], rt.inputs[0])
        sa = _math(nodes, "ADD", None, None, (-1400, -500))
        links.new(rt.outputs[0], sa.inputs[0])
        links.new(alpha.outputs[0], sa.inputs[1])
        fac = _math(nodes, "MULTIPLY", None, None, (-1250, -500))
        links.new(s_.outputs[0], fac.inputs[0])
        links.new(sa.outputs[0], fac.inputs[1])
        d = _vmath(nodes, "SUBTRACT", (-1850, -400))
        links.new(coord.outputs["Reflection"], d.inputs[0])
        links.new(geo.outputs["Normal"], d.inputs[1])
        sc = _vmath(nodes, "SCALE", (-1100, -400))
        links.new(d.outputs["Vector"], sc.inputs[0])
        links.new(fac.outputs[0], sc.inputs["Scale"])
        ad = _vmath(nodes, "ADD", (-950, -400))
        links.new(geo.outputs["Normal"], ad.inputs[0])
        links.new(sc.outputs["Vector"], ad.inputs[1])
        nrm = _vmath(nodes, "NORMALIZE", (-800, -400))
        links.new(ad.outputs["Vector"], nrm.inputs[0])
        refl = nrm.outputs["Vector"]
    normal_vec = reader.lookup_vector(geo.outputs["Normal"], 400)
    fetch_vec = reader.lookup_vector(refl, -400)
    diffuse_color = reader.lookup(maps["diffuse"], normal_vec, "normal", 500, "diffuse")

    levels = sorted((lobes_mod.ggx_roughness(n), n, p) for n, p in maps.items() if n.startswith(lobes_mod.GGX_PREFIX))
    if maps.get("mirror"):
        levels.insert(0, (0.0, "mirror", maps["mirror"]))
    spec_color = _blend_levels(nodes, links, levels, r.outputs[0], lambda path, name, y: (
        reader.env_node(path, fetch_vec, y, name).outputs["Color"] if name == "mirror"
        else reader.lookup(path, fetch_vec, "fetch", y, name)), 400)

    # diffuse: (1 - Metallic) Base Color D(N) (1 - S(F0_d))
    one_minus_m = _math(nodes, "SUBTRACT", 1.0, None, (900, 500))
    links.new(gin.outputs["Metallic"], one_minus_m.inputs[1])
    diff = _vmath(nodes, "MULTIPLY", (1000, 400))
    links.new(gin.outputs["Base Color"], diff.inputs[0])
    links.new(diffuse_color, diff.inputs[1])
    below = _vmath(nodes, "SUBTRACT", (1000, 250))
    below.inputs[0].default_value = (1.0, 1.0, 1.0)
    links.new(diel_factor, below.inputs[1])
    diff2 = _vmath(nodes, "MULTIPLY", (1150, 400))
    links.new(diff.outputs["Vector"], diff2.inputs[0])
    links.new(below.outputs["Vector"], diff2.inputs[1])
    diff3 = _vmath(nodes, "SCALE", (1300, 400))
    links.new(diff2.outputs["Vector"], diff3.inputs[0])
    links.new(one_minus_m.outputs[0], diff3.inputs["Scale"])
    colour = diff3.outputs["Vector"]
    if spec_color is not None:
        spec = _vmath(nodes, "MULTIPLY", (1150, -300))
        links.new(spec_color, spec.inputs[0])
        links.new(spec_factor, spec.inputs[1])
        total = _vmath(nodes, "ADD", (1450, 0))
        links.new(colour, total.inputs[0])
        links.new(spec.outputs["Vector"], total.inputs[1])
        colour = total.outputs["Vector"]
    if sun is not None:
        sun_colour = _sun_term(nodes, links, sun, geo.outputs["Normal"], geo.outputs["Incoming"],
                               coord.outputs["Reflection"], mu.outputs[0],
                               r.outputs[0], f0_out, spec_comp, diel_factor, gin.outputs["Base Color"],
                               one_minus_m.outputs[0], -1100, -2300)
        total = _vmath(nodes, "ADD", (1500, -150))
        links.new(colour, total.inputs[0])
        links.new(sun_colour, total.inputs[1])
        colour = total.outputs["Vector"]
    _emit(group, colour, gout, strength, levels, old_images, 1600)
    group["prefiltered_ibl_sun"] = sun is not None
    return group


def _sun_term(nodes, links, sun, normal, incoming, refl, mu, rough, f0, comp, diel_factor, base, one_minus_m, x, y):
    """The split-off sun in closed form: E_sun (BRDF) (n.l) for the Principled BSDF's two layers,
        specular  E_sun (alpha / alpha')^2 D(h_p) G2(n.l_p, n.v) F(v.h_p) / (4 n.v) comp,
        diffuse   E_sun (1 - Metallic) Base Color (1 - S(F0_d)) max(0, n.l) / pi,
    with ggx.h's D and height-correlated G2, Schlick's F and comp the energy compensation of
    _specular_factor. The disk of half-angle theta_s is taken by its representative point
    (Karis 2013, "Real shading in Unreal Engine 4", area lights): l_p is the direction of the
    disk closest to the mirror direction R (R itself inside the disk), h_p = normalize(l_p + v),
    and (alpha / alpha')^2 with alpha' = min(1, alpha + theta_s / 2) keeps the highlight's
    energy, so a sharp metal shows the disk's flat top and a rough one the lobe. The maps the
    group reads are then the residual's, without the sun."""
    l = tuple(float(c) for c in sun["direction"])
    e_sun = tuple(float(c) for c in sun["irradiance"])
    half = float(sun.get("half_angle", 0.0))

    def m(op, a=None, b=None, loc=(0, 0), clamp=False):
        return _op(nodes, op, a, b, loc, clamp)

    def dot_const(vec, const, loc):
        d = _vmath(nodes, "DOT_PRODUCT", loc)
        links.new(vec, d.inputs[0])
        d.inputs[1].default_value = const
        return d.outputs["Value"]

    nl_raw = dot_const(normal, l, (x, y))
    nl = m("MAXIMUM", nl_raw, 0.0, (x + 150, y))
    # the representative point: l_p = R inside the disk, else the disk's edge toward R,
    # L cos theta_s + T sin theta_s with T = normalize(R - L (R.L))
    c_rl = dot_const(refl, l, (x - 300, y - 700))
    lvec = nodes.new("ShaderNodeCombineXYZ")
    lvec.location = (x - 300, y - 760)
    for axis, c in zip("XYZ", l):
        lvec.inputs[axis].default_value = c
    l_par = _vmath(nodes, "SCALE", (x - 150, y - 700))
    links.new(lvec.outputs["Vector"], l_par.inputs[0])
    links.new(c_rl, l_par.inputs["Scale"])
    t_raw = _vmath(nodes, "SUBTRACT", (x, y - 700))
    links.new(refl, t_raw.inputs[0])
    links.new(l_par.outputs["Vector"], t_raw.inputs[1])
    t_dir = _vmath(nodes, "NORMALIZE", (x + 150, y - 700))
    links.new(t_raw.outputs["Vector"], t_dir.inputs[0])
    t_s = _vmath(nodes, "SCALE", (x + 300, y - 700))
    links.new(t_dir.outputs["Vector"], t_s.inputs[0])
    t_s.inputs["Scale"].default_value = math.sin(half)
    edge = _vmath(nodes, "ADD", (x + 450, y - 700))
    links.new(t_s.outputs["Vector"], edge.inputs[0])
    edge.inputs[1].default_value = tuple(c * math.cos(half) for c in l)
    inside = m("GREATER_THAN", c_rl, math.cos(half) - 1e-12, (x + 150, y - 800))
    to_r = _vmath(nodes, "SUBTRACT", (x + 600, y - 760))
    links.new(refl, to_r.inputs[0])
    links.new(edge.outputs["Vector"], to_r.inputs[1])
    to_r_s = _vmath(nodes, "SCALE", (x + 750, y - 760))
    links.new(to_r.outputs["Vector"], to_r_s.inputs[0])
    links.new(inside, to_r_s.inputs["Scale"])
    lp_raw = _vmath(nodes, "ADD", (x + 900, y - 700))
    links.new(edge.outputs["Vector"], lp_raw.inputs[0])
    links.new(to_r_s.outputs["Vector"], lp_raw.inputs[1])
    lp = _vmath(nodes, "NORMALIZE", (x + 1050, y - 700))
    links.new(lp_raw.outputs["Vector"], lp.inputs[0])
    nlp = _vmath(nodes, "DOT_PRODUCT", (x + 1200, y - 700))
    links.new(normal, nlp.inputs[0])
    links.new(lp.outputs["Vector"], nlp.inputs[1])
    # h_p = normalize(l_p + v)
    hv = _vmath(nodes, "ADD", (x, y - 100))
    links.new(incoming, hv.inputs[0])
    links.new(lp.outputs["Vector"], hv.inputs[1])
    hn = _vmath(nodes, "NORMALIZE", (x + 150, y - 100))
    links.new(hv.outputs["Vector"], hn.inputs[0])
    nh = _vmath(nodes, "DOT_PRODUCT", (x + 300, y - 100))
    links.new(normal, nh.inputs[0])
    links.new(hn.outputs["Vector"], nh.inputs[1])
    vh = _vmath(nodes, "DOT_PRODUCT", (x + 300, y - 160))
    links.new(incoming, vh.inputs[0])
    links.new(hn.outputs["Vector"], vh.inputs[1])
    nh_c = m("MAXIMUM", nh.outputs["Value"], 0.0, (x + 450, y - 100))
    vh_c = m("MAXIMUM", vh.outputs["Value"], 0.0, (x + 450, y - 160), clamp=True)
    alpha = m("POWER", rough, 2.0, (x, y - 250))
    alpha_w = m("ADD", alpha, 0.5 * half, (x + 150, y - 250), clamp=True)
    alpha_d = m("MAXIMUM", alpha, 1e-4, (x + 150, y - 300))
    # D = a^2 / (pi ((a^2 - 1) c^2 + 1)^2) at h_p, a = alpha, times (alpha / alpha')^2
    a2 = m("MULTIPLY", alpha_d, alpha_d, (x + 300, y - 250))
    c2 = m("MULTIPLY", nh_c, nh_c, (x + 600, y - 100))
    q = m("MULTIPLY_ADD", m("SUBTRACT", a2, 1.0, (x + 450, y - 250)), c2, (x + 750, y - 250))
    q.node.inputs[2].default_value = 1.0
    q2 = m("MULTIPLY", q, q, (x + 900, y - 250))
    d_pt = m("DIVIDE", a2, m("MULTIPLY", q2, math.pi, (x + 1050, y - 300)), (x + 1200, y - 250))
    ratio = m("DIVIDE", alpha_d, alpha_w, (x + 1050, y - 350))
    d_ = m("MULTIPLY", d_pt, m("MULTIPLY", ratio, ratio, (x + 1200, y - 350)), (x + 1350, y - 250))

    # Lambda(c) = (sqrt(1 + alpha^2 (1 - c^2) / c^2) - 1) / 2, for c = n.l and n.v
    def lam(c, yy):
        cc = m("MAXIMUM", c, 1e-4, (x, yy))
        c2_ = m("MULTIPLY", cc, cc, (x + 150, yy))
        t2 = m("DIVIDE", m("SUBTRACT", 1.0, c2_, (x + 300, yy)), c2_, (x + 450, yy))
        a_2 = m("MULTIPLY", alpha, alpha, (x + 300, yy - 40))
        inner = m("MULTIPLY_ADD", a_2, t2, (x + 600, yy))
        inner.node.inputs[2].default_value = 1.0
        return m("MULTIPLY", m("SUBTRACT", m("SQRT", inner, None, (x + 750, yy)), 1.0, (x + 900, yy)), 0.5,
                 (x + 1050, yy))
    g2 = m("DIVIDE", 1.0, m("ADD", m("ADD", lam(nlp.outputs["Value"], y - 400), lam(mu, y - 480), (x + 1200, y - 440)), 1.0,
                            (x + 1350, y - 440)), (x + 1500, y - 440))
    # scalar part: D G2 / (4 n.v), and 0 where the sun is below the surface
    lit = m("GREATER_THAN", nl_raw, 0.0, (x + 150, y + 60))
    spec_s = m("MULTIPLY", m("DIVIDE", m("MULTIPLY", d_, g2, (x + 1650, y - 300)), m("MULTIPLY", mu, 4.0, (x + 1500, y - 520)),
                             (x + 1800, y - 300)), lit, (x + 1950, y - 300))
    # F = F0 + (1 - F0)(1 - v.h)^5, per channel
    fc = m("POWER", m("SUBTRACT", 1.0, vh_c, (x + 600, y - 160)), 5.0, (x + 750, y - 160))
    one_minus_f0 = _vmath(nodes, "SUBTRACT", (x + 600, y - 600))
    one_minus_f0.inputs[0].default_value = (1.0, 1.0, 1.0)
    links.new(f0, one_minus_f0.inputs[1])
    fcs = _vmath(nodes, "SCALE", (x + 750, y - 600))
    links.new(one_minus_f0.outputs["Vector"], fcs.inputs[0])
    links.new(fc, fcs.inputs["Scale"])
    fres = _vmath(nodes, "ADD", (x + 900, y - 600))
    links.new(f0, fres.inputs[0])
    links.new(fcs.outputs["Vector"], fres.inputs[1])
    spec = _vmath(nodes, "SCALE", (x + 2100, y - 400))
    links.new(fres.outputs["Vector"], spec.inputs[0])
    links.new(spec_s, spec.inputs["Scale"])
    spec_c = _vmath(nodes, "MULTIPLY", (x + 2250, y - 400))
    links.new(spec.outputs["Vector"], spec_c.inputs[0])
    links.new(comp, spec_c.inputs[1])
    # diffuse: (1 - Metallic) Base Color (1 - S(F0_d)) n.l / pi
    below = _vmath(nodes, "SUBTRACT", (x + 1950, y + 100))
    below.inputs[0].default_value = (1.0, 1.0, 1.0)
    links.new(diel_factor, below.inputs[1])
    dif = _vmath(nodes, "MULTIPLY", (x + 2100, y + 100))
    links.new(base, dif.inputs[0])
    links.new(below.outputs["Vector"], dif.inputs[1])
    dif_s = _vmath(nodes, "SCALE", (x + 2250, y + 100))
    links.new(dif.outputs["Vector"], dif_s.inputs[0])
    links.new(m("MULTIPLY", m("MULTIPLY", nl, 1.0 / math.pi, (x + 1950, y + 160)), one_minus_m, (x + 2100, y + 160)),
              dif_s.inputs["Scale"])
    both = _vmath(nodes, "ADD", (x + 2400, y))
    links.new(dif_s.outputs["Vector"], both.inputs[0])
    links.new(spec_c.outputs["Vector"], both.inputs[1])
    out = _vmath(nodes, "MULTIPLY", (x + 2550, y))
    links.new(both.outputs["Vector"], out.inputs[0])
    out.inputs[1].default_value = e_sun
    return out.outputs["Vector"]


def set_preview(world, rgba):
    """The analysis's preview (preview.py: the map, its sun outlined) as a packed image."""
    settings = world.prefiltered_ibl
    h, w = rgba.shape[:2]
    name = settings.preview_image or ("IBL Preview " + world.name)
    img = bpy.data.images.get(name)
    if img is not None and tuple(img.size) != (w, h):
        bpy.data.images.remove(img)
        img = None
    if img is None:
        img = bpy.data.images.new(name, w, h, alpha=False)
    # Blender stores rows bottom first
    img.pixels.foreach_set(rgba[::-1].reshape(-1).astype("float32"))
    img.pack()
    img.use_fake_user = True
    if not bpy.app.background:
        img.preview_ensure()
    settings.preview_image = img.name
    return img


def make_preview_material(name, group, albedo=(0.8, 0.8, 0.8), specular=(1, 1, 1), roughness=0.5, mix=0.0):
    """A material whose surface is the node group (for previews and tests)."""
    mat = bpy.data.materials.get(name) or bpy.data.materials.new(name)
    nt = compat.enable_nodes(mat)
    nt.nodes.clear()
    g = nt.nodes.new("ShaderNodeGroup")
    g.node_tree = group
    g.inputs["Albedo"].default_value = (*albedo, 1.0)
    g.inputs["Specular"].default_value = (*specular, 1.0)
    g.inputs["Roughness"].default_value = roughness
    g.inputs["Mix"].default_value = mix
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    out.location = (300, 0)
    nt.links.new(g.outputs["Shader"], out.inputs["Surface"])
    return mat


def restore(scene, world):
    """Undo Apply: the original map and strength back in the world; everything Apply made
    (lamp, pivots, ground, overlay, their collection, camera nodes, drivers, the residual and
    source-copy images, the node group when no material uses it) removed."""
    settings = world.prefiltered_ibl
    applied = settings.applied() or {}
    put_back = False
    if compat.uses_nodes(world):
        nt = world.node_tree
        try:
            src = world_source.find_environment(describe(nt))
        except world_source.SourceError:
            src = None
        if src is not None:
            env = nt.nodes[src["env_node"]]
            original = bpy.data.images.get(settings.original_image) if settings.original_image else None
            if original is not None and env.image is not None and env.image.name == settings.residual_image:
                env.image = original
                put_back = True
            bg = nt.nodes[src["background_node"]]
            k = applied.get("sky_scale", 1.0)
            if not src.get("strength_linked") and k > 0 and k != 1.0:
                bg.inputs["Strength"].default_value = bg.inputs["Strength"].default_value / k
        _remove_drivers(nt, 'nodes["%s"].inputs["Strength"].default_value' % (CAMERA_PREFIX + " Background"))
        remove_camera_background(world)
    original = bpy.data.images.get(settings.original_image) if settings.original_image else None
    if original is not None and put_back and applied.get("fake_user_set_on") == original.name:
        original.use_fake_user = False
    for name in (SUN_NAME, GROUND_NAME, OVERLAY_NAME):
        obj = bpy.data.objects.get(name)
        if obj is not None:
            bpy.data.objects.remove(obj, do_unlink=True)
    _remove_pivots()
    for coll, name in ((bpy.data.lights, SUN_NAME), (bpy.data.meshes, GROUND_NAME),
                       (bpy.data.meshes, OVERLAY_NAME), (bpy.data.materials, GROUND_NAME)):
        block = coll.get(name)
        if block is not None and block.users == 0:
            coll.remove(block)
    coll = bpy.data.collections.get(COLLECTION)
    if coll is not None and not coll.objects and not coll.children:
        bpy.data.collections.remove(coll)
    group_images = []
    kept_group = False
    for group_name in GROUP_NAMES:
        group = bpy.data.node_groups.get(group_name)
        if group is None:
            continue
        if group.users - (1 if group.use_fake_user else 0) == 0:
            group_images += [n.image.name for n in group.nodes if n.type in ("TEX_ENVIRONMENT", "TEX_IMAGE") and n.image]
            bpy.data.node_groups.remove(group)
        else:
            # materials use it: it keeps following the (now unscaled) Background strength
            kept_group = True
            node = group.nodes.get(GROUP_STRENGTH)
            gpath = 'nodes["%s"].inputs["Scale"].default_value' % GROUP_STRENGTH
            _remove_drivers(group, gpath)
            if node is not None and compat.uses_nodes(world):
                try:
                    src = world_source.find_environment(describe(world.node_tree))
                    node.inputs["Scale"].default_value = src["strength"]
                    if not src.get("strength_linked"):
                        _driver(group, gpath, -1, world, strength_socket_path(src), "var")
                except world_source.SourceError:
                    pass
    for name in [settings.residual_image, applied.get("camera_image", "")] + group_images:
        if name != settings.original_image:
            _remove_image(name)
    settings.residual_image = ""
    settings.applied_json = ""
    return kept_group
