#!/usr/bin/python3
"""Makes a large test panorama: a real map upsampled to WIDTH x WIDTH/2, plus a sharp sun.

    /usr/bin/python3 scripts/make_large_map.py SOURCE.exr WIDTH OUT.exr

Issue 16 asks for 8k and 16k inputs made by a script and kept out of the repo. Upsampling
alone blurs the source's own sun over many texels, which is not what an 8k or 16k HDRI
holds, so a sharp sun is added: a disc the real sun's size (0.53 deg across) at 35 deg
elevation, azimuth 120 deg (away from sunrise.exr's own sun), whose irradiance at normal
incidence is 20 times the upsampled map's mean radiance times pi. Each texel near the disc
gets the fraction of its area inside it (8 x 8 subsamples per texel), so the sun carries
the same energy at every width, and the same file comes out of every run (no random
numbers).

The output is float RGB EXR with PIZ (lossless), written to a temporary beside OUT and
renamed, so an interrupted run leaves no half file. OUT must not exist.
"""

import math
import os
import sys

import numpy as np
import OpenImageIO as oiio

SUN_RADIUS = math.radians(0.53 / 2)
SUN_ELEVATION = math.radians(35.0)
SUN_AZIMUTH = math.radians(120.0)
SUN_TO_SKY = 20.0
SUBSAMPLES = 8


def fail(message):
    sys.stderr.write(f"make_large_map.py: {message}\n")
    sys.exit(1)


def sun_direction():
    ce = math.cos(SUN_ELEVATION)
    return np.array([ce * math.cos(SUN_AZIMUTH), ce * math.sin(SUN_AZIMUTH), math.sin(SUN_ELEVATION)])


def texel_directions(width, height, xs, ys):
    """Directions (Blender's convention, DESIGN.md section 3) at pixel coordinates xs, ys
    (continuous, y = 0 the top edge)."""
    u = xs / width
    v = 1.0 - ys / height
    phi = (0.5 - u) * 2.0 * math.pi
    elevation = (v - 0.5) * math.pi
    ce = np.cos(elevation)
    return np.stack([ce * np.cos(phi), ce * np.sin(phi), np.sin(elevation)], axis=-1)


def add_sun(pixels, mean_radiance):
    height, width, _ = pixels.shape
    d = sun_direction()
    # The sun's pixel window, with a margin of two texels.
    u = 0.5 - math.atan2(d[1], d[0]) / (2 * math.pi)
    v = 0.5 + math.asin(d[2]) / math.pi
    cx, cy = u * width, (1.0 - v) * height
    ry = SUN_RADIUS / math.pi * height + 2
    rx = ry / math.cos(SUN_ELEVATION) + 2
    x0, x1 = int(math.floor(cx - rx)), int(math.ceil(cx + rx))
    y0, y1 = int(math.floor(cy - ry)), int(math.ceil(cy + ry))
    offsets = (np.arange(SUBSAMPLES) + 0.5) / SUBSAMPLES
    xs = (np.arange(x0, x1)[:, None] + offsets[None, :]).reshape(-1)
    ys = (np.arange(y0, y1)[:, None] + offsets[None, :]).reshape(-1)
    gx, gy = np.meshgrid(xs, ys)
    dirs = texel_directions(width, height, gx, gy)
    inside = (dirs @ d) >= math.cos(SUN_RADIUS)
    # Coverage of each texel (subsample fraction): the texel's radiance gains coverage * L_sun.
    cover = inside.reshape(y1 - y0, SUBSAMPLES, x1 - x0, SUBSAMPLES).mean(axis=(1, 3))
    solid_angle = 2 * math.pi * (1 - math.cos(SUN_RADIUS))
    e_sun = SUN_TO_SKY * math.pi * mean_radiance
    l_sun = e_sun / solid_angle  # radiance of the disc: E_sun over its solid angle
    colour = np.array([1.0, 0.92, 0.82], np.float32)
    cols = np.arange(x0, x1) % width
    pixels[y0:y1, cols, :] += (cover[:, :, None] * l_sun * colour[None, None, :]).astype(np.float32)
    return e_sun


def main():
    if len(sys.argv) != 4:
        fail("usage: make_large_map.py SOURCE.exr WIDTH OUT.exr")
    source, width, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    if width < 64 or width % 2 or width > 65536:
        fail(f"width {width}: must be even, 64 to 65536")
    if os.path.exists(out):
        fail(f"{out}: exists (remove it first; this script never overwrites a file)")
    buf = oiio.ImageBuf(source)
    if buf.has_error:
        fail(f"{source}: {buf.geterror()}")
    spec = buf.spec()
    roi = oiio.ROI(0, width, 0, width // 2, 0, 1, 0, 3)
    big = oiio.ImageBufAlgo.resize(buf, roi=roi)
    if big.has_error:
        fail(f"{source}: resize to {width}: {big.geterror()}")
    pixels = big.get_pixels(oiio.FLOAT).reshape(width // 2, width, 3)
    del big
    # The resize filter rings below zero next to sharp edges; radiance cannot be negative.
    np.maximum(pixels, 0.0, out=pixels)
    # The mean radiance by solid angle (rows weighted by cos of latitude).
    rows = (np.arange(width // 2) + 0.5) / (width // 2)
    weight = np.cos((0.5 - rows) * math.pi)
    mean = float((pixels.mean(axis=(1, 2)) * weight).sum() / weight.sum())
    e_sun = add_sun(pixels, mean)
    tmp = out + ".partial.exr"
    outspec = oiio.ImageSpec(width, width // 2, 3, oiio.FLOAT)
    outspec.attribute("compression", "piz")
    o = oiio.ImageOutput.create(tmp)
    if o is None or not o.open(tmp, outspec):
        fail(f"{tmp}: cannot write ({oiio.geterror()})")
    if not o.write_image(pixels):
        fail(f"{tmp}: write failed ({o.geterror()})")
    o.close()
    os.replace(tmp, out)
    print(f"{out}: {width}x{width // 2} from {source} ({spec.width}x{spec.height}), "
          f"sun E = {e_sun:.4g} (x{SUN_TO_SKY:g} the sky's pi * mean {mean:.4g})")


if __name__ == "__main__":
    main()
