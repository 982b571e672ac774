"""Shared pieces of the equirect convention tests (run by /usr/bin/python3, not inside Blender).

The idea: a map whose colour is its own image position. Texel (x, y) of a W x H map holds
R = (x + 0.5) / W, G = (y + 0.5) / H, B = a fixed marker. A renderer that looks at the map
along a direction d with nearest-texel lookup therefore reports, in the rendered pixel, the
image position (s, t) it used for d. We compare that with `ibl lookup` for the same convention.
"""
import argparse
import json
import math
import os
import shutil
import subprocess
import sys

import numpy as np
import OpenImageIO as oiio

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from reference_util import read_centre_pixel, require_program  # noqa: E402,F401 (used by callers)

WIDTH = 64
HEIGHT = 32
MARKER_B = 0.25

# World directions (right-handed, Z up). Axes, obliques in each hemisphere and octant mix,
# and two near the poles where s is still well defined.
DIRECTIONS = [
    ("+X", (1.0, 0.0, 0.0)),
    ("-X", (-1.0, 0.0, 0.0)),
    ("+Y", (0.0, 1.0, 0.0)),
    ("-Y", (0.0, -1.0, 0.0)),
    ("+Z", (0.0, 0.0, 1.0)),
    ("-Z", (0.0, 0.0, -1.0)),
    ("(1,2,0.5)", (1.0, 2.0, 0.5)),
    ("(-0.3,-0.8,-0.5)", (-0.3, -0.8, -0.5)),
    ("(0.6,-0.7,0.2)", (0.6, -0.7, 0.2)),
    ("(-0.5,0.4,0.9)", (-0.5, 0.4, 0.9)),
    ("(0.1,0.2,0.97)", (0.1, 0.2, 0.97)),
    ("(-0.15,-0.1,-0.98)", (-0.15, -0.1, -0.98)),
    # 1 degree from the poles (azimuth 30 and 200 degrees): the rows right next to the poles.
    ("+Z tilted 1deg", (math.sin(math.radians(1)) * math.cos(math.radians(30)),
                        math.sin(math.radians(1)) * math.sin(math.radians(30)),
                        math.cos(math.radians(1)))),
    ("-Z tilted 1deg", (math.sin(math.radians(1)) * math.cos(math.radians(200)),
                        math.sin(math.radians(1)) * math.sin(math.radians(200)),
                        -math.cos(math.radians(1)))),
]


def normalized(d):
    n = math.sqrt(sum(c * c for c in d))
    return tuple(c / n for c in d)


def is_pole(d, eps=1e-9):
    """Exactly at a pole the longitude, hence s, is undefined: only t can be compared."""
    x, y, _ = normalized(d)
    return abs(x) < eps and abs(y) < eps


def parse_args(description):
    p = argparse.ArgumentParser(description=description)
    p.add_argument("--ibl", required=True, help="path of the `ibl` executable")
    p.add_argument("--out", required=True, help="output folder (under the build tree)")
    return p.parse_args()


def write_uv_map(path, width=WIDTH, height=HEIGHT):
    xs = (np.arange(width, dtype=np.float64) + 0.5) / width
    ys = (np.arange(height, dtype=np.float64) + 0.5) / height
    img = np.empty((height, width, 3), dtype=np.float32)
    img[:, :, 0] = xs[np.newaxis, :]
    img[:, :, 1] = ys[:, np.newaxis]
    img[:, :, 2] = MARKER_B
    out = oiio.ImageOutput.create(path)
    if out is None:
        raise RuntimeError(f"cannot create {path}: {oiio.geterror()}")
    spec = oiio.ImageSpec(width, height, 3, "float")
    spec.attribute("compression", "zip")
    if not out.open(path, spec) or not out.write_image(img):
        raise RuntimeError(f"cannot write {path}: {out.geterror()}")
    out.close()


def start_lookups(ibl, map_path, directions, convention):
    """Starts `ibl lookup` for every direction at once (they can overlap the render)."""
    procs = []
    for d in directions:
        dir_arg = ",".join(repr(float(c)) for c in d)
        procs.append(subprocess.Popen(
            [ibl, "lookup", map_path, f"--dir={dir_arg}", f"--convention={convention}"],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True))
    return procs


def finish_lookups(procs):
    results = []
    for p in procs:
        stdout, stderr = p.communicate()
        if p.returncode != 0:
            raise RuntimeError(f"ibl lookup failed ({p.returncode}): {stderr.strip()}")
        results.append(json.loads(stdout))
    return results


def wrapped_difference(a, b):
    """Signed a - b on the circle of circumference 1 (s wraps at the seam)."""
    d = (a - b) % 1.0
    return d - 1.0 if d > 0.5 else d


def compare(program, convention, lookups, measured):
    """measured: list of (name, direction, (R, G, B)); lookups: `ibl lookup` results in the
    same order. Prints a table; returns the failures."""
    tol_s = 1.0 / WIDTH
    tol_t = 1.0 / HEIGHT
    failures = []
    print(f"\n{program} against `ibl lookup --convention {convention}` "
          f"({WIDTH}x{HEIGHT} map; tolerance one texel: ds <= {tol_s:.4f}, dt <= {tol_t:.4f})")
    header = (f"{'direction':<20} {'expected s':>10} {'expected t':>10} {'measured s':>10} "
              f"{'measured t':>10} {'ds':>8} {'dt':>8}  texel exp/meas   result")
    print(header)
    print("-" * len(header))
    notes = []
    for (name, d, (r, g, b)), j in zip(measured, lookups):
        s, t = float(j["s"]), float(j["t"])
        pole = is_pole(d)
        ds = wrapped_difference(r, s)
        dt = g - t
        problems = []
        # The rendered value must be one texel's exact code: a texel centre in R and G and the
        # marker in B. Anything else means colour management, filtering or blending of several
        # texels crept in (renders use one ray per pixel), and the position reading is void.
        if abs(b - MARKER_B) > 2e-3:
            problems.append(f"B={b:.5f} is not the marker {MARKER_B}")
        for value, n, axis in ((r, WIDTH, "R"), (g, HEIGHT, "G")):
            code = value * n - 0.5
            if abs(code - round(code)) > 0.02:
                problems.append(f"{axis}={value:.5f} is no texel centre")
        if not pole and abs(ds) > tol_s:
            problems.append(f"|ds|={abs(ds):.4f} > {tol_s:.4f}")
        # Exactly at +Z (t = 0) both renderers read the bottom row: their nearest lookup takes
        # row floor(v * H) with v = 1 there and wraps it to row 0 of a bottom-up image. That is
        # one point of zero solid angle (1 degree away they read the top row, see the tilted
        # directions), so it is accepted, but only in exactly that form, and reported.
        pole_wrap = pole and t <= 1e-12 and g > 1.0 - tol_t
        if pole_wrap:
            notes.append(f"{name}: the exact pole reads the bottom row (G={g:.4f}), "
                         f"`ibl lookup` the top row (t={t:.4f}); accepted as the renderer's row wrap")
        elif abs(dt) > tol_t:
            problems.append(f"|dt|={abs(dt):.4f} > {tol_t:.4f}")
        mx = min(int(math.floor(r * WIDTH)), WIDTH - 1)
        my = min(int(math.floor(g * HEIGHT)), HEIGHT - 1)
        ex, ey = j["texel"]
        ds_text = "pole" if pole else f"{ds:+.4f}"
        result = ("ok" if not pole_wrap else "ok (pole wrap, see note)") if not problems \
            else "FAIL: " + "; ".join(problems)
        print(f"{name:<20} {s:>10.4f} {t:>10.4f} {r:>10.4f} {g:>10.4f} {ds_text:>8} {dt:>+8.4f}"
              f"  ({ex:>2},{ey:>2})/({mx:>2},{my:>2})  {result}")
        if problems:
            failures.append((name, problems))
    for note in notes:
        print("note: " + note)
    print(f"{len(measured) - len(failures)}/{len(measured)} directions agree"
          + ("" if not failures else f"; {len(failures)} FAIL"))
    return failures


def prepare_out(out):
    os.makedirs(out, exist_ok=True)
    return os.path.abspath(out)
