"""Renders the pictures of docs/addon.md with the installed addon (not a test).

    BLENDER_USER_SCRIPTS=$(mktemp -d) blender -b --factory-startup --python-exit-code 1 \
        --python tests/addon/make_guide_pictures.py -- ZIP MAP OUT_DIR

Writes OUT_DIR/scene.blend (the maps beside it), OUT_DIR/addon_render.png (Cycles: Sun lamp +
residual world + shadow catcher, left; the "Prefiltered IBL" node group, one sample, right)
and OUT_DIR/addon_maps.png (the residual and the prefiltered maps it made).
"""
import math
import os
import sys

import addon_utils
import bpy
import numpy as np
import OpenImageIO as oiio
from mathutils import Matrix, Vector

ZIP, MAP, OUT = sys.argv[sys.argv.index("--") + 1:][:3]
os.makedirs(OUT, exist_ok=True)
W, H = 400, 240

bpy.ops.preferences.addon_install(filepath=ZIP, overwrite=True)
addon_utils.enable("prefiltered_ibl", default_set=True)
from prefiltered_ibl import paths, scene_setup  # noqa: E402

scene = bpy.context.scene
for obj in list(scene.objects):
    bpy.data.objects.remove(obj, do_unlink=True)

# the world: the map through a Mapping node (turned so the sun comes from the left)
world = bpy.data.worlds.new("hdri")
scene.world = world
world.use_nodes = True
nt = world.node_tree
nt.nodes.clear()
tc = nt.nodes.new("ShaderNodeTexCoord")
mp = nt.nodes.new("ShaderNodeMapping")
mp.inputs["Rotation"].default_value = (0.0, 0.0, math.radians(-120))
env = nt.nodes.new("ShaderNodeTexEnvironment")
env.image = bpy.data.images.load(MAP)
bg = nt.nodes.new("ShaderNodeBackground")
out = nt.nodes.new("ShaderNodeOutputWorld")
nt.links.new(tc.outputs["Generated"], mp.inputs["Vector"])
nt.links.new(mp.outputs["Vector"], env.inputs["Vector"])
nt.links.new(env.outputs["Color"], bg.inputs["Color"])
nt.links.new(bg.outputs["Background"], out.inputs["Surface"])
bpy.ops.wm.save_as_mainfile(filepath=os.path.join(OUT, "scene.blend"))

# three spheres on the ground: diffuse, rough and glossy
specs = [("diffuse", (0.8, 0.8, 0.8), 1.0, 0.0), ("rough", (0.8, 0.5, 0.3), 0.5, 0.5),
         ("glossy", (0.9, 0.9, 0.9), 0.3, 1.0)]
spheres = []
for i, (name, colour, rough, metal) in enumerate(specs):
    bpy.ops.mesh.primitive_uv_sphere_add(segments=96, ring_count=48, radius=0.5,
                                         location=(0.0, (i - 1) * 1.25, 0.5))
    obj = bpy.context.active_object
    bpy.ops.object.shade_smooth()
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    p = mat.node_tree.nodes["Principled BSDF"]
    p.inputs["Base Color"].default_value = (*colour, 1.0)
    p.inputs["Roughness"].default_value = rough
    p.inputs["Metallic"].default_value = metal
    obj.data.materials.append(mat)
    spheres.append((obj, colour, rough, metal))

s = world.prefiltered_ibl
s.ground_height = 0.0
s.show_floor_overlay = False
for op in ("analyze", "prefilter", "apply"):
    print(op, getattr(bpy.ops.prefiltered_ibl, op)())
print(s.last_message)

cam = bpy.data.objects.new("cam", bpy.data.cameras.new("cam"))
scene.collection.objects.link(cam)
scene.camera = cam
cam.data.lens = 40
eye = Vector((4.6, 0.0, 1.6))
f = (Vector((0, 0, 0.45)) - eye).normalized()
right = f.cross(Vector((0, 0, 1))).normalized()
up = right.cross(f)
cam.matrix_world = Matrix(((right.x, up.x, -f.x, eye.x), (right.y, up.y, -f.y, eye.y),
                           (right.z, up.z, -f.z, eye.z), (0, 0, 0, 1)))

scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.use_denoising = False
scene.cycles.use_adaptive_sampling = False
scene.render.resolution_x, scene.render.resolution_y = W, H
scene.render.resolution_percentage = 100
scene.render.film_transparent = False
scene.view_settings.view_transform = "Filmic"
scene.view_settings.exposure = -0.5
scene.render.image_settings.file_format = "PNG"
scene.render.image_settings.color_mode = "RGB"


def render(name, samples):
    scene.cycles.samples = samples
    scene.render.filepath = os.path.join(OUT, name)
    bpy.ops.render.render(write_still=True)
    inp = oiio.ImageInput.open(scene.render.filepath)
    px = inp.read_image(format=oiio.UINT8)
    inp.close()
    os.remove(scene.render.filepath)
    return np.asarray(px).reshape(H, W, -1)[:, :, :3]


left = render("left.png", 128)
# the same spheres shaded by the node group: one sample, no lamp or catcher needed for them
group = bpy.data.node_groups[scene_setup.GROUP_NAME]
for obj, colour, rough, metal in spheres:
    m = scene_setup.make_preview_material("preview_" + obj.name, group, albedo=colour,
                                          specular=colour if metal else (1.0, 1.0, 1.0),
                                          roughness=rough, mix=max(metal, 0.04))
    obj.data.materials[0] = m
# the group carries the whole map (sun included) without shadows: no lamp, no catcher
for name in (scene_setup.SUN_NAME, scene_setup.GROUND_NAME):
    bpy.data.objects[name].hide_render = True
right = render("right.png", 1)
gap = np.full((H, 6, 3), 255, np.uint8)
pic = np.concatenate([left, gap, right], axis=1)


def save_png(path, rgb):
    o = oiio.ImageOutput.create(path)
    o.open(path, oiio.ImageSpec(rgb.shape[1], rgb.shape[0], 3, oiio.UINT8))
    o.write_image(np.ascontiguousarray(rgb))
    o.close()


save_png(os.path.join(OUT, "addon_render.png"), pic)

# the maps: residual, diffuse and the Phong maps, tone-mapped side by side
a = s.analysis()
pre = s.prefilter_result()
tiles = []
names = ["residual"] + sorted(pre["maps"], key=lambda n: (n != "diffuse", n))
for name in names:
    path = a["residual"] if name == "residual" else paths.from_blender_path(pre["maps"][name], bpy.data.filepath)
    buf = oiio.ImageBuf(path)
    buf = oiio.ImageBufAlgo.resize(buf, roi=oiio.ROI(0, 256, 0, 128, 0, 1, 0, 3))
    px = np.asarray(buf.get_pixels(oiio.FLOAT)).reshape(128, 256, -1)[:, :, :3]
    px = px / (1.0 + px)  # Reinhard, so the bright spots stay readable
    tiles.append((np.clip(px, 0, 1) ** (1 / 2.2) * 255).astype(np.uint8))
    tiles.append(np.full((128, 4, 3), 255, np.uint8))
save_png(os.path.join(OUT, "addon_maps.png"), np.concatenate(tiles[:-1], axis=1))
print("maps shown:", names)
