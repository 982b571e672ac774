"""Runs inside Blender: the "Prefiltered IBL (Principled)" node group against Cycles' own
Principled BSDF, sphere by sphere (issue 14).

    blender -b --factory-startup --python-exit-code 1 --python blender_principled_checks.py -- JOB.json

With "Principled (GGX) Maps" on, Apply makes the GGX maps of the roughness values asked and
the directional-albedo table, and builds the group. Spheres of roughness 0.1, 0.3, 0.6 and 1
(the Extra Roughness), metallic 0 and 1, base colour 0.8, are rendered twice from the same
orthographic camera:
  - Cycles, Principled BSDF lit by the ORIGINAL world (no lamp, no catcher), JOB["samples"]
    samples (the truth);
  - the node group with the same inputs, an Emission shader, 1 sample, world sampling off.
Each pixel's n.v is known from the sphere (orthographic view: n.v = sqrt(1 - rho^2)). Per
sphere: the mean error relative to the mean, sum |ours - Cycles| / sum Cycles (luminance),
over the pixels with n.v > 0.2, and the same by n.v bin (reported). Writes OUT/results.json
like blender_addon_checks.py, with the table under "principled".
"""
import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_addon_checks as checks  # noqa: E402

check = checks.check
ROUGHNESS = (0.1, 0.3, 0.6, 1.0)
METALLIC = (0.0, 1.0)
SIZE = 64
VIEW = (0.35, -1.0, 0.3)  # toward the camera
# The goal: 2% mean where n.v > 0.2. The dielectric spheres meet it on Blender 4.x
# (Principled v2: Lambert diffuse under the specular layer, energy compensation); 3.x's
# Principled has Burley's diffuse, which the diffuse map cannot hold (measured 4.6% at
# roughness 1). The metal spheres do not meet it: the split sum's own error on a low sun or a
# softbox (docs/ggx.md, measured up to 20.6%), so their limits guard what was measured, with
# a quarter more, and the goal stays open.
DIELECTRIC_LIMIT = 0.02 if bpy.app.version >= (4, 0, 0) else 0.06
METAL_LIMIT = {0.1: 0.26, 0.3: 0.20, 0.6: 0.16, 1.0: 0.12}
OURS_SAMPLES = 16


def principled_material(name, rough, metallic):
    compat = checks.addon("compat")
    mat = bpy.data.materials.new(name)
    nt = compat.enable_nodes(mat)
    p = next(n for n in nt.nodes if n.type == "BSDF_PRINCIPLED")
    p.inputs["Base Color"].default_value = (0.8, 0.8, 0.8, 1.0)
    p.inputs["Roughness"].default_value = rough
    p.inputs["Metallic"].default_value = metallic
    return mat, p


def group_material(name, group, rough, metallic, ior, level):
    compat = checks.addon("compat")
    mat = bpy.data.materials.new(name)
    nt = compat.enable_nodes(mat)
    nt.nodes.clear()
    g = nt.nodes.new("ShaderNodeGroup")
    g.node_tree = group
    g.inputs["Base Color"].default_value = (0.8, 0.8, 0.8, 1.0)
    g.inputs["Roughness"].default_value = rough
    g.inputs["Metallic"].default_value = metallic
    g.inputs["IOR"].default_value = ior
    g.inputs["Specular IOR Level"].default_value = level
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    nt.links.new(g.outputs["Shader"], out.inputs["Surface"])
    return mat


def nv_of_pixels(h, w):
    """n.v of each pixel centre of a unit sphere filling the orthographic view (ortho_scale
    2.2): rho = distance from the centre in sphere radii."""
    ys, xs = np.mgrid[0:h, 0:w]
    px = 2.2 / w
    rho = np.hypot((xs + 0.5 - w / 2) * px, (ys + 0.5 - h / 2) * px)
    return np.sqrt(np.clip(1.0 - rho ** 2, 0.0, 1.0)), rho


def run():
    checks.install_addon()
    out = checks.OUT
    scene = checks.empty_scene()
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(out, "principled.blend"))
    scene_setup = checks.addon("scene_setup")
    world = checks.make_world(checks.JOB["map"])
    s = world.prefiltered_ibl
    s.principled_maps = True
    s.include_scene_lobes = False
    s.extra_roughness = ",".join(str(r) for r in ROUGHNESS)
    res, err = checks.call("prefiltered_ibl.apply")
    check("Apply with Principled (GGX) Maps", res == {"FINISHED"}, detail=err)
    if res != {"FINISHED"}:
        return
    group = bpy.data.node_groups.get(scene_setup.PRINCIPLED_GROUP_NAME)
    check("the Principled node group exists", group is not None)
    if group is None:
        return
    for name in ("IBL Ground", "IBL Sun"):
        obj = bpy.data.objects.get(name)
        if obj is not None:
            obj.hide_render = True
    # the truth: the original map as the world, as the artist had it before Apply
    orig = world.copy()
    env = checks.env_node(orig)
    if s.original_image:
        env.image = bpy.data.images[s.original_image]
    scene_setup.remove_camera_background(orig)
    samples = int(checks.JOB.get("samples", 1024))
    compat = checks.addon("compat")
    table = []
    for metallic in METALLIC:
        for rough in ROUGHNESS:
            label = "r%.1f_m%d" % (rough, metallic)
            mat, p = principled_material("truth_" + label, rough, metallic)
            # 4.x: F0 from IOR (1.5) and Specular IOR Level (0.5); 3.x: F0 = 0.08 Specular, which
            # is IOR 1.5 at Specular 0.5 (its own IOR input is for transmission only)
            ior = float(p.inputs["IOR"].default_value) if compat.at_least(4) else 1.5
            level_name = compat.principled_socket_name("specular")
            level = float(p.inputs[level_name].default_value)
            obj = checks.sphere(scene, "sphere_" + label, mat)
            checks.ortho_camera(scene, VIEW)
            checks.setup_render(scene, SIZE, samples, transparent=True)
            scene.world = orig
            # two truths of different seeds: their mean is the truth, their difference its noise
            t1 = checks.render(scene, "truth_" + label)
            scene.cycles.seed = 2
            t2 = checks.render(scene, "truth2_" + label)
            truth = {"rgb": 0.5 * (t1["rgb"] + t2["rgb"]), "alpha": np.minimum(t1["alpha"], t2["alpha"])}
            obj.data.materials[0] = group_material("group_" + label, group, rough, metallic, ior, level)
            # the group is deterministic: its samples only integrate each pixel as the truth's do
            # (the same filter), so a sun's highlight narrower than a pixel is not aliased
            checks.setup_render(scene, SIZE, OURS_SAMPLES, transparent=True)
            scene.world = world
            sampling = world.cycles.sampling_method
            world.cycles.sampling_method = "NONE"
            ours = checks.render(scene, "group_" + label)
            world.cycles.sampling_method = sampling
            bpy.data.objects.remove(obj, do_unlink=True)
            h, w = truth["alpha"].shape
            nv, rho = nv_of_pixels(h, w)
            m = (truth["alpha"] > 0.999) & (ours["alpha"] > 0.999) & (rho < 0.98)
            lt = checks.luminance(truth["rgb"])
            lo = checks.luminance(ours["rgb"])
            row = {"roughness": rough, "metallic": metallic, "bins": []}
            for b in range(10):
                mb = m & (nv >= b / 10) & (nv < (b + 1) / 10 if b < 9 else nv <= 1.0)
                den = float(lt[mb].sum())
                row["bins"].append({"nv_lo": b / 10, "pixels": int(mb.sum()),
                                    "error": float(np.abs(lo[mb] - lt[mb]).sum() / den) if den > 0 else None,
                                    "signed": float((lo[mb] - lt[mb]).sum() / den) if den > 0 else None})
            mm = m & (nv > 0.2)
            mean = float(np.abs(lo[mm] - lt[mm]).sum() / max(1e-12, lt[mm].sum()))
            # E|mean of two - truth| = E|t1 - t2| / 2 per pixel: the truth's own error
            noise = float(0.5 * np.abs(checks.luminance(t1["rgb"])[mm] - checks.luminance(t2["rgb"])[mm]).sum()
                          / max(1e-12, lt[mm].sum()))
            row["cycles_noise"] = noise
            row["mean_above_0.2"] = mean
            row["signed_above_0.2"] = float((lo[mm] - lt[mm]).sum() / max(1e-12, lt[mm].sum()))
            table.append(row)
            base = DIELECTRIC_LIMIT if metallic == 0.0 else METAL_LIMIT[rough]
            limit = base + noise
            check("%s: node group within %.0f%% (+ Cycles' own noise) of Cycles' Principled BSDF where "
                  "n.v > 0.2 (mean)" % (label, 100 * base), mean <= limit, value=mean, limit=limit,
                  detail="Cycles noise %.4f; signed %+.4f; by n.v bin: %s" % (noise, row["signed_above_0.2"], " ".join(
                      "%.3f" % x["error"] if x["error"] is not None else "-" for x in row["bins"])))
    checks.RESULTS["principled"] = table


checks.run_and_write(run)
