"""What the POV-Ray and Cycles reference tests and their benchmark scripts share (plain
Python with numpy and OpenImageIO, run by /usr/bin/python3; no bpy):

- require_program: a missing renderer fails the test loudly, never skips it;
- reading a render back: as RGB, as named channels (multilayer EXR), or its centre pixel;
- luminance, with the Rec.709 weights of core/include/ibl/types.h.
"""
import shutil
import sys

import numpy as np
import OpenImageIO as oiio

LUMA = np.array([0.2126, 0.7152, 0.0722])


def require_program(name):
    """The path of `name`; exits 2 with a FAIL line when it is not on PATH."""
    path = shutil.which(name)
    if path is None:
        sys.stderr.write(f"FAIL: `{name}` is not on PATH; this reference test needs it (CI installs it).\n")
        sys.exit(2)
    return path


def _pixels(path):
    """(spec, float32 array height x width x channels), row 0 at the top."""
    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise RuntimeError(f"cannot read {path}: {oiio.geterror()}")
    spec = inp.spec()
    px = inp.read_image(0, 0, 0, spec.nchannels, "float")
    inp.close()
    if px is None:
        raise RuntimeError(f"{path}: cannot read pixels")
    return spec, np.asarray(px, dtype=np.float32).reshape(spec.height, spec.width, spec.nchannels)


def read_rgb(path):
    """The first three channels as float64, height x width x 3."""
    spec, px = _pixels(path)
    if spec.nchannels < 3:
        raise RuntimeError(f"{path}: {spec.nchannels} channels, expected RGB")
    return px[:, :, :3].astype(np.float64)


def read_channels(path):
    """{channel name: 2D float64 array} (a multilayer EXR's passes are 'Layer.Pass.R', ...)."""
    spec, px = _pixels(path)
    return {n: px[:, :, i].astype(np.float64) for i, n in enumerate(spec.channelnames)}


def read_centre_pixel(path):
    """(R, G, B) of the centre pixel (odd sizes have an exact centre)."""
    rgb = read_rgb(path)
    h, w = rgb.shape[:2]
    return tuple(float(c) for c in rgb[h // 2, w // 2])


def luminance(rgb):
    return rgb @ LUMA
