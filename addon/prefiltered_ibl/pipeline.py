"""Analyze and Prefilter as plain functions of a native Library and file paths (bpy-free).

Every function takes `lib` (a native.Library, or any object with the same methods) and a
progress callable(fraction) -> bool, and returns plain data that the operators store in
Blender properties. Files are written to a folder first under a temporary name and then
renamed, so a cancelled or failed run leaves no half-written map.
"""
import json
import os

from . import lobes as lobes_mod
from . import manifest as manifest_mod

ANALYSIS_NAME = "analysis.json"
RESIDUAL_NAME = "residual.exr"
SOURCE_STEM = "source"
ANALYSIS_FORMAT = 2
# Smaller maps cannot hold a sun or a horizon: a 64 x 32 texel is 5.6 degrees across
MIN_WIDTH, MIN_HEIGHT = 64, 32
# Share of the light at its normal a "forced" sun needs: any compact light the analysis finds
FORCED_MIN_SHARE = 1e-6


class InputError(Exception):
    """A map the pipeline refuses, with what is wrong in the user's words."""


def analysis_settings(force_sun=False, min_share=0.2):
    """The native sun settings the addon sets (the rest stay at the library's defaults)."""
    return {"min_share": FORCED_MIN_SHARE if force_sun else float(min_share)}


def check_map(envmap, path):
    """Refuse maps too small to light from; warn about 8-bit maps whose highlights clip.

    Returns warnings (strings). An 8-bit (or 16-bit integer) file stores at most 1.0, so a
    sun in it is clipped to the brightest displayable value: its energy is lost, and the
    split can only take what is left.
    """
    name = os.path.basename(path)
    if envmap.width < MIN_WIDTH or envmap.height < MIN_HEIGHT:
        raise InputError("'%s' is %d x %d pixels: too small to light a scene (at least %d x %d)"
                         % (name, envmap.width, envmap.height, MIN_WIDTH, MIN_HEIGHT))
    warnings = []
    if envmap.pixel_type in ("uint8", "int8", "uint16", "int16"):
        clipped = _clipped_fraction(envmap)
        if clipped > 0:
            warnings.append("'%s' is a %s-bit image: %.2g%% of it is clipped at 1.0, so its sun has "
                            "lost most of its energy; use an HDR map (.hdr or .exr)"
                            % (name, "8" if "8" in envmap.pixel_type else "16", 100 * clipped))
        else:
            warnings.append("'%s' is a low dynamic range image (%s): the light it gives is only as "
                            "bright as the display; use an HDR map (.hdr or .exr)" % (name, envmap.pixel_type))
    return warnings


def _clipped_fraction(envmap):
    import numpy as np
    px = np.frombuffer(envmap.pixels(), dtype=np.float32).reshape(-1, 3)
    top = px.max(axis=1)
    return float(np.count_nonzero(top >= 0.999)) / max(1, top.size)


def _noop(_fraction):
    return True


def _analysis_dict(a, content_hash, source_path, envmap):
    return {
        "format": ANALYSIS_FORMAT,
        "source": os.path.abspath(source_path),
        "hash": content_hash,
        "width": int(envmap.width),
        "height": int(envmap.height),
        "has_sun": bool(a.has_sun),
        "direction": [float(x) for x in a.direction],
        "half_angle": float(a.half_angle),
        "extent": float(a.extent),
        "irradiance": [float(x) for x in a.irradiance],
        "share": float(a.share),
        "reason": str(a.reason),
        "input_power": _floats(a.input_power),
        "residual_power": _floats(a.residual_power),
        "warnings": [str(w) for w in getattr(envmap, "warnings", ()) or ()],
    }


def _floats(x):
    try:
        return [float(v) for v in x]
    except TypeError:
        return float(x)


def read_cached_analysis(folder, content_hash, settings=None):
    """The analysis stored in folder for this content hash and settings (and its residual), or None."""
    try:
        with open(os.path.join(folder, ANALYSIS_NAME)) as f:
            d = json.load(f)
    except (OSError, ValueError):
        return None
    if not isinstance(d, dict) or d.get("format") != ANALYSIS_FORMAT or d.get("hash") != content_hash:
        return None
    if d.get("settings") != (settings or {}):
        return None
    if d.get("has_sun") and not os.path.isfile(os.path.join(folder, RESIDUAL_NAME)):
        return None
    d["cached"] = True
    return d


def _preview(envmap, d, width):
    from . import preview
    sun = (d["direction"], d["half_angle"]) if d.get("has_sun") else None
    return preview.preview_rgba(envmap.pixels(), envmap.width, envmap.height, width, sun)


def analyze(lib, source_path, folder=None, progress=None, settings=None, preview_width=0):
    """The dominant-light analysis of a map file, as a dict.

    settings: native sun settings (analysis_settings()). With a folder: reuse
    folder/analysis.json when the content hash and the settings match; otherwise write the
    residual map (if there is a sun) and analysis.json there. Key "residual" holds the
    residual file's absolute path (or None when there is no sun or no folder); with
    preview_width > 0, key "preview" an RGBA array (preview.py).
    """
    progress = progress or _noop
    settings = dict(settings or {})
    content_hash = lib.file_content_hash(source_path)
    if folder is not None:
        cached = read_cached_analysis(folder, content_hash, settings)
        if cached is not None:
            cached["residual"] = os.path.join(folder, RESIDUAL_NAME) if cached["has_sun"] else None
            if preview_width > 0:
                with lib.load_map(source_path) as envmap:
                    cached["preview"] = _preview(envmap, cached, preview_width)
            progress(1.0)
            return cached
    with lib.load_map(source_path) as envmap:
        input_warnings = check_map(envmap, source_path)
        a = lib.analyze(envmap, progress=progress, **settings)
        try:
            d = _analysis_dict(a, content_hash, source_path, envmap)
            d["warnings"] = input_warnings + d["warnings"]
            d["settings"] = settings
            d["residual"] = None
            d["cached"] = False
            if folder is not None:
                os.makedirs(folder, exist_ok=True)
                if d["has_sun"]:
                    out = os.path.join(folder, RESIDUAL_NAME)
                    tmp = os.path.join(folder, ".residual-%d.exr" % os.getpid())
                    if os.path.exists(tmp):
                        os.unlink(tmp)
                    a.write_residual(tmp, overwrite=True)
                    os.replace(tmp, out)
                    d["residual"] = out
                _write_json_atomic(os.path.join(folder, ANALYSIS_NAME),
                                   {k: v for k, v in d.items() if k not in ("residual", "cached")})
        finally:
            a.close()
        if preview_width > 0:
            d["preview"] = _preview(envmap, d, preview_width)
    return d


def copy_source(source_path, folder):
    """The source map copied into the maps folder (source<ext>), so the .blend and its folder
    hold everything a render needs: camera rays and the mirror lobe read this copy."""
    from . import paths
    ext = os.path.splitext(source_path)[1].lower() or ".exr"
    return paths.copy_into(source_path, folder, SOURCE_STEM + ext)


def _write_json_atomic(path, data):
    from . import paths
    paths.write_if_changed(path, (json.dumps(data, indent=2) + "\n").encode("utf-8"))


# The node group reads the maps by Blender's Image Texture "Cubic" (scene_setup._cubic_lookup),
# so they are made, checked and stored for that reader: the cubic B-spline of coefficients
# meets the tolerance at 4-64x fewer texels than bilinear (core bspline_map.h, issue 16).
READER = "cubic"


def prefilter(lib, source_path, folder, lobes, tolerance=0.005, progress=None, verify=True, reader=READER):
    """Make the maps of `lobes` for a map file in folder, reusing those that exist.

    "mirror" is not prefiltered (the source map is its own mirror map). Returns
    {"hash", "maps": {lobe_name: absolute file}, "made": [names], "reused": [names],
     "entries": {lobe_name: manifest entry}}.
    """
    progress = progress or _noop
    content_hash = lib.file_content_hash(source_path)
    wanted = [l for l in lobes if l != lobes_mod.MIRROR]
    os.makedirs(folder, exist_ok=True)
    # The core reuses the maps made from this input at this tolerance or tighter, makes the
    # rest and rewrites the manifest to list both (prefilter_into_folder, prefilter_set.h).
    with lib.load_map(source_path) as envmap:
        check_map(envmap, source_path)
        infos = lib.prefilter_to_files(envmap, wanted, folder, tolerance=tolerance, overwrite=True,
                                       reuse=True, progress=progress, verify=verify,
                                       source_path=os.path.abspath(source_path), reader=reader)
    progress(1.0)
    new = manifest_mod.read(folder)
    entries = {}
    for e in (new or {}).get("maps", ()):
        entries[lobes_mod.lobe_name(manifest_mod.entry_lobe(e))] = e
    maps = {i["name"]: i["path"] for i in infos}
    made = [i["name"] for i in infos if not i["reused"]]
    reusable = [i["name"] for i in infos if i["reused"]]
    errors = {}
    for i in infos:
        e = entries.get(i["name"], {})
        measured = e.get("measured") if isinstance(e, dict) else None
        if i.get("measured_max") is not None:
            errors[i["name"]] = {"value": i["measured_max"], "measured": True}
        elif isinstance(measured, dict) and measured.get("max_error") is not None:
            errors[i["name"]] = {"value": measured["max_error"], "measured": True}
        else:
            errors[i["name"]] = {"value": i.get("expected_error"), "measured": False}
    return {"hash": content_hash, "maps": maps, "made": made, "reused": sorted(reusable),
            "entries": entries, "errors": errors}
