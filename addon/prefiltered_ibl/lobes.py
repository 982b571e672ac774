"""Which prefiltered lobes a scene needs: Principled roughness -> Phong exponent (bpy-free).

The facts are the core's (core/include/ibl/lobe.h), read through the C ABI so the addon never
restates them: the lobe names (the maps' file stems), the default Phong exponents (powers of
4 from 1 to 4096: each step halves the lobe's angular width), the roughness <-> exponent
mapping n = (1 / r^4 - 1) / 2 (its derivation is in lobe.h) and the mirror threshold (an
exponent above 8192).

This module adds the addon's choice on top: a material's exponent is clamped to the default
exponents' range and rounded in log space to the nearest of them, so that a scene with many
materials needs only a few maps; above the mirror threshold the material is a mirror, which
reads the source map itself.
"""
import math

from . import native

DIFFUSE = "diffuse"
MIRROR = "mirror"
GGX_PREFIX = "ggx_"
# GGX maps are made on this grid of roughness: a scene's materials share them, and a
# material between two levels blends the two (the Principled node group).
GGX_STEP = 0.05

_library = None


def _core():
    """The native library, loaded on first use (native.load(): the addon's bundled copy, or
    IBL_C_LIBRARY)."""
    global _library
    if _library is None:
        _library = native.load()
    return _library


def exponents():
    """The default Phong exponents, ascending (the core's default_phong_exponents())."""
    return _core().default_exponents()


def roughness_to_exponent(roughness):
    """The unclamped, unquantized Phong exponent for a Principled roughness (clamped to [0, 1]):
    math.inf for roughness 0 and 0 for roughness >= 1."""
    return _core().roughness_to_exponent(float(roughness))


def exponent_to_roughness(n):
    """Inverse of roughness_to_exponent: the roughness whose exponent is n (n >= 0)."""
    return _core().exponent_to_roughness(float(n))


def quantize_exponent(n):
    """The nearest of exponents() to n in log space, after clamping (n must be finite)."""
    grid = exponents()
    n = min(max(n, grid[0]), grid[-1])
    ln = math.log(n)
    return min(grid, key=lambda e: (abs(math.log(e) - ln), e))


def lobe_for_roughness(roughness):
    """The lobe a material of this roughness uses: MIRROR or a quantized exponent (float)."""
    n = roughness_to_exponent(roughness)
    if n > _core().mirror_exponent():
        return MIRROR
    return quantize_exponent(n)


def _lobes_for(roughnesses, lobe_of, order, include_diffuse):
    """"diffuse" (if asked), the deduplicated lobe_of(r) of the finite roughness values sorted
    by `order`, then "mirror" if any of them is a mirror. None and non-numbers are skipped."""
    levels = set()
    mirror = False
    for r in roughnesses:
        try:
            r = float(r)
        except (TypeError, ValueError):
            continue
        if not math.isfinite(r):
            continue
        lobe = lobe_of(r)
        if lobe == MIRROR:
            mirror = True
        else:
            levels.add(lobe)
    out = [DIFFUSE] if include_diffuse else []
    out.extend(sorted(levels, key=order))
    if mirror:
        out.append(MIRROR)
    return out


def lobes_for_roughnesses(roughnesses, include_diffuse=True):
    """The sorted, deduplicated lobes for a scene's roughness values.

    "diffuse" first (if asked), then exponents ascending, then "mirror".
    Roughness values that are None or not finite are skipped.
    """
    return _lobes_for(roughnesses, lobe_for_roughness, float, include_diffuse)


def ggx_lobe_for_roughness(roughness):
    """The GGX lobe a Principled roughness uses: "ggx_<r>" with r rounded to GGX_STEP, or
    MIRROR below half a step (the source map itself)."""
    r = min(max(float(roughness), 0.0), 1.0)
    q = round(round(r / GGX_STEP) * GGX_STEP, 6)
    if q < GGX_STEP * 0.5:
        return MIRROR
    return lobe_name(GGX_PREFIX + repr(q))


def ggx_roughness(lobe):
    """The roughness of a "ggx_<r>" lobe (ValueError otherwise)."""
    t = str(lobe)
    if not t.startswith(GGX_PREFIX):
        raise ValueError("not a GGX lobe: %r" % lobe)
    r = float(t[len(GGX_PREFIX):])
    if not (0.02 <= r <= 1.0):
        raise ValueError("GGX roughness outside [0.02, 1]: %r" % lobe)
    return r


def ggx_lobes_for_roughnesses(roughnesses, include_diffuse=True):
    """The sorted, deduplicated GGX lobes for a scene's roughness values: "diffuse" first (if
    asked), then "ggx_<r>" by roughness ascending, then "mirror" if any is below half a step.
    Values that are None or not finite are skipped."""
    return _lobes_for(roughnesses, ggx_lobe_for_roughness, ggx_roughness, include_diffuse)


def lobe_name(lobe):
    """The file stem the core writes for a lobe: "diffuse", "mirror", "phong_64", "phong_6.35"."""
    return _core().lobe_name(lobe)


def parse_lobe(text):
    """"diffuse", "mirror", "64", "phong_64" -> the lobe value, "ggx_0.3" -> itself;
    ValueError otherwise."""
    t = str(text).strip()
    if t in (DIFFUSE, MIRROR):
        return t
    if t.startswith(GGX_PREFIX):
        ggx_roughness(t)
        return t
    if t.startswith("phong_"):
        t = t[len("phong_"):]
    n = float(t)
    if not math.isfinite(n) or n < 0:
        raise ValueError("not a Phong exponent: %r" % text)
    return n


def artist_name(name):
    """What the panel calls a lobe: "Diffuse", "Mirror", or "Glossy" with the roughness whose
    exponent it is (roughness_to_exponent), e.g. phong_64 -> "Glossy 0.30"."""
    if name == DIFFUSE:
        return "Diffuse"
    if name == MIRROR:
        return "Mirror"
    if str(name).startswith(GGX_PREFIX):
        try:
            return "GGX %.2f" % ggx_roughness(name)
        except ValueError:
            return name
    try:
        return "Glossy %.2f" % exponent_to_roughness(float(parse_lobe(name)))
    except (ValueError, TypeError):
        return name
