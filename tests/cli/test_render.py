#!/usr/bin/python3
"""`ibl render` end to end: the five-sphere example in preview, the EXR and PNG it writes
(sizes, finite values, the PNG is the EXR tonemapped), the map cache reused on a second run,
the refusal to overwrite, Ctrl-C in the middle of a render, and bad scene files reported with the file and the key.

    test_render.py --ibl PATH/TO/ibl --examples examples --scratch BUILD/tests/cli/render_scratch
"""

import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import time

import numpy as np

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
from cli_util import Failures, read_image, run_ibl  # noqa: E402


def read(path):
    return read_image(path)[1]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ibl", required=True)
    ap.add_argument("--examples", required=True)
    ap.add_argument("--scratch", required=True)
    a = ap.parse_args()
    f = Failures()
    shutil.rmtree(a.scratch, ignore_errors=True)
    os.makedirs(a.scratch)
    scene = os.path.join(a.examples, "five_spheres.json")
    out = os.path.join(a.scratch, "five")
    maps = os.path.join(a.scratch, "maps")

    rc, so, se, problem = run_ibl(a.ibl, ["render", scene, "-o", out, "--preview", "--maps", maps])
    f.check(problem is None and rc == 0, f"preview render ran: rc {rc} {problem} {se}")
    f.check("wrote" in so and "prefiltered maps" in so, f"maps written to the cache: {so}")
    exr, png = read(out + ".exr"), read(out + ".png")
    f.check(exr.shape == (45, 80, 3), f"preview is a quarter of 320x180: {exr.shape}")
    f.check(png.shape == exr.shape, f"PNG has the EXR's size: {png.shape}")
    f.check(np.all(np.isfinite(exr)) and exr.min() >= 0, "EXR finite and non-negative")
    # The PNG is the EXR through the ACES curve and sRGB: it rises with the EXR's luminance.
    lum = exr @ [0.2126, 0.7152, 0.0722]
    plum = png[..., :3] @ [0.2126, 0.7152, 0.0722]
    order = np.argsort(lum.ravel())
    lo, hi = plum.ravel()[order[:200]].mean(), plum.ravel()[order[-200:]].mean()
    f.check(hi > lo + 0.2, f"PNG brighter where the EXR is: {lo:.3f} vs {hi:.3f}")
    manifest = json.load(open(os.path.join(maps, "manifest.json")))
    lobes = sorted(m["lobe"] for m in manifest["maps"])
    f.check(lobes == ["diffuse", "phong_256", "phong_32", "phong_8"],
            f"only the scene's lobes are made (no mirror map, no others): {lobes}")

    # A second run reuses the cache and gives the same picture.
    rc, so, se, problem = run_ibl(a.ibl, ["render", scene, "-o", out + "_again", "--preview", "--maps", maps])
    f.check(rc == 0 and "reused 4 prefiltered maps" in so, f"second run reuses the maps: {so} {se}")
    again = read(out + "_again.exr")
    f.check(np.max(np.abs(again - exr)) < 1e-5, f"same picture from the cached maps: {np.max(np.abs(again - exr))}")

    # Existing outputs are not replaced without --force.
    before = os.path.getmtime(out + ".exr")
    rc, so, se, problem = run_ibl(a.ibl, ["render", scene, "-o", out, "--preview"])
    f.check(problem is None and rc == 1 and "exists" in se, f"refuses to overwrite: rc {rc} {se}")
    f.check(os.path.getmtime(out + ".exr") == before, "the old file is untouched")

    # Ctrl-C (SIGINT) in the middle of a long render stops it cleanly: exit 130, no output.
    long_out = os.path.join(a.scratch, "long")
    proc = subprocess.Popen([a.ibl, "render", scene, "-o", long_out, "--width", "1280", "--height", "720",
                             "--samples", "64"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    time.sleep(3.0)
    proc.send_signal(signal.SIGINT)
    try:
        so, se = proc.communicate(timeout=60)
        f.check(proc.returncode == 130, f"SIGINT: exit 130 (cancelled), got {proc.returncode}: {se.strip()}")
        f.check("cancel" in se.lower(), f"SIGINT: says it was cancelled: {se.strip()}")
    except subprocess.TimeoutExpired:
        proc.kill()
        f.check(False, "SIGINT: the render did not stop within 60 s")
    f.check(not os.path.exists(long_out + ".exr") and not os.path.exists(long_out + ".png"),
            "SIGINT: no output written")
    f.check(not [n for n in os.listdir(a.scratch) if ".tmp-" in n], "SIGINT: no temporary files left")

    # Bad scene files.
    bad = {
        "missing.json": None,
        "notjson.json": "{ camera: ",
        "typo.json": json.dumps({"camera": {"widht": 10}}),
        "nomap.json": json.dumps({"environment": {"map": "no_such_map.exr"}}),
        "badobj.json": json.dumps({"materials": {"a": {}}, "objects": [{"type": "mesh", "file": "gone.obj", "material": "a"}]}),
    }
    expect = {"missing.json": "no such file", "notjson.json": "not valid JSON",
              "typo.json": "unknown key \"widht\"", "nomap.json": "no_such_map.exr",
              "badobj.json": "gone.obj"}
    for name, text in bad.items():
        path = os.path.join(a.scratch, name)
        if text is not None:
            with open(path, "w") as fh:
                fh.write(text)
        rc, so, se, problem = run_ibl(a.ibl, ["render", path, "-o", os.path.join(a.scratch, "bad")])
        f.check(problem is None and rc == 1, f"{name}: clean failure, rc {rc} {problem}")
        f.check(expect[name] in se, f"{name}: message names the problem: {se.strip()}")
        f.check(not os.path.exists(os.path.join(a.scratch, "bad.exr")), f"{name}: no output written")
    turntable(a, f, scene)
    return f.finish("ibl render")


def turntable(a, f, scene):
    """--turntable 3: three frames at rotations 0, 120 and 240 degrees, each the same picture
    as a plain render of the scene turned that far (the lighting is made once and turned at
    lookup; the plain render splits and prefilters the turned scene's map itself), and the
    MP4 made of them."""
    out = os.path.join(a.scratch, "spin")
    rc, so, se, problem = run_ibl(a.ibl, ["render", scene, "-o", out, "--preview", "--turntable", "3"])
    f.check(problem is None and rc == 0, f"turntable ran: rc {rc} {problem} {se}")
    f.check("rendered 3 frames" in so, f"turntable reports its frames: {so}")
    example = json.load(open(scene))
    for k in range(3):
        frame = f"{out}_{k:04d}.png"
        if not os.path.exists(frame):
            f.check(False, f"turntable frame {frame} written")
            continue
        turned = json.loads(json.dumps(example))
        turned["environment"]["rotation"] = example["environment"].get("rotation", 0) + 120 * k
        path = os.path.join(a.scratch, f"turned_{k}.json")
        with open(path, "w") as fh:
            json.dump(turned, fh)
        single = os.path.join(a.scratch, f"turned_{k}")
        rc, so2, se2, problem = run_ibl(a.ibl, ["render", path, "-o", single, "--preview"])
        f.check(rc == 0, f"plain render at {120 * k} degrees: {se2}")
        got, want = read(frame), read(single + ".png")
        diff = float(np.max(np.abs(got - want))) if got.shape == want.shape else float("inf")
        f.check(diff == 0, f"frame {k} is the plain render at {120 * k} degrees: max |diff| {diff}")
    mp4 = out + ".mp4"
    f.check(os.path.exists(mp4) and os.path.getsize(mp4) > 1000, f"turntable video written: {mp4}")
    # Its frames are refused, like any output, without --force.
    rc, so, se, problem = run_ibl(a.ibl, ["render", scene, "-o", out, "--preview", "--turntable", "3"])
    f.check(rc == 1 and "exists" in se, f"turntable refuses to overwrite its frames: rc {rc} {se}")


if __name__ == "__main__":
    sys.exit(main())
