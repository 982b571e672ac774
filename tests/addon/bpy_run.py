"""Runs a Blender script under the bpy module (a PyPI wheel) as the Blender binary would run it.

    VENV/bin/python bpy_run.py BLEND_OR_- SCRIPT -- ARGS...

is `blender -b --factory-startup [BLEND] --python-exit-code 1 --python SCRIPT -- ARGS...`: the
caller points BLENDER_USER_CONFIG, BLENDER_USER_SCRIPTS and BLENDER_USER_EXTENSIONS at fresh
folders, so nothing of the user's own Blender is read; an exception exits non-zero.
"""
import runpy
import sys

import bpy

blend, script = sys.argv[1], sys.argv[2]
if blend != "-":
    bpy.ops.wm.open_mainfile(filepath=blend)
sys.argv = [script] + sys.argv[3:]
runpy.run_path(script, run_name="__main__")
