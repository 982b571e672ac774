#!/usr/bin/python3
"""The hostile-input corpus (tests/data/hostile, made by scripts/make_hostile_data.py) and the
hostile cases that cannot be files in a repository (FIFOs, devices, symbolic link loops,
sparse giants, names that are not UTF-8, bad arguments), each run through `ibl`:

- it ends on its own within 60 s, without a signal, a crash or a sanitizer report;
- exit 1 with one "ibl: error: " line that names the file (or the argument) and says what is
  wrong in the words listed here, and nothing on stdout;
- nothing is left in the output folder: no output, no temporary.

    test_hostile.py --ibl PATH/TO/ibl --data tests/data/hostile --scratch BUILD/FOLDER
"""

import argparse
import json
import os
import shutil
import signal
import subprocess
import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree

from cli_util import Failures, run_ibl

# file -> (command, exit code, words the message must contain[, what it must name if not the
# file itself]). Commands: "info" (ibl info
# FILE), "render" (ibl render FILE -o OUT --preview), "analyze-sibl" (ibl analyze builtin:sky
# --compare-sibl FILE).
CORPUS = {
    # maps
    "zeros.exr": ("info", 1, "not a readable image"),
    "zeros.bin": ("info", 1, "not a readable image"),
    "random_bytes.hdr": ("info", 1, "not a readable image"),
    "exr_magic_only.exr": ("info", 1, "damaged OpenEXR"),
    "exr_2gb_attribute.exr": ("info", 1, "declares 2147483632 bytes"),
    "flt_max.exr": ("info", 1, "overflowing"),
    "above_1e20.exr": ("info", 1, "overflowing"),
    "all_nan.exr": ("info", 1, "NaN"),
    "rgbe_exponent255.hdr": ("info", 1, "overflowing"),
    "hdr_claims_65536.hdr": ("info", 1, "pixel budget"),
    "hdr_lying_1024.hdr": ("info", 1, "truncated"),
    "hdr_bad_resolution.hdr": ("info", 1, "damaged Radiance HDR"),
    "hdr_zero_size.hdr": ("info", 1, "zero size"),
    "png_claims_100000.png": ("info", 1, "pixel budget"),
    "png_claims_16x8_no_data.png": ("info", 1, "damaged PNG"),
    "png_truncated.png": ("info", 1, "damaged PNG"),
    "png_bad_crc.png": ("info", 0, None),  # an ancillary chunk's CRC: libpng reads on
    "tiff_truncated.tif": ("info", 1, "damaged TIFF"),
    "jpeg_header_only.jpg": ("info", 1, "damaged JPEG"),
    "strip_4097x1.exr": ("info", 1, "far from the 2:1"),
    "tall_1x64.exr": ("info", 1, "far from the 2:1"),
    # scenes
    "scene_empty.json": ("render", 1, "not valid JSON"),
    "scene_not_json.json": ("render", 1, "not valid JSON"),
    "scene_array.json": ("render", 1, "object"),
    "scene_nan_literal.json": ("render", 1, "not valid JSON"),
    "scene_deep_nesting.json": ("render", 1, ""),
    "scene_truncated.json": ("render", 1, "not valid JSON"),
    "scene_invalid_utf8.json": ("render", 1, "not valid JSON"),
    "scene_intensity_1e38.json": ("render", 1, "intensity"),
    "scene_mandelbulb_iterations.json": ("render", 1, "iterations"),
    "scene_mandelbulb_steps.json": ("render", 1, "max_steps"),
    "scene_render_work.json": ("render", 1, "over the limit"),
    "scene_camera_16384.json": ("render", 1, "pixels, over the limit"),
    "scene_camera_degenerate.json": ("render", 1, "look_at equals position"),
    "scene_fov_zero.json": ("render", 1, "fov"),
    "scene_samples_int_max.json": ("render", 1, "samples"),
    "scene_samples_fraction.json": ("render", 1, "samples"),
    "scene_negative_radius.json": ("render", 1, "radius"),
    "scene_unknown_material.json": ("render", 1, "unknown material"),
    "scene_unknown_type.json": ("render", 1, "unknown type"),
    "scene_unknown_key.json": ("render", 1, "zoom"),
    "scene_far_sphere.json": ("render", 1, "1e12"),
    "scene_exponent_1e30.json": ("render", 1, "exponent"),
    # these name the file the scene refers to, the one that is wrong
    "scene_map_missing.json": ("render", 1, "no such file", "no_such_map.exr"),
    "scene_map_is_folder.json": ("render", 1, "directory", "hostile/."),
    "scene_map_is_scene.json": ("render", 1, "not a readable image"),
    "scene_map_is_zeros.json": ("render", 1, "not a readable image", "zeros.exr"),
    "scene_obj_missing.json": ("render", 1, "no such file", "no_such.obj"),
    "obj_scale_1e308.json": ("render", 1, "1e12"),
    "obj_bad_number.json": ("render", 1, "bad number"),
    "obj_nan_vertex.json": ("render", 1, ""),
    "obj_index_out_of_range.json": ("render", 1, "index"),
    "obj_huge_index.json": ("render", 1, "index"),
    "obj_no_faces.json": ("render", 1, "no faces"),
    "obj_degenerate.json": ("render", 1, "degenerate"),
    "obj_long_line.json": ("render", 1, "longer than"),
    "obj_binary.json": ("render", 1, ""),
    # other inputs
    "sibl_no_sun.ibl": ("analyze-sibl", 1, "[Sun]"),
    "sibl_bad_numbers.ibl": ("analyze-sibl", 1, "SUNu"),
}
# Files the corpus holds that are not cases themselves (the meshes the obj_* scenes use).
SUPPORT = {n[:-5] + ".obj" for n in CORPUS if n.startswith("obj_")}


def command(kind, path, out):
    if kind == "info":
        return ["info", path]
    if kind == "render":
        return ["render", path, "-o", os.path.join(out, "r"), "--preview"]
    if kind == "analyze-sibl":
        return ["analyze", "builtin:sky", "--sky-width", "64", "-o", out, "--compare-sibl", path]
    raise ValueError(kind)


def check(ibl, args, named, want_rc, words, out, fail, label):
    """Runs one case; `named` is what the message must name (a path or an option)."""
    if out:
        shutil.rmtree(out, ignore_errors=True)
        os.makedirs(out)
    rc, stdout, err, problem = run_ibl(ibl, args, timeout=60)
    if not fail.check(problem is None, f"{label}: {problem}; stderr: {err.strip()[:400]}"):
        return
    fail.check(rc == want_rc, f"{label}: exit {rc}, expected {want_rc}; stderr: {err.strip()[:400]}")
    if want_rc == 1:
        lines = [l for l in err.splitlines() if l.strip() and not l.startswith("warning: ")]
        fail.check(len(lines) >= 1 and lines[-1].startswith("ibl: error: "),
                   f"{label}: stderr does not end in one 'ibl: error: ' line: {err!r}")
        fail.check(not any(l.startswith("libpng") for l in lines), f"{label}: a library printed: {err!r}")
        fail.check(named in err, f"{label}: the message does not name {named}: {err!r}")
        if words:
            fail.check(words in err, f"{label}: the message does not say {words!r}: {err!r}")
        fail.check(stdout.strip() == "", f"{label}: printed to stdout on failure: {stdout[:200]!r}")
        if out:
            left = sorted(os.listdir(out))
            fail.check(left == [], f"{label}: left files behind in the output folder: {left}")


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--ibl", required=True)
    ap.add_argument("--data", required=True)
    ap.add_argument("--scratch", required=True)
    a = ap.parse_args()
    fail = Failures()
    shutil.rmtree(a.scratch, ignore_errors=True)
    os.makedirs(a.scratch)
    out = os.path.join(a.scratch, "out")

    present = set(os.listdir(a.data)) - {"README.md"}
    fail.check(present == set(CORPUS) | SUPPORT,
               f"corpus and test disagree: only in the folder {sorted(present - set(CORPUS) - SUPPORT)}, "
               f"only here {sorted(set(CORPUS) | SUPPORT - present)}")
    for name, (kind, want, words, *named) in sorted(CORPUS.items()):
        path = os.path.join(a.data, name)
        check(a.ibl, command(kind, path, out), named[0] if named else path, want, words, out, fail, name)

    # The exporters hand the map to another program: they must refuse what render refuses.
    for name in ("scene_map_missing.json", "scene_map_is_folder.json", "scene_map_is_scene.json",
                 "scene_map_is_zeros.json", "scene_intensity_1e38.json", "obj_scale_1e308.json"):
        kind, want, words, *named = CORPUS[name]
        path = os.path.join(a.data, name)
        check(a.ibl, ["export-blender", path, "-o", os.path.join(out, "b.py")], named[0] if named else path,
              1, None, out, fail, "export-blender " + name)
        check(a.ibl, ["export-pov", path, "-o", out], named[0] if named else path, 1, None, out, fail,
              "export-pov " + name)

    s = a.scratch
    # Made here: what a repository cannot hold.
    os.mkfifo(os.path.join(s, "fifo.exr"))
    os.mkfifo(os.path.join(s, "fifo.ibl"))
    os.symlink("loop.exr", os.path.join(s, "loop.exr"))
    os.makedirs(os.path.join(s, "folder.exr"))
    with open(os.path.join(s, "sparse_scene.json"), "wb") as f:
        f.truncate(65 << 20)  # sparse: 65 MB on paper, nothing on disk
    with open(os.path.join(s, "sparse.obj"), "wb") as f:
        f.truncate((2 << 30) + 1)
    with open(os.path.join(s, "sparse_obj.json"), "w") as f:
        json.dump({"camera": {"position": [0, -7, 1.7], "look_at": [0, 0, 0.45]},
                   "environment": {"map": "builtin:sky"}, "materials": {"m": {"albedo": 0.5}},
                   "objects": [{"type": "mesh", "file": "sparse.obj", "material": "m"}]}, f)
    with open(os.path.join(s, "many_objects.json"), "w") as f:
        spheres = ",".join('{"type":"sphere","center":[0,0,0],"radius":1,"material":"m"}' for _ in range(100001))
        f.write('{"camera":{"position":[0,-7,1.7],"look_at":[0,0,0.45]},"environment":{"map":"builtin:sky"},'
                '"materials":{"m":{"albedo":0.5}},"objects":[' + spheres + "]}")
    cases = [
        (["info", os.path.join(s, "fifo.exr")], os.path.join(s, "fifo.exr"), "not a regular file"),
        (["info", os.path.join(s, "loop.exr")], os.path.join(s, "loop.exr"), "symbolic links"),
        (["info", os.path.join(s, "folder.exr")], os.path.join(s, "folder.exr"), "directory"),
        (["info", "/dev/zero"], "/dev/zero", "not a regular file"),
        (["info", os.path.join(s, "missing.exr")], os.path.join(s, "missing.exr"), "no such file"),
        (command("analyze-sibl", "/dev/zero", out), "/dev/zero", "not a regular file"),
        (command("analyze-sibl", os.path.join(s, "fifo.ibl"), out), os.path.join(s, "fifo.ibl"), "not a regular file"),
        (command("render", os.path.join(s, "sparse_scene.json"), out), "sparse_scene.json", "over the limit"),
        (command("render", os.path.join(s, "sparse_obj.json"), out), "sparse.obj", "over the limit"),
        (command("render", os.path.join(s, "many_objects.json"), out), "many_objects.json", "over the limit"),
        (["prefilter", "builtin:sky", "--sky-width", "64", "-o", out, "--width", "65536"], "--max-pixels", "over the limit"),
        (["prefilter", "builtin:sky", "--sky-width", "64", "-o", out, "--exponents", "1e30"], "--exponents", "above the limit"),
        # The work of the texel sums, estimated before they start: an exact 4096-wide diffuse
        # map of the 1024-wide sky (6.8e12), and the 4097 x 1 strip loaded anyway under a lowered limit.
        (["prefilter", "builtin:sky", "-o", out, "--method", "exact", "--width", "4096",
          "--exponents", "64"], "--max-work", "over the limit"),
        (["prefilter", os.path.join(a.data, "strip_4097x1.exr"), "--any-aspect", "-o", out, "--max-work", "1e10"],
         "--max-work", "over the limit"),
        (["prefilter", "builtin:sky", "--sky-width", "64", "-o", out, "--exponents", "4,x"], "--exponents", "not a number"),
        (["lookup", "builtin:sky", "--dir", "inf,0,0"], "--dir", "finite"),
        (["lookup", "builtin:sky", "--dir", "0,0,0"], "--dir", "not all zero"),
        (["render", os.path.join(a.data, "..", "..", "..", "examples", "five_spheres.json"), "-o", ""], "-o", "file name"),
        (["render", os.path.join(a.data, "..", "..", "..", "examples", "five_spheres.json"), "-o", out,
          "--width", "16384", "--height", "16384"], "pixels", "over the limit"),
    ]
    for args, named, words in cases:
        o = out if "-o" in args and args[args.index("-o") + 1] == out else None
        check(a.ibl, args, named, 1, words, o, fail, " ".join(args)[:120])

    # A file name that is not UTF-8: named as well as it can be, never an internal error.
    raw = os.path.join(s.encode(), b"caf\xe9.exr")
    shutil.copy(os.path.join(a.data, "flt_max.exr"), raw)
    p = subprocess.run([a.ibl, "info", "--json", raw], capture_output=True, timeout=60)
    err = p.stderr.decode("utf-8", "replace")
    fail.check(p.returncode == 1 and "internal error" not in err and "caf" in err,
               f"non-UTF-8 name: exit {p.returncode}: {err!r}")
    shutil.copy(os.path.join(a.data, "..", "rgb_float.exr"), raw)
    p = subprocess.run([a.ibl, "analyze", raw, "-o", os.path.join(s.encode(), b"an")], capture_output=True, timeout=60)
    fail.check(p.returncode == 0, f"analyze of a non-UTF-8 name: exit {p.returncode}: {p.stderr[:300]!r}")

    total = len(CORPUS) + len(cases) + 2 + 12
    print(f"{total} hostile cases")
    return fail.finish("hostile inputs")


if __name__ == "__main__":
    sys.exit(main())
