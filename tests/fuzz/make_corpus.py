#!/usr/bin/python3
"""Writes the fuzzers' seed corpora, tests/fuzz/corpus/<harness>/.

    /usr/bin/python3 tests/fuzz/make_corpus.py

(the Debian interpreter: it has numpy and OpenImageIO's bindings). The seeds are the small
files of tests/data/ and examples/ plus synthetic ones made here, each a few KB at most: the
formats and variants a reader has separate code for (EXR compressions, tiles, mipmaps, half;
RLE and flat Radiance; PNG grey, palette-free RGBA and 16 bit; TIFF strips, tiles, float), so
the fuzzer starts inside every branch rather than having to discover each header. The values
are fixed formulas, with one bright texel as a sun, so no randomness.

c_api seeds are 5 setting bytes (tests/fuzz/c_api.cpp) followed by a map file.
"""

import os
import shutil
import sys

import numpy as np
import OpenImageIO as oiio

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CORPUS = os.path.join(ROOT, "tests", "fuzz", "corpus")
MAX_SEED = 8192  # bytes; the fuzzers' -max_len is 4096 to 16384 (scripts/fuzz.sh)
FIXED_DATE = "2000:01:01 00:00:00"  # OpenEXR writes the time otherwise: seeds would differ


def sky(width, height, channels=3):
    """A smooth sky with one bright texel (a sun), so the sun analysis has something to find."""
    y, x = np.mgrid[0:height, 0:width].astype(np.float32)
    img = np.zeros((height, width, channels), np.float32)
    for c in range(channels):
        img[..., c] = 0.2 + 0.5 * (1 - y / height) + 0.05 * c + 0.01 * x / width
    img[height // 4, width // 3, :3] = 500.0
    return img


def write(path, pixels, fmt, **attrs):
    height, width, channels = pixels.shape
    spec = oiio.ImageSpec(width, height, channels, fmt)
    spec.attribute("DateTime", FIXED_DATE)
    tile = attrs.pop("tile", None)
    if tile:
        spec.tile_width, spec.tile_height = tile
    for key, value in attrs.items():
        spec.attribute(key, value)
    out = oiio.ImageOutput.create(path)
    if out is None or not out.open(path, spec):
        sys.exit(f"cannot write {path}: {oiio.geterror()}")
    data = pixels
    if fmt == "uint8":
        data = np.clip(pixels / 2 * 255, 0, 255).astype(np.uint8)
    elif fmt == "uint16":
        data = np.clip(pixels / 2 * 65535, 0, 65535).astype(np.uint16)
    if not out.write_image(data):
        sys.exit(f"cannot write {path}: {out.geterror()}")
    out.close()


def synthetic_images(folder):
    """Writes the synthetic image seeds into folder; returns their paths."""
    made = []

    def add(name, pixels, fmt, **attrs):
        path = os.path.join(folder, name)
        write(path, pixels, fmt, **attrs)
        made.append(path)

    for comp in ("none", "rle", "zips", "zip", "piz", "pxr24", "b44", "b44a", "dwaa"):
        add(f"exr_{comp}.exr", sky(16, 8), "half", compression=comp)
    add("exr_float_zip.exr", sky(16, 8), "float", compression="zip")
    add("exr_tiled.exr", sky(16, 8), "half", tile=(8, 8), compression="zip")
    add("exr_rgba_tiled.exr", sky(16, 8, 4), "half", tile=(4, 4), compression="rle")
    add("exr_y.exr", sky(16, 8, 1), "half", compression="none")
    add("hdr_rle.hdr", sky(32, 16), "float")  # width 8 to 32767: RLE scanlines
    add("hdr_flat.hdr", sky(4, 2), "float")   # narrower than 8: flat scanlines
    add("png_rgb8.png", sky(16, 8), "uint8")
    add("png_grey16.png", sky(16, 8, 1), "uint16")
    add("png_ga8.png", sky(16, 8, 2), "uint8")
    add("png_rgba16.png", sky(16, 8, 4), "uint16")
    add("tif_float.tif", sky(16, 8), "float", compression="none")
    add("tif_half_zip.tif", sky(16, 8), "half", compression="zip")
    add("tif_uint8_lzw.tif", sky(16, 8), "uint8", compression="lzw")
    add("tif_uint16_tiled.tif", sky(16, 8), "uint16", tile=(16, 16), compression="zip")
    add("tif_rgba8_packbits.tif", sky(16, 8, 4), "uint8", compression="packbits")
    # A mipmapped tiled EXR, as maketx would make for a texture.
    path = os.path.join(folder, "exr_mipmap.exr")
    buf = oiio.ImageBuf(oiio.ImageSpec(16, 8, 3, "half"))
    buf.set_pixels(oiio.ROI(0, 16, 0, 8, 0, 1, 0, 3), sky(16, 8))
    config = oiio.ImageSpec()
    config.attribute("maketx:fileformatname", "openexr")
    config.attribute("tile_width", 8)
    config.attribute("tile_height", 8)
    config.attribute("DateTime", FIXED_DATE)
    if oiio.ImageBufAlgo.make_texture(oiio.MakeTxTexture, buf, path, config):
        made.append(path)
    return made


# Scenes reaching every reader of scene_file.cpp: each key, each object type, the "mirror"
# exponent, null for infinity. "mesh.obj" is the quad the harness writes beside them.
SCENES = {
    "empty.json": "{}",
    "all_keys.json": """{
  "comment": "every key",
  "camera": {"position": [0, -5, 1], "look_at": [0, 0, 0.5], "up": [0, 0, 1], "fov": 40,
             "width": 32, "height": 18},
  "environment": {"map": "builtin:sky", "rotation": 30, "intensity": 1.5, "split_sun": false},
  "materials": {"grey": {"albedo": 0.5}, "gloss": {"albedo": [0.2, 0.3, 0.4], "specular": 1,
                "exponent": 64, "mix": 0.5}, "chrome": {"exponent": "mirror", "mix": 1}},
  "objects": [
    {"type": "sphere", "name": "s", "material": "gloss", "center": [0, 0, 1], "radius": 0.5},
    {"type": "box", "material": "grey", "min": [-1, -1, 0], "max": [-0.5, -0.5, 0.5]},
    {"type": "plane", "material": "grey", "point": [0, 0, 0], "normal": [0, 0, 1], "size": null},
    {"type": "mesh", "material": "chrome", "file": "mesh.obj", "scale": 2, "translate": [1, 0, 0]},
    {"type": "mandelbulb", "material": "grey", "center": [0, 2, 1], "scale": 0.5, "power": 8,
     "iterations": 4, "max_steps": 16, "epsilon": 0.001}
  ],
  "floor": {"enabled": true, "height": 0, "shadows": true, "occlusion": false,
            "occlusion_distance": null, "sun_samples": 4, "env_samples": 8},
  "render": {"samples": 1, "jitter": false, "sun_samples": 2, "secondary_rays": true,
             "secondary_samples": 2, "bent_normals": true, "specular_clamp": 10,
             "tonemap_before_average": true, "tonemap": "reinhard", "exposure": -1,
             "tolerance": 0.01, "seed": 7}
}""",
    "mesh_only.json": """{"materials": {"m": {}}, "objects": [{"type": "mesh", "material": "m",
 "file": "mesh.obj"}]}""",
}

# OBJ statements of every kind load_obj parses or skips, and meshes whose BVH takes each
# branch: a grid (SAH splits), coincident centroids (the split in half), degenerate faces.
OBJS = {
    "forms.obj": """# every corner form, negative indices, a polygon
o thing
g group
s 1
usemtl none
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
vt 0 0
vn 0 0 1
vn 0 0 -1
f 1 2 3
f 1/1 2/1 3/1
f 1//1 3//2 4//1
f 1/1/1 2/1/1 3/1/1 4/1/1
f -4 -3 -2 -1
""",
    "degenerate.obj": "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 4\nf 1 1 1\n",
    "coincident.obj": "".join(f"v {x} 0 0\nv {-x} 1 0\nv 0 {-1 - x} 0\n" for x in range(8))
    + "".join(f"f {3 * i + 1} {3 * i + 2} {3 * i + 3}\n" for i in range(8)),
    "grid.obj": "".join(f"v {x} {y} {0.1 * x * y}\n" for y in range(6) for x in range(6))
    + "".join(f"f {6 * y + x + 1} {6 * y + x + 2} {6 * y + x + 8} {6 * y + x + 7}\n"
              for y in range(5) for x in range(5)),
}


def small_files(folder, suffixes):
    names = sorted(os.listdir(folder)) if os.path.isdir(folder) else []
    return [os.path.join(folder, n) for n in names
            if n.endswith(suffixes) and os.path.getsize(os.path.join(folder, n)) <= MAX_SEED]


def reset(harness):
    folder = os.path.join(CORPUS, harness)
    shutil.rmtree(folder, ignore_errors=True)
    os.makedirs(folder)
    return folder


def main():
    images = reset("load_image")
    for path in small_files(os.path.join(ROOT, "tests", "data"), (".exr", ".hdr", ".png", ".tif")):
        shutil.copy(path, images)
    for path in small_files(os.path.join(ROOT, "examples", "maps"), (".exr", ".hdr")):
        shutil.copy(path, images)
    synthetic_images(images)
    for name in sorted(os.listdir(images)):
        if os.path.getsize(os.path.join(images, name)) > MAX_SEED:
            os.remove(os.path.join(images, name))  # a variant that came out too big to seed

    # The C ABI: each map under 4 KB with a few setting prefixes, one per method, with and
    # without the check, a cancel on one.
    c_api = reset("c_api")
    prefixes = [bytes([m << 2 | v << 5, w, e | t << 3, 0x31, s])
                for m, v, w, e, t, s in [(0, 1, 0, 4, 0, 0), (1, 1, 16, 1, 1, 1), (2, 0, 32, 5, 2, 2),
                                         (3, 1, 8, 6, 3, 3), (4, 0, 16, 2, 0, 0x85)]]
    maps = [p for p in sorted(os.listdir(images))
            if os.path.getsize(os.path.join(images, p)) <= 4096 - 5]
    for i, name in enumerate(maps):
        with open(os.path.join(images, name), "rb") as f:
            body = f.read()
        prefix = prefixes[i % len(prefixes)]
        with open(os.path.join(c_api, os.path.splitext(name)[0] + ".bin"), "wb") as f:
            f.write(prefix + body)

    scenes = reset("scene_file")
    for path in small_files(os.path.join(ROOT, "examples"), (".json",)):
        shutil.copy(path, scenes)
    objs = reset("obj")
    for path in small_files(os.path.join(ROOT, "examples"), (".obj",)):
        shutil.copy(path, objs)
    for folder, texts in ((scenes, SCENES), (objs, OBJS)):
        for name, text in texts.items():
            with open(os.path.join(folder, name), "w") as f:
                f.write(text)
    for harness in ("load_image", "c_api", "scene_file", "obj"):
        folder = os.path.join(CORPUS, harness)
        print(f"{harness}: {len(os.listdir(folder))} seeds")


if __name__ == "__main__":
    main()
