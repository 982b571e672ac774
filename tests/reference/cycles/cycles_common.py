"""Shared by the Cycles reference test and scripts/bench_cycles.py (plain Python, no bpy).

- scene files: the five-sphere example with another map and size;
- renders: `ibl export-blender` + Blender Cycles, cached by a hash of the script text, the
  map's content and the Blender command line, so a rerun costs nothing; `ibl render`;
- masks from the scene geometry (pixel-centre rays against the spheres and the floor),
  eroded by one pixel;
- the region metrics.
"""
import hashlib
import json
import os
import shutil
import subprocess
import sys
import time

import numpy as np
import OpenImageIO as oiio

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
from reference_util import LUMA, luminance, require_program  # noqa: E402,F401 (used by callers)
from reference_util import read_channels as read_exr  # noqa: E402

MAPS_DIR = "/usr/share/blender/datafiles/studiolights/world"


def rgb_of(channels, layer=None):
    """An H x W x 3 array: a multilayer pass (layer 'Combined', 'Shadow Catcher') or plain R, G, B."""
    if layer is None:
        return np.dstack([channels[c] for c in "RGB"])
    names = {}
    for n in channels:
        parts = n.split(".")
        if len(parts) >= 2 and parts[-2] == layer:
            names[parts[-1]] = n
    return np.dstack([channels[names[c]] for c in "RGB"])


def map_hash(path, h):
    """The map's size and pixels (not its file bytes: a rewritten EXR may carry a new date)."""
    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise RuntimeError(f"cannot open {path}: {oiio.geterror()}")
    spec = inp.spec()
    px = inp.read_image(format=oiio.FLOAT)
    inp.close()
    h.update(f"{spec.width}x{spec.height}x{spec.nchannels}".encode())
    h.update(np.ascontiguousarray(px).tobytes())


def make_scene(examples, map_path, width, height, out_path, rotation=None, objects=True,
               occlusion_distance="keep", samples=None, secondary=False):
    """The five-sphere example with `map_path`, the size, and the changes asked for."""
    with open(os.path.join(examples, "five_spheres.json")) as f:
        scene = json.load(f)
    scene["environment"]["map"] = map_path
    if rotation is not None:
        scene["environment"]["rotation"] = rotation
    scene["camera"]["width"] = width
    scene["camera"]["height"] = height
    if not objects:
        scene["objects"] = []
    if occlusion_distance != "keep":
        scene["floor"]["occlusion_distance"] = occlusion_distance
    if samples is not None:
        scene["render"]["samples"] = samples
    scene["render"]["secondary_rays"] = bool(secondary)
    with open(out_path, "w") as f:
        json.dump(scene, f, indent=1)
    return scene


def export_script(ibl, scene_path, script_path, samples, width, height, extra=()):
    cmd = [ibl, "export-blender", scene_path, "-o", script_path, "--samples", str(samples),
           "--width", str(width), "--height", str(height), "--force"] + list(extra)
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{res.stdout}\n{res.stderr}")
    with open(script_path) as f:
        return f.read()


def script_map(text):
    for line in text.splitlines():
        if line.startswith("WORLD = dict(map="):
            return json.loads(line[len("WORLD = dict(map="):].split(",")[0])
    raise RuntimeError("the exported script names no map")


BPY_RUN = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "addon", "bpy_run.py")


def cycles_render(blender, script_path, cache_dir, args=(), log=None, bpy_python=None, env=None):
    """Renders the exported script in Cycles, or returns the cached EXR and 0 seconds.

    `blender` is the Blender binary, or with `bpy_python` (a bpy wheel's interpreter, run
    through tests/addon/bpy_run.py with `env`) a label of that Blender's version.
    The key is the hash of the script text, the map's content, the arguments and the Blender.
    Returns (path, wall seconds of the Blender run, seconds Cycles reported for the render).
    """
    with open(script_path) as f:
        text = f.read()
    h = hashlib.sha256()
    h.update(text.encode())
    map_hash(script_map(text), h)
    h.update(json.dumps(list(args)).encode())
    if bpy_python is not None:
        h.update(("bpy " + str(blender)).encode())
    os.makedirs(cache_dir, exist_ok=True)
    key = h.hexdigest()[:24]
    path = os.path.join(cache_dir, key + ".exr")
    meta = os.path.join(cache_dir, key + ".json")
    if os.path.exists(path) and os.path.exists(meta):
        with open(meta) as f:
            m = json.load(f)
        return path, 0.0, m["render_seconds"], True
    tmp = path + ".part.exr"
    if bpy_python is None:
        cmd = [blender, "-b", "--factory-startup", "--python-exit-code", "1", "--python", script_path,
               "--", "--output", tmp] + list(args)
    else:
        cmd = [bpy_python, BPY_RUN, "-", script_path, "--", "--output", tmp] + list(args)
    start = time.monotonic()
    res = subprocess.run(cmd, capture_output=True, text=True, env=env)
    wall = time.monotonic() - start
    if log:
        with open(log, "w") as f:
            f.write(res.stdout + res.stderr)
    if res.returncode != 0 or not os.path.exists(tmp):
        raise RuntimeError(f"blender failed ({res.returncode}) on {script_path}:\n{res.stdout[-3000:]}\n{res.stderr[-3000:]}")
    render_seconds = render_time(res.stdout)
    os.replace(tmp, path)
    with open(meta, "w") as f:
        json.dump({"script": script_path, "args": list(args), "wall_seconds": wall,
                   "render_seconds": render_seconds}, f)
    return path, wall, render_seconds, False


def render_time(stdout):
    """Cycles' own 'Time: mm:ss.ss' of the render (without Blender's start-up), in seconds."""
    best = None
    for line in stdout.splitlines():
        line = line.strip()
        if line.startswith("Time:"):
            t = line.split()[1]
            parts = [float(p) for p in t.split(":")]
            sec = 0.0
            for p in parts:
                sec = sec * 60 + p
            best = sec
    return best if best is not None else float("nan")


def ibl_render(ibl, scene_path, out_stem):
    cmd = [ibl, "render", scene_path, "-o", out_stem, "--force"]
    start = time.monotonic()
    res = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.monotonic() - start
    if res.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{res.stdout}\n{res.stderr}")
    return rgb_of(read_exr(out_stem + ".exr")), wall


# --- geometry ----------------------------------------------------------------------------

def camera_rays(scene):
    c = scene["camera"]
    pos = np.array(c["position"], float)
    f = np.array(c["look_at"], float) - pos
    f /= np.linalg.norm(f)
    r = np.cross(f, np.array(c.get("up", [0, 0, 1]), float))
    r /= np.linalg.norm(r)
    u = np.cross(r, f)
    w, h = c["width"], c["height"]
    t = np.tan(0.5 * np.radians(c["fov"]))
    xs = (2 * (np.arange(w) + 0.5) / w - 1) * (w / h) * t
    ys = (1 - 2 * (np.arange(h) + 0.5) / h) * t
    d = f[None, None, :] + r[None, None, :] * xs[None, :, None] + u[None, None, :] * ys[:, None, None]
    return pos, d / np.linalg.norm(d, axis=2, keepdims=True)


def label_pixels(scene):
    """Per pixel centre: the sphere index hit first, -2 for the floor, -1 for the background;
    and the floor point (x, y) where the floor is hit."""
    label, point, _ = pixel_geometry(scene)
    return label, point


def pixel_geometry(scene):
    """label_pixels' label and floor point, and n.v where a sphere is hit (0 elsewhere)."""
    pos, d = camera_rays(scene)
    h, w, _ = d.shape
    best = np.full((h, w), np.inf)
    label = np.full((h, w), -1, int)
    nv = np.zeros((h, w))
    for i, o in enumerate(scene["objects"]):
        if o["type"] != "sphere":
            continue
        c = np.array(o["center"], float)
        rad = o.get("radius", 1.0)
        oc = pos - c
        b = d @ oc
        disc = b * b - (oc @ oc - rad * rad)
        t = -b - np.sqrt(np.maximum(disc, 0))
        hit = (disc > 0) & (t > 0) & (t < best)
        best[hit] = t[hit]
        label[hit] = i
        n = (pos[None, None, :] + d * t[:, :, None] - c) / rad
        nv[hit] = -np.sum(d * n, axis=2)[hit]
    fz = scene["floor"].get("height", 0.0)
    tf = (fz - pos[2]) / np.where(d[:, :, 2] < 0, d[:, :, 2], -1e-300)
    floor = (d[:, :, 2] < 0) & (tf < best) & (label == -1)
    label[floor] = -2
    point = pos[None, None, :2] + d[:, :, :2] * np.where(floor, tf, 0)[:, :, None]
    nv[label < 0] = 0
    return label, point, nv


def erode(mask):
    """Pixels whose 8 neighbours are also in the mask."""
    m = mask.copy()
    p = np.pad(mask, 1, constant_values=False)
    h, w = mask.shape
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            m &= p[1 + dy:1 + dy + h, 1 + dx:1 + dx + w]
    return m


def region_masks(scene, near=1.5):
    """{'sphere i': interior, 'floor': floor pixels within `near` m of a sphere's foot}."""
    label, point = label_pixels(scene)
    masks = {}
    for i, o in enumerate(scene["objects"]):
        masks[o.get("name", f"sphere {i}")] = erode(label == i)
    floor = erode(label == -2)
    close = np.zeros_like(floor)
    for o in scene["objects"]:
        c = np.array(o["center"][:2], float)
        close |= np.linalg.norm(point - c, axis=2) < near
    masks["floor"] = floor & close
    masks["background"] = erode(label == -1)
    return masks


def rel_errors(got, ref, mask):
    """(|mean lum got - mean lum ref| / mean lum ref, per-pixel mean |L - L_ref| / L_ref)."""
    lg, lr = luminance(got)[mask], luminance(ref)[mask]
    return abs(lg.mean() - lr.mean()) / lr.mean(), float(np.mean(np.abs(lg - lr) / lr))


def ratio_error(got_ratio, ref_ratio, mask):
    """Mean over the mask and the channels of |ratio - ratio_ref|; and the signed mean."""
    d = got_ratio[mask] - ref_ratio[mask]
    return float(np.mean(np.abs(d))), float(np.mean(d))


def finish(out, results, t0, failures, what):
    """Writes results.json in `out`, prints the total time and the failures (each named by
    `what`, e.g. "check(s) failed"); returns the process's exit status."""
    path = os.path.join(out, "results.json")
    with open(path, "w") as f:
        json.dump(results, f, indent=1)
    print(f"total {time.monotonic() - t0:.1f} s; results in {path}")
    if failures:
        print(f"{len(failures)} {what}: " + "; ".join(failures))
        return 1
    return 0
