"""Analyze and Prefilter as plain functions of a native Library and file paths (bpy-free).

Every function takes `lib` (a native.Library, or any object with the same methods) and a
progress callable(fraction) -> bool, and returns plain data that the operators store in
Blender properties. Files are written to a folder first under a temporary name and then
renamed, so a cancelled or failed run leaves no half-written map.
"""
import json
import os
import tempfile

from . import lobes as lobes_mod
from . import manifest as manifest_mod

ANALYSIS_NAME = "analysis.json"
RESIDUAL_NAME = "residual.exr"
ANALYSIS_FORMAT = 1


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


def read_cached_analysis(folder, content_hash):
    """The analysis stored in folder for this content hash (and its residual), or None."""
    try:
        with open(os.path.join(folder, ANALYSIS_NAME)) as f:
            d = json.load(f)
    except (OSError, ValueError):
        return None
    if not isinstance(d, dict) or d.get("format") != ANALYSIS_FORMAT or d.get("hash") != content_hash:
        return None
    if d.get("has_sun") and not os.path.isfile(os.path.join(folder, RESIDUAL_NAME)):
        return None
    d["cached"] = True
    return d


def analyze(lib, source_path, folder=None, progress=None):
    """The dominant-light analysis of a map file, as a dict.

    With a folder: reuse folder/analysis.json when the content hash matches; otherwise write
    the residual map (if there is a sun) and analysis.json there. Key "residual" holds the
    residual file's absolute path (or None when there is no sun or no folder).
    """
    progress = progress or _noop
    content_hash = lib.file_content_hash(source_path)
    if folder is not None:
        cached = read_cached_analysis(folder, content_hash)
        if cached is not None:
            cached["residual"] = os.path.join(folder, RESIDUAL_NAME) if cached["has_sun"] else None
            progress(1.0)
            return cached
    with lib.load_map(source_path) as envmap:
        a = lib.analyze(envmap, progress=progress)
        try:
            d = _analysis_dict(a, content_hash, source_path, envmap)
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
    return d


def _write_json_atomic(path, data):
    folder = os.path.dirname(path)
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", suffix=".json", dir=folder)
    with os.fdopen(fd, "w") as f:
        json.dump(data, f, indent=2)
        f.write("\n")
    os.replace(tmp, path)


def prefilter(lib, source_path, folder, lobes, tolerance=0.005, progress=None):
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
        infos = lib.prefilter_to_files(envmap, wanted, folder, tolerance=tolerance, overwrite=True,
                                       reuse=True, progress=progress,
                                       source_path=os.path.abspath(source_path))
    progress(1.0)
    new = manifest_mod.read(folder)
    entries = {}
    for e in (new or {}).get("maps", ()):
        entries[lobes_mod.lobe_name(manifest_mod.entry_lobe(e))] = e
    maps = {i["name"]: i["path"] for i in infos}
    made = [i["name"] for i in infos if not i["reused"]]
    reusable = [i["name"] for i in infos if i["reused"]]
    return {"hash": content_hash, "maps": maps, "made": made, "reused": sorted(reusable),
            "entries": entries}
