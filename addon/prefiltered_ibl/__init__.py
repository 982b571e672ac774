"""Prefiltered IBL: lights a Blender scene from an HDR panorama (World properties panel).

Analyze finds the dominant light (the sun), Prefilter makes diffuse and Phong maps for the
lobes the scene's materials use, Apply sets up the residual world, a Sun lamp, a shadow-catcher
ground plane and the "Prefiltered IBL" node group. The work is done by the native library
lib/libibl_c.so through native.py; the logic modules (lobes, rotation, world_source, paths,
manifest, pipeline, jobs) do not import bpy and are tested in plain Python.
"""

bl_info = {
    "name": "Prefiltered IBL",
    "author": "ibl project",
    "version": (0, 2, 0),
    "blender": (3, 4, 0),
    "location": "Properties > World > Prefiltered IBL",
    "description": "Sun lamp, residual world, shadow catcher and noise-free prefiltered lighting from an HDRI",
    "doc_url": "",
    "category": "Lighting",
}

try:
    import bpy  # noqa: F401
except ImportError:  # plain Python: only the bpy-free modules are used
    bpy = None


def register():
    from . import operators, panels, properties
    properties.register()
    operators.register()
    panels.register()


def unregister():
    from . import operators, panels, properties
    panels.unregister()
    operators.unregister()
    properties.unregister()
