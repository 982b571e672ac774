"""The addon's bpy-free pipeline with the real native library, in plain Python (label `addon`).

    IBL_C_LIBRARY=build/plugin/libibl_c.so /usr/bin/python3 test_pipeline_native.py ADDON_DIR MAP OUT

Analyze and Prefilter a real map through pipeline.py and native.py exactly as the operators
do, without Blender: the residual and the maps are written, a second run reuses them (content
hash), a changed tolerance makes only what it must, and the sun direction goes through the
rotation module to the lamp and back.
"""
import json
import math
import os
import shutil
import sys
import time

sys.dont_write_bytecode = True


def main():
    addon_dir, map_path, out = sys.argv[1:4]
    sys.path.insert(0, os.path.abspath(addon_dir))
    from prefiltered_ibl import lobes, manifest, native, pipeline, rotation
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    failures = []
    count = [0]

    def check(name, ok, detail=""):
        count[0] += 1
        print("%s  %s  %s" % ("PASS" if ok else "FAIL", name, detail))
        if not ok:
            failures.append(name)

    lib = native.load()
    check("library loads", lib.version_number > 0, "%s from %s" % (lib.version, lib.path))
    folder = os.path.join(out, "maps")
    t = time.monotonic()
    a = pipeline.analyze(lib, map_path, folder)
    check("analyze: sun found and residual written", a["has_sun"] and os.path.isfile(a["residual"]),
          "share %.3f, half-angle %.3f deg, %.2f s" % (a["share"], math.degrees(a["half_angle"]),
                                                      time.monotonic() - t))
    power = [i - r for i, r in zip(a["input_power"], a["residual_power"])]
    check("analyze: input power = residual + sun (per channel)",
          all(abs(p - e) / e < 1e-3 for p, e in zip(power, a["irradiance"])),
          "input - residual = %s, E_sun = %s" % (["%.4g" % p for p in power], ["%.4g" % e for e in a["irradiance"]]))
    b = pipeline.analyze(lib, map_path, folder)
    check("analyze again: cached by content hash", b["cached"] and b["direction"] == a["direction"])

    wanted = lobes.lobes_for_roughnesses([0.3, 0.5, 0.02])
    check("lobes for roughness 0.3, 0.5, 0.02", wanted == ["diffuse", 4.0, 64.0, "mirror"], str(wanted))
    progress = []
    r = pipeline.prefilter(lib, map_path, folder, wanted, 0.01, lambda f: progress.append(f) or True)
    check("prefilter: maps made", sorted(r["made"]) == ["diffuse", "phong_4", "phong_64"], str(r["made"]))
    check("prefilter: progress reported and monotone", len(progress) > 1 and progress == sorted(progress),
          "%d calls, last %.3f" % (len(progress), progress[-1] if progress else -1))
    m = manifest.read(folder)
    check("manifest: source hash is the file's", manifest.source_hash(m) == lib.file_content_hash(map_path))
    r2 = pipeline.prefilter(lib, map_path, folder, wanted, 0.01)
    check("prefilter again: everything reused", r2["made"] == [] and len(r2["reused"]) == 3)
    r3 = pipeline.prefilter(lib, map_path, folder, ["diffuse", 4.0, 16.0], 0.01)
    check("prefilter with one new lobe: only it is made", r3["made"] == ["phong_16"], str(r3["made"]))
    m = manifest.read(folder)
    check("manifest: merged", sorted(e["file"] for e in m["maps"]) ==
          ["diffuse.exr", "phong_16.exr", "phong_4.exr", "phong_64.exr"], json.dumps([e["file"] for e in m["maps"]]))
    check("no temporary files left", not [f for f in os.listdir(folder) if f.startswith(".")], str(os.listdir(folder)))

    # cancel from the progress callback: nothing is left behind
    before = sorted(os.listdir(folder))
    try:
        pipeline.prefilter(lib, map_path, folder, ["diffuse", 256.0], 0.001, lambda f: False)
        check("cancel raises Cancelled", False)
    except native.Cancelled:
        check("cancel raises Cancelled", True)
    check("cancel leaves the folder as it was", sorted(os.listdir(folder)) == before)

    stages = [{"kind": "mapping", "type": "POINT", "rotation": (0.3, -0.2, 1.9)},
              {"kind": "tex_mapping", "type": "POINT", "rotation": (0.0, 0.0, 0.4)}]
    d = rotation.map_to_world(stages, a["direction"])
    e = rotation.sun_lamp_euler(d)
    back = rotation.world_to_map(stages, rotation.lamp_direction(e))
    err = math.degrees(rotation.angle_between(back, a["direction"]))
    check("lamp direction through a rotated mapping and back", err < 1e-6, "%.2e deg" % err)
    print("%d passed, %d failed" % (count[0] - len(failures), len(failures)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
