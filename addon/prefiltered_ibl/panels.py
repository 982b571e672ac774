"""The World properties panel and its sub-panels: Source, Sun, Maps, Scene.

Blender's own layout: properties label-left (use_property_split), read-outs as a label pair
in the same split, lines short enough for the editor's default width (LINE characters; the
UI test measures them in pixels), words an artist uses (Diffuse, Glossy with its roughness).
"""
import math

import bpy

from . import lobes as lobes_mod
from . import native
from . import operators
from . import rotation
from . import scene_setup
from . import world_source

# Characters a line may hold at the Properties editor's default width (factory startup)
LINE = 40
SPLIT = 0.4  # Blender's property split: label column of 40%


def _deg(x):
    return math.degrees(x)


def _wrap(text, width=LINE):
    words, lines, line = str(text).split(), [], ""
    for w in words:
        while len(w) > width:  # a path or a long word: cut it
            if line:
                lines.append(line)
                line = ""
            lines.append(w[:width])
            w = w[width:]
        if line and len(line) + 1 + len(w) > width:
            lines.append(line)
            line = w
        else:
            line = (line + " " + w).strip()
    if line:
        lines.append(line)
    return lines or [""]


def _readout(layout, key, value, icon="NONE"):
    """A label pair in the property split: key right-aligned on the left, value on the right."""
    row = layout.split(factor=SPLIT)
    left = row.row()
    left.alignment = "RIGHT"
    left.label(text=key)
    row.label(text=value, icon=icon)


def _split(layout):
    """A panel's layout in Blender's property split (labels left, no decorators)."""
    layout.use_property_split = True
    layout.use_property_decorate = False
    return layout


def _settings(context):
    return context.world.prefiltered_ibl


def _percent(x):
    return "%.2f%%" % (100.0 * x) if x < 0.1 else "%.1f%%" % (100.0 * x)


class _Base:
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "world"

    @classmethod
    def poll(cls, context):
        return getattr(context, "world", None) is not None

    def split_layout(self):
        """The panel's layout in Blender's property split (labels left, no decorators)."""
        layout = _split(self.layout)
        return layout


class PREFILTEREDIBL_PT_world(_Base, bpy.types.Panel):
    bl_idname = "PREFILTEREDIBL_PT_world"
    bl_label = "Prefiltered IBL"

    def draw(self, context):
        layout = _split(self.layout)
        world = context.world
        settings = world.prefiltered_ibl

        ok, text = operators.library_status()
        if not ok:
            box = layout.box()
            box.alert = True
            box.label(text="Native library unavailable", icon="ERROR")
            for line in _wrap(text):
                box.label(text=line)
            box.operator("prefiltered_ibl.reload_library", icon="FILE_REFRESH")

        if not bpy.data.filepath:
            col = layout.column()
            col.label(text="Save the .blend first:", icon="INFO")
            col.label(text="the maps are written beside it")

        layout.prop(settings, "source", expand=True)
        if settings.source == "FILE":
            layout.prop(settings, "filepath")
        else:
            try:
                src = scene_setup.discover(world)
                _readout(layout, "Image", src["image"]["name"], "IMAGE_DATA")
                if src["image"].get("packed"):
                    _readout(layout, "", "packed: unpacked at Analyze")
                n_stages = len([s for s in src["stages"] if s["kind"] != "tex_mapping"])
                if n_stages:
                    _readout(layout, "Rotation", "%d node(s) before it" % n_stages)
                for w in src["warnings"]:
                    col = layout.column()
                    for i, line in enumerate(_wrap(w)):
                        col.label(text=line, icon="ERROR" if i == 0 else "BLANK1")
            except Exception as e:  # the panel never raises: it says what is wrong
                col = layout.column()
                col.alert = True
                for i, line in enumerate(_wrap(str(e))):
                    col.label(text=line, icon="ERROR" if i == 0 else "BLANK1")

        job = operators.running_job()
        if job is not None:
            row = layout.row()
            row.label(text="%s %.0f%%" % (operators._running["label"], 100 * job.fraction), icon="TIME")
            row.operator("prefiltered_ibl.cancel", icon="CANCEL")

        if settings.last_error:
            col = layout.column()
            col.alert = True
            for i, line in enumerate(_wrap(settings.last_error)):
                col.label(text=line, icon="ERROR" if i == 0 else "BLANK1")
        elif settings.last_message:
            col = layout.column()
            for i, line in enumerate(_wrap(settings.last_message)):
                col.label(text=line, icon="INFO" if i == 0 else "BLANK1")


class PREFILTEREDIBL_PT_sun(_Base, bpy.types.Panel):
    bl_idname = "PREFILTEREDIBL_PT_sun"
    bl_label = "Sun"
    bl_parent_id = "PREFILTEREDIBL_PT_world"

    def draw(self, context):
        layout = _split(self.layout)
        world = context.world
        settings = world.prefiltered_ibl
        layout.prop(settings, "force_sun")
        row = layout.row()
        row.active = not settings.force_sun
        row.prop(settings, "min_share")
        layout.operator("prefiltered_ibl.analyze", icon="LIGHT_SUN")
        a = settings.analysis()
        if a is None:
            return
        if a.get("has_sun"):
            d = a.get("world_direction", a["direction"])
            try:  # live: the world's rotation as it is now
                d = rotation.map_to_world(scene_setup.discover(world)["stages"], a["direction"])
            except Exception:
                pass
            _readout(layout, "Sun", "%s of the light" % _percent(a["share"]), "CHECKMARK")
            _readout(layout, "Azimuth", "%.1f°" % _deg(math.atan2(d[1], d[0])))
            _readout(layout, "Elevation", "%.1f°" % _deg(math.asin(max(-1.0, min(1.0, d[2])))))
            _readout(layout, "Size", "%.2f° across" % _deg(2 * a["half_angle"]))
            e = [x * a.get("strength", 1.0) for x in a["irradiance"]]
            _readout(layout, "Irradiance", "%.3g W/m²" % max(e))
        else:
            _readout(layout, "Sun", "none found", "X")
            if a.get("reason"):
                col = layout.column()
                for line in _wrap(a["reason"]):
                    col.label(text=line)
        img = bpy.data.images.get(settings.preview_image) if settings.preview_image else None
        if img is not None and img.preview is not None:
            layout.template_icon(icon_value=img.preview.icon_id, scale=8.0)


def lobe_label(name):
    try:
        return lobes_mod.artist_name(name)
    except native.NativeLibraryError:
        return name


class PREFILTEREDIBL_PT_maps(_Base, bpy.types.Panel):
    bl_idname = "PREFILTEREDIBL_PT_maps"
    bl_label = "Maps"
    bl_parent_id = "PREFILTEREDIBL_PT_world"

    def draw(self, context):
        layout = _split(self.layout)
        settings = _settings(context)
        layout.prop(settings, "include_scene_lobes")
        layout.prop(settings, "extra_roughness")
        layout.prop(settings, "principled_maps")
        layout.prop(settings, "tolerance")
        layout.prop(settings, "check_accuracy")
        try:
            needed = operators._needed_lobes(context.scene, settings)
            names = [lobes_mod.lobe_name(l) for l in needed]
            _readout(layout, "Needed", "%d map(s)" % len([n for n in names if n != "mirror"]))
        except ValueError as e:
            layout.label(text=str(e)[:LINE], icon="ERROR")
            names = []
        except native.NativeLibraryError:
            # The lobes come from the core; without the library the operators report why.
            layout.label(text="Needs the native library", icon="ERROR")
            names = []
        p = settings.prefilter_result()
        errors = (p or {}).get("errors", {})
        for name in names:
            if name == "mirror":
                _readout(layout, "Mirror", "the map itself")
                continue
            err = errors.get(name)
            if err is None or err.get("value") is None:
                value = "not made yet"
            else:
                value = "%s %s" % (_percent(err["value"]), "measured" if err.get("measured") else "estimated")
            _readout(layout, lobe_label(name), value)
        layout.operator("prefiltered_ibl.prefilter", icon="IMAGE_RGB")
        if p is not None:
            _readout(layout, "Last run", "%d made, %d reused" % (len(p["made"]), len(p["reused"])))


class PREFILTEREDIBL_PT_scene(_Base, bpy.types.Panel):
    bl_idname = "PREFILTEREDIBL_PT_scene"
    bl_label = "Scene"
    bl_parent_id = "PREFILTEREDIBL_PT_world"

    def draw(self, context):
        layout = _split(self.layout)
        settings = _settings(context)
        col = layout.column()
        col.prop(settings, "exposure")
        col.prop(settings, "sun_balance", slider=True)
        col = layout.column()
        col.prop(settings, "ground_height")
        col.prop(settings, "show_floor_overlay")
        col.prop(settings, "sun_in_background")
        row = layout.row()
        row.operator("prefiltered_ibl.apply", icon="CHECKMARK")
        row.operator("prefiltered_ibl.restore", icon="LOOP_BACK")
        applied = settings.applied()
        if applied and "lamp" in applied and not applied["lamp"].get("live_rotation", True):
            layout.label(text="Lamp not linked live: Apply again", icon="ERROR")


CLASSES = (PREFILTEREDIBL_PT_world, PREFILTEREDIBL_PT_sun, PREFILTEREDIBL_PT_maps, PREFILTEREDIBL_PT_scene)


def register():
    for c in CLASSES:
        bpy.utils.register_class(c)


def unregister():
    for c in reversed(CLASSES):
        bpy.utils.unregister_class(c)
