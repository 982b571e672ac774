#!/usr/bin/python3
"""Writes the hostile-input corpus: small files a careless or malicious user could hand to
`ibl`, each meant to fail cleanly (a message naming the file and the problem, exit 1, nothing
written). tests/cli/test_hostile.py holds what each must do.

    /usr/bin/python3 scripts/make_hostile_data.py OUTPUT_FOLDER

Nothing large is stored: a file that must be big (a 65 MB scene, a 2 GB OBJ) is made sparse,
and one that must be many (100001 objects) is written here, at test time, into the test's
scratch folder. Deterministic: no random numbers, no clocks.
"""

import json
import os
import struct
import sys
import zlib

import numpy as np
import OpenImageIO as oiio


def write_image(path, pixels, fmt="float", attributes=None):
    h, w, c = pixels.shape
    spec = oiio.ImageSpec(w, h, c, fmt)
    spec.attribute("DateTime", "2000:01:01 00:00:00")
    if path.endswith(".exr"):
        spec.attribute("compression", "none")
    for k, v in (attributes or {}).items():
        spec.attribute(k, v)
    out = oiio.ImageOutput.create(path)
    if out is None or not out.open(path, spec):
        raise RuntimeError(f"{path}: {oiio.geterror()}")
    out.write_image(pixels)
    out.close()


def write_bytes(path, data):
    with open(path, "wb") as f:
        f.write(data)


def ramp(w=16, h=8):
    y, x = np.mgrid[0:h, 0:w]
    img = np.stack([(1 + x + 16 * y) / 64.0] * 3, axis=-1)
    return img.astype(np.float32)


def png_chunk(kind, data):
    body = kind + data
    return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)


def png_claiming(width, height):
    """A PNG whose IHDR claims width x height, with one tiny IDAT: a lying header."""
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    idat = zlib.compress(b"\0" + b"\0" * 3)
    return b"\x89PNG\r\n\x1a\n" + png_chunk(b"IHDR", ihdr) + png_chunk(b"IDAT", idat) + png_chunk(b"IEND", b"")


def rgbe_file(width, height, scanlines=b"", exposure_line=""):
    head = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n" + exposure_line + "\n" + f"-Y {height} +X {width}\n"
    return head.encode() + scanlines


SCENE = {
    "camera": {"position": [0, -7, 1.7], "look_at": [0, 0, 0.45], "up": [0, 0, 1], "fov": 30,
               "width": 64, "height": 36},
    "environment": {"map": "builtin:sky", "split_sun": True},
    "materials": {"grey": {"albedo": 0.8, "mix": 0}},
    "objects": [{"type": "sphere", "center": [0, 0, 0.5], "radius": 0.5, "material": "grey"}],
    "render": {"samples": 1, "sun_samples": 1},
}


def scene(**changes):
    """SCENE with top-level sections updated: scene(camera={"fov": 0}) changes one key."""
    s = json.loads(json.dumps(SCENE))
    for section, value in changes.items():
        if isinstance(value, dict) and isinstance(s.get(section), dict):
            s[section].update(value)
        else:
            s[section] = value
    return s


def write_scene(path, s):
    with open(path, "w") as f:
        json.dump(s, f)


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "tests", "data", "hostile")
    os.makedirs(out, exist_ok=True)
    p = lambda name: os.path.join(out, name)

    # --- maps -------------------------------------------------------------------------------
    write_bytes(p("zeros.exr"), b"\0" * 16384)          # OpenImageIO once tried every reader
    write_bytes(p("zeros.bin"), b"\0" * 16384)
    write_bytes(p("random_bytes.hdr"), bytes((i * 7919 + 13) % 251 for i in range(4096)))
    write_image(p("flt_max.exr"), np.full((8, 16, 3), np.finfo(np.float32).max, np.float32))
    write_image(p("above_1e20.exr"), np.where(ramp() > 1.5, np.float32(1e25), ramp()).astype(np.float32))
    # RGBE with exponent byte 255: 2^128 times the mantissa, beyond float.
    write_bytes(p("rgbe_exponent255.hdr"), rgbe_file(16, 8, bytes([128, 128, 128, 255]) * 128))
    write_bytes(p("hdr_claims_65536.hdr"), rgbe_file(65536, 32768, bytes([128, 128, 128, 128]) * 64))
    write_bytes(p("hdr_lying_1024.hdr"), rgbe_file(1024, 512, bytes([128, 128, 128, 128]) * 10))
    write_bytes(p("hdr_bad_resolution.hdr"), b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y x +X 16\n")
    write_bytes(p("hdr_zero_size.hdr"), rgbe_file(0, 0))
    write_bytes(p("png_claims_100000.png"), png_claiming(100000, 100000))
    write_bytes(p("png_claims_16x8_no_data.png"), png_claiming(16, 8)[:-12])
    good_png = p("_tmp.png")
    write_image(good_png, (ramp() * 255 / 3).astype(np.uint8), "uint8")
    data = open(good_png, "rb").read()
    os.remove(good_png)
    write_bytes(p("png_truncated.png"), data[: len(data) // 2])
    bad_crc = bytearray(data)
    bad_crc[33 + 8] ^= 0xFF  # inside the first chunk after IHDR
    write_bytes(p("png_bad_crc.png"), bytes(bad_crc))
    tif = p("_tmp.tif")
    write_image(tif, ramp(), "float")
    data = open(tif, "rb").read()
    os.remove(tif)
    write_bytes(p("tiff_truncated.tif"), data[: len(data) // 3])
    write_bytes(p("jpeg_header_only.jpg"), b"\xff\xd8\xff\xe0\x00\x10JFIF\x00\x01\x01\x00\x00\x01\x00\x01\x00\x00")
    write_image(p("strip_4097x1.exr"), np.ones((1, 4097, 3), np.float32))
    write_image(p("tall_1x64.exr"), np.ones((64, 1, 3), np.float32))
    write_image(p("all_nan.exr"), np.full((8, 16, 3), np.nan, np.float32))
    # A header attribute declaring 2 GB (found by fuzzing: OpenEXR allocated it).
    write_bytes(p("exr_2gb_attribute.exr"), b"\x76\x2f\x31\x01\x02\x00\x00\x00capDate\0string\0" +
                struct.pack("<i", 0x7FFFFFF0) + b"xyz")
    write_bytes(p("exr_magic_only.exr"), b"\x76\x2f\x31\x01\x02\x00\x00\x00")

    # --- scenes -----------------------------------------------------------------------------
    write_bytes(p("scene_empty.json"), b"")
    write_bytes(p("scene_not_json.json"), b"camera: yes\n")
    write_bytes(p("scene_array.json"), b"[]")
    write_bytes(p("scene_nan_literal.json"), json.dumps(SCENE).replace('"fov": 30', '"fov": NaN').encode())
    write_bytes(p("scene_deep_nesting.json"), b'{"camera": ' + b"[" * 20000 + b"]" * 20000 + b"}")
    write_bytes(p("scene_truncated.json"), json.dumps(SCENE).encode()[:100])
    write_bytes(p("scene_invalid_utf8.json"), json.dumps(SCENE).replace("grey", "gr\udcffy", 1).encode("utf-8", "surrogateescape"))
    write_scene(p("scene_intensity_1e38.json"), scene(environment={"intensity": 1e38}))
    write_scene(p("scene_mandelbulb_iterations.json"),
                scene(objects=[{"type": "mandelbulb", "iterations": 1000000000, "material": "grey"}]))
    write_scene(p("scene_mandelbulb_steps.json"),
                scene(objects=[{"type": "mandelbulb", "max_steps": 2000000000, "material": "grey"}]))
    write_scene(p("scene_render_work.json"),
                scene(camera={"width": 16384, "height": 8192}, render={"samples": 65536}))
    write_scene(p("scene_camera_16384.json"), scene(camera={"width": 16384, "height": 16384}))
    write_scene(p("scene_camera_degenerate.json"), scene(camera={"look_at": [0, -7, 1.7]}))
    write_scene(p("scene_fov_zero.json"), scene(camera={"fov": 0}))
    write_scene(p("scene_samples_int_max.json"), scene(render={"samples": 2147483647}))
    write_scene(p("scene_samples_fraction.json"), scene(render={"samples": 1.5}))
    write_scene(p("scene_negative_radius.json"),
                scene(objects=[{"type": "sphere", "center": [0, 0, 0], "radius": -1, "material": "grey"}]))
    write_scene(p("scene_unknown_material.json"),
                scene(objects=[{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "gold"}]))
    write_scene(p("scene_unknown_type.json"), scene(objects=[{"type": "teapot", "material": "grey"}]))
    write_scene(p("scene_unknown_key.json"), scene(camera={"zoom": 2}))
    write_scene(p("scene_far_sphere.json"),
                scene(objects=[{"type": "sphere", "center": [1e300, 0, 0], "radius": 1, "material": "grey"}]))
    write_scene(p("scene_exponent_1e30.json"),
                scene(materials={"grey": {"albedo": 0.8, "specular": 0.5, "exponent": 1e30, "mix": 0.5}}))
    write_scene(p("scene_map_missing.json"), scene(environment={"map": "no_such_map.exr"}))
    write_scene(p("scene_map_is_folder.json"), scene(environment={"map": "."}))
    write_scene(p("scene_map_is_scene.json"), scene(environment={"map": "scene_map_is_scene.json"}))
    write_scene(p("scene_map_is_zeros.json"), scene(environment={"map": "zeros.exr"}))

    # --- OBJ meshes (each with the scene that uses it) -----------------------------------------
    def mesh_scene(name, obj_text, **mesh):
        with open(p(name + ".obj"), "w") as f:
            f.write(obj_text)
        write_scene(p(name + ".json"),
                    scene(objects=[dict({"type": "mesh", "file": name + ".obj", "material": "grey"}, **mesh)]))

    tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"
    mesh_scene("obj_scale_1e308", tri, scale=1e308)
    mesh_scene("obj_bad_number", "v 0 0 zero\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    mesh_scene("obj_nan_vertex", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    mesh_scene("obj_index_out_of_range", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n")
    mesh_scene("obj_huge_index", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999\n")
    mesh_scene("obj_no_faces", "v 0 0 0\nv 1 0 0\nv 0 1 0\n")
    mesh_scene("obj_degenerate", "v 0 0 0\nv 0 0 0\nv 0 0 0\nf 1 2 3\n")
    mesh_scene("obj_long_line", "v 0 0 0\nv 1 0 0\nv 0 1 0\n# " + "x" * 8000 + "\nf 1 2 3\n")
    mesh_scene("obj_binary", "\0\1\2\3" * 64)
    write_scene(p("scene_obj_missing.json"),
                scene(objects=[{"type": "mesh", "file": "no_such.obj", "material": "grey"}]))

    # --- other inputs -----------------------------------------------------------------------------
    write_bytes(p("sibl_no_sun.ibl"), b"[Header]\nName = \"x\"\n")
    write_bytes(p("sibl_bad_numbers.ibl"), b"[Sun]\nSUNu = left\nSUNv = 0.5\n")


if __name__ == "__main__":
    main()
