#!/usr/bin/python3
"""`ibl prefilter` end to end on a half sky (L = 1 above the horizon, 0 below), whose diffuse
map has the closed form E/pi = (1 + n_z) / 2: the values written, the manifest, the refusal to
replace, and --reuse keeping the maps made from the same input at this tolerance or tighter.

    test_prefilter.py --ibl PATH/TO/ibl --scratch BUILD/tests/cli/prefilter_scratch
"""

import argparse
import json
import math
import os
import shutil
import sys

import numpy as np
import OpenImageIO as oiio

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
from cli_util import Failures, read_image, run_ibl  # noqa: E402


def read(path):
    return read_image(path)[1]


def write_half_sky(path, width=128):
    """L = 1 in the rows above the equator (an even height puts it on a row boundary)."""
    h = width // 2
    px = np.zeros((h, width, 3), dtype=np.float32)
    px[: h // 2] = 1.0
    out = oiio.ImageOutput.create(path)
    out.open(path, oiio.ImageSpec(width, h, 3, "float"))
    out.write_image(px)
    out.close()


def row_nz(height):
    """z of each row's centre, Blender's convention (row 0 at the top, v = 0.5 + asin(z)/pi)."""
    return np.array([math.cos(math.pi * (y + 0.5) / height) for y in range(height)])


def snapshot(folder):
    return {n: open(os.path.join(folder, n), "rb").read() for n in sorted(os.listdir(folder))}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ibl", required=True)
    ap.add_argument("--scratch", required=True)
    a = ap.parse_args()
    f = Failures()
    shutil.rmtree(a.scratch, ignore_errors=True)
    os.makedirs(a.scratch)
    src = os.path.join(a.scratch, "half.exr")
    write_half_sky(src)
    out = os.path.join(a.scratch, "maps")
    base = ["prefilter", src, "-o", out, "--method", "exact"]

    rc, so, se, problem = run_ibl(a.ibl, base + ["--exponents", "4"])
    f.check(problem is None and rc == 0, f"prefilter runs: rc {rc} {problem} {se}")
    if rc == 0:
        d = read(os.path.join(out, "diffuse.exr"))
        want = (1 + row_nz(d.shape[0])) / 2
        err = np.max(np.abs(d[..., 1] - want[:, None]))
        f.check(err < 0.005, f"diffuse = (1 + n_z)/2 within the tolerance 0.5%: max error {err:.5f}")
        p = read(os.path.join(out, "phong_4.exr"))
        # Around r = +z the whole lobe is lit (1), around -z none of it (0).
        f.check(p[0, :, 1].min() > 0.99 and p[-1, :, 1].max() < 0.01,
                f"phong_4 is 1 at the zenith and 0 at the nadir: {p[0, 0, 1]:.4f} {p[-1, 0, 1]:.4f}")
        m = json.load(open(os.path.join(out, "manifest.json")))
        f.check(sorted(e["lobe"] for e in m["maps"]) == ["diffuse", "phong_4"],
                f"manifest lists the two maps: {[e['lobe'] for e in m['maps']]}")
        f.check(all(e["measured"]["max_error"] <= 0.005 for e in m["maps"]),
                f"measured errors within the tolerance: {[e['measured']['max_error'] for e in m['maps']]}")
    before = snapshot(out)

    rc, so, se, problem = run_ibl(a.ibl, base + ["--exponents", "4"])
    f.check(problem is None and rc == 1 and "exists" in se and "--force" in se,
            f"refuses to replace without --force: rc {rc} {se}")
    f.check(snapshot(out) == before, "a refusal changes no file")

    rc, so, se, problem = run_ibl(a.ibl, base + ["--exponents", "4", "--reuse"])
    f.check(problem is None and rc == 0 and so.count("reused") == 2 and "wrote 0 maps" in so,
            f"--reuse keeps both maps: rc {rc} {so} {se}")
    f.check(snapshot(out) == before, "reusing changes no file")

    rc, so, se, problem = run_ibl(a.ibl, base + ["--exponents", "4,16", "--reuse"])
    f.check(problem is None and rc == 0 and so.count("reused") == 2 and "wrote 1 maps" in so,
            f"--reuse makes only the new lobe: rc {rc} {so} {se}")
    after = snapshot(out)
    f.check(all(after[n] == before[n] for n in ("diffuse.exr", "phong_4.exr")), "the reused maps are untouched")
    m = json.load(open(os.path.join(out, "manifest.json")))
    f.check(sorted(e["lobe"] for e in m["maps"]) == ["diffuse", "phong_16", "phong_4"],
            f"the manifest lists old and new: {[e['lobe'] for e in m['maps']]}")

    # A tighter tolerance than the maps were made at is not met by them: they would be
    # replaced, which needs --force.
    rc, so, se, problem = run_ibl(a.ibl, base + ["--exponents", "4", "--reuse", "--tolerance", "0.001"])
    f.check(problem is None and rc == 1 and "exists" in se, f"a tighter tolerance is not reused: rc {rc} {se}")

    # A width set by hand that cannot meet the tolerance: the maps are written, and both the
    # command and the manifest say the tolerance is not met (the half sky's kink at the
    # horizon errs by about h / 4 of the slope on a 16-wide map, 5% of the peak).
    coarse = os.path.join(a.scratch, "coarse")
    rc, so, se, problem = run_ibl(a.ibl, ["prefilter", src, "-o", coarse, "--method", "exact", "--width", "16",
                                          "--exponents", ""])
    f.check(problem is None and rc == 0, f"a coarse prefilter runs: rc {rc} {problem} {se}")
    f.check("warning: diffuse: the tolerance 0.005 is not met: measured error" in se and "width 16" in se,
            f"the command warns that the tolerance is not met: {se!r}")
    if rc == 0:
        m = json.load(open(os.path.join(coarse, "manifest.json")))
        e = [e for e in m["maps"] if e["lobe"] == "diffuse"][0]
        f.check(e["tolerance_met"] is False and e["measured"]["max_error"] > 0.005 and "not met" in e["reason"],
                f"the manifest says so: {e.get('tolerance_met')} {e['measured']['max_error']} {e.get('reason')!r}")
        f.check(all(e["tolerance_met"] is True for e in json.load(open(os.path.join(out, "manifest.json")))["maps"]),
                "the maps that meet it say so")
    return f.finish("ibl prefilter")


if __name__ == "__main__":
    sys.exit(main())
