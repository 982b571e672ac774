"""Runs inside Blender: the addon's split (Sun lamp + residual world) rendered by EEVEE, against Cycles.

    blender -b --factory-startup --python-exit-code 1 --python blender_eevee_checks.py -- JOB.json

EEVEE renders here on the CPU: Mesa's llvmpipe through a surfaceless EGL context, in
background mode, no window needed (measured on 3.4.1, 4.2.23, 4.5.17 and 5.0.1; EEVEE Next's
first render spends 40-80 s compiling shaders, cached by Mesa afterwards). Three checks:

1. shadows: a sphere over a white plane, lit by the lamp Apply made for a synthetic map whose
   sun stands 50 degrees high: the plane's shadow contrast (1 - shadow / lit, the shadow found
   by projecting the sphere along the lamp) in EEVEE against Cycles;
2. five spheres (Principled: diffuse, metal at roughness 0.6, 0.35, 0.15, mirror) on
   sunrise.exr after Apply: each sphere's mean luminance in EEVEE against Cycles lit by the
   original world (the truth the split must keep);
3. EEVEE Next only (4.2+): the same five spheres lit by the ORIGINAL world, left to EEVEE's own
   world-sun extraction (World.sun_threshold), on sunrise.exr and on a synthetic map with two
   equal suns 90 degrees apart; the error of each approach against Cycles is reported, and the
   split's must not exceed the limit;
4. the "Prefiltered IBL" node group on spheres, EEVEE against Cycles pixel by pixel: its maps
   hold cubic B-spline coefficients read by Image Texture "Cubic", which both engines must
   read the same way.
Writes OUT/results.json like blender_addon_checks.py.
"""
import json
import math
import os
import sys
import traceback

import bpy
import numpy as np
import OpenImageIO as oiio
from mathutils import Vector

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_addon_checks as checks  # noqa: E402

check = checks.check
SIZE = (240, 48)          # five spheres in a row, ~40 px across each
EEVEE_SAMPLES = 16
CYCLES_SAMPLES = 128
SPHERES = [("diffuse", None), ("metal_0.6", 0.6), ("metal_0.35", 0.35), ("metal_0.15", 0.15),
           ("mirror", 0.0)]
SPACING = 2.4
# Limits from the measurements written in docs/addon.md (EEVEE section). The shadow contrast
# |EEVEE - Cycles|, absolute: EEVEE Next's virtual shadow maps measured 0.013; EEVEE Legacy's
# cascaded shadow maps blur the shadow at their defaults, measured 0.20.
SHADOW_CONTRAST_LIMIT = 0.1 if bpy.app.version >= (4, 2, 0) else 0.25
# Each sphere's mean luminance, relative. The mirror is reported, not judged: its mean is the
# sun's reflection, a speck of 30,000 that EEVEE draws from the lamp at another size and energy.
SPHERE_MEAN_LIMIT = {"diffuse": 0.10, "metal_0.6": 0.10, "metal_0.35": 0.10, "metal_0.15": 0.15}


def synthetic_map(path, suns, width=512):
    """A dim sky gradient plus sun disks: suns = [(azimuth_deg, elevation_deg, share)], each
    0.6 degrees across, together `sum(share)` of the map's irradiance-weighted energy."""
    h = width // 2
    v = (np.arange(h) + 0.5) / h
    elev = (0.5 - v) * math.pi
    sky = 0.25 + 0.75 * np.clip(np.sin(elev), 0, 1)[:, None] * np.ones((1, width))
    sky[elev < 0] = 0.15
    img = np.repeat(sky[:, :, None], 3, axis=2).astype(np.float64)
    img[..., 2] *= 1.2
    u = (np.arange(width) + 0.5) / width
    phi = (0.5 - u) * 2 * math.pi  # Blender: u = 0.5 - atan2(y, x) / 2pi
    dirs = np.stack([np.cos(elev)[:, None] * np.cos(phi)[None, :],
                     np.cos(elev)[:, None] * np.sin(phi)[None, :],
                     np.sin(elev)[:, None] * np.ones((1, width))], axis=-1)
    texel = (2 * math.pi / width) * (math.pi / h) * np.cos(elev)[:, None] * np.ones((1, width))
    sky_power = float((sky * texel).sum())
    for az, el, share in suns:
        a, e = math.radians(az), math.radians(el)
        d = np.array([math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e)])
        disk = (dirs @ d) > math.cos(math.radians(0.6))
        area = float(texel[disk].sum())
        img[disk] += share * sky_power / max(1e-12, area) * np.array([1.0, 0.95, 0.85])
    out = oiio.ImageOutput.create(path)
    out.open(path, oiio.ImageSpec(width, h, 3, oiio.FLOAT))
    out.write_image(img.astype(np.float32))
    out.close()
    return path


def use_engine(scene, engine):
    if engine == "CYCLES":
        checks.setup_render(scene, SIZE[0], CYCLES_SAMPLES, transparent=True)
    else:
        checks.setup_render(scene, SIZE[0], 1, transparent=True)
        scene.render.engine = checks.addon("compat").eevee_engine()
        scene.eevee.taa_render_samples = EEVEE_SAMPLES
    scene.render.resolution_x, scene.render.resolution_y = SIZE


def five_spheres(scene):
    compat = checks.addon("compat")
    objs = []
    for i, (name, rough) in enumerate(SPHERES):
        mat = bpy.data.materials.new("eevee_" + name)
        nt = compat.enable_nodes(mat)
        p = next(n for n in nt.nodes if n.type == "BSDF_PRINCIPLED")
        p.inputs["Base Color"].default_value = (0.8, 0.8, 0.8, 1.0)
        if rough is None:
            p.inputs["Roughness"].default_value = 1.0
            p.inputs[compat.principled_socket_name("specular")].default_value = 0.0
            p.inputs["Metallic"].default_value = 0.0
        else:
            p.inputs["Roughness"].default_value = rough
            p.inputs["Metallic"].default_value = 1.0
        obj = checks.sphere(scene, "eevee_" + name, mat)
        obj.location = ((i - 2) * SPACING, 0.0, 0.0)
        # each sphere sees the world, not its neighbours (EEVEE's probes hold the world only)
        obj.visible_glossy = False
        obj.visible_diffuse = False
        objs.append(obj)
    return objs


def front_camera(scene, view):
    cam = checks.camera(scene, "eevee_cam")
    cam.data.type = "ORTHO"
    cam.data.ortho_scale = SPACING * 5
    cam.data.sensor_fit = "HORIZONTAL"
    d = Vector(view).normalized()
    cam.matrix_world = checks.look_matrix(tuple(10 * d), -d)
    return cam


# Luminance above this is the sun's reflection (sunrise.exr's sky stays below 18 at its
# 99.99th percentile; its sun reaches 32,744): the clipped means compare the rest.
SPECK = 20.0


def sphere_means(img):
    """Mean luminance of each sphere's pixels (the middle 80% of its disc, fully covered), and
    the same with luminance clipped at SPECK (name + " clipped")."""
    h, w = img["alpha"].shape
    px = SPACING * 5 / w
    ys, xs = np.mgrid[0:h, 0:w]
    lum = checks.luminance(img["rgb"])
    out = {}
    for i, (name, _) in enumerate(SPHERES):
        cx = (i + 0.5) * w / 5
        r = 0.8 / px
        m = ((xs + 0.5 - cx) ** 2 + (ys + 0.5 - h / 2) ** 2 < r * r) & (img["alpha"] > 0.999)
        out[name] = float(lum[m].mean()) if m.any() else float("nan")
        out[name + " clipped"] = float(np.minimum(lum[m], SPECK).mean()) if m.any() else float("nan")
    return out


def rel(a, b):
    return {k: abs(b[k] - a[k]) / a[k] for k in a}


def click_through(scene, map_path):
    """Analyze / Prefilter / Apply on a fresh world of map_path: the world, its settings."""
    world = checks.make_world(map_path)
    for op in ("analyze", "prefilter", "apply"):
        res, err = checks.call("prefiltered_ibl." + op)
        if res != {"FINISHED"}:
            raise RuntimeError("%s on %s: %s" % (op, map_path, err))
    ground = bpy.data.objects.get("IBL Ground")
    if ground is not None:
        ground.hide_render = True  # a Cycles shadow catcher; not part of these comparisons
    return world


def original_world(world):
    """A copy of the world with the original map and none of Apply's camera nodes."""
    w = world.copy()
    env = checks.env_node(w)
    s = world.prefiltered_ibl
    if s.original_image:
        env.image = bpy.data.images[s.original_image]
    checks.addon("scene_setup").remove_camera_background(w)
    return w


def shadow_check(scene, out):
    compat = checks.addon("compat")
    path = synthetic_map(os.path.join(out, "sun50.exr"), [(30.0, 50.0, 4.0)])
    world = click_through(scene, path)
    lamp = bpy.data.objects.get("IBL Sun")
    check("sun50 map: Apply made a Sun lamp", lamp is not None)
    toward = lamp.matrix_world.to_3x3() @ Vector((0, 0, 1))
    mat = checks.white_diffuse()
    ball = checks.sphere(scene, "shadow_ball", mat, radius=0.5)
    ball.location = (0, 0, 1.5)
    bpy.ops.mesh.primitive_plane_add(size=6.0, location=(0, 0, 0))
    plane = bpy.context.active_object
    plane.data.materials.append(mat)
    cam = checks.camera(scene, "shadow_cam")
    cam.data.type = "ORTHO"
    cam.data.ortho_scale = 6.0
    cam.matrix_world = checks.look_matrix((0, 0, 10), (0, 0, -1))
    centre = Vector((0, 0, 1.5)) - toward * (1.5 / toward.z)  # the ball's shadow on z = 0
    n = 96
    ys, xs = np.mgrid[0:n, 0:n]
    wx = (xs + 0.5) / n * 6.0 - 3.0
    wy = 3.0 - (ys + 0.5) / n * 6.0
    # the shadow: an ellipse stretched along the sun's azimuth by 1/sin(elevation)
    az = Vector((toward.x, toward.y, 0)).normalized()
    along = (wx - centre.x) * az.x + (wy - centre.y) * az.y
    across = -(wx - centre.x) * az.y + (wy - centre.y) * az.x
    q = (along * toward.z) ** 2 + across ** 2
    umbra = q < (0.5 * 0.6) ** 2
    lit = (q > (0.5 * 1.6) ** 2) & (q < 1.2 ** 2) & (np.hypot(wx, wy) > 0.8)
    result = {}
    for engine in ("CYCLES", "EEVEE"):
        use_engine(scene, engine)
        scene.render.film_transparent = False
        scene.render.resolution_x = scene.render.resolution_y = n
        img = checks.render(scene, "shadow_" + engine.lower())
        lum = checks.luminance(img["rgb"])
        result[engine] = 1.0 - float(lum[umbra].mean()) / float(lum[lit].mean())
    for obj in (ball, plane):
        bpy.data.objects.remove(obj, do_unlink=True)
    checks.RESULTS["shadow_contrast"] = result
    d = abs(result["EEVEE"] - result["CYCLES"])
    check("EEVEE: the split-off Sun lamp casts a shadow like Cycles' (contrast 1 - shadow/lit)",
          result["EEVEE"] > 0.3 and d <= SHADOW_CONTRAST_LIMIT, value=d, limit=SHADOW_CONTRAST_LIMIT,
          detail="EEVEE %.3f, Cycles %.3f; %s" % (result["EEVEE"], result["CYCLES"], compat.eevee_engine()))
    scene.world = world


def five_sphere_check(scene, out, label, map_path):
    world = click_through(scene, map_path)
    objs = five_spheres(scene)
    front_camera(scene, (0.0, -1.0, 0.2))  # sunrise's sun is to the front right
    orig = original_world(world)
    scene.world = orig
    lamp = bpy.data.objects.get("IBL Sun")
    if lamp is not None:
        lamp.hide_render = True
    use_engine(scene, "CYCLES")
    truth = sphere_means(checks.render(scene, label + "_cycles_original"))
    rows = {"cycles_original": truth}
    compat = checks.addon("compat")
    if compat.has_world_sun_extraction():
        use_engine(scene, "EEVEE")
        rows["eevee_own_sun"] = sphere_means(checks.render(scene, label + "_eevee_own_sun"))
    scene.world = world
    if lamp is not None:
        lamp.hide_render = False
    use_engine(scene, "EEVEE")
    rows["eevee_split"] = sphere_means(checks.render(scene, label + "_eevee_split"))
    for obj in objs:
        bpy.data.objects.remove(obj, do_unlink=True)
    bpy.data.worlds.remove(orig)
    errors = {k: rel(truth, v) for k, v in rows.items() if k != "cycles_original"}
    checks.RESULTS.setdefault("five_spheres", {})[label] = {"means": rows, "errors": errors}
    return errors


# The node group's maps are read by Image Texture "Cubic" (the files hold B-spline
# coefficients, core bspline_map.h): EEVEE's GLSL must read them as Cycles' kernel does, which
# blender_addon_checks.py measures against an independent B-spline. A map of coefficients read
# any other way (bilinear, or a Catmull-Rom) differs from its spline by about a percent on
# the glossy maps (their lobes are a few texels wide), everywhere: the mean is judged. The
# engines' normals and reflection vectors differ a little at every pixel, which the 99th
# percentile shows: 1.08% for the glossy spheres with cubic maps and the same 1.08% with
# bilinear maps read by Environment Texture "Linear" (measured on 4.5.17), so it is no
# reader's error.
NODE_GROUP_MEAN_LIMIT = 0.005
NODE_GROUP_P99_LIMIT = 0.02


def node_group_eevee_check(scene, world):
    """Spheres shaded by the node group (Emission, no light sampled): EEVEE against Cycles,
    pixel by pixel over the sphere's interior."""
    scene_setup = checks.addon("scene_setup")
    scene.world = world
    group = bpy.data.node_groups[scene_setup.GROUP_NAME]
    view = (0.3, -1.0, 0.25)
    # Apply ran before the spheres had materials, so it made the diffuse map and the Phong
    # map of the panel's extra roughness (0.5): one glossy map, whatever roughness asks
    for label, mix, rough in (("diffuse", 0.0, 0.5), ("glossy", 1.0, 0.5)):
        mat = scene_setup.make_preview_material("ibl_eevee_group_" + label, group, albedo=(1, 1, 1),
                                               specular=(1, 1, 1), roughness=rough, mix=mix)
        obj = checks.sphere(scene, "eevee_group_" + label, mat)
        checks.ortho_camera(scene, view)
        checks.setup_render(scene, 64, 1, transparent=True)
        scene.cycles.filter_width = 0.01
        sampling = world.cycles.sampling_method
        world.cycles.sampling_method = "NONE"
        cyc = checks.render(scene, "group_%s_cycles" % label)
        world.cycles.sampling_method = sampling
        scene.render.engine = checks.addon("compat").eevee_engine()
        scene.eevee.taa_render_samples = 1
        scene.render.filter_size = 0.01
        eev = checks.render(scene, "group_%s_eevee" % label)
        scene.render.filter_size = 1.5
        bpy.data.objects.remove(obj, do_unlink=True)
        # the interior: both fully covered, and away from the rim, where the two engines'
        # pixel footprints interpolate normals differently
        h, w = cyc["alpha"].shape
        ys, xs = np.mgrid[0:h, 0:w]
        inside = ((xs + 0.5 - w / 2) ** 2 + (ys + 0.5 - h / 2) ** 2) < (0.8 * w / 2.2) ** 2
        m = inside & (cyc["alpha"] > 0.999) & (eev["alpha"] > 0.999)
        a, b = cyc["rgb"][m], eev["rgb"][m]
        scale = float(np.abs(a).max())
        err = np.abs(b - a) / np.maximum(np.abs(a), 1e-3 * scale)
        p99 = float(np.percentile(err, 99)) if m.any() else float("inf")
        mean = float(err.mean()) if m.any() else float("inf")
        check("node group %s: EEVEE reads the cubic maps as Cycles does (mean relative error)" % label,
              m.sum() > 500 and mean <= NODE_GROUP_MEAN_LIMIT and p99 <= NODE_GROUP_P99_LIMIT,
              value=mean, limit=NODE_GROUP_MEAN_LIMIT,
              detail="over %d pixels; 99th percentile %.2e (limit %g), max %.2e of peak" % (
                  int(m.sum()), p99, NODE_GROUP_P99_LIMIT,
                  float(np.abs(b - a).max() / scale) if m.any() else 0.0))


def run():
    checks.install_addon()
    out = checks.OUT
    scene = checks.empty_scene()
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(out, "eevee.blend"))
    compat = checks.addon("compat")
    shadow_check(scene, out)
    errs = five_sphere_check(scene, out, "sunrise", checks.JOB["map"])
    split = errs["eevee_split"]
    for name, lim in SPHERE_MEAN_LIMIT.items():
        own = errs.get("eevee_own_sun", {}).get(name)
        check("sunrise, %s sphere: EEVEE with the split within %.0f%% of Cycles (original world)"
              % (name, 100 * lim), split[name] <= lim, value=split[name], limit=lim,
              detail="" if own is None else "EEVEE's own world sun: %.4f" % own)
    check("sunrise, mirror sphere: EEVEE against Cycles (reported)", True, value=split["mirror"],
          detail="clipped at %g: %.4f" % (SPECK, split["mirror clipped"]))
    node_group_eevee_check(scene, scene.world)
    if compat.has_world_sun_extraction():
        path = synthetic_map(os.path.join(out, "two_suns.exr"), [(0.0, 40.0, 1.5), (90.0, 40.0, 1.5)])
        errs2 = five_sphere_check(scene, out, "two_suns", path)
        for approach in ("eevee_split", "eevee_own_sun"):
            e = errs2[approach]
            worst = max(e[k] for k in SPHERE_MEAN_LIMIT)
            judged = approach == "eevee_split"
            check("two suns 90 deg apart, %s: worst non-mirror sphere against Cycles%s"
                  % (approach, "" if judged else " (reported)"),
                  worst <= 0.10 or not judged, value=worst, limit=0.10 if judged else None,
                  detail=", ".join("%s %.3f" % (k, e[k]) for k in (*SPHERE_MEAN_LIMIT, "mirror")))


def main():
    os.makedirs(checks.OUT, exist_ok=True)
    try:
        run()
    except Exception:
        check("no exception", False, detail=traceback.format_exc()[-2000:])
    with open(os.path.join(checks.OUT, "results.json"), "w") as f:
        json.dump(checks.RESULTS, f, indent=2, default=str)


main()
