"""Shared pieces of the POV-Ray scene tests and benchmark (run by /usr/bin/python3).

- scene variants of examples/five_spheres.json written as JSON (absolute map paths);
- `ibl export-pov`, `ibl render` and POV-Ray runs, POV-Ray's cached by a hash of everything
  that decides its output (the .pov text, the residual map's pixels, the arguments, the
  version), so a rerun costs nothing;
- region masks computed from the scene geometry with the camera model of
  core/include/ibl/shadow_catcher.h (camera_ray), eroded by one pixel;
- the comparison numbers.
"""
import hashlib
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time

import numpy as np
import OpenImageIO as oiio

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from reference_util import LUMA, luminance, require_program  # noqa: E402,F401 (used by callers)
from reference_util import read_rgb as read_exr  # noqa: E402

def file_hash(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def pixel_hash(path):
    """Hash of an image's pixels (not its header bytes, which may hold a date)."""
    px = read_exr(path).astype(np.float32)
    return hashlib.sha256(px.tobytes() + str(px.shape).encode()).hexdigest()


# ---------------------------------------------------------------------------------------
# Scenes

def five_spheres(examples, map_path, width, height, rotation=0.0, samples=16, secondary=False,
                 objects=True, jitter=True):
    """The five-sphere example as a dict, with an absolute map path, the size, and reference
    settings for our tracer: the floor's environment occlusion to infinity (POV-Ray has no
    occlusion distance), many floor samples, no tonemap concerns (the EXR is linear)."""
    with open(os.path.join(examples, "five_spheres.json")) as f:
        scene = json.load(f)
    scene.pop("comment", None)
    scene["camera"]["width"] = width
    scene["camera"]["height"] = height
    scene["environment"]["map"] = map_path
    scene["environment"]["rotation"] = rotation
    scene["floor"]["occlusion_distance"] = None
    scene["floor"]["sun_samples"] = 64
    scene["floor"]["env_samples"] = 256
    scene["render"]["samples"] = samples
    scene["render"]["jitter"] = jitter
    scene["render"]["sun_samples"] = 16
    scene["render"]["secondary_rays"] = secondary
    scene["render"]["secondary_samples"] = 32
    if not objects:
        scene["objects"] = []
    return scene


def write_json(path, obj):
    with open(path, "w") as f:
        json.dump(obj, f, indent=1)


def run(cmd, log, cwd=None):
    start = time.monotonic()
    res = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    elapsed = time.monotonic() - start
    with open(log, "w") as f:
        f.write(" ".join(cmd) + "\n" + res.stdout + res.stderr)
    if res.returncode != 0:
        raise RuntimeError(f"{cmd[0]} exited {res.returncode} (log {log}):\n{res.stderr[-3000:]}")
    return res.stdout, elapsed


def export_pov(ibl, scene_json, out_dir, radiosity_count=None, radiosity_recursion=None):
    cmd = [ibl, "export-pov", scene_json, "-o", out_dir, "--force"]
    if radiosity_count is not None:
        cmd += ["--radiosity-count", str(radiosity_count)]
    if radiosity_recursion is not None:
        cmd += ["--radiosity-recursion", str(radiosity_recursion)]
    stdout, _ = run(cmd, out_dir + ".export.log")
    sun = None
    m = re.search(r"sun: toward \(([-\d.e]+), ([-\d.e]+), ([-\d.e]+)\) in the map, half-angle ([\d.e]+) deg", stdout)
    if m:
        sun = (np.array([float(m.group(i)) for i in (1, 2, 3)]), float(m.group(4)))
    return sun


def povray_version(povray):
    res = subprocess.run([povray, "--version"], capture_output=True, text=True)
    return (res.stdout + res.stderr).splitlines()[0] if (res.stdout + res.stderr) else "?"


def render_pov(povray, pov_file, width, height, cache_dir, extra_args=()):
    """Renders `pov_file` (from its folder, where its residual.exr is) to linear EXR; cached.
    Returns (image, seconds, cached): seconds is the time of the run that made the image."""
    args = ["-D", "-A", "+FE", f"+W{width}", f"+H{height}"] + list(extra_args)
    folder = os.path.dirname(os.path.abspath(pov_file))
    with open(pov_file) as f:
        text = f.read()
    key = hashlib.sha256()
    key.update(text.encode())
    for name in sorted(set(re.findall(r'exr "([^"]+)"', text))):
        key.update(name.encode() + pixel_hash(os.path.join(folder, name)).encode())
    key.update(" ".join(args).encode())
    key.update(povray_version(povray).encode())
    digest = key.hexdigest()[:24]
    os.makedirs(cache_dir, exist_ok=True)
    cached = os.path.join(cache_dir, digest + ".exr")
    timing = os.path.join(cache_dir, digest + ".seconds")
    if os.path.exists(cached) and os.path.exists(timing):
        with open(timing) as f:
            return read_exr(cached), float(f.read()), True
    tmp = os.path.join(folder, os.path.basename(pov_file) + ".render.exr")
    if os.path.exists(tmp):
        os.remove(tmp)
    _, seconds = run([povray] + args + [f"+O{os.path.basename(tmp)}", os.path.basename(pov_file)],
                     pov_file + ".log", cwd=folder)
    if not os.path.exists(tmp):
        raise RuntimeError(f"POV-Ray wrote no {tmp}")
    shutil.move(tmp, cached + ".part")
    os.replace(cached + ".part", cached)
    with open(timing, "w") as f:
        f.write(f"{seconds:.3f}\n")
    return read_exr(cached), seconds, False


def render_ours(ibl, scene_json, out_stem):
    _, seconds = run([ibl, "render", scene_json, "-o", out_stem, "--force"], out_stem + ".log")
    return read_exr(out_stem + ".exr"), seconds


# ---------------------------------------------------------------------------------------
# Geometry: shadow_catcher.h camera_ray and ray-sphere tests

def camera_rays(cam, width, height):
    """Unit ray directions (H, W, 3) through the pixel centres: camera_ray of shadow_catcher.h
    at (x + 0.5, y + 0.5)."""
    pos = np.array(cam["position"], float)
    f = np.array(cam["look_at"], float) - pos
    f /= np.linalg.norm(f)
    right = np.cross(f, np.array(cam["up"], float))
    right /= np.linalg.norm(right)
    up = np.cross(right, f)
    t = math.tan(math.radians(cam["fov"]) / 2)
    xs = (np.arange(width) + 0.5) / width
    ys = (np.arange(height) + 0.5) / height
    a = (2 * xs - 1) * (width / height) * t
    b = (1 - 2 * ys) * t
    d = f[None, None, :] + a[None, :, None] * right[None, None, :] + b[:, None, None] * up[None, None, :]
    return pos, d / np.linalg.norm(d, axis=2, keepdims=True)


def hit_sphere(o, d, c, r):
    """Nearest t > 1e-9 of rays o + t d (o (3,) or (..., 3)) with the sphere, inf for a miss."""
    f = o - c
    b = np.sum(f * d, axis=-1)
    cc = np.sum(f * f, axis=-1) - r * r
    disc = b * b - cc
    sq = np.sqrt(np.maximum(disc, 0))
    t0, t1 = -b - sq, -b + sq
    t = np.where(t0 > 1e-9, t0, np.where(t1 > 1e-9, t1, np.inf))
    return np.where(disc >= 0, t, np.inf)


FLOOR = -2
BACKGROUND = -1


def label_image(scene):
    """What each pixel centre's ray sees first: object index, FLOOR or BACKGROUND; plus the
    hit points and normals for the objects."""
    cam = scene["camera"]
    w, h = cam["width"], cam["height"]
    pos, d = camera_rays(cam, w, h)
    best = np.full((h, w), np.inf)
    label = np.full((h, w), BACKGROUND, dtype=int)
    for i, obj in enumerate(scene["objects"]):
        assert obj["type"] == "sphere"
        t = hit_sphere(pos, d, np.array(obj["center"], float), obj.get("radius", 1.0))
        closer = t < best
        best[closer] = t[closer]
        label[closer] = i
    fl = scene.get("floor", {})
    if fl.get("enabled", True):
        hgt = fl.get("height", 0.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (hgt - pos[2]) / d[:, :, 2]
        t = np.where((t > 0) & np.isfinite(t), t, np.inf)
        closer = t < best
        best[closer] = t[closer]
        label[closer] = FLOOR
    return label, pos, d, best


def eroded(label, value):
    """Pixels whose 3x3 neighbourhood all carry `value` (the image border never qualifies)."""
    m = label == value
    out = np.zeros_like(m)
    out[1:-1, 1:-1] = m[1:-1, 1:-1]
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            out[1:-1, 1:-1] &= m[1 + dy:m.shape[0] - 1 + dy, 1 + dx:m.shape[1] - 1 + dx]
    return out


def mirror_clean_mask(scene, label, pos, d, t, index, sun_dir=None, sun_margin_deg=6.0):
    """The mirror sphere's eroded pixels whose reflected ray escapes to the map: not into
    another object (plain IBL looks the map up there; POV-Ray sees the neighbour) and not
    within sun_margin_deg of the sun (a sub-pixel disk whose texels and POV-Ray's uniform
    disc of the same energy differ pixel by pixel)."""
    m = eroded(label, index)
    obj = scene["objects"][index]
    c = np.array(obj["center"], float)
    p = pos + d * np.where(np.isfinite(t), t, 0)[:, :, None]
    n = (p - c) / obj.get("radius", 1.0)
    r = d - 2 * np.sum(d * n, axis=2, keepdims=True) * n
    for j, other in enumerate(scene["objects"]):
        if j == index:
            continue
        tj = hit_sphere(p + 1e-6 * n, r, np.array(other["center"], float), other.get("radius", 1.0))
        m &= ~np.isfinite(tj)
    if sun_dir is not None:
        cosang = r @ (sun_dir / np.linalg.norm(sun_dir))
        m &= cosang < math.cos(math.radians(sun_margin_deg))
    return m


def rotate_z(v, degrees):
    a = math.radians(degrees)
    c, s = math.cos(a), math.sin(a)
    return np.array([c * v[0] - s * v[1], s * v[0] + c * v[1], v[2]])


# ---------------------------------------------------------------------------------------
# Numbers

def region_errors(test, ref, mask):
    """On luminance over the mask: the relative error of the region's mean (bias) and the
    mean per-pixel relative error."""
    a = luminance(test)[mask]
    b = luminance(ref)[mask]
    if a.size == 0:
        return float("nan"), float("nan"), 0
    mean_rel = abs(a.mean() - b.mean()) / b.mean()
    pix_rel = float(np.mean(np.abs(a - b) / np.maximum(b, 1e-6)))
    return float(mean_rel), pix_rel, int(a.size)


def ratio_errors(with_img, without_img, ref_ratio, mask, shadow_below=0.97):
    """Floor: |ratio - ratio_ref| averaged over the floor mask, and over its shadowed part
    (where either ratio is below shadow_below)."""
    ratio = luminance(with_img) / np.maximum(luminance(without_img), 1e-9)
    diff = np.abs(ratio - ref_ratio)[mask]
    shadow = mask & ((ratio < shadow_below) | (ref_ratio < shadow_below))
    sd = np.abs(ratio - ref_ratio)[shadow]
    return (float(diff.mean()) if diff.size else float("nan"),
            float(sd.mean()) if sd.size else float("nan"), int(shadow.sum()),
            float(np.mean(ratio[shadow])) if sd.size else float("nan"),
            float(np.mean(ref_ratio[shadow])) if sd.size else float("nan"))
