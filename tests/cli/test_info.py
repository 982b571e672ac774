#!/usr/bin/python3
"""`ibl info --json` on the eight blender-data panoramas against an independent numpy
computation: size, per-channel power with exact texel solid angles, range, brightest texel
and, with the Blender equirect convention, its direction.

    test_info.py --ibl PATH/TO/ibl --maps /usr/share/blender/datafiles/studiolights/world
"""

import argparse
import json
import math
import os
import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree

import numpy as np

from cli_util import Failures, read_image, run_ibl

MAPS = ["city", "courtyard", "forest", "interior", "night", "studio", "sunrise", "sunset"]


def read_rgb(path):
    spec, pixels = read_image(path)
    return spec, pixels.astype(np.float32)


def reference(path):
    """What `ibl info` must say, computed here from the file alone."""
    spec, px = read_rgb(path)
    h, w = spec.height, spec.width
    rgb = px[..., :3] if spec.nchannels >= 3 else np.repeat(px[..., :1], 3, axis=2)
    if not np.all(np.isfinite(rgb)):
        raise RuntimeError(f"{path}: unexpected NaN/Inf in a blender-data map")
    negative = int(np.count_nonzero(rgb < 0))
    rgb = np.maximum(rgb, 0).astype(np.float64)
    # Texel solid angle: dphi * (cos theta_top - cos theta_bottom), theta from the zenith.
    theta = np.pi * np.arange(h + 1) / h
    omega = (2 * np.pi / w) * (np.cos(theta[:-1]) - np.cos(theta[1:]))
    power = (rgb.sum(axis=1) * omega[:, None]).sum(axis=0)
    lum = 0.2126 * rgb[..., 0] + 0.7152 * rgb[..., 1] + 0.0722 * rgb[..., 2]
    flat = int(np.argmax(lum))  # the first maximum in row-major order, as a strict > scan
    by, bx = divmod(flat, w)
    # Blender: u = 0.5 - atan2(y, x) / 2pi, v = 0.5 + asin(z) / pi, v = 0 the bottom row.
    phi = (0.5 - (bx + 0.5) / w) * 2 * np.pi
    elev = (0.5 - (by + 0.5) / h) * np.pi
    direction = np.array([math.cos(elev) * math.cos(phi), math.cos(elev) * math.sin(phi), math.sin(elev)])
    return {
        "width": w, "height": h, "channels": spec.nchannels, "pixel_type": str(spec.format),
        "power": power, "mean": power / (4 * np.pi),
        "min": rgb.reshape(-1, 3).min(axis=0), "max": rgb.reshape(-1, 3).max(axis=0),
        "negative": negative, "texel": (bx, by), "luminance": float(lum[by, bx]),
        "direction": direction, "azimuth_deg": math.degrees(phi), "elevation_deg": math.degrees(elev),
        "omega_sum": float(omega.sum() * w),
    }


def rel_close(a, b, rel):
    return abs(a - b) <= rel * max(abs(b), 1e-30)


def check_map(ibl, path, fail):
    name = os.path.basename(path)
    rc, out, err, problem = run_ibl(ibl, ["info", "--json", path])
    if not fail.check(problem is None and rc == 0, f"{name}: ibl info exited {rc} ({problem}): {err.strip()}"):
        return
    try:
        got = json.loads(out)
    except json.JSONDecodeError as e:
        fail.check(False, f"{name}: output is not JSON ({e}): {out[:200]!r}")
        return
    ref = reference(path)
    fail.check(abs(ref["omega_sum"] - 4 * np.pi) < 1e-9, f"{name}: solid angles sum to {ref['omega_sum']}")
    fail.check(got["width"] == ref["width"] and got["height"] == ref["height"],
               f"{name}: size {got['width']}x{got['height']}, numpy {ref['width']}x{ref['height']}")
    fail.check(got["channels"] == ref["channels"], f"{name}: channels {got['channels']} vs {ref['channels']}")
    fail.check(got["pixel_type"] == ref["pixel_type"], f"{name}: pixel_type {got['pixel_type']} vs {ref['pixel_type']}")
    fail.check(got["format"] == "openexr", f"{name}: format {got['format']}")
    fail.check(got["convention"] == "blender", f"{name}: convention {got['convention']}")
    fail.check(got["file"] == path, f"{name}: file {got['file']!r}")
    for k in range(3):
        fail.check(rel_close(got["power"][k], ref["power"][k], 1e-4),
                   f"{name}: power[{k}] {got['power'][k]:.9g}, numpy {ref['power'][k]:.9g}")
        fail.check(rel_close(got["mean"][k], ref["mean"][k], 1e-4),
                   f"{name}: mean[{k}] {got['mean'][k]:.9g}, numpy {ref['mean'][k]:.9g}")
        fail.check(got["max"][k] == ref["max"][k], f"{name}: max[{k}] {got['max'][k]} vs {ref['max'][k]}")
        fail.check(got["min"][k] == ref["min"][k], f"{name}: min[{k}] {got['min'][k]} vs {ref['min'][k]}")
    fail.check(got["negative_clamped"] == ref["negative"],
               f"{name}: negative_clamped {got['negative_clamped']}, numpy counts {ref['negative']}")
    fail.check(got["nonfinite_replaced"] == 0, f"{name}: nonfinite_replaced {got['nonfinite_replaced']}")
    b = got["brightest"]
    fail.check(tuple(b["texel"]) == ref["texel"], f"{name}: brightest texel {b['texel']}, numpy {ref['texel']}")
    fail.check(rel_close(b["luminance"], ref["luminance"], 1e-6),
               f"{name}: peak luminance {b['luminance']}, numpy {ref['luminance']}")
    d = np.array(b["direction"], dtype=np.float64)
    err_dir = float(np.max(np.abs(d - ref["direction"])))
    fail.check(err_dir <= 1e-4, f"{name}: brightest direction {d.tolist()}, numpy {ref['direction'].tolist()} (off by {err_dir:.3g})")
    fail.check(abs(b["elevation_deg"] - ref["elevation_deg"]) <= 1e-4,
               f"{name}: elevation {b['elevation_deg']} deg, numpy {ref['elevation_deg']}")
    daz = (b["azimuth_deg"] - ref["azimuth_deg"] + 180.0) % 360.0 - 180.0
    fail.check(abs(daz) <= 1e-4, f"{name}: azimuth {b['azimuth_deg']} deg, numpy {ref['azimuth_deg']}")
    print(f"{name}: {ref['width']}x{ref['height']}, power {np.round(ref['power'], 4).tolist()}, "
          f"brightest texel {ref['texel']} at azimuth {ref['azimuth_deg']:.3f}, elevation "
          f"{ref['elevation_deg']:.3f} deg; ibl took {got['seconds'] * 1000:.1f} ms", flush=True)
    return ref


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--ibl", required=True)
    ap.add_argument("--maps", required=True)
    args = ap.parse_args()
    paths = [os.path.join(args.maps, m + ".exr") for m in MAPS]
    missing = [p for p in paths if not os.path.isfile(p)]
    if missing:
        print("skipping: blender-data maps not found:", ", ".join(missing))
        return 77
    fail = Failures()
    refs = {}
    for p in paths:
        refs[os.path.basename(p)] = check_map(args.ibl, p, fail)
    # The sun of sunrise.exr is above the horizon: a sanity check on the numpy side too.
    sun = refs.get("sunrise.exr")
    if sun is not None:
        fail.check(0 < sun["elevation_deg"] < 30, f"sunrise.exr: sun elevation {sun['elevation_deg']} deg")
    return fail.finish("ibl info on the blender-data maps")


if __name__ == "__main__":
    sys.exit(main())
