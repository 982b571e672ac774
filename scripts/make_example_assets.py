#!/usr/bin/python3
"""Makes the examples' small assets: the open box mesh and the spots map.

    /usr/bin/python3 scripts/make_example_assets.py   (writes into examples/)

The open box is five solid slabs (a floor and four walls, no lid) written as one OBJ: a
concave object, where plain IBL lights the inner walls with sky they cannot see. The spots
map is a dim sky with three small, very bright spots (single texels 10^4 times the sky):
the case where sampling methods show fireflies and a prefiltered lookup does not.
"""
import os
import sys

import numpy as np
import OpenImageIO as oiio

HERE = os.path.dirname(os.path.abspath(__file__))
EXAMPLES = os.path.join(HERE, "..", "examples")


def slab(lo, hi):
    """The 8 corners and 6 quads (outward, counter-clockwise) of an axis-aligned box."""
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    v = [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0),
         (x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)]
    quads = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]
    return v, quads


def write_open_box(path, inner=1.0, wall=0.1, height=1.2):
    o = inner + wall
    parts = [((-o, -o, 0.0), (o, o, wall)),            # floor of the box
             ((-o, -o, wall), (-inner, o, height)),    # walls
             ((inner, -o, wall), (o, o, height)),
             ((-inner, -o, wall), (inner, -inner, height)),
             ((-inner, inner, wall), (inner, o, height))]
    lines = ["# An open box: five solid slabs, no lid (made by scripts/make_example_assets.py)"]
    base = 1
    for lo, hi in parts:
        v, quads = slab(lo, hi)
        lines += ["v %.6f %.6f %.6f" % p for p in v]
        lines += ["f %d %d %d %d" % tuple(base + i for i in q) for q in quads]
        base += len(v)
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def write_spots(path, width=256, height=128):
    y = (np.arange(height) + 0.5) / height          # 0 at the top
    elevation = (0.5 - y) * np.pi
    sky = np.where(elevation > 0, 0.25 + 0.35 * np.sin(elevation), 0.12)
    img = np.zeros((height, width, 3), np.float32)
    img[:] = sky[:, None, None] * np.array([0.8, 0.9, 1.0], np.float32)
    # Three single-texel spots of very different colours and strengths.
    for (u, v, rgb) in [(0.30, 0.30, (9000, 8000, 6000)), (0.62, 0.22, (2000, 4000, 9000)),
                        (0.80, 0.40, (6000, 2500, 1500))]:
        img[int(v * height), int(u * width)] = rgb
    spec = oiio.ImageSpec(width, height, 3, "half")
    spec.attribute("compression", "zip")
    out = oiio.ImageOutput.create(path)
    if not out or not out.open(path, spec):
        sys.exit("cannot write %s: %s" % (path, oiio.geterror()))
    out.write_image(img)
    out.close()


def main():
    os.makedirs(os.path.join(EXAMPLES, "maps"), exist_ok=True)
    write_open_box(os.path.join(EXAMPLES, "open_box.obj"))
    write_spots(os.path.join(EXAMPLES, "maps", "spots.exr"))
    print("wrote examples/open_box.obj and examples/maps/spots.exr")


if __name__ == "__main__":
    main()
