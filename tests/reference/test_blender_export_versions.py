"""`ibl export-blender`'s script renders the same scene on every supported Blender version.

    /usr/bin/python3 test_blender_export_versions.py --ibl build/cli/ibl \
        --scene tests/reference/export_versions_scene.json --every-kind tests/reference/export_every_kind.json \
        --versions scripts/blender-versions.txt \
        --cache-dir ~/.cache/prefiltered-ibl --out build/tests/reference/export_versions

Exports the scene once (160x90, 64 samples), renders the script with Debian's Blender 3.4
at seeds 1 and 2 (the two differ by Cycles' noise only: that is the noise floor) and with each
bpy wheel of scripts/blender-versions.txt at seed 1, then compares each render with 3.4's on
16x16-pixel block means of luminance, each difference relative to the block's value or to a
tenth of the brightest block, whichever is larger (so a dark block is judged in absolute
terms). A version passes when its worst block differs from 3.4 by no more than three times the
noise floor's worst block (and 2% at least), and its whole image mean by no more than 1%.
Each version also renders the export of --every-kind (every object and material kind the
script builds: sphere, box, plane, a mesh with vertex normals; diffuse, Multi-GGX glossy,
mirror, Principled) at 4 samples, with and without its objects: both must render, finite, and the objects
must change the image (their pixels' mean differs from the background by over 5%). A version
whose environment is missing or reports another version fails with the reason, and so does a
versions file that names no bpy version.
"""
import argparse
import os
import shutil
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "cycles"))
from cycles_common import export_script, rgb_of  # noqa: E402
from reference_util import luminance, read_channels, require_program  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
BPY_RUN = os.path.join(HERE, "..", "addon", "bpy_run.py")
BLOCK = 16


def combined(path):
    ch = read_channels(path)
    try:
        return rgb_of(ch, "Combined")
    except KeyError:
        raise RuntimeError("%s has no Combined pass (channels %s)" % (path, sorted(ch)))


def blocks(lum):
    h, w = lum.shape
    h, w = h - h % BLOCK, w - w % BLOCK
    return lum[:h, :w].reshape(h // BLOCK, BLOCK, w // BLOCK, BLOCK).mean(axis=(1, 3))


def compare(a, b):
    """(worst block difference, relative to max(block, peak block / 10); mean difference)."""
    la, lb = blocks(luminance(a)), blocks(luminance(b))
    worst = float((np.abs(lb - la) / np.maximum(la, 0.1 * la.max())).max())
    mean = float(abs(luminance(b).mean() - luminance(a).mean()) / luminance(a).mean())
    return worst, mean


def render(cmd, env, log):
    start = time.monotonic()
    res = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=600)
    with open(log, "w") as f:
        f.write(res.stdout + res.stderr)
    if res.returncode != 0:
        raise RuntimeError("exit %d: %s" % (res.returncode, (res.stdout + res.stderr)[-1500:]))
    return time.monotonic() - start


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ibl", required=True)
    ap.add_argument("--scene", required=True)
    ap.add_argument("--every-kind", required=True)
    ap.add_argument("--versions", required=True)
    ap.add_argument("--cache-dir", required=True)
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    blender = require_program("blender")
    out = os.path.abspath(args.out)
    shutil.rmtree(out, ignore_errors=True)
    os.makedirs(out)
    script = os.path.join(out, "scene.py")
    export_script(args.ibl, args.scene, script, 64, 160, 90)
    every = os.path.join(out, "every_kind.py")
    export_script(args.ibl, args.every_kind, every, 4, 160, 90)
    env = dict(os.environ)
    for var in ("BLENDER_USER_CONFIG", "BLENDER_USER_SCRIPTS", "BLENDER_USER_EXTENSIONS"):
        env[var] = os.path.join(out, "user", var.lower())

    def binary(output, seed):
        return [blender, "-b", "--factory-startup", "--python-exit-code", "1", "--python", script,
                "--", "--output", output, "--seed", str(seed)]

    renders = {}
    failures = []
    for label, seed in (("3.4", 1), ("3.4 seed 2", 2)):
        path = os.path.join(out, "render_%s.exr" % label.replace(" ", "_"))
        t = render(binary(path, seed), env, path + ".log")
        renders[label] = combined(path)
        print("Blender %s: rendered in %.1f s" % (label, t))
    floor_worst, floor_mean = compare(renders["3.4"], renders["3.4 seed 2"])
    limit = max(2.0 * 0.01, 3.0 * floor_worst)
    print("noise floor (3.4, seed 1 vs 2): worst block %.4f, mean %.4f; limit %.4f" % (
        floor_worst, floor_mean, limit))
    with open(args.versions) as f:
        lines = [l.split() for l in f if l[:1].isdigit()]
    if not any(source == "pypi" for _, source, _ in lines):
        failures.append("%s names no bpy version to compare with 3.4" % args.versions)
    for version, source, _ in lines:
        if source != "pypi":
            continue
        python = os.path.join(args.cache_dir, "bpy-" + version, "bin", "python")
        path = os.path.join(out, "render_%s.exr" % version)
        if not os.path.isfile(python):
            reason = "its environment %s is missing (scripts/install-deps.sh)" % python
            failed = os.path.join(args.cache_dir, "bpy-" + version + ".failed")
            if os.path.isfile(failed):
                reason += ": " + open(failed).read().strip()
            failures.append("Blender %s: %s" % (version, reason))
            continue
        try:
            got = subprocess.run([python, "-c", "import bpy; print(bpy.app.version_string.split()[0])"],
                                 capture_output=True, text=True, env=env, timeout=60).stdout.strip()
            if got != version:
                raise RuntimeError("%s reports Blender %r" % (python, got))
            t = render([python, BPY_RUN, "-", script, "--", "--output", path, "--seed", "1"], env,
                       path + ".log")
            worst, mean = compare(renders["3.4"], combined(path))
            with_objects = os.path.join(out, "every_kind_%s.exr" % version)
            without = os.path.join(out, "every_kind_%s_empty.exr" % version)
            render([python, BPY_RUN, "-", every, "--", "--output", with_objects], env, with_objects + ".log")
            render([python, BPY_RUN, "-", every, "--", "--output", without, "--no-objects"], env,
                   without + ".log")
            a, b = luminance(combined(with_objects)), luminance(combined(without))
            if not (np.isfinite(a).all() and np.isfinite(b).all()):
                raise RuntimeError("%s: not finite" % with_objects)
            changed = float(np.abs(a - b).mean() / b.mean())
            if changed <= 0.05:
                raise RuntimeError("%s: the objects change the image by only %.3f" % (with_objects, changed))
        except (RuntimeError, subprocess.TimeoutExpired) as e:
            failures.append("Blender %s: the exported script failed: %s" % (version, e))
            continue
        ok = worst <= limit and mean <= 0.01
        print("%s  Blender %s vs 3.4: worst block %.4f (limit %.4f), mean %.4f (limit 0.01), %.1f s" % (
            "PASS" if ok else "FAIL", version, worst, limit, mean, t))
        if not ok:
            failures.append("Blender %s renders the exported scene differently from 3.4" % version)
    for f in failures:
        print("FAIL  " + f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
