"""manifest.json: which prefiltered maps already exist for an unchanged input (bpy-free).

The folder holds the maps and a manifest in the format of `ibl prefilter` (cli/
prefilter_command.cpp): {"source": {"path", "hash_fnv1a64", "width", "height"},
"convention", "units", "lobes", "tolerance", "maps": [{"file", "lobe", "kind", "exponent",
"width", "height", "method", "measured": {...}, ...}], ...}. Which maps are reused is the
core's decision (prefilter_into_folder in core/include/ibl/prefilter_set.h); the addon only
reads the manifest to show what was made.
"""
import json
import os

from . import lobes as lobes_mod

NAME = "manifest.json"


def read(folder):
    """The manifest dict of folder, or None if there is none or it is unreadable."""
    path = os.path.join(folder, NAME)
    try:
        with open(path) as f:
            m = json.load(f)
    except (OSError, ValueError):
        return None
    return m if isinstance(m, dict) else None


def source_hash(manifest):
    try:
        return str(manifest["source"]["hash_fnv1a64"])
    except (KeyError, TypeError):
        return None


def entry_lobe(entry):
    """The lobe value (\"diffuse\", \"mirror\", float exponent or \"ggx_<r>\") of a manifest map
    entry."""
    kind = entry.get("kind")
    if kind in ("diffuse", "mirror"):
        return kind
    if kind == "ggx" and "roughness" in entry:
        return lobes_mod.GGX_PREFIX + repr(float(entry["roughness"]))
    if "exponent" in entry:
        return float(entry["exponent"])
    return lobes_mod.parse_lobe(entry.get("lobe", ""))
