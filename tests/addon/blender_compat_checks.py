"""Runs inside each supported Blender: every branch of the addon's compat.py does what it says.

    blender -b --factory-startup --python-exit-code 1 --python blender_compat_checks.py -- JOB.json

For each difference, two checks: the addon's way works on this version (the socket exists, the
value reads back, the render setting takes), and the other version's way is really absent or
different here, so the branch on bpy.app.version sits where the change happened. JOB.json as
for blender_addon_checks.py; writes OUT/results.json.
"""
import json
import os
import sys
import traceback

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_addon_checks as checks  # noqa: E402  (installs nothing until asked)

V = tuple(bpy.app.version)


def enum_ids(struct, prop):
    return [i.identifier for i in struct.bl_rna.properties[prop].enum_items]


def run():
    checks.install_addon()
    compat = checks.addon("compat")
    check = checks.check
    check("compat.VERSION is bpy.app.version", compat.VERSION == V, value=str(V))

    # colour spaces (4.0: new OCIO config)
    names = enum_ids(bpy.types.ColorManagedInputColorspaceSettings, "name")
    other = "Linear" if compat.at_least(4) else "Linear Rec.709"
    img = bpy.data.images.new("compat_probe", 4, 4, float_buffer=True)
    img.colorspace_settings.name = compat.linear_colorspace()
    check("linear colour space '%s' is set and read back" % compat.linear_colorspace(),
          img.colorspace_settings.name == compat.linear_colorspace())
    check("the other version's name '%s' is not offered here" % other, other not in names,
          detail=", ".join(n for n in names if "inear" in n))

    # use_nodes (5.0: deprecated, always nodes)
    w = bpy.data.worlds.new("compat_world")
    check("a new world uses nodes only from 5.0 on", compat.uses_nodes(w) == compat.at_least(5))
    nt = compat.enable_nodes(w)
    check("enable_nodes gives the world a node tree it is shaded by",
          nt is not None and compat.uses_nodes(w) and (compat.at_least(5) or w.use_nodes))
    m = bpy.data.materials.new("compat_material")
    compat.enable_nodes(m)
    check("enable_nodes gives a material its Principled BSDF",
          compat.uses_nodes(m) and any(n.type == "BSDF_PRINCIPLED" for n in m.node_tree.nodes))

    # node-group interface (4.0)
    g = bpy.data.node_groups.new("compat_group", "ShaderNodeTree")
    check("NodeTree.inputs exists only before 4.0", hasattr(g, "inputs") == (not compat.at_least(4)))
    compat.new_group_socket(g, "INPUT", "NodeSocketColor", "Albedo")
    compat.new_group_socket(g, "INPUT", "NodeSocketFloat", "Roughness", factor=True)
    compat.new_group_socket(g, "OUTPUT", "NodeSocketShader", "Shader")
    node = m.node_tree.nodes.new("ShaderNodeGroup")
    node.node_tree = g
    rough = node.inputs.get("Roughness")
    check("group node shows the interface: inputs Albedo, Roughness; output Shader",
          [s.name for s in node.inputs] == ["Albedo", "Roughness"]
          and [s.name for s in node.outputs] == ["Shader"],
          detail="%s -> %s" % ([s.name for s in node.inputs], [s.name for s in node.outputs]))
    check("the Roughness input is a factor (0..1 slider)",
          rough is not None and rough.bl_idname == "NodeSocketFloatFactor", detail=rough and rough.bl_idname)
    compat.clear_group_interface(g)
    check("clear_group_interface removes every socket",
          len(node.inputs) == 0 and len(node.outputs) == 0)

    # Principled BSDF inputs (4.0)
    p = next(n for n in m.node_tree.nodes if n.type == "BSDF_PRINCIPLED")
    keys = ("specular", "metallic", "roughness", "transmission", "coat", "coat_roughness")
    missing = [compat.principled_socket_name(k) for k in keys
               if compat.principled_socket_name(k) not in p.inputs]
    check("every Principled input the addon reads exists", not missing, detail=str(missing))
    old = "Specular IOR Level" if not compat.at_least(4) else "Clearcoat"
    check("the other version's name '%s' is not an input here" % old, old not in p.inputs)
    p.inputs[compat.principled_socket_name("specular")].default_value = 0.0
    p.inputs[compat.principled_socket_name("metallic")].default_value = 0.0
    p.inputs[compat.principled_socket_name("transmission")].default_value = 0.0
    p.inputs[compat.principled_socket_name("coat")].default_value = 0.0
    scene_setup = checks.addon("scene_setup")
    check("a Principled BSDF without specular, metal, glass or coat needs no glossy lobe",
          scene_setup.principled_roughnesses(p) == [])
    p.inputs[compat.principled_socket_name("coat")].default_value = 1.0
    p.inputs[compat.principled_socket_name("coat_roughness")].default_value = 0.2
    got = scene_setup.principled_roughnesses(p)
    check("its coat asks for the coat's roughness", len(got) == 1 and abs(got[0] - 0.2) < 1e-6,
          value=str(got))

    # lights (4.0: one shadow flag; 4.5: exposure)
    light = bpy.data.lights.new("compat_sun", "SUN")
    compat.set_light_shadow(light, False)
    off = compat.light_shadow(light)
    compat.set_light_shadow(light, True)
    check("set_light_shadow turns the lamp's shadow off and on", not off and compat.light_shadow(light))
    check("light.cycles.cast_shadow exists only before 4.0",
          hasattr(light.cycles, "cast_shadow") == (not compat.at_least(4)))
    check("Light.exposure exists from 4.5 on", hasattr(light, "exposure") == compat.at_least(4, 5))
    if compat.at_least(4, 5):
        light.exposure = 2.0
        light.use_temperature = True
        scaled = compat.light_scale(light)
        compat.set_light_exposure_neutral(light)
        check("light_scale is 2^exposure; neutral: exposure 0, no colour temperature",
              scaled == 4.0 and light.exposure == 0.0 and compat.light_scale(light) == 1.0
              and not light.use_temperature)
    check("Light.use_temperature exists from 4.5 on",
          hasattr(light, "use_temperature") == compat.at_least(4, 5))

    # engines and output
    engines = enum_ids(bpy.types.RenderSettings, "engine")
    check("EEVEE's engine id is '%s'" % compat.eevee_engine(), compat.eevee_engine() in engines,
          detail=str(engines))
    scene = bpy.context.scene
    scene.render.engine = compat.eevee_engine()
    check("the engine can be set to EEVEE", scene.render.engine == compat.eevee_engine())
    scene.render.engine = "CYCLES"
    check("World.sun_threshold (EEVEE Next's world sun) exists exactly where compat says",
          hasattr(w, "sun_threshold") == compat.has_world_sun_extraction())
    ims = scene.render.image_settings
    compat.set_exr_multilayer(ims)
    check("render output set to multilayer EXR", ims.file_format == "OPEN_EXR_MULTILAYER")
    check("image_settings.media_type exists from 5.0 on", hasattr(ims, "media_type") == compat.at_least(5))


def main():
    os.makedirs(checks.OUT, exist_ok=True)
    try:
        run()
    except Exception:
        checks.check("no exception", False, detail=traceback.format_exc()[-2000:])
    with open(os.path.join(checks.OUT, "results.json"), "w") as f:
        json.dump(checks.RESULTS, f, indent=2, default=str)


main()
