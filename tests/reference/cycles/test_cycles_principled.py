"""`ibl render`'s Principled materials against Cycles' Principled BSDF, sphere by sphere.

    /usr/bin/python3 test_cycles_principled.py --ibl build/cli/ibl --examples examples \\
        --bpy ~/.cache/prefiltered-ibl/bpy-4.5.17/bin/python --expect-version 4.5.17 \\
        --cache-dir ~/.cache/prefiltered-ibl/cycles-principled --out build/.../cycles_principled

examples/principled_spheres.json (dielectric and metal spheres of roughness 0.1, 0.3, 0.6, 1)
under sunrise.exr and studio.exr, at 320x180 without the floor: `ibl export-blender` writes the
scene for Cycles, which the bpy wheel of --expect-version renders (the tracer models 4.x's
Principled BSDF: render/principled.h) at two seeds of --samples / 2 each, cached under
--cache-dir by a hash of the script, the map, the arguments and the version. The truth is
their mean, and half their difference is Cycles' own noise. `ibl render` renders the same
scene at 16 samples with secondary rays (Cycles has the light between the spheres) and
without. Per sphere, over its eroded interior: the mean |L - L_cycles| / mean L_cycles where
n.v > 0.2 (the issue's measure), and the same by n.v bins of 0.1, written to results.json.
The pixels showing the sun's highlight (over 8x the region's median) are reported apart: on
a smooth metal one pixel holds the sun's whole image, and where a neighbouring sphere's edge
cuts it, the split-off sun's disk (its fitted size) and the map's own sun are cut
differently. A sphere passes when its error with secondary rays, without those pixels, is
within its limit (LIMITS) plus Cycles' noise.
"""
import argparse
import json
import os
import subprocess
import sys
import time

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import numpy as np  # noqa: E402

import cycles_common as cc  # noqa: E402

WIDTH, HEIGHT = 320, 180
SAMPLES = 1024
OUR_SAMPLES = 16
NV_MIN = 0.2
SUN_FACTOR = 8.0
# By metallic and roughness, on the secondary-ray render without the sun's pixels (docs/ggx.md
# has the table these guard): what was measured with about a quarter more. The dielectrics
# are within the issue's 2% where Cycles' noise allows; the metals are not (the split sum's
# error grows as the lobe narrows and the light gets harder, studio's softboxes above all),
# and their limits only guard against regressions.
LIMITS = {
    "sunrise": {(0, 0.1): 0.04, (0, 0.3): 0.04, (0, 0.6): 0.04, (0, 1.0): 0.04,
                (1, 0.1): 0.05, (1, 0.3): 0.10, (1, 0.6): 0.06, (1, 1.0): 0.05},
    "studio": {(0, 0.1): 0.04, (0, 0.3): 0.045, (0, 0.6): 0.04, (0, 1.0): 0.04,
               (1, 0.1): 0.26, (1, 0.3): 0.28, (1, 0.6): 0.25, (1, 1.0): 0.20},
}


def errors(got, truth, mask, nv):
    """(mean |dL| / mean L where n.v > NV_MIN, the signed mean dL / mean L there,
    [per n.v bin of 0.1: (pixels, error or None)])."""
    lg, lt = cc.luminance(got), cc.luminance(truth)
    m = mask & (nv > NV_MIN)
    main = float(np.abs(lg[m] - lt[m]).mean() / lt[m].mean()) if m.any() else float("nan")
    signed = float((lg[m] - lt[m]).mean() / lt[m].mean()) if m.any() else float("nan")
    bins = []
    for b in range(10):
        mb = mask & (nv >= b / 10) & (nv < (b + 1) / 10 + (1e-9 if b == 9 else 0))
        err = float(np.abs(lg[mb] - lt[mb]).mean() / lt[mb].mean()) if mb.sum() >= 4 else None
        bins.append((int(mb.sum()), err))
    return main, signed, bins


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ibl", required=True)
    ap.add_argument("--examples", required=True)
    ap.add_argument("--bpy", required=True, help="the bpy wheel's Python")
    ap.add_argument("--expect-version", required=True)
    ap.add_argument("--cache-dir", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--samples", type=int, default=SAMPLES)
    args = ap.parse_args()
    out = os.path.abspath(args.out)
    os.makedirs(out, exist_ok=True)
    if not os.path.isfile(args.bpy):
        print(f"FAIL: {args.bpy} is missing (scripts/install-deps.sh makes it)")
        return 2
    env = dict(os.environ)
    for var in ("BLENDER_USER_CONFIG", "BLENDER_USER_SCRIPTS", "BLENDER_USER_EXTENSIONS"):
        env[var] = os.path.join(out, "user", var.lower())
    got = subprocess.run([args.bpy, "-c", "import bpy; print(bpy.app.version_string.split()[0])"],
                         capture_output=True, text=True, env=env, timeout=120).stdout.strip()
    if got != args.expect_version:
        print(f"FAIL: {args.bpy} reports Blender {got!r}, expected {args.expect_version}")
        return 2
    with open(os.path.join(args.examples, "principled_spheres.json")) as f:
        example = json.load(f)
    materials = example["materials"]
    failures, results = [], {}
    t0 = time.monotonic()
    for label in ("sunrise", "studio"):
        map_path = os.path.join(cc.MAPS_DIR, label + ".exr")
        if not os.path.exists(map_path):
            print(f"FAIL: {map_path} is missing (Debian's blender-data)")
            return 2
        scene = json.loads(json.dumps(example))
        scene["environment"]["map"] = map_path
        scene["camera"]["width"], scene["camera"]["height"] = WIDTH, HEIGHT
        scene["floor"]["enabled"] = False
        scene["render"]["samples"] = OUR_SAMPLES
        paths = {}
        for variant, secondary in (("plain", False), ("secondary", True)):
            scene["render"]["secondary_rays"] = secondary
            paths[variant] = os.path.join(out, f"{label}_{variant}.json")
            with open(paths[variant], "w") as f:
                json.dump(scene, f, indent=1)
        script = os.path.join(out, f"{label}.py")
        cc.export_script(args.ibl, paths["plain"], script, args.samples // 2, WIDTH, HEIGHT)
        seeds = []
        for seed in (1, 2):
            exr, wall, _, hit = cc.cycles_render(args.expect_version, script, args.cache_dir, ["--seed", str(seed)],
                                                 log=os.path.join(out, f"{label}_cycles_{seed}.log"),
                                                 bpy_python=args.bpy, env=env)
            print(f"{label}: Cycles {args.expect_version}, {args.samples // 2} spp, seed {seed}: "
                  + ("cached" if hit else f"{wall:.1f} s"))
            seeds.append(cc.rgb_of(cc.read_exr(exr), "Combined"))
        truth = 0.5 * (seeds[0] + seeds[1])
        ours = {v: cc.ibl_render(args.ibl, paths[v], os.path.join(out, f"{label}_ours_{v}"))[0] for v in paths}
        labels, _, nv = cc.pixel_geometry(scene)
        r = {}
        for i, o in enumerate(scene["objects"]):
            mat = materials[o["material"]]
            mask = cc.erode(labels == i)
            lt = cc.luminance(truth)
            m = mask & (nv > NV_MIN)
            noise = float(0.5 * np.abs(cc.luminance(seeds[0])[m] - cc.luminance(seeds[1])[m]).mean() / lt[m].mean())
            row = {"metallic": mat["metallic"], "roughness": mat["roughness"], "pixels": int(m.sum()),
                   "cycles_noise": noise}
            for v in ours:
                row[v], row[v + "_signed"], row[v + "_bins"] = errors(ours[v], truth, mask, nv)
                # Without the pixels showing the sun's highlight (over SUN_FACTOR x the
                # region's median in either image): an image of a few pixels whose coverage
                # 16 samples do not resolve, and which decides a smooth metal's mean alone.
                lo, lc = cc.luminance(ours[v]), cc.luminance(truth)
                sun = mask & (np.maximum(lo, lc) > SUN_FACTOR * np.median(lc[mask]))
                row[v + "_no_sun"], _, _ = errors(ours[v], truth, mask & ~sun, nv)
                row[v + "_sun_pixels"] = int((sun & (nv > NV_MIN)).sum())
            r[o["name"]] = row
            limit = LIMITS[label][(int(mat["metallic"]), float(mat["roughness"]))] + noise
            ok = row["secondary_no_sun"] <= limit
            print(f"{'ok  ' if ok else 'FAIL'} {label} {o['name']:15s} secondary rays {100 * row['secondary']:6.2f}%"
                  f" ({100 * row['secondary_signed']:+.1f}%; {100 * row['secondary_no_sun']:.2f}% without"
                  f" {row['secondary_sun_pixels']} sun px)  plain {100 * row['plain']:6.2f}%"
                  f" ({100 * row['plain_signed']:+.1f}%)  Cycles noise {100 * noise:5.2f}%  limit {100 * limit:5.2f}%"
                  f"  by n.v: " + " ".join("-" if e is None else f"{100 * e:.1f}" for _, e in row["secondary_bins"]))
            if not ok:
                failures.append(f"{label} {o['name']}")
        results[label] = r
    return cc.finish(out, results, t0, failures, "sphere(s) over their limit")

if __name__ == "__main__":
    sys.exit(main())
