"""Exposure and the sun/sky balance, with the light's total kept (bpy-free).

The analysis splits the map's power P (the luminance of the integral of L over the sphere)
into the sun's share p and the residual sky's 1 - p. A balance b in [-1, 1] moves the sun's
share toward 1 (b > 0) or toward 0 (b < 0):

    p' = p + b (1 - p)   (b >= 0),        p' = p (1 + b)   (b < 0),

and scales the sun by s_sun = p'/p and the sky by s_sky = (1 - p')/(1 - p), so that
p s_sun + (1 - p) s_sky = p' + 1 - p' = 1: the total is unchanged at every balance.
Exposure e (in stops, as Blender's Film exposure) multiplies both by 2^e.
|b| is held below LIMIT so the sky (which the lamp's live link reads its strength from)
never reaches zero.
"""
import math

LIMIT = 0.99


def clamp_balance(b):
    return max(-LIMIT, min(LIMIT, float(b)))


def target_share(share, b):
    p = min(max(float(share), 0.0), 1.0)
    b = clamp_balance(b)
    return p + b * (1.0 - p) if b >= 0 else p * (1.0 + b)


def scales(share, b, exposure=0.0):
    """(sun scale, sky scale), exposure included. Without a sun (share 0) the sky takes it all."""
    k = 2.0 ** float(exposure)
    if not math.isfinite(k):
        raise ValueError("exposure %r is out of range" % exposure)
    p = min(max(float(share), 0.0), 1.0)
    if p <= 0.0:
        return k, k
    if p >= 1.0:  # a map that is all sun: the sky has nothing to scale
        return k, k
    q = target_share(p, b)
    return k * q / p, k * (1.0 - q) / (1.0 - p)
