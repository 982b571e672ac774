"""The World properties panel: Source, Analyze, Prefilter, Apply."""
import math

import bpy

from . import lobes as lobes_mod
from . import native
from . import operators
from . import scene_setup
from . import world_source


def _deg(x):
    return math.degrees(x)


class PREFILTEREDIBL_PT_world(bpy.types.Panel):
    bl_idname = "PREFILTEREDIBL_PT_world"
    bl_label = "Prefiltered IBL"
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "world"

    @classmethod
    def poll(cls, context):
        return getattr(context, "world", None) is not None

    def draw(self, context):
        layout = self.layout
        world = context.world
        settings = world.prefiltered_ibl

        ok, text = operators.library_status()
        if not ok:
            box = layout.box()
            box.alert = True
            box.label(text="Native library unavailable", icon="ERROR")
            for line in _wrap(text, 60):
                box.label(text=line)
            box.operator("prefiltered_ibl.reload_library", icon="FILE_REFRESH")

        if not bpy.data.filepath:
            layout.label(text="Save the .blend first: maps are written beside it", icon="INFO")

        # Source
        col = layout.column()
        col.row().prop(settings, "source", expand=True)
        if settings.source == "FILE":
            col.prop(settings, "filepath")
        else:
            try:
                src = scene_setup.discover(world)
                col.label(text="%s (%s)" % (src["image"]["name"], src["env_node"]), icon="IMAGE_DATA")
                n_stages = len([s for s in src["stages"] if s["kind"] != "tex_mapping"])
                if n_stages:
                    col.label(text="%d rotation node(s) before it" % n_stages, icon="ORIENTATION_GIMBAL")
                for w in src["warnings"]:
                    col.label(text=w, icon="ERROR")
            except world_source.SourceError as e:
                col.alert = True
                col.label(text=str(e), icon="ERROR")

        job = operators.running_job()
        if job is not None:
            row = layout.row()
            row.label(text="%s: %.0f%%" % (operators._running["label"], 100 * job.fraction), icon="TIME")
            row.operator("prefiltered_ibl.cancel", icon="CANCEL")

        # Analyze
        box = layout.box()
        box.operator("prefiltered_ibl.analyze", icon="LIGHT_SUN")
        a = settings.analysis()
        if a is not None:
            if a.get("has_sun"):
                d = a.get("world_direction", a["direction"])
                box.label(text="Dominant light: yes (%.0f%% of the light)" % (100 * a["share"]), icon="CHECKMARK")
                box.label(text="Direction: azimuth %.1f°, elevation %.1f°" % (
                    _deg(math.atan2(d[1], d[0])), _deg(math.asin(max(-1.0, min(1.0, d[2]))))))
                box.label(text="Size: %.2f° across" % _deg(2 * a["half_angle"]))
                e = [x * a.get("strength", 1.0) for x in a["irradiance"]]
                box.label(text="E sun: %.3g, %.3g, %.3g W/m²" % tuple(e))
            else:
                box.label(text="Dominant light: none", icon="X")
                if a.get("reason"):
                    for line in _wrap(a["reason"], 60):
                        box.label(text=line)

        # Prefilter
        box = layout.box()
        box.prop(settings, "include_scene_lobes")
        box.prop(settings, "extra_roughness")
        box.prop(settings, "tolerance")
        try:
            needed = operators._needed_lobes(context.scene, settings)
            box.label(text="Lobes: " + ", ".join(lobes_mod.lobe_name(l) for l in needed))
        except ValueError as e:
            box.label(text=str(e), icon="ERROR")
        except native.NativeLibraryError:
            # The lobes come from the core; without the library the operators report why.
            box.label(text="Lobes: need the native library", icon="ERROR")
        box.operator("prefiltered_ibl.prefilter", icon="IMAGE_RGB")
        p = settings.prefilter_result()
        if p is not None:
            box.label(text="%d maps (%d made, %d reused)" % (len(p["maps"]), len(p["made"]), len(p["reused"])))

        # Apply
        box = layout.box()
        box.prop(settings, "ground_height")
        box.prop(settings, "show_floor_overlay")
        box.prop(settings, "sun_in_background")
        row = box.row()
        row.operator("prefiltered_ibl.apply", icon="CHECKMARK")
        row.operator("prefiltered_ibl.restore", icon="LOOP_BACK")

        if settings.last_error:
            col = layout.column()
            col.alert = True
            for line in _wrap(settings.last_error, 60):
                col.label(text=line)
        elif settings.last_message:
            for line in _wrap(settings.last_message, 60):
                layout.label(text=line)


def _wrap(text, width):
    words, lines, line = str(text).split(), [], ""
    for w in words:
        if line and len(line) + 1 + len(w) > width:
            lines.append(line)
            line = w
        else:
            line = (line + " " + w).strip()
    if line:
        lines.append(line)
    return lines or [""]


CLASSES = (PREFILTEREDIBL_PT_world,)


def register():
    for c in CLASSES:
        bpy.utils.register_class(c)


def unregister():
    for c in reversed(CLASSES):
        bpy.utils.unregister_class(c)
