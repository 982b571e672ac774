#!/usr/bin/python3
"""How wide must a prefiltered map be for each reader's interpolation? (issue 16, deliverable 2)

    /usr/bin/python3 scripts/interpolation_bench.py --ibl build/cli/ibl MAP --out docs/interpolation_bench.csv

For each Phong exponent, the map is made by the sh method (its series and exact spot sums, so
every width holds samples of the same function) at widths 256..2048 and at a reference width
four times the largest, all by `ibl prefilter --method sh --width W --no-verify`. Each width is
then read back at the reference's texel centres (none of them on the coarser grid) by:

  - bilinear, as the core's lookup and Blender's Environment Texture "Linear" read it;
  - the uniform cubic B-spline (Blender's "Cubic": Cycles and EEVEE weigh a 4 x 4 footprint by
    the B-spline, which smooths and does not pass through the texels), of the texels as
    stored: what a Cubic reader of today's maps returns;
  - the same B-spline of the map's interpolation coefficients (Unser, Aldroubi & Eden 1991:
    the texels filtered by the inverse of the sampled B-spline, (1, 4, 1) / 6, so that the
    spline passes through every texel): what a Cubic reader would return if the file held the
    coefficients instead of the texels.

The coefficients are solved on the sphere's own periodic paths: along each row (longitude
wraps), and along each full meridian circle, down one column and up the column opposite
(azimuth + 180 degrees), so the spline is smooth over the poles; a reader's out-of-range rows
are the rows across the pole, half a turn round. Errors are luminance, relative to the
reference's peak, at the reference's texel centres within 80 degrees of the equator (the pole
caps are read by a separate rule in the core and the addon). Writes one CSV row per exponent,
width and reader.
"""

import argparse
import csv
import os
import subprocess
import sys
import tempfile

import numpy as np
import OpenImageIO as oiio

LUM = np.array([0.2126, 0.7152, 0.0722])


def make(ibl, source, n, width, folder):
    out = os.path.join(folder, f"n{n}_w{width}")
    subprocess.run([ibl, "prefilter", source, "-o", out, "--exponents", str(n), "--method", "sh",
                    "--width", str(width), "--no-verify"], check=True, stdout=subprocess.DEVNULL)
    name = f"phong_{n:g}.exr"
    buf = oiio.ImageBuf(os.path.join(out, name))
    px = buf.get_pixels(oiio.FLOAT)
    if px is None:
        sys.exit(f"{out}/{name}: unreadable")
    return px[:, :, :3] @ LUM  # luminance: the readers are linear, so one channel stands for three


def periodic_prefilter(a, axis):
    """Coefficients c with (c[k-1] + 4 c[k] + c[k+1]) / 6 = a[k], periodic along `axis`."""
    n = a.shape[axis]
    k = np.fft.fftfreq(n) * n
    b = (4.0 + 2.0 * np.cos(2.0 * np.pi * k / n)) / 6.0
    shape = [1] * a.ndim
    shape[axis] = n
    return np.real(np.fft.ifft(np.fft.fft(a, axis=axis) / b.reshape(shape), axis=axis))


def coefficients(m):
    """Interpolation coefficients of an equirect map (rows top to bottom), periodic in
    longitude and along each meridian circle."""
    h, w = m.shape
    c = periodic_prefilter(m, axis=1)
    # The meridian circle through column x: rows 0..h-1 of column x, then rows h-1..0 of
    # column x + w/2.
    circle = np.concatenate([c, np.roll(c, -w // 2, axis=1)[::-1, :]], axis=0)
    circle = periodic_prefilter(circle, axis=0)
    return circle[:h, :]


def bspline_weights(t):
    """Uniform cubic B-spline weights of the four texels around a point t in [0, 1) past the
    second of them."""
    t2, t3 = t * t, t * t * t
    return np.stack([(1 - t) ** 3 / 6, (3 * t3 - 6 * t2 + 4) / 6, (-3 * t3 + 3 * t2 + 3 * t + 1) / 6, t3 / 6])


def read(m, xs, ys, kind):
    """m at continuous texel coordinates xs, ys (texel centres at i + 0.5)."""
    h, w = m.shape
    fx, fy = xs - 0.5, ys - 0.5
    ix, iy = np.floor(fx).astype(int), np.floor(fy).astype(int)
    tx, ty = fx - ix, fy - iy

    def texel(r, col):
        # rows across a pole: the row on the other side, half a turn round
        col = np.where((r < 0) | (r >= h), col + w // 2, col) % w
        r = np.where(r < 0, -1 - r, np.where(r >= h, 2 * h - 1 - r, r))
        return m[r, col]

    if kind == "bilinear":
        r0 = np.clip(iy, 0, h - 1)
        r1 = np.clip(iy + 1, 0, h - 1)
        x0, x1 = ix % w, (ix + 1) % w
        return ((1 - ty) * ((1 - tx) * m[r0, x0] + tx * m[r0, x1]) + ty * ((1 - tx) * m[r1, x0] + tx * m[r1, x1]))
    wx, wy = bspline_weights(tx), bspline_weights(ty)
    out = np.zeros_like(xs, dtype=np.float64)
    for j in range(4):
        for i in range(4):
            out += wy[j] * wx[i] * texel(iy - 1 + j, ix - 1 + i)
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ibl", required=True)
    ap.add_argument("map")
    ap.add_argument("--out", required=True)
    ap.add_argument("--exponents", default="20.2,64,203,645,2048,4096")
    ap.add_argument("--widths", default="256,512,1024,2048")
    a = ap.parse_args()
    widths = [int(w) for w in a.widths.split(",")]
    ref_width = 4 * max(widths)
    rows = []
    with tempfile.TemporaryDirectory(prefix="ibl-interp-") as folder:
        for n_text in a.exponents.split(","):
            n = float(n_text)
            ref = make(a.ibl, a.map, n, ref_width, folder)
            rh, rw = ref.shape
            peak = ref.max()
            # The reference's texel centres within 80 degrees of the equator, every 3rd.
            yy, xx = np.mgrid[0:rh:3, 0:rw:3]
            lat = 90.0 - 180.0 * (yy + 0.5) / rh
            keep = np.abs(lat) < 80.0
            yy, xx = yy[keep], xx[keep]
            truth = ref[yy, xx]
            for w in widths:
                m = make(a.ibl, a.map, n, w, folder)
                h = m.shape[0]
                xs, ys = (xx + 0.5) * w / rw, (yy + 0.5) * h / rh
                coef = coefficients(m)
                for kind, src, how in (("bilinear", m, "bilinear"), ("cubic of the texels", m, "cubic"),
                                       ("cubic of the coefficients", coef, "cubic")):
                    err = np.abs(read(src, xs, ys, how) - truth) / peak
                    rows.append({"exponent": n_text, "width": w, "reader": kind, "max_error": float(err.max()),
                                 "mean_error": float(err.mean())})
                    print(f"n={n_text:>6} width {w:5d} {kind:26s} max {100 * err.max():8.4f}%  mean {100 * err.mean():8.5f}%",
                          flush=True)
    with open(a.out + ".partial", "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=["exponent", "width", "reader", "max_error", "mean_error"])
        wr.writeheader()
        for r in rows:
            wr.writerow({**r, "max_error": f"{r['max_error']:.6g}", "mean_error": f"{r['mean_error']:.6g}"})
    os.replace(a.out + ".partial", a.out)


if __name__ == "__main__":
    main()
