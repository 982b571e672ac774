"""manifest.json: which prefiltered maps already exist for an unchanged input (bpy-free).

The folder holds the maps and a manifest in the format of `ibl prefilter` (cli/
prefilter_command.cpp): {"source": {"path", "hash_fnv1a64", "width", "height"},
"convention", "units", "lobes", "tolerance", "maps": [{"file", "lobe", "kind", "exponent",
"width", "height", "method", "measured": {...}, ...}], ...}. A map is reusable when the
manifest's source hash equals the input's content hash, the manifest lists the lobe at a
tolerance no looser than asked, and the file exists.
"""
import json
import os
import tempfile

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
    """The lobe value (\"diffuse\", \"mirror\" or float exponent) of a manifest map entry."""
    kind = entry.get("kind")
    if kind in ("diffuse", "mirror"):
        return kind
    if "exponent" in entry:
        return float(entry["exponent"])
    return lobes_mod.parse_lobe(entry.get("lobe", ""))


def split_reusable(manifest, folder, content_hash, wanted, tolerance=None):
    """(reusable {lobe_name: entry}, missing [lobe]) for the wanted lobes."""
    reusable, missing = {}, []
    ok = manifest is not None and source_hash(manifest) == str(content_hash)
    if ok and tolerance is not None:
        try:
            ok = float(manifest.get("tolerance", 1.0)) <= float(tolerance) * (1 + 1e-9)
        except (TypeError, ValueError):
            ok = False
    entries = {}
    if ok:
        for e in manifest.get("maps", ()):
            try:
                entries[lobes_mod.lobe_name(entry_lobe(e))] = e
            except (ValueError, TypeError):
                continue
    for lobe in wanted:
        name = lobes_mod.lobe_name(lobe)
        e = entries.get(name)
        if e is not None and os.path.isfile(os.path.join(folder, e.get("file", name + ".exr"))):
            reusable[name] = e
        else:
            missing.append(lobe)
    return reusable, missing


def merge(old, new, content_hash):
    """The manifest after adding new's maps to old's (old dropped if its hash differs)."""
    if old is None or source_hash(old) != str(content_hash):
        return new
    merged = dict(new)
    by_name = {}
    for e in old.get("maps", ()):
        by_name[e.get("file")] = e
    for e in new.get("maps", ()):
        by_name[e.get("file")] = e
    def key(e):
        try:
            lobe = entry_lobe(e)
        except (ValueError, TypeError):
            return (3, 0.0)
        if lobe == "diffuse":
            return (0, 0.0)
        if lobe == "mirror":
            return (2, 0.0)
        return (1, float(lobe))
    merged["maps"] = sorted(by_name.values(), key=key)
    try:
        merged["tolerance"] = max(float(old.get("tolerance", 0)), float(new.get("tolerance", 0)))
    except (TypeError, ValueError):
        pass
    merged["seconds"] = sum(float(e.get("seconds", 0.0)) for e in merged["maps"])
    return merged


def write_atomic(folder, manifest):
    """Write folder/manifest.json through a temporary file and a rename."""
    fd, tmp = tempfile.mkstemp(prefix=".manifest-", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "w") as f:
            json.dump(manifest, f, indent=2)
            f.write("\n")
        os.replace(tmp, os.path.join(folder, NAME))
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
