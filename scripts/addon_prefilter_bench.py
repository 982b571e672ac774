"""Times the addon's Prefilter button in headless Blender (issue 16: "Addon Prefilter on
sunrise.exr with the check: <= 1.5 s").

    VENV/bin/python tests/addon/bpy_run.py - scripts/addon_prefilter_bench.py -- ZIP MAP OUT.json [RUNS]

or `blender -b --factory-startup --python scripts/addon_prefilter_bench.py -- ZIP MAP OUT.json`.
Point BLENDER_USER_CONFIG, BLENDER_USER_SCRIPTS and BLENDER_USER_EXTENSIONS at fresh
folders (scripts/bench.sh does), so nothing of a user's Blender is read or changed.

Installs the addon zip, saves a .blend with the map as its world (Map File source), asks for
the roughness of each of the addon's seven Phong levels (so Prefilter makes diffuse and all
seven), and runs bpy.ops.prefiltered_ibl.prefilter() as the button does in background mode
(the same work, run synchronously), with and without the accuracy check, each RUNS times
on an empty maps folder. Writes OUT.json: the median and every run's wall time, and the
maps' own time from the folder's manifest.
"""
import json
import os
import shutil
import statistics
import sys
import tempfile
import time

import bpy

ADDON = "prefiltered_ibl"
REPO = "user_default"


def main():
    args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else sys.argv[1:]
    zip_path, map_path, out_json = args[:3]
    runs = int(args[3]) if len(args) > 3 else 3
    if bpy.app.version >= (4, 2, 0):
        res = bpy.ops.extensions.package_install_files(filepath=zip_path, repo=REPO, enable_on_install=True)
        package = "bl_ext.%s.%s" % (REPO, ADDON)
    else:
        import addon_utils
        bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
        res = addon_utils.enable(ADDON, default_set=True, handle_error=None) and {"FINISHED"}
        package = ADDON
    if res != {"FINISHED"} or not hasattr(bpy.types.World, "prefiltered_ibl"):
        raise RuntimeError("the addon did not install from %s" % zip_path)
    lobes = sys.modules[package + ".lobes"]
    work = tempfile.mkdtemp(prefix="ibl-addon-bench-")
    blend = os.path.join(work, "bench.blend")
    world = bpy.data.worlds.new("bench")
    bpy.context.scene.world = world
    st = world.prefiltered_ibl
    st.source = "FILE"
    st.filepath = map_path
    st.include_scene_lobes = False
    st.extra_roughness = ",".join("%.6f" % lobes.exponent_to_roughness(n) for n in lobes.exponents())
    bpy.ops.wm.save_as_mainfile(filepath=blend)
    result = {"blender": bpy.app.version_string, "map": map_path, "runs": runs}
    try:
        for check in (True, False):
            st.check_accuracy = check
            times, maps_seconds, made = [], [], 0
            for _ in range(runs):
                for name in os.listdir(work):
                    p = os.path.join(work, name)
                    if os.path.isdir(p):
                        shutil.rmtree(p)
                t0 = time.monotonic()
                r = bpy.ops.prefiltered_ibl.prefilter()
                times.append(time.monotonic() - t0)
                if r != {"FINISHED"}:
                    raise RuntimeError("Prefilter: %s (%s)" % (r, st.last_error))
                info = json.loads(st.prefilter_json)
                made = len(info["made"])
                folder = os.path.dirname(next(iter(bpy.path.abspath(v) for v in info["maps"].values())))
                with open(os.path.join(folder, "manifest.json")) as f:
                    manifest = json.load(f)
                maps_seconds.append(sum(m["seconds"] for m in manifest["maps"]))
            key = "check" if check else "no_check"
            result[key] = {"median_s": statistics.median(times), "runs_s": times,
                           "maps_s": statistics.median(maps_seconds), "maps_made": made}
            print("addon Prefilter (%s, %s): %.2f s median of %s; maps %.2f s; %d maps"
                  % (bpy.app.version_string, key, result[key]["median_s"],
                     ", ".join("%.2f" % t for t in times), result[key]["maps_s"], made), flush=True)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    with open(out_json, "w") as f:
        json.dump(result, f, indent=2)


main()
