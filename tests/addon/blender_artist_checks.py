"""Runs inside headless Blender: the addon as a lighting artist meets it (issue 13), on every version.

    blender -b --factory-startup --python-exit-code 1 --python blender_artist_checks.py -- JOB.json

The source map is copied next to the .blend (OUT/src/) and referenced by a relative path, as
an artist's project holds it, so the farm copy at another folder depth (test_blender_addon.py)
cannot reach it: whatever the copy renders comes from the .blend and its maps folder.

1. undo: every scene-changing operator is one undo step; after a move and Apply, undo takes
   back exactly the Apply, redo brings it back; a property edit (Exposure) undoes with its
   effect on the world;
2. the catcher plane is seen by camera and shadow rays only: a diffuse and a metal sphere over
   it against the original world without a plane, their mean within 1% (and the same render
   with the plane visible to every ray, as before, reported);
3. the live link: turning the Mapping node turns the lamp (drivers with simple expressions,
   no re-Apply), checked against rotation.map_to_world and by a render along the lamp; the
   Background strength drives the lamp; a hand edit of the lamp survives a re-Apply;
4. Check Accuracy off and on: errors "estimated" against "measured", both times reported;
5. exposure and sun/sky balance keep the total; "Force a Sun" on sunset.exr finds its sun;
   the preview image outlines the sun where the analysis found it;
6. the panel: lines within the width, artist's words, the old result cleared by an error;
   Restore removes all Apply made; re-Apply (also with another map) adds no datablock;
7. bad input named: a folder, a tiny map, an 8-bit map with a clipped sun, a packed image
   (unpacked beside the .blend and analysed).
Writes OUT/results.json like blender_addon_checks.py, and OUT/farm_job.json for the farm copy.
"""
import json
import math
import os
import shutil
import sys
import time
import traceback

import bpy
import numpy as np
import OpenImageIO as oiio
from mathutils import Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_addon_checks as checks  # noqa: E402

check = checks.check
addon = checks.addon
call = checks.call
JOB = checks.JOB
OUT = checks.OUT
RESULTS = checks.RESULTS
SAMPLES = JOB.get("samples", 64)
SIZE = 72


def op(name, **kw):
    """An operator called as the UI calls it: with an undo push (bpy's undo argument)."""
    mod, fn = name.split(".")
    try:
        return getattr(getattr(bpy.ops, mod), fn)("EXEC_DEFAULT", True, **kw), ""
    except RuntimeError as e:
        return {"ERROR"}, str(e)


def world():
    return bpy.context.scene.world


def settings():
    return world().prefiltered_ibl


def counts():
    return {k: len(getattr(bpy.data, k)) for k in ("objects", "images", "collections", "lights", "meshes",
                                                   "materials", "node_groups")}


def principled(name, metallic, roughness, colour=(0.8, 0.8, 0.8)):
    mat = bpy.data.materials.new(name)
    addon("compat").enable_nodes(mat)
    p = mat.node_tree.nodes["Principled BSDF"]
    p.inputs["Base Color"].default_value = (*colour, 1.0)
    p.inputs["Metallic"].default_value = metallic
    p.inputs["Roughness"].default_value = roughness
    return mat


def project(map_path):
    """OUT/project/scene.blend with the map in OUT/project/src/, referenced relatively."""
    folder = os.path.join(OUT, "project")
    os.makedirs(os.path.join(folder, "src"), exist_ok=True)
    local = os.path.join(folder, "src", os.path.basename(map_path))
    shutil.copyfile(map_path, local)
    scene = checks.empty_scene()
    w = checks.make_world(local)
    env = checks.env_node(w)
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(folder, "scene.blend"))
    env.image.filepath = bpy.path.relpath(local)
    return scene, w


def mean_lum(img, mask):
    return float(checks.luminance(img["rgb"])[mask].mean())


def undo_checks(scene):
    mover = checks.sphere(scene, "mover", checks.white_diffuse(), radius=0.2)
    mover.location = (0, 0, -30)
    mover.hide_render = True
    bpy.ops.ed.undo_push(message="initial")
    bpy.data.objects["mover"].location.x = 2.0
    bpy.ops.ed.undo_push(message="move")
    res, err = op("prefiltered_ibl.apply")
    check("Apply finished", res == {"FINISHED"}, detail=err)
    check("Apply made the lamp", bpy.data.objects.get("IBL Sun") is not None)
    bpy.ops.ed.undo()
    s = settings()
    env = checks.env_node(world())
    check("undo after Apply undoes exactly the Apply",
          bpy.data.objects.get("IBL Sun") is None and bpy.data.objects.get("IBL Ground") is None
          and not s.residual_image and abs(bpy.data.objects["mover"].location.x - 2.0) < 1e-9
          and not env.image.name.startswith("residual"),
          detail="lamp %s, mover x %.3f, world image %s" % (
              bpy.data.objects.get("IBL Sun"), bpy.data.objects["mover"].location.x, env.image.name))
    bpy.ops.ed.redo()
    check("redo brings the Apply back", bpy.data.objects.get("IBL Sun") is not None
          and abs(bpy.data.objects["mover"].location.x - 2.0) < 1e-9)
    for name in ("analyze", "prefilter", "apply", "restore"):
        cls = getattr(addon("operators"), "PREFILTEREDIBL_OT_" + name)
        check("%s registers an undo step" % name, "UNDO" in cls.bl_options, value=sorted(cls.bl_options))
    bg = next(n for n in world().node_tree.nodes if n.type == "BACKGROUND" and not n.name.startswith("IBL"))
    before = bg.inputs["Strength"].default_value
    bpy.ops.wm.context_set_float("EXEC_DEFAULT", True, data_path="scene.world.prefiltered_ibl.exposure", value=1.0)
    bg = next(n for n in world().node_tree.nodes if n.type == "BACKGROUND" and not n.name.startswith("IBL"))
    doubled = bg.inputs["Strength"].default_value
    bpy.ops.ed.undo()
    bg = next(n for n in world().node_tree.nodes if n.type == "BACKGROUND" and not n.name.startswith("IBL"))
    check("Exposure +1 doubles the sky, and undo takes it back",
          abs(doubled / before - 2.0) < 1e-6 and abs(bg.inputs["Strength"].default_value - before) < 1e-9
          and settings().exposure == 0.0, value=doubled / before)
    bpy.data.objects.remove(bpy.data.objects["mover"], do_unlink=True)


def catcher_checks(scene):
    """Spheres standing on the catcher, as applied, against the original world without a plane."""
    s = settings()
    lamp = bpy.data.objects["IBL Sun"]
    ground = bpy.data.objects["IBL Ground"]
    flags = {k: getattr(ground, "visible_" + k) for k in ("camera", "shadow", "diffuse", "glossy", "transmission")}
    check("catcher seen by camera and shadow rays only",
          flags == {"camera": True, "shadow": True, "diffuse": False, "glossy": False, "transmission": False},
          detail=str(flags))
    diffuse = checks.sphere(scene, "cat_diffuse", principled("cat_d", 0.0, 0.5))
    metal = checks.sphere(scene, "cat_metal", principled("cat_m", 1.0, 0.25, (0.9, 0.9, 0.9)))
    diffuse.location = (-1.1, 0, 1.0)
    metal.location = (1.1, 0, 1.0)
    checks.setup_render(scene, SIZE, 2 * SAMPLES, transparent=True)
    scene.render.resolution_x = 2 * SIZE
    scene.cycles.max_bounces = 2
    scene.cycles.diffuse_bounces = 2
    scene.cycles.glossy_bounces = 2
    cam = checks.camera(scene, "cat_cam")
    cam.data.type = "ORTHO"
    cam.data.ortho_scale = 4.6
    view = Vector((0.25, -1.0, 0.35)).normalized()
    cam.matrix_world = checks.look_matrix(tuple(Vector((0, 0, 1.0)) + 8 * view), tuple(-view))
    # A: the original world, no plane, no lamp
    orig_world = world().copy()
    checks.env_node(orig_world).image = bpy.data.images[s.original_image]
    for n in list(orig_world.node_tree.nodes):
        if n.name.startswith("IBL Camera"):
            orig_world.node_tree.nodes.remove(n)
    out = next(n for n in orig_world.node_tree.nodes if n.type == "OUTPUT_WORLD")
    bg = next(n for n in orig_world.node_tree.nodes if n.type == "BACKGROUND")
    orig_world.node_tree.links.new(bg.outputs[0], out.inputs["Surface"])
    bg.inputs["Strength"].default_value = 1.0
    live = world()
    scene.world = orig_world
    ground.hide_render = lamp.hide_render = True
    a = checks.render(scene, "catcher_original")
    scene.world = live
    ground.hide_render = lamp.hide_render = False
    scene.cycles.seed = 2
    b = checks.render(scene, "catcher_applied")
    # the plane as it was before: visible to every ray
    ground.visible_diffuse = ground.visible_glossy = ground.visible_transmission = True
    scene.cycles.seed = 3
    c = checks.render(scene, "catcher_all_rays")
    ground.visible_diffuse = ground.visible_glossy = ground.visible_transmission = False
    bpy.data.worlds.remove(orig_world)
    h, w = a["alpha"].shape
    cols = np.arange(w)[None, :].repeat(h, 0)
    sphere_px = a["alpha"] > 0.999
    RESULTS["catcher"] = {}
    for label, mask in (("diffuse", sphere_px & (cols < w // 2)), ("metal", sphere_px & (cols >= w // 2))):
        la, lb, lc = mean_lum(a, mask), mean_lum(b, mask), mean_lum(c, mask)
        after, before = abs(lb / la - 1), abs(lc / la - 1)
        RESULTS["catcher"][label] = {"after": after, "before": before, "pixels": int(mask.sum())}
        check("%s sphere over the catcher within 1%% of the original world" % label, after <= 0.01,
              value=after, limit=0.01,
              detail="%d pixels; with the plane visible to every ray (before) %.1f%%" % (mask.sum(), 100 * before))
    for o in (diffuse, metal):
        bpy.data.objects.remove(o, do_unlink=True)


def lamp_toward_sun(lamp):
    return (lamp.matrix_world.to_3x3() @ Vector((0, 0, 1))).normalized()


def live_link_checks(scene):
    rot = addon("rotation")
    s = settings()
    a = s.analysis()
    lamp = bpy.data.objects["IBL Sun"]
    drivers = []
    for idb in [lamp.data, world().node_tree, bpy.data.node_groups.get("Prefiltered IBL")] + \
            [o for o in bpy.data.objects if o.name.startswith("IBL Sun Pivot")]:
        ad = getattr(idb, "animation_data", None)
        drivers += list(ad.drivers) if ad else []
    check("the live link is drivers with simple expressions (no Python at render time)",
          len(drivers) >= 5 and all(fc.driver.is_simple_expression and fc.driver.is_valid for fc in drivers),
          value=len(drivers), detail="not simple or invalid: %s" % [
              (fc.id_data.name, fc.data_path, fc.array_index, fc.driver.expression,
               [v.targets[0].data_path for v in fc.driver.variables])
              for fc in drivers if not (fc.driver.is_simple_expression and fc.driver.is_valid)])
    mp = world().node_tree.nodes["Mapping"]
    mp.inputs["Rotation"].default_value = (math.radians(12), math.radians(-8), math.radians(73))
    checks.env_node(world()).texture_mapping.rotation = (0.0, 0.0, math.radians(-25))
    bpy.context.view_layer.update()
    src = addon("scene_setup").discover(world())
    want = Vector(rot.map_to_world(src["stages"], a["direction"]))
    got = lamp_toward_sun(lamp)
    err = math.degrees(got.angle(want))
    check("turning the Mapping node turns the lamp (no re-Apply)", err < 1e-3, value=err, limit=1e-3,
          detail="degrees between the lamp and rotation.map_to_world")
    ang, _ = checks.sun_in_render(scene, world(), lamp, "live_rotated")
    check("rotated world, not re-applied: a render along the lamp finds the map's sun",
          ang < checks.SUN_LIMIT_DEG, value=ang, limit=checks.SUN_LIMIT_DEG)
    # the node group's driver runs when a material in the scene uses the group
    ss = addon("scene_setup")
    user = checks.sphere(scene, "group_user", ss.make_preview_material("group_mat", bpy.data.node_groups[ss.GROUP_NAME]))
    user.location = (0, 0, -40)
    bg = world().node_tree.nodes["Background"]
    e0 = lamp.data.energy
    bg.inputs["Strength"].default_value *= 3.0
    bpy.context.view_layer.update()
    cam_bg = world().node_tree.nodes.get("IBL Camera Background")
    group_k = bpy.data.node_groups["Prefiltered IBL"].nodes["IBL Strength"].inputs["Scale"].default_value
    check("Background strength x3 drives the lamp, the camera background and the node group x3",
          abs(lamp.data.energy / e0 - 3.0) < 1e-5 and abs(cam_bg.inputs["Strength"].default_value - 3.0) < 1e-5
          and abs(group_k - 3.0) < 1e-5,
          value=lamp.data.energy / e0, detail="camera %.4f, group %.4f" % (
              cam_bg.inputs["Strength"].default_value, group_k))
    bg.inputs["Strength"].default_value /= 3.0
    mesh = user.data
    bpy.data.objects.remove(user, do_unlink=True)
    bpy.data.meshes.remove(mesh)
    bpy.data.materials.remove(bpy.data.materials["group_mat"])
    lamp.data.color = (1.0, 0.5, 0.4)
    res, err = op("prefiltered_ibl.apply")
    lamp = bpy.data.objects["IBL Sun"]
    check("a hand edit of the lamp's colour is kept by re-Apply",
          res == {"FINISHED"} and tuple(round(x, 5) for x in lamp.data.color) == (1.0, 0.5, 0.4),
          detail="%s %s" % (tuple(lamp.data.color), err))
    mp.inputs["Rotation"].default_value = (0.0, 0.0, 0.0)
    checks.env_node(world()).texture_mapping.rotation = (0.0, 0.0, 0.0)
    bpy.context.view_layer.update()


def accuracy_check_checks():
    s = settings()
    times = {}
    for verify, tol in ((False, 0.0045), (True, 0.004)):
        s.check_accuracy = verify
        s.tolerance = tol  # tighter than the maps there: made anew
        t0 = time.monotonic()
        res, err = op("prefiltered_ibl.prefilter")
        times[verify] = time.monotonic() - t0
        p = s.prefilter_result()
        kinds = {e["measured"] for e in p["errors"].values()} if p else set()
        check("Prefilter with Check Accuracy %s: errors %s" % ("on" if verify else "off",
                                                                "measured" if verify else "estimated"),
              res == {"FINISHED"} and kinds == {verify} and p["made"],
              value=round(times[verify], 2), detail="seconds; made %s %s" % (p and p["made"], err))
    RESULTS["prefilter_seconds"] = {"check_off": times[False], "check_on": times[True]}
    s.check_accuracy = True
    s.tolerance = 0.005


def levels_checks():
    s = settings()
    a = s.analysis()
    applied = s.applied()
    lamp = bpy.data.objects["IBL Sun"]
    bg = world().node_tree.nodes["Background"]
    user = applied["user_strength"]
    peak = applied["lamp"]["peak"]
    p = a["share"]
    for b in (0.6, -0.7):
        s.sun_balance = b
        bpy.context.view_layer.update()
        s_sun = lamp.data.energy / (user * peak)
        s_sky = bg.inputs["Strength"].default_value / user
        total = p * s_sun + (1 - p) * s_sky
        check("balance %+.1f keeps the total light (sun share %.2f -> %.2f)" % (b, p, p * s_sun),
              abs(total - 1.0) < 1e-5 and abs(p * s_sun - addon("balance").target_share(p, b)) < 1e-5,
              value=total)
    s.sun_balance = 0.0
    # an edit of the Background strength after Apply is the user's: a later balance keeps it
    bg.inputs["Strength"].default_value = 2.0
    s.sun_balance = 0.3
    s_sun, s_sky = addon("balance").scales(p, 0.3)
    bpy.context.view_layer.update()
    check("a balance change keeps a hand edit of the Background strength",
          abs(s.applied()["user_strength"] - 2.0) < 1e-6 and abs(bg.inputs["Strength"].default_value - 2.0 * s_sky) < 1e-6
          and abs(lamp.data.energy - 2.0 * s_sun * peak) < 1e-4 * lamp.data.energy,
          value=s.applied()["user_strength"])
    s.sun_balance = 0.0
    bg.inputs["Strength"].default_value = user
    bpy.context.view_layer.update()
    s.exposure = -1.0
    bpy.context.view_layer.update()
    check("exposure -1 halves sun and sky", abs(lamp.data.energy / (user * peak) - 0.5) < 1e-5
          and abs(bg.inputs["Strength"].default_value / user - 0.5) < 1e-6)
    s.exposure = 0.0
    bpy.context.view_layer.update()
    # the preview: the analysis's sun outlined in the packed image
    img = bpy.data.images.get(s.preview_image)
    prev = addon("preview")
    ok = img is not None and img.packed_file is not None
    if ok:
        w, h = img.size
        px = np.array(img.pixels[:], dtype=np.float32).reshape(h, w, 4)[::-1]
        ring = prev.ring_pixels(a["direction"], a["half_angle"], w, h)
        hits = sum(1 for r, c in ring if np.allclose(px[r, c, :3], prev.RING, atol=2 / 255))
        ok = hits == len(ring)
    check("the preview outlines the sun where the analysis found it", ok,
          detail="%s ring pixels of %s" % (locals().get("hits"), len(locals().get("ring", ()))))


def force_sun_checks(scene, sunset):
    s = settings()
    s.source = "FILE"
    s.filepath = sunset
    s.force_sun = False
    res, err = op("prefiltered_ibl.analyze")
    a = s.analysis()
    check("sunset.exr: no dominant light at the default threshold", res == {"FINISHED"} and not a["has_sun"],
          detail=a and a["reason"])
    s.force_sun = True
    res, err = op("prefiltered_ibl.analyze")
    a = s.analysis()
    px = checks.read_map(sunset)
    lum = checks.luminance(px)
    y, x = np.unravel_index(np.argmax(lum), lum.shape)
    h, w = lum.shape
    u, v = (x + 0.5) / w, 1.0 - (y + 0.5) / h
    phi, lat = (0.5 - u) * 2 * math.pi, (v - 0.5) * math.pi
    brightest = Vector((math.cos(lat) * math.cos(phi), math.cos(lat) * math.sin(phi), math.sin(lat)))
    off = math.degrees(brightest.angle(Vector(a["direction"]))) if a and a["has_sun"] else 180.0
    check("Force a Sun on sunset.exr splits off the sun at its brightest texel",
          res == {"FINISHED"} and a["has_sun"] and off < 2.0, value=off, limit=2.0,
          detail="share %.3f, %.2f deg across" % (a["share"], math.degrees(2 * a["half_angle"])) if a else err)
    s.force_sun = False
    s.source = "WORLD"
    s.filepath = ""


def panel_checks():
    s = settings()
    log = checks.draw_panel()
    texts = checks.labels(log)
    line = addon("panels").LINE
    long_ = [t for t in texts if len(t) > line]
    check("every panel line fits the default width (%d characters)" % line, not long_, detail=str(long_))
    words = " | ".join(texts)
    check("the panel speaks an artist's words", "Diffuse" in texts and any(t.startswith("Glossy ") for t in texts)
          and "phong_" not in words and "E sun" not in words, detail=words[:500])
    # an error clears the old result
    s.source = "FILE"
    s.filepath = OUT
    res, err = op("prefiltered_ibl.analyze")
    check("a folder as the map file: the error says so", res == {"ERROR"} and "is a folder" in err, detail=err)
    texts = checks.labels(checks.draw_panel())
    check("after an error the old result is gone", s.analysis() is None and not s.last_message
          and not any(t.endswith("of the light") for t in texts), detail=" | ".join(texts)[:400])
    s.source = "WORLD"
    s.filepath = ""


def bad_input_checks(scene):
    s = settings()
    s.source = "FILE"
    tiny = os.path.join(OUT, "tiny.exr")
    o = oiio.ImageOutput.create(tiny)
    o.open(tiny, oiio.ImageSpec(16, 8, 3, oiio.FLOAT))
    o.write_image(np.full((8, 16, 3), 0.5, np.float32))
    o.close()
    s.filepath = tiny
    res, err = op("prefiltered_ibl.analyze")
    check("a tiny map: refused with its size", res == {"ERROR"} and "16 x 8 pixels" in err, detail=err)
    ldr = os.path.join(OUT, "clipped_sun.png")
    px = np.full((64, 128, 3), 0.35, np.float32)
    px[20:22, 40:42] = 1.0
    o = oiio.ImageOutput.create(ldr)
    o.open(ldr, oiio.ImageSpec(128, 64, 3, oiio.UINT8))
    o.write_image(px)
    o.close()
    s.filepath = ldr
    op("prefiltered_ibl.analyze")
    a = s.analysis()
    warned = [w for w in (a or {}).get("warnings", []) if "8-bit" in w and "clipped" in w]
    check("an 8-bit map with a clipped sun: warned", bool(warned), detail=str(a and a.get("warnings")))
    s.source = "WORLD"
    s.filepath = ""
    # a packed image: unpacked beside the .blend and analysed
    packed_world = checks.make_world(JOB["map"])
    img = checks.env_node(packed_world).image
    img = img.copy()
    img.pack()
    img.filepath = "//gone/%s" % os.path.basename(JOB["map"])  # its file is not there
    checks.env_node(packed_world).image = img
    res, err = call("prefiltered_ibl.analyze")
    a = packed_world.prefiltered_ibl.analysis()
    folder = os.path.join(os.path.dirname(bpy.data.filepath), "scene_ibl", "packed")
    check("a packed image is unpacked beside the .blend and analysed",
          res == {"FINISHED"} and a is not None and a["has_sun"] and os.path.isdir(folder)
          and os.listdir(folder), detail="%s %s" % (err, os.listdir(folder) if os.path.isdir(folder) else "-"))


def restore_checks():
    op("prefiltered_ibl.restore")
    clean = counts()
    res, err = op("prefiltered_ibl.apply")
    first, names = counts(), {i.name for i in bpy.data.images}
    res, err = op("prefiltered_ibl.apply")
    second = counts()
    check("re-Apply replaces, adds no datablock", res == {"FINISHED"} and first == second,
          detail="%s -> %s; new images %s; images %s" % (
              first, second, sorted({i.name for i in bpy.data.images} - names),
              [(i.name, i.filepath, i.users) for i in bpy.data.images] if first != second else ""))
    res, err = op("prefiltered_ibl.restore")
    after = counts()
    diff = {k: after[k] - clean[k] for k in after if after[k] != clean[k]}
    check("Restore removes everything Apply made", res == {"FINISHED"} and diff == {},
          detail="left over %s" % diff)
    strength = world().node_tree.nodes["Background"].inputs["Strength"].default_value
    check("Restore puts the strength back", abs(strength - 1.0) < 1e-9, value=strength)


def farm_setup(scene):
    """The scene the farm copy must render identically: camera toward the sun, a sphere."""
    lamp = bpy.data.objects["IBL Sun"]
    toward = lamp_toward_sun(lamp)
    ball = checks.sphere(scene, "farm_ball", principled("farm_mat", 1.0, 0.2))
    ball.location = tuple(6 * toward)
    checks.setup_render(scene, 48, 4)
    cam = checks.camera(scene, "farm_cam")
    cam.data.type = "PERSP"
    cam.data.angle = math.radians(40)
    cam.matrix_world = checks.look_matrix((0, 0, 0), tuple(toward))
    ref = checks.render(scene, "farm_reference")
    bpy.ops.wm.save_mainfile()
    with open(os.path.join(OUT, "farm_job.json"), "w") as f:
        json.dump({"reference": os.path.join(OUT, "farm_reference.exr"),
                   "peak": float(checks.luminance(ref["rgb"]).max())}, f)


def main():
    os.makedirs(OUT, exist_ok=True)
    try:
        checks.install_addon()
        project(JOB["map"])
        world_name = world().name
        settings().extra_roughness = "0.3"
        res, err = op("prefiltered_ibl.analyze")
        check("Analyze finished", res == {"FINISHED"}, detail=err)
        undo_checks(bpy.context.scene)
        scene = bpy.context.scene  # undo re-reads the data: fetch it again
        catcher_checks(scene)
        live_link_checks(scene)
        accuracy_check_checks()
        levels_checks()
        panel_checks()
        force_sun_checks(scene, os.path.join(os.path.dirname(JOB["map"]), "sunset.exr"))
        bad_input_checks(scene)
        scene.world = bpy.data.worlds[world_name]
        restore_checks()
        res, err = op("prefiltered_ibl.apply")
        farm_setup(bpy.context.scene)
    except Exception:
        check("no exception", False, detail=traceback.format_exc()[-2000:])
    with open(os.path.join(OUT, "results.json"), "w") as f:
        json.dump(RESULTS, f, indent=2, default=str)


if __name__ == "__main__":
    main()
