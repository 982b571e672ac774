"""Every difference between the Blender versions the addon runs on (3.4, 4.2 LTS, 4.5 LTS, 5.0).

One place, so the rest of the addon reads the same on all of them. Each difference branches on
bpy.app.version (never on a caught AttributeError) and names the release that made it; each one
is exercised on every supported version by tests/addon/blender_compat_checks.py. Measured on
Debian's Blender 3.4.1 and the PyPI bpy wheels 4.2.23, 4.5.17 and 5.0.1.
"""
import bpy

VERSION = tuple(bpy.app.version)


def at_least(major, minor=0):
    return VERSION[:2] >= (major, minor)


# --- colour management ----------------------------------------------------------------------

def linear_colorspace():
    """The name of scene-linear Rec.709 for image data.

    4.0 replaced the OCIO config: "Linear" became "Linear Rec.709" (the old name is gone from
    the enum, so assigning it raises). 5.0 also offers the role "scene_linear"; the explicit
    name is kept so a .blend saved in 4.x opens the same.
    """
    return "Linear Rec.709" if at_least(4) else "Linear"


# --- node trees ------------------------------------------------------------------------------

def uses_nodes(idblock):
    """Whether a world or material is shaded by its node tree.

    5.0 deprecated World/Material.use_nodes (removal planned for 6.0): every world and material
    has a node tree and reading the flag warns. Before 5.0 the flag decides.
    """
    if at_least(5):
        return idblock.node_tree is not None
    return bool(idblock.use_nodes) and idblock.node_tree is not None


def enable_nodes(idblock):
    """Give a world or material its node tree (5.0: it always has one; the flag is deprecated)."""
    if not at_least(5):
        idblock.use_nodes = True
    return idblock.node_tree


def clear_group_interface(group):
    """Remove every input and output socket of a node group.

    4.0 replaced NodeTree.inputs/outputs with NodeTree.interface (panels and sockets as items).
    """
    if at_least(4):
        group.interface.clear()
    else:
        group.inputs.clear()
        group.outputs.clear()


def new_group_socket(group, in_out, socket_type, name, factor=False):
    """A node-group socket; in_out "INPUT" or "OUTPUT"; factor: a float shown as a 0..1 slider.

    4.0: NodeTree.interface.new_socket(name, in_out=, socket_type=) takes only base socket types,
    so a factor is a NodeSocketFloat with subtype "FACTOR" (3.x: the type NodeSocketFloatFactor).
    """
    if at_least(4):
        s = group.interface.new_socket(name, in_out=in_out, socket_type=socket_type)
        if factor:
            s.subtype = "FACTOR"
        return s
    sockets = group.inputs if in_out == "INPUT" else group.outputs
    if factor and socket_type == "NodeSocketFloat":
        socket_type = "NodeSocketFloatFactor"
    return sockets.new(socket_type, name)


# --- the Principled BSDF ---------------------------------------------------------------------

# 4.0 rebuilt the Principled BSDF (OpenPBR-like layers): inputs were renamed and some merged.
# The addon reads only what decides which specular lobes a material needs.
_PRINCIPLED_3 = {"specular": "Specular", "metallic": "Metallic", "roughness": "Roughness",
                 "transmission": "Transmission", "coat": "Clearcoat",
                 "coat_roughness": "Clearcoat Roughness"}
_PRINCIPLED_4 = {"specular": "Specular IOR Level", "metallic": "Metallic",
                 "roughness": "Roughness", "transmission": "Transmission Weight",
                 "coat": "Coat Weight", "coat_roughness": "Coat Roughness"}


def principled_socket_name(key):
    """The input name of a Principled BSDF for a key of _PRINCIPLED_3 in this version."""
    return (_PRINCIPLED_4 if at_least(4) else _PRINCIPLED_3)[key]


def principled_input(node, key):
    """The socket's value, or None where it is linked (a texture decides it per pixel)."""
    s = node.inputs[principled_socket_name(key)]
    if s.is_linked:
        return None
    return float(s.default_value)


# --- lights ----------------------------------------------------------------------------------

def set_light_shadow(light, on):
    """Whether the lamp casts shadows in Cycles and EEVEE.

    3.x has two flags: light.cycles.cast_shadow (Cycles) and light.use_shadow (EEVEE). 4.0 merged
    them into light.use_shadow for both engines (the Cycles one is gone).
    """
    light.use_shadow = bool(on)
    if not at_least(4):
        light.cycles.cast_shadow = bool(on)


def light_shadow(light):
    if at_least(4):
        return bool(light.use_shadow)
    return bool(light.cycles.cast_shadow)


def set_light_exposure_neutral(light):
    """The lamp emits energy * colour and nothing else.

    4.5 added Light.exposure (strength = energy * 2^exposure) and a colour temperature
    (use_temperature, which tints the colour); the lamp's energy and colour are set as E_sun,
    so the exposure must be 0 and the temperature off (a reused lamp may carry either).
    """
    if at_least(4, 5):
        light.exposure = 0.0
        light.use_temperature = False


def light_scale(light):
    """The factor by which the lamp's emission exceeds energy * colour (4.5+: 2^exposure)."""
    if at_least(4, 5):
        return 2.0 ** float(light.exposure)
    return 1.0


# --- render engines and output ---------------------------------------------------------------

def eevee_engine():
    """The identifier of EEVEE in RenderSettings.engine.

    4.2 replaced EEVEE (Legacy) with EEVEE Next under the id BLENDER_EEVEE_NEXT; 5.0 renamed it
    back to BLENDER_EEVEE.
    """
    return "BLENDER_EEVEE_NEXT" if at_least(4, 2) and not at_least(5) else "BLENDER_EEVEE"


def has_world_sun_extraction():
    """EEVEE Next (4.2+) turns the brightest part of the world into a sun lamp of its own
    (World.sun_threshold, sun_angle, use_sun_shadow); EEVEE Legacy (3.x) has no such step."""
    return at_least(4, 2)


def set_exr_multilayer(image_settings):
    """Write renders as multilayer float EXR (every pass, one file).

    5.0 split the output kind into image_settings.media_type: OPEN_EXR_MULTILAYER is in the
    file_format enum only while media_type is MULTI_LAYER_IMAGE.
    """
    if at_least(5):
        image_settings.media_type = "MULTI_LAYER_IMAGE"
    image_settings.file_format = "OPEN_EXR_MULTILAYER"
