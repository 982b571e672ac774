"""Which prefiltered lobes a scene needs: Principled roughness -> Phong exponent (bpy-free).

The mapping, in three published steps:
  1. GGX / Trowbridge-Reitz width: alpha = roughness^2, as Blender's Principled BSDF and the
     Disney model define it (Burley 2012, "Physically-Based Shading at Disney", section 5.4).
  2. Blinn-Phong exponent with the same highlight: n_blinn = 2 / alpha^2 - 2
     (Walter, Marschner, Li, Torrance 2007, "Microfacet Models for Refraction through Rough
     Surfaces", eq. 30, the Beckmann/Phong correspondence).
  3. Reflection-vector Phong, whose lobe is about the half-vector lobe's width doubled, so its
     exponent is about a quarter: n_phong = n_blinn / 4 (the half angle between the normal and
     the half-vector is half the angle between the reflection vector and the light).

So n = (1 / roughness^4 - 1) / 2. The exponent is clamped to [MIN_EXPONENT, MAX_EXPONENT] and
rounded in log space to the nearest of EXPONENTS (powers of 4: each step halves the lobe's
angular width), so that a scene with many materials needs only a few maps. A roughness
below MIRROR_ROUGHNESS (exponent above 8192) is a mirror: the source map itself.
"""
import math

EXPONENTS = (1.0, 4.0, 16.0, 64.0, 256.0, 1024.0, 4096.0)
MIN_EXPONENT = EXPONENTS[0]
MAX_EXPONENT = EXPONENTS[-1]
MIRROR_EXPONENT = 8192.0
# (1 / r^4 - 1) / 2 = 8192  ->  r = (1 / 16385) ** 0.25
MIRROR_ROUGHNESS = (1.0 / (2.0 * MIRROR_EXPONENT + 1.0)) ** 0.25
DIFFUSE = "diffuse"
MIRROR = "mirror"


def roughness_to_exponent(roughness):
    """The unclamped, unquantized reflection-vector Phong exponent for a Principled roughness.

    Returns math.inf for roughness 0 and 0 for roughness >= 1.
    """
    r = min(max(float(roughness), 0.0), 1.0)
    if r == 0.0:
        return math.inf
    return max(0.0, (1.0 / r ** 4 - 1.0) / 2.0)


def exponent_to_roughness(n):
    """Inverse of roughness_to_exponent: the roughness whose exponent is n (n >= 0)."""
    if n <= 0:
        return 1.0
    if math.isinf(n):
        return 0.0
    return (1.0 / (2.0 * n + 1.0)) ** 0.25


def quantize_exponent(n):
    """The nearest of EXPONENTS to n in log space, after clamping (n must be finite)."""
    n = min(max(n, MIN_EXPONENT), MAX_EXPONENT)
    ln = math.log(n)
    return min(EXPONENTS, key=lambda e: (abs(math.log(e) - ln), e))


def lobe_for_roughness(roughness):
    """The lobe a material of this roughness uses: MIRROR or a quantized exponent (float)."""
    n = roughness_to_exponent(roughness)
    if n > MIRROR_EXPONENT:
        return MIRROR
    return quantize_exponent(n)


def lobes_for_roughnesses(roughnesses, include_diffuse=True):
    """The sorted, deduplicated lobes for a scene's roughness values.

    "diffuse" first (if asked), then exponents ascending, then "mirror".
    Roughness values that are None or not finite are skipped.
    """
    exps = set()
    mirror = False
    for r in roughnesses:
        if r is None:
            continue
        try:
            r = float(r)
        except (TypeError, ValueError):
            continue
        if not math.isfinite(r):
            continue
        lobe = lobe_for_roughness(r)
        if lobe == MIRROR:
            mirror = True
        else:
            exps.add(lobe)
    out = [DIFFUSE] if include_diffuse else []
    out.extend(sorted(exps))
    if mirror:
        out.append(MIRROR)
    return out


def lobe_name(lobe):
    """The file stem the core writes for a lobe: "diffuse", "mirror", "phong_64", "phong_6.35"."""
    if lobe in (DIFFUSE, MIRROR):
        return lobe
    return "phong_%s" % format_g(float(lobe))


def format_g(x):
    """C's printf("%g"): six significant digits, no trailing zeros."""
    return "%g" % x


def parse_lobe(text):
    """"diffuse", "mirror", "64", "phong_64" -> the lobe value; ValueError otherwise."""
    t = str(text).strip()
    if t in (DIFFUSE, MIRROR):
        return t
    if t.startswith("phong_"):
        t = t[len("phong_"):]
    n = float(t)
    if not math.isfinite(n) or n < 0:
        raise ValueError("not a Phong exponent: %r" % text)
    return n
