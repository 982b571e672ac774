#!/usr/bin/python3
"""`ibl analyze` end to end on blender-data's sunrise.exr (and courtyard.exr, which has no
sun), checked against an independent numpy computation: the brightest region's centroid and
energy, residual + sun = input, the residual left untouched away from the sun, the refusal to
overwrite, and the sIBL [Sun] written and compared.

    test_analyze.py --ibl PATH/TO/ibl --maps /usr/share/blender/datafiles/studiolights/world \
                    --scratch BUILD/tests/cli/analyze_scratch
"""

import argparse
import json
import math
import os
import shutil
import sys
from collections import deque

import numpy as np

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
from cli_util import Failures, read_image, run_ibl  # noqa: E402

LUMA = np.array([0.2126, 0.7152, 0.0722])


def read_rgb(path):
    spec, px = read_image(path)
    rgb = px[..., :3] if spec.nchannels >= 3 else np.repeat(px[..., :1], 3, axis=2)
    return np.maximum(rgb, 0.0)  # as the loader does: negative values clamped to 0


def solid_angles(h, w):
    # Texel solid angle: dphi * (cos theta_top - cos theta_bottom), theta from the zenith.
    theta = np.pi * np.arange(h + 1) / h
    return (2 * np.pi / w) * (np.cos(theta[:-1]) - np.cos(theta[1:]))


def directions(h, w):
    # Blender's equirect: u = 0.5 - atan2(y, x) / 2pi, v = 0.5 + asin(z) / pi, row 0 at the top.
    theta = np.pi * (np.arange(h) + 0.5) / h
    phi = (0.5 - (np.arange(w) + 0.5) / w) * 2 * np.pi
    st, ct = np.sin(theta)[:, None], np.cos(theta)[:, None]
    return np.stack([st * np.cos(phi)[None, :], st * np.sin(phi)[None, :], np.broadcast_to(ct, (h, w))], -1)


def uv_direction(u, v):
    """sIBL SUNu, SUNv read as image fractions from the top-left, in Blender's convention."""
    phi = (0.5 - u) * 2 * np.pi
    theta = np.pi * v
    return np.array([math.sin(theta) * math.cos(phi), math.sin(theta) * math.sin(phi), math.cos(theta)])


def angle_deg(a, b):
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    return math.degrees(math.atan2(np.linalg.norm(np.cross(a, b)), float(np.dot(a, b))))


def brightest_region(rgb, fraction=1e-3):
    """The texels 8-connected (wrapping across the seam) to the brightest texel whose luminance
    is above `fraction` of its: an independent, simpler cut than the library's."""
    h, w = rgb.shape[:2]
    lum = rgb @ LUMA
    by, bx = np.unravel_index(int(np.argmax(lum)), lum.shape)
    mask = lum > fraction * lum[by, bx]
    seen = np.zeros_like(mask)
    seen[by, bx] = True
    queue, texels = deque([(by, bx)]), []
    while queue:
        y, x = queue.popleft()
        texels.append((y, x))
        for dy in (-1, 0, 1):
            for dx in (-1, 0, 1):
                yy, xx = y + dy, (x + dx) % w
                if 0 <= yy < h and mask[yy, xx] and not seen[yy, xx]:
                    seen[yy, xx] = True
                    queue.append((yy, xx))
    ys = np.array([t[0] for t in texels])
    xs = np.array([t[1] for t in texels])
    omega = solid_angles(h, w)
    weight = lum[ys, xs] * omega[ys]
    d = directions(h, w)[ys, xs]
    centroid = (d * weight[:, None]).sum(axis=0)
    return centroid / np.linalg.norm(centroid), float(weight.sum()), len(texels)


def power(rgb):
    omega = solid_angles(*rgb.shape[:2])
    return (rgb.sum(axis=1) * omega[:, None]).sum(axis=0)


def read_sibl(path):
    sun, section = {}, None
    with open(path) as f:
        for line in f:
            line = line.strip()
            if not line or line.startswith("--"):
                continue
            if line.startswith("["):
                section = line.strip("[]")
                continue
            if section == "Sun" and " = " in line:
                key, value = line.split(" = ", 1)  # the spec wants spaces around "="
                sun[key.strip()] = value.strip()
    return sun


def check_sunrise(ibl, maps, scratch, fail):
    path = os.path.join(maps, "sunrise.exr")
    out = os.path.join(scratch, "sunrise")
    sibl = os.path.join(scratch, "sunrise.ibl")
    rc, stdout, err, problem = run_ibl(ibl, ["analyze", path, "-o", out, "--json", "--sibl", sibl])
    if not fail.check(problem is None and rc == 0, f"sunrise: exit {rc} ({problem}): {err.strip()}"):
        return
    try:
        printed = json.loads(stdout)
        with open(os.path.join(out, "analysis.json")) as f:
            got = json.load(f)
    except (json.JSONDecodeError, OSError) as e:
        fail.check(False, f"sunrise: JSON not readable: {e}")
        return
    fail.check(printed == got, "sunrise: --json output differs from analysis.json")
    fail.check(got["has_sun"] is True, f"sunrise: no sun found ({got.get('reason')})")
    if not got["has_sun"]:
        return
    sun = got["sun"]
    rgb = read_rgb(path)
    h, w = rgb.shape[:2]
    fail.check(got["width"] == w and got["height"] == h, f"sunrise: size {got['width']}x{got['height']}")

    # Direction and energy against the independent cut.
    centroid, energy, count = brightest_region(rgb)
    d = np.array(sun["direction"])
    err_deg = angle_deg(d, centroid)
    fail.check(err_deg < 0.1, f"sunrise: direction {d.tolist()} is {err_deg:.4f} deg from numpy's centroid {centroid.tolist()}")
    az = math.degrees(math.atan2(centroid[1], centroid[0]))
    el = math.degrees(math.asin(centroid[2]))
    fail.check(abs((sun["azimuth_deg"] - az + 180) % 360 - 180) < 0.1 and abs(sun["elevation_deg"] - el) < 0.1,
               f"sunrise: azimuth/elevation {sun['azimuth_deg']:.3f}/{sun['elevation_deg']:.3f}, numpy {az:.3f}/{el:.3f}")
    e_lum = float(np.dot(sun["irradiance"], LUMA))
    fail.check(abs(e_lum / energy - 1) < 0.03,
               f"sunrise: lum(E_sun) {e_lum:.5g}, numpy's {count} brightest texels hold {energy:.5g}")
    # DESIGN.md section 4: the sun carries 59% of the power.
    share_of_power = e_lum / float(np.dot(power(rgb), LUMA))
    fail.check(0.55 < share_of_power < 0.65, f"sunrise: the sun holds {share_of_power:.3f} of the power")
    fail.check(sun["share"] > 0.5, f"sunrise: share {sun['share']}")
    fail.check(0 < sun["half_angle_deg"] < 2, f"sunrise: half-angle {sun['half_angle_deg']} deg")
    omc = 2 * math.sin(math.radians(sun["half_angle_deg"]) / 2) ** 2
    fail.check(abs(sun["extent"] - omc) <= 1e-9 + 1e-6 * omc, f"sunrise: extent {sun['extent']} vs 1 - cos = {omc}")
    lamp = sun["blender_sun_lamp"]
    for k in range(3):
        fail.check(abs(lamp["strength"] * lamp["color"][k] - sun["irradiance"][k]) <= 1e-5 * lamp["strength"],
                   f"sunrise: strength x colour != E_sun in channel {k}")

    # Residual + sun = input, per channel, with numpy's own solid angles.
    residual_path = os.path.join(out, "residual.exr")
    if fail.check(os.path.isfile(residual_path), "sunrise: no residual.exr"):
        res = read_rgb(residual_path)
        fail.check(res.shape == rgb.shape, f"sunrise: residual is {res.shape}, input {rgb.shape}")
        p_in, p_res = power(rgb), power(res)
        for k in range(3):
            total = p_res[k] + sun["irradiance"][k]
            fail.check(abs(total - p_in[k]) <= 1e-3 * p_in[k],
                       f"sunrise: residual + sun = {total:.6g} in channel {k}, input {p_in[k]:.6g}")
        fail.check(bool(np.all(np.isfinite(res))) and float(res.min()) >= 0.0, "sunrise: residual has negative or non-finite texels")
        changed = np.any(res != rgb, axis=2)
        far = directions(h, w)[changed] @ d
        reach = math.radians(sun["max_radius_deg"]) + 2 * math.pi / h
        fail.check(bool(np.all(far >= math.cos(reach))), "sunrise: the residual differs from the input away from the sun")
        fail.check(float((res @ LUMA).max()) < 0.05 * float((rgb @ LUMA).max()), "sunrise: the residual still holds the sun")

    # The sIBL [Sun], read back as "u, v from the top-left".
    if fail.check(os.path.isfile(sibl), "sunrise: no .ibl written"):
        s = read_sibl(sibl)
        try:
            u, v = float(s["SUNu"]), float(s["SUNv"])
            color = [int(c) for c in s["SUNcolor"].split(",")]
            multi = float(s["SUNmulti"])
        except (KeyError, ValueError) as e:
            fail.check(False, f"sunrise: bad [Sun] section {s}: {e}")
            return
        fail.check(angle_deg(uv_direction(u, v), d) < 0.01, f"sunrise: SUNu {u} SUNv {v} is not the sun's direction")
        fail.check(v < 0.5, f"sunrise: SUNv {v} should be above the middle row (the sun is above the horizon)")
        fail.check(max(color) == 255 and min(color) >= 0, f"sunrise: SUNcolor {color}")
        for k in range(3):
            fail.check(abs(color[k] / 255 * multi - sun["irradiance"][k]) <= 0.005 * multi + 1e-9,
                       f"sunrise: SUNcolor/255 x SUNmulti != E_sun in channel {k}")
        # Compare: our own .ibl is 0 deg away; one with the sun moved 10 deg in azimuth along the
        # horizon row is about 10 cos(elevation) deg away.
        rc, stdout, err, problem = run_ibl(ibl, ["analyze", path, "--compare-sibl", sibl, "--json"])
        if fail.check(problem is None and rc == 0, f"sunrise: --compare-sibl exit {rc} ({problem}): {err.strip()}"):
            c = json.loads(stdout)["compare_sibl"]
            fail.check(c["angle_deg"] < 0.01, f"sunrise: compare with our own .ibl gives {c['angle_deg']} deg")
        moved = os.path.join(scratch, "moved.ibl")
        u2 = (u + 10.0 / 360.0) % 1.0
        with open(moved, "w") as f:
            f.write("[Header]\nName = \"moved\"\n\n[Sun]\n--ten degrees of azimuth off\n"
                    f"SUNcolor = 255,255,255\nSUNmulti = 1.0\nSUNu = {u2:.6f}\nSUNv = {v:.6f}\n")
        want = angle_deg(uv_direction(u2, v), d)
        rc, stdout, err, problem = run_ibl(ibl, ["analyze", path, "--compare-sibl", moved])
        if fail.check(problem is None and rc == 0, f"sunrise: --compare-sibl exit {rc} ({problem}): {err.strip()}"):
            line = [l for l in stdout.splitlines() if l.startswith("sIBL:")]
            fail.check(len(line) == 1 and f"is {want:.3f} deg from our sun" in line[0],
                       f"sunrise: compare printed {line}, want {want:.3f} deg")

    # Nothing is replaced without --force; with it, everything is.
    before = os.path.getmtime(os.path.join(out, "analysis.json"))
    rc, stdout, err, problem = run_ibl(ibl, ["analyze", path, "-o", out])
    fail.check(problem is None and rc == 1 and "exists" in err and "--force" in err,
               f"sunrise: rerun without --force: exit {rc} ({problem}): {err.strip()}")
    fail.check(os.path.getmtime(os.path.join(out, "analysis.json")) == before, "sunrise: analysis.json was replaced")
    rc, stdout, err, problem = run_ibl(ibl, ["analyze", path, "-o", out, "--force"])
    fail.check(problem is None and rc == 0 and "decision:    yes" in stdout,
               f"sunrise: rerun with --force: exit {rc} ({problem}): {err.strip()}")
    print(f"sunrise: sun at azimuth {sun['azimuth_deg']:.3f}, elevation {sun['elevation_deg']:.3f} deg "
          f"({err_deg:.4f} deg from numpy's centroid of {count} texels), half-angle {sun['half_angle_deg']:.3f} deg, "
          f"E_sun {np.round(sun['irradiance'], 4).tolist()}, share {sun['share']:.3f}", flush=True)


def check_courtyard(ibl, maps, scratch, fail):
    path = os.path.join(maps, "courtyard.exr")
    out = os.path.join(scratch, "courtyard")
    rc, stdout, err, problem = run_ibl(ibl, ["analyze", path, "-o", out, "--json"])
    if not fail.check(problem is None and rc == 0, f"courtyard: exit {rc} ({problem}): {err.strip()}"):
        return
    got = json.loads(stdout)
    fail.check(got["has_sun"] is False and got["sun"] is None, f"courtyard: a sun was found ({got['reason']})")
    res = read_rgb(os.path.join(out, "residual.exr"))
    fail.check(bool(np.array_equal(res, read_rgb(path))), "courtyard: without a sun the residual must be the input")
    # No sun, no [Sun]: refused, and nothing written.
    sibl = os.path.join(scratch, "courtyard.ibl")
    rc, stdout, err, problem = run_ibl(ibl, ["analyze", path, "--sibl", sibl])
    fail.check(problem is None and rc == 1 and "no dominant light" in err and not os.path.exists(sibl),
               f"courtyard: --sibl without a sun: exit {rc} ({problem}): {err.strip()}")
    print(f"courtyard: no sun ({got['reason']}); {got['regions_found']} bright regions", flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--ibl", required=True)
    ap.add_argument("--maps", required=True)
    ap.add_argument("--scratch", required=True)
    args = ap.parse_args()
    needed = [os.path.join(args.maps, m) for m in ("sunrise.exr", "courtyard.exr")]
    missing = [p for p in needed if not os.path.isfile(p)]
    if missing:
        print("skipping: blender-data maps not found:", ", ".join(missing))
        return 77
    shutil.rmtree(args.scratch, ignore_errors=True)
    os.makedirs(args.scratch)
    fail = Failures()
    check_sunrise(args.ibl, args.maps, args.scratch, fail)
    check_courtyard(args.ibl, args.maps, args.scratch, fail)
    return fail.finish("ibl analyze")


if __name__ == "__main__":
    sys.exit(main())
