"""Runs in a Blender WITHOUT the addon on a copy of a .blend and its maps folder (a render farm).

    blender -b --factory-startup COPY/scene.blend --python-exit-code 1 --python blender_farm_check.py \
        -- OUT.json [FARM_JOB.json]

Every image the scene uses must resolve from the copy's folder (relative paths) and load, and
a frame using the node group must render. With FARM_JOB.json ({"reference": EXR, "peak"}),
the scene's own camera frame (the camera background, the lamp's drivers, a metal sphere) is
rendered first and must equal the reference the original .blend rendered, and no image the
scene uses may resolve outside the copy's folder. Writes OUT.json: {"checks": [...]}.
"""
import json
import os
import sys

import bpy

out = sys.argv[sys.argv.index("--") + 1]
checks = []


def check(name, ok, detail=""):
    checks.append({"name": name, "ok": bool(ok), "value": None, "limit": None, "detail": detail})


check("addon not installed", not any(k.split(".")[-1] == "prefiltered_ibl"
                                     for k in bpy.context.preferences.addons.keys()))
folder = os.path.dirname(bpy.data.filepath)
farm_job = sys.argv[sys.argv.index("--") + 2] if len(sys.argv) > sys.argv.index("--") + 2 else None
if farm_job:
    import numpy as np
    import OpenImageIO as oiio
    job = json.load(open(farm_job))
    used = [i for i in bpy.data.images if i.users > 0 and i.source == "FILE" and i.packed_file is None
            and not i.use_fake_user]
    outside = [(i.name, bpy.path.abspath(i.filepath)) for i in used
               if not os.path.abspath(bpy.path.abspath(i.filepath)).startswith(folder + os.sep)]
    check("every image the render uses lies in the copy's folder", used and not outside,
          "%d images; outside: %s" % (len(used), outside))
    scene = bpy.context.scene
    scene.render.filepath = os.path.join(folder, "farm_same_frame.exr")
    bpy.ops.render.render(write_still=True)

    def read(path):
        inp = oiio.ImageInput.open(path)
        spec = inp.spec()
        px = inp.read_image(format=oiio.FLOAT).reshape(spec.height, spec.width, spec.nchannels)
        inp.close()
        return px[..., :3]
    a, b = read(job["reference"]), read(scene.render.filepath)
    diff = float(np.abs(a - b).max()) / max(job["peak"], 1e-9)
    check("the copy at another folder depth renders the same frame as the original",
          a.shape == b.shape and diff < 1e-5, "max difference %.3g of the peak %.3g" % (diff, job["peak"]))
# the maps the addon wrote (the source HDRI is the user's own file, wherever it lives)
ibl_images = [i for i in bpy.data.images if i.filepath.startswith("//scene_ibl/")]
missing = [i.filepath for i in ibl_images if not os.path.isfile(bpy.path.abspath(i.filepath))]
check("maps resolve beside the copied .blend", ibl_images and not missing,
      "%d relative images, missing %s" % (len(ibl_images), missing))
loaded = []
for img in ibl_images:
    img.reload()
    loaded.append(img.has_data or (img.size[0] > 0))
check("maps load", all(loaded), str([i.name for i in ibl_images]))
scene = bpy.context.scene
group = bpy.data.node_groups.get("Prefiltered IBL")
check("the node group is saved in the .blend", group is not None)
mat = bpy.data.materials.new("farm")
if bpy.app.version < (5, 0, 0):  # 5.0: every material has its node tree (use_nodes deprecated)
    mat.use_nodes = True
nt = mat.node_tree
nt.nodes.clear()
g = nt.nodes.new("ShaderNodeGroup")
g.node_tree = group
o = nt.nodes.new("ShaderNodeOutputMaterial")
nt.links.new(g.outputs["Shader"], o.inputs["Surface"])
bpy.ops.mesh.primitive_uv_sphere_add(radius=1.0)
bpy.context.active_object.data.materials.append(mat)
cam = bpy.data.objects.new("farm_cam", bpy.data.cameras.new("farm_cam"))
scene.collection.objects.link(cam)
cam.location = (0, -5, 0)
cam.rotation_euler = (1.5708, 0, 0)
scene.camera = cam
scene.render.engine = "CYCLES"
scene.cycles.samples = 1
scene.cycles.use_denoising = False
scene.render.resolution_x = scene.render.resolution_y = 16
if hasattr(scene.render.image_settings, "media_type"):  # 5.0: the kind of output first
    scene.render.image_settings.media_type = "IMAGE"
scene.render.image_settings.file_format = "OPEN_EXR"
scene.render.filepath = os.path.join(folder, "farm_frame.exr")
bpy.ops.render.render(write_still=True)
import OpenImageIO as oiio  # noqa: E402
inp = oiio.ImageInput.open(scene.render.filepath)
px = inp.read_image(format=oiio.FLOAT)
inp.close()
centre = [float(x) for x in px[8][8][:3]]
# a missing image renders magenta (1, 0, 1) in Cycles: the maps' light has green in it
check("a frame with the node group renders from the maps", centre[1] > 0.01 and all(x == x for x in centre),
      "centre pixel %s" % centre)
with open(out, "w") as f:
    json.dump({"checks": checks}, f, indent=2)
