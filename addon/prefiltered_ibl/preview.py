"""A small picture of the map with the found sun's disk outlined (bpy-free, numpy).

The map is box-filtered down to about `width` columns, tone-mapped for display (exposure set
so the median luminance shows as mid grey, Reinhard x / (1 + x) on that, then the sRGB
transfer curve) and the sun's cone drawn on it as a ring: the points at angle r from the
sun's direction, r the sun's half-angle but at least two preview texels so a sub-texel sun is
still seen. The ring is drawn where those directions land in the equirect picture (Blender's
convention, DESIGN.md section 3), so near a pole it is as stretched as the sun itself.
"""
import math

import numpy as np

RING = (1.0, 0.35, 0.05)
RING_POINTS = 1440


def direction_to_pixel(d, width, height):
    """(column, row from the top) as floats, for a unit direction in Blender's convention."""
    x, y, z = d
    u = 0.5 - math.atan2(y, x) / (2.0 * math.pi)
    v = 0.5 + math.asin(max(-1.0, min(1.0, z))) / math.pi
    return (u % 1.0) * width, (1.0 - v) * height


def pixel_direction(col, row, width, height):
    """The direction at the centre of preview pixel (col, row from the top)."""
    u = (col + 0.5) / width
    v = 1.0 - (row + 0.5) / height
    phi = (0.5 - u) * 2.0 * math.pi
    lat = (v - 0.5) * math.pi
    return (math.cos(lat) * math.cos(phi), math.cos(lat) * math.sin(phi), math.sin(lat))


def downsample(rgb, width):
    """Box filter (h, w, 3) by the integer factor that brings w nearest to `width` from above."""
    h, w = rgb.shape[:2]
    f = max(1, w // max(1, int(width)))
    oh, ow = max(1, h // f), max(1, w // f)
    cut = rgb[:oh * f, :ow * f].astype(np.float64)
    return cut.reshape(oh, f, ow, f, 3).mean(axis=(1, 3))


def tonemap(rgb):
    lum = 0.2126 * rgb[..., 0] + 0.7152 * rgb[..., 1] + 0.0722 * rgb[..., 2]
    finite = lum[np.isfinite(lum) & (lum > 0)]
    median = float(np.median(finite)) if finite.size else 1.0
    x = np.clip(rgb, 0.0, None) * (0.18 / max(median, 1e-12))
    x = x / (1.0 + x)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1.0 / 2.4) - 0.055)


def ring_radius(half_angle, width):
    return max(float(half_angle), 2.0 * 2.0 * math.pi / width)


def ring_pixels(direction, half_angle, width, height):
    """The set of (row, col) the ring covers."""
    d = np.asarray(direction, dtype=np.float64)
    d = d / np.linalg.norm(d)
    r = ring_radius(half_angle, width)
    hint = np.array([0.0, 0.0, 1.0]) if abs(d[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    t1 = np.cross(d, hint)
    t1 /= np.linalg.norm(t1)
    t2 = np.cross(d, t1)
    out = set()
    for i in range(RING_POINTS):
        a = 2.0 * math.pi * i / RING_POINTS
        p = math.cos(r) * d + math.sin(r) * (math.cos(a) * t1 + math.sin(a) * t2)
        c, row = direction_to_pixel(p, width, height)
        out.add((min(height - 1, int(row)), int(c) % width))
    return out


def preview_rgba(pixels, width, height, out_width=256, sun=None):
    """RGBA floats (rows from the top) for a map's pixels (flat RGB, rows top-first).

    sun: None or (direction, half_angle) in the map's own frame.
    """
    rgb = np.asarray(pixels, dtype=np.float32).reshape(height, width, 3)
    small = tonemap(downsample(rgb, out_width))
    oh, ow = small.shape[:2]
    out = np.ones((oh, ow, 4), dtype=np.float32)
    out[..., :3] = small
    if sun is not None:
        for row, col in ring_pixels(sun[0], sun[1], ow, oh):
            out[row, col, :3] = RING
    return out
