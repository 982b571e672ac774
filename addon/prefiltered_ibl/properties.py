"""The addon's settings and results, stored per World (bpy.types.World.prefiltered_ibl)."""
import json

import bpy
from bpy.props import (BoolProperty, EnumProperty, FloatProperty, FloatVectorProperty,
                       PointerProperty, StringProperty)


def _ground_height_changed(self, context):
    from . import scene_setup
    scene_setup.set_ground_height(self.ground_height)


def _overlay_changed(self, context):
    from . import scene_setup
    scene_setup.set_overlay_visible(self.show_floor_overlay)


def _levels_changed(self, context):
    from . import scene_setup
    scene_setup.apply_levels(self.id_data)


class PrefilteredIBLWorldSettings(bpy.types.PropertyGroup):
    source: EnumProperty(
        name="Source",
        items=[("WORLD", "World Texture", "The image of the world's Environment Texture, with its "
                "own rotation and any Mapping node before it"),
               ("FILE", "File", "An HDR or EXR panorama file (Apply puts it in the world)")],
        default="WORLD")
    filepath: StringProperty(name="Map File", subtype="FILE_PATH",
                             description="Equirectangular .hdr or .exr panorama (2:1)")
    tolerance: FloatProperty(name="Tolerance", default=0.005, min=1e-4, max=0.1, precision=4,
                             description="Largest prefilter error as a fraction of the peak")
    check_accuracy: BoolProperty(
        name="Check Accuracy", default=True,
        description="Measure each map's error against the exact sum at probe directions (slower); "
                    "off, the panel shows the error model's estimate")
    force_sun: BoolProperty(
        name="Force a Sun", default=False,
        description="Split off the brightest compact light even when it carries less than the "
                    "detection threshold's share of the light")
    min_share: FloatProperty(
        name="Threshold", default=0.2, min=0.0, max=1.0, subtype="FACTOR",
        description="Least share of the light at its own normal for a light to count as the "
                    "dominant one (the analysis's decision)")
    exposure: FloatProperty(
        name="Exposure", default=0.0, soft_min=-10.0, soft_max=10.0, min=-30.0, max=30.0,
        update=_levels_changed, description="Scales the sky and the sun by 2^exposure (stops)")
    sun_balance: FloatProperty(
        name="Sun/Sky Balance", default=0.0, min=-0.99, max=0.99, subtype="FACTOR",
        update=_levels_changed,
        description="Moves light from the sky to the sun (right) or from the sun to the sky (left); "
                    "the total is kept")
    include_scene_lobes: BoolProperty(
        name="Lobes From Materials", default=True,
        description="Make the Phong maps for the roughness of the scene's Principled BSDFs")
    principled_maps: BoolProperty(
        name="Principled (GGX) Maps", default=False,
        description="Also make GGX maps (the split sum of the Principled BSDF's specular, on a 0.05 grid of "
                    "the same roughness values) and the directional-albedo table, and build the "
                    "\"Prefiltered IBL (Principled)\" node group at Apply")
    extra_roughness: StringProperty(
        name="Extra Roughness", default="0.5",
        description="Comma-separated roughness values to make maps for as well")
    sun_in_background: BoolProperty(
        name="Sun in Background", default=True,
        description="Camera rays see the original map, sun disk included; every other ray sees "
                    "the residual and the Sun lamp (takes effect at Apply)")
    ground_height: FloatProperty(name="Ground Height", default=0.0, unit="LENGTH",
                                 update=_ground_height_changed,
                                 description="Height of the shadow-catcher ground plane")
    show_floor_overlay: BoolProperty(name="Floor Overlay", default=True, update=_overlay_changed,
                                     description="Show a grid at the ground's height in the viewport")

    # Results (written by the operators)
    analyzed: BoolProperty(default=False)
    analysis_json: StringProperty(default="", description="The last analysis, as JSON")
    prefilter_json: StringProperty(default="", description="The last prefilter result, as JSON")
    sun_world_direction: FloatVectorProperty(size=3, default=(0.0, 0.0, 1.0))
    original_image: StringProperty(default="")
    residual_image: StringProperty(default="")
    applied_json: StringProperty(default="", description="What Apply made and set, as JSON")
    preview_image: StringProperty(default="")
    last_message: StringProperty(default="")
    last_error: StringProperty(default="")

    def analysis(self):
        try:
            return json.loads(self.analysis_json) if self.analysis_json else None
        except ValueError:
            return None

    def applied(self):
        try:
            return json.loads(self.applied_json) if self.applied_json else None
        except ValueError:
            return None

    def prefilter_result(self):
        try:
            return json.loads(self.prefilter_json) if self.prefilter_json else None
        except ValueError:
            return None


CLASSES = (PrefilteredIBLWorldSettings,)


def register():
    for c in CLASSES:
        bpy.utils.register_class(c)
    bpy.types.World.prefiltered_ibl = PointerProperty(type=PrefilteredIBLWorldSettings)


def unregister():
    del bpy.types.World.prefiltered_ibl
    for c in reversed(CLASSES):
        bpy.utils.unregister_class(c)
