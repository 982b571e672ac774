"""Where the maps go: a folder beside the .blend, referenced by Blender-relative paths (bpy-free).

A render farm copies the .blend with its folder; Blender resolves "//" against the .blend's
own folder, so the maps are found wherever the pair lands.
"""
import os
import re

FOLDER_SUFFIX = "_ibl"


class UnsavedBlendError(Exception):
    """The .blend has no file yet, so there is nowhere beside it to write."""


def safe_name(text, fallback="map"):
    s = re.sub(r"[^A-Za-z0-9._-]+", "_", str(text)).strip("._")
    return s[:64] or fallback


def blend_folder(blend_path):
    if not blend_path:
        raise UnsavedBlendError("save the .blend first: the maps are written beside it")
    return os.path.dirname(os.path.abspath(blend_path))


def maps_dir(blend_path, source_path, content_hash):
    """<blend folder>/<blend stem>_ibl/<source stem>_<first 12 hex of the hash>."""
    folder = blend_folder(blend_path)
    stem = os.path.splitext(os.path.basename(blend_path))[0]
    src = os.path.splitext(os.path.basename(source_path))[0]
    return os.path.join(folder, safe_name(stem, "scene") + FOLDER_SUFFIX,
                        "%s_%s" % (safe_name(src), str(content_hash)[:12]))


def to_blender_relative(path, blend_path):
    """"//sub/file.exr" for a path under or beside the .blend's folder (forward slashes).

    Paths on another drive (where os.path.relpath fails) stay absolute.
    """
    folder = blend_folder(blend_path)
    try:
        rel = os.path.relpath(os.path.abspath(path), folder)
    except ValueError:
        return os.path.abspath(path)
    return "//" + rel.replace(os.sep, "/")


def from_blender_path(path, blend_path):
    """An absolute path for a Blender path ("//..." relative to the .blend, or absolute)."""
    if path.startswith("//"):
        return os.path.normpath(os.path.join(blend_folder(blend_path), path[2:]))
    return os.path.abspath(path)
