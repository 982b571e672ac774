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


class MapFileError(Exception):
    """A map path that is not a readable file (the message says what it is instead)."""


def check_map_file(path, what="the map file"):
    """Raise MapFileError naming `path` when it is missing, a folder or not a regular file."""
    if not path:
        raise MapFileError("%s has no path" % what)
    if os.path.isdir(path):
        raise MapFileError("%s '%s' is a folder, not an image file" % (what, path))
    if not os.path.exists(path):
        raise MapFileError("%s '%s' does not exist" % (what, path))
    if not os.path.isfile(path):
        raise MapFileError("%s '%s' is not a regular file (a device, pipe or socket)" % (what, path))
    if os.path.getsize(path) == 0:
        raise MapFileError("%s '%s' is empty (0 bytes)" % (what, path))


def _same_bytes(path, data):
    try:
        if os.path.getsize(path) != len(data):
            return False
        with open(path, "rb") as f:
            return f.read() == data
    except OSError:
        return False


def _replace_atomically(dest, fill):
    """fill(temporary path) writes the bytes; the temporary (a unique name beside dest) then
    replaces dest in one rename, so a reader never sees half a file; removed on any failure."""
    import tempfile
    folder = os.path.dirname(dest)
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", dir=folder)
    os.close(fd)
    try:
        fill(tmp)
        os.replace(tmp, dest)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return dest


def write_if_changed(path, data):
    """Write bytes to path unless it already holds them (through _replace_atomically).
    Returns path."""
    if _same_bytes(path, data):
        return path

    def fill(tmp):
        with open(tmp, "wb") as f:
            f.write(data)
    return _replace_atomically(path, fill)


def copy_into(source, folder, name):
    """folder/name holding the bytes of `source` (through _replace_atomically); kept when it
    already has the same bytes. A copy, not a hard link: an editor that rewrites the user's
    file in place would otherwise change the copy too."""
    import filecmp
    import shutil
    dest = os.path.join(folder, name)
    if os.path.isfile(dest) and filecmp.cmp(source, dest, shallow=False):
        return dest
    return _replace_atomically(dest, lambda tmp: shutil.copyfile(source, tmp))
