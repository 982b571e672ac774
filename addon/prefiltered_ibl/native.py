"""ctypes loader of the native library libibl_c.so (the C ABI, plugin/include/ibl_c.h).

Plain Python (no bpy), so it runs and is tested in /usr/bin/python3 as well as in Blender.
Every C function's argtypes and restype are declared; every failing status becomes an
exception carrying the library's thread-local message. ctypes releases the GIL during a
native call, so the work may run in a worker thread; progress callbacks then come from the
native worker threads (never two at once) and take the GIL for their own duration.

Errors
    IblError(Exception)          .code (int, the C ibl_status), .code_name (str), .message
                                 (str); str(e) is the message.
    NativeLibraryError(IblError) the library is missing, cannot be loaded, lacks a symbol or
                                 has another major version; the message names the path and
                                 the reason. Its code is NATIVE_LIBRARY_ERROR (-1).
    Cancelled(IblError)          a progress callback returned False (code 11).
    Invalid arguments found on the Python side raise IblError with code 1 (invalid argument),
    as the library would.

Loading
    EXPECTED_VERSION_MAJOR       the C ABI major version this module speaks.
    default_library_path()       $IBL_C_LIBRARY if set, else <this folder>/lib/libibl_c.so.
    load(path=None) -> Library   loads, checks the major version, declares every function.

Library (attributes version: str, version_number: int (major<<16|minor<<8|patch), path: str)
    load_map(path, replace_nonfinite=True, max_pixels=0, convention="blender") -> EnvMap
        max_pixels 0 means the library's default budget (what the available memory holds).
    make_sky(width=1024) -> EnvMap                  the built-in sky (sky.h)
    map_from_pixels(width, height, rgb, convention="blender") -> EnvMap
        rgb: any sequence or buffer of width*height*3 floats, rows top-first.
    file_content_hash(path) -> str                  the manifest's "hash_fnv1a64"
    save_map(envmap, path, overwrite=False, half=False)
    analyze(envmap, progress=None, **settings) -> Analysis
        settings (optional): seed_contrast, grow_contrast, background_radius, rim_texels,
        ring_texels, max_regions, min_share, max_half_angle (radians), as in sun.h.
    prefilter_to_files(envmap, lobes, out_dir, tolerance=0.005, overwrite=False,
                       progress=None, source_path=None, method="auto", width=0,
                       half=False, verify=True, reuse=False, reader="bilinear") -> list[dict]
        reader: "bilinear" (the files hold samples) or "cubic" (B-spline coefficients for
        Blender's Image Texture "Cubic", width x (height + 4); manifest "reader").
        lobes: "diffuse", "mirror", a Phong exponent (int or float) or "phong_<n>".
        Writes <Lobe::name()>.exr per lobe and manifest.json exactly as `ibl prefilter`
        does (source hash of source_path when given, else of the map's own file, else of
        its pixels). With reuse, keeps the maps already there that were made from this
        input at this tolerance or tighter. Refuses (IblError code 10) before any work if a
        map to be made would replace a file. One dict per lobe: name, kind
        ("diffuse"/"phong"/"mirror"), exponent (the core's: 1.0 for diffuse, inf for the
        mirror), path, width, height, method, measured_mean, measured_max (None without the
        check), expected_error, detail, seconds, reused.
    prefilter_to_buffer(envmap, lobe, width=0, tolerance=0.005, progress=None,
                        method="auto") -> (width, height, array.array('f'))
        RGB floats, rows top-first.
    lobe_name(lobe) -> str, default_exponents() -> tuple, roughness_to_exponent(r),
    exponent_to_roughness(n), mirror_exponent(): the lobes' facts from the core (lobe.h).
    reusable_maps(out_dir, source_hash, lobes) -> list[bool]
        per lobe: out_dir/manifest.json has this source hash, lists the lobe made for the
        bilinear reader and its file exists (the C ABI asks for bilinear maps only).
    catcher_ratio(analysis, points, normal=(0, 0, 1), spheres=(), boxes=(),
                  sun_samples=64, env_samples=256, occlusion_distance=inf, seed=0,
                  plane_point=None, progress=None) -> list of (r, g, b)
        The shadow-catcher ratio (shadow_catcher.h) at world points of the plane with this
        normal through plane_point (default: the first point; other points are projected
        onto it), lit by the analysis' sun and residual. spheres: ((cx, cy, cz), r) each;
        boxes: ((lx, ly, lz), (hx, hy, hz)) each.
    sun_visibility(analysis, points, normal=(0, 0, 1), spheres=(), boxes=(), samples=64,
                   seed=0) -> list of float
        The cosine-weighted visible fraction of the sun's disk at each point (1 if no sun).

EnvMap (.width, .height, .warnings (list of str), .path, .format, .pixel_type,
        .convention, .nonfinite_count, .negative_count; .pixels() -> array('f'),
        .content_hash(); .close(), context manager)

Analysis (.has_sun, .direction (x, y, z) unit, world frame Z up, toward the sun,
          .half_angle (radians), .extent (1 - cos), .irradiance (r, g, b) E_sun in W/m^2 at
          normal incidence, .share, .reason, .input_power, .residual_power,
          .spread_half_angle, .regions_found, .regions (list of dict);
          .write_residual(path, overwrite=False, half=False) (EXR or HDR by extension,
          atomic, refuses to overwrite unless asked), .residual() -> EnvMap;
          .close(), context manager)

Progress: a callable(fraction: float) -> bool. Returning False cancels the call, which then
raises Cancelled; None (no return value) continues. An exception raised inside the callback
never crosses into C: the trampoline catches it, cancels the native call, and re-raises it
once the call has returned.
"""
import array
import ctypes
import math
import os
import threading

__all__ = [
    "EXPECTED_VERSION_MAJOR", "NATIVE_LIBRARY_ERROR", "IblError", "NativeLibraryError",
    "Cancelled", "default_library_path", "load", "Library", "EnvMap", "Analysis",
]

EXPECTED_VERSION_MAJOR = 0
# 0.x: minor versions change structs (0.2 added ibl_write_settings.reuse and
# ibl_prefiltered_info.reused) and add functions this module binds (0.3:
# ibl_envmap_from_pixels_checked; 0.4: ibl_prefilter_settings.reader; 0.5: GGX lobes, with
# ibl_lobe.roughness, and ibl_dfg_write), so it needs at least this minor.
MINIMUM_VERSION_MINOR = 5
# ibl_reader, by index: how the maps are read (0.4 added ibl_prefilter_settings.reader)
READERS = ("bilinear", "cubic")
NATIVE_LIBRARY_ERROR = -1

# ibl_status values (ibl_c.h); 0 to 12 are the core's ibl::ErrorCode.
OK = 0
INVALID_ARGUMENT = 1
FILE_EXISTS = 10
CANCELLED = 11

_CODE_NAMES = {
    0: "ok", 1: "invalid argument", 2: "file not found", 3: "file unreadable",
    4: "not an image", 5: "truncated or corrupt", 6: "bad size", 7: "too large",
    8: "non-finite pixels", 9: "write failed", 10: "file exists", 11: "cancelled",
    12: "internal error", 13: "out of memory", 14: "buffer too small",
    NATIVE_LIBRARY_ERROR: "native library",
}

_CONVENTIONS = {"blender": 0, "povray": 1, "glsl": 2}
_CONVENTION_NAMES = {v: k for k, v in _CONVENTIONS.items()}
_METHODS = {"auto": 0, "exact": 1, "pyramid": 2, "sh": 3, "sampled": 4}
_LOBE_DIFFUSE, _LOBE_PHONG, _LOBE_MIRROR, _LOBE_GGX = 0, 1, 2, 3
_KIND_NAMES = {_LOBE_DIFFUSE: "diffuse", _LOBE_PHONG: "phong", _LOBE_MIRROR: "mirror", _LOBE_GGX: "ggx"}


# --- errors ----------------------------------------------------------------------------------

class IblError(Exception):
    """A failure reported by the native library (or found before calling it)."""

    def __init__(self, message, code=INVALID_ARGUMENT, code_name=None):
        super().__init__(message)
        self.message = message
        self.code = int(code)
        self.code_name = code_name or _CODE_NAMES.get(self.code, "unknown error")

    def __str__(self):
        return self.message


class NativeLibraryError(IblError):
    """The native library is missing, unloadable, incomplete or of another major version."""

    def __init__(self, message):
        super().__init__(message, NATIVE_LIBRARY_ERROR)


class Cancelled(IblError):
    """A progress callback asked to stop."""

    def __init__(self, message="cancelled by the progress callback", code=CANCELLED, code_name=None):
        super().__init__(message, code, code_name)


def _invalid(message):
    return IblError(message, INVALID_ARGUMENT)


# --- the C structs (field for field as in ibl_c.h) -------------------------------------------

_c_double3 = ctypes.c_double * 3


class _LoadSettings(ctypes.Structure):
    _fields_ = [("replace_nonfinite", ctypes.c_int), ("max_pixels", ctypes.c_int64),
                ("convention", ctypes.c_int)]


class _EnvmapInfo(ctypes.Structure):
    _fields_ = [("width", ctypes.c_int), ("height", ctypes.c_int), ("convention", ctypes.c_int),
                ("source_channels", ctypes.c_int), ("srgb_decoded", ctypes.c_int),
                ("nonfinite_count", ctypes.c_int64), ("negative_count", ctypes.c_int64),
                ("warning_count", ctypes.c_size_t), ("path", ctypes.c_char_p),
                ("format", ctypes.c_char_p), ("pixel_type", ctypes.c_char_p)]


class _SaveSettings(ctypes.Structure):
    _fields_ = [("overwrite", ctypes.c_int), ("half", ctypes.c_int)]


class _SunSettings(ctypes.Structure):
    _fields_ = [("seed_contrast", ctypes.c_double), ("grow_contrast", ctypes.c_double),
                ("background_radius", ctypes.c_double), ("rim_texels", ctypes.c_int),
                ("ring_texels", ctypes.c_int), ("max_regions", ctypes.c_int),
                ("min_share", ctypes.c_double), ("max_half_angle", ctypes.c_double)]


class _SunInfo(ctypes.Structure):
    _fields_ = [("has_sun", ctypes.c_int), ("direction", _c_double3),
                ("half_angle", ctypes.c_double), ("extent", ctypes.c_double),
                ("irradiance", _c_double3), ("share", ctypes.c_double),
                ("spread_half_angle", ctypes.c_double), ("input_power", _c_double3),
                ("residual_power", _c_double3), ("regions_found", ctypes.c_int),
                ("region_count", ctypes.c_size_t), ("reason", ctypes.c_char_p)]


class _RegionInfo(ctypes.Structure):
    _fields_ = [("direction", _c_double3), ("half_angle", ctypes.c_double),
                ("extent", ctypes.c_double), ("irradiance", _c_double3),
                ("share", ctypes.c_double), ("spread_half_angle", ctypes.c_double),
                ("solid_angle", ctypes.c_double), ("peak_luminance", ctypes.c_double),
                ("peak_contrast", ctypes.c_double), ("texels", ctypes.c_int),
                ("peak_x", ctypes.c_int), ("peak_y", ctypes.c_int)]


class _Lobe(ctypes.Structure):
    _fields_ = [("kind", ctypes.c_int), ("exponent", ctypes.c_double), ("roughness", ctypes.c_double)]


class _PrefilterSettings(ctypes.Structure):
    _fields_ = [("method", ctypes.c_int), ("tolerance", ctypes.c_double),
                ("width", ctypes.c_int), ("max_width", ctypes.c_int),
                ("samples", ctypes.c_int), ("seed", ctypes.c_uint32),
                ("verify", ctypes.c_int), ("probes", ctypes.c_int),
                ("reader", ctypes.c_int)]


class _PrefilteredInfo(ctypes.Structure):
    _fields_ = [("lobe", _Lobe), ("name", ctypes.c_char_p), ("method", ctypes.c_char_p),
                ("detail", ctypes.c_char_p), ("path", ctypes.c_char_p),
                ("width", ctypes.c_int), ("height", ctypes.c_int), ("verified", ctypes.c_int),
                ("probes", ctypes.c_int), ("peak", ctypes.c_double),
                ("expected_error", ctypes.c_double), ("measured_mean", ctypes.c_double),
                ("measured_max", ctypes.c_double), ("seconds", ctypes.c_double),
                ("reused", ctypes.c_int)]


class _WriteSettings(ctypes.Structure):
    _fields_ = [("overwrite", ctypes.c_int), ("half", ctypes.c_int),
                ("source_path", ctypes.c_char_p), ("reuse", ctypes.c_int)]


class _Sphere(ctypes.Structure):
    _fields_ = [("center", _c_double3), ("radius", ctypes.c_double)]


class _Box(ctypes.Structure):
    _fields_ = [("lo", _c_double3), ("hi", _c_double3)]


class _Scene(ctypes.Structure):
    _fields_ = [("spheres", ctypes.POINTER(_Sphere)), ("sphere_count", ctypes.c_size_t),
                ("boxes", ctypes.POINTER(_Box)), ("box_count", ctypes.c_size_t)]


class _Plane(ctypes.Structure):
    _fields_ = [("point", _c_double3), ("normal", _c_double3)]


class _CatcherSettings(ctypes.Structure):
    _fields_ = [("sun_samples", ctypes.c_int), ("env_samples", ctypes.c_int),
                ("occlusion_distance", ctypes.c_double), ("seed", ctypes.c_uint32)]


_PROGRESS_FN = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_double, ctypes.c_void_p)

# Opaque handles: typed pointers to incomplete structs, so ctypes refuses to pass one kind of
# handle where another is expected.
class _EnvmapStruct(ctypes.Structure):
    pass


class _AnalysisStruct(ctypes.Structure):
    pass


class _SetStruct(ctypes.Structure):
    pass


_P = ctypes.POINTER
_ENVMAP = _P(_EnvmapStruct)
_ANALYSIS = _P(_AnalysisStruct)
_SET = _P(_SetStruct)
_status = ctypes.c_int
_size = ctypes.c_size_t
_cstr = ctypes.c_char_p
_vp = ctypes.c_void_p

# Every exported function: (name, restype, argtypes).
_SIGNATURES = [
    ("ibl_version", ctypes.c_uint, []),
    ("ibl_version_string", _cstr, []),
    ("ibl_last_error", _cstr, []),
    ("ibl_last_error_code", _status, []),
    ("ibl_status_name", _cstr, [ctypes.c_int]),
    ("ibl_load_settings_init", None, [_P(_LoadSettings)]),
    ("ibl_load_map", _status, [_cstr, _P(_LoadSettings), _P(_ENVMAP)]),
    ("ibl_make_sky", _status, [ctypes.c_int, _P(_ENVMAP)]),
    ("ibl_envmap_from_pixels", _status, [ctypes.c_int, ctypes.c_int, _P(ctypes.c_float), ctypes.c_int,
                                         _P(_ENVMAP)]),
    ("ibl_envmap_from_pixels_checked", _status, [ctypes.c_int, ctypes.c_int, _P(ctypes.c_float), _size,
                                                 _P(_LoadSettings), _P(_ENVMAP)]),
    ("ibl_envmap_free", None, [_ENVMAP]),
    ("ibl_envmap_get_info", _status, [_ENVMAP, _P(_EnvmapInfo)]),
    ("ibl_envmap_warning", _status, [_ENVMAP, _size, _P(_cstr)]),
    ("ibl_envmap_copy_pixels", _status, [_ENVMAP, _P(ctypes.c_float), _size]),
    ("ibl_save_settings_init", None, [_P(_SaveSettings)]),
    ("ibl_envmap_save", _status, [_ENVMAP, _cstr, _P(_SaveSettings)]),
    ("ibl_file_content_hash", _status, [_cstr, ctypes.c_char_p, _size]),
    ("ibl_envmap_content_hash", _status, [_ENVMAP, ctypes.c_char_p, _size]),
    ("ibl_sun_settings_init", None, [_P(_SunSettings)]),
    ("ibl_analyze", _status, [_ENVMAP, _P(_SunSettings), _PROGRESS_FN, _vp, _P(_ANALYSIS)]),
    ("ibl_analysis_free", None, [_ANALYSIS]),
    ("ibl_analysis_get_sun", _status, [_ANALYSIS, _P(_SunInfo)]),
    ("ibl_analysis_region", _status, [_ANALYSIS, _size, _P(_RegionInfo)]),
    ("ibl_analysis_residual", _status, [_ANALYSIS, _P(_ENVMAP)]),
    ("ibl_analysis_write_residual", _status, [_ANALYSIS, _cstr, _P(_SaveSettings)]),
    ("ibl_prefilter_settings_init", None, [_P(_PrefilterSettings)]),
    ("ibl_prefilter", _status, [_ENVMAP, _P(_Lobe), _size, _P(_PrefilterSettings), _PROGRESS_FN, _vp,
                                _P(_SET)]),
    ("ibl_prefiltered_set_free", None, [_SET]),
    ("ibl_prefiltered_set_count", _status, [_SET, _P(_size)]),
    ("ibl_prefiltered_set_info", _status, [_SET, _size, _P(_PrefilteredInfo)]),
    ("ibl_prefiltered_set_copy_pixels", _status, [_SET, _size, _P(ctypes.c_float), _size]),
    ("ibl_write_settings_init", None, [_P(_WriteSettings)]),
    ("ibl_prefilter_to_files", _status, [_ENVMAP, _P(_Lobe), _size, _P(_PrefilterSettings), _cstr,
                                         _P(_WriteSettings), _PROGRESS_FN, _vp, _P(_SET)]),
    ("ibl_prefilter_reusable", _status, [_cstr, _cstr, _P(_Lobe), _size, _P(ctypes.c_int)]),
    ("ibl_lobe_name", _status, [_P(_Lobe), ctypes.c_char_p, _size]),
    ("ibl_default_exponents", _status, [_P(ctypes.c_double), _size, _P(_size)]),
    ("ibl_dfg_write", _status, [_cstr, ctypes.c_int, ctypes.c_int, _P(ctypes.c_double)]),
    ("ibl_roughness_to_exponent", ctypes.c_double, [ctypes.c_double]),
    ("ibl_exponent_to_roughness", ctypes.c_double, [ctypes.c_double]),
    ("ibl_mirror_exponent", ctypes.c_double, []),
    ("ibl_catcher_settings_init", None, [_P(_CatcherSettings)]),
    ("ibl_catcher_ratio", _status, [_ANALYSIS, _P(_Plane), _P(_Scene), _P(_CatcherSettings),
                                    _P(ctypes.c_double), _size, _P(ctypes.c_float), _PROGRESS_FN,
                                    _vp]),
    ("ibl_sun_visibility", _status, [_ANALYSIS, _P(_Scene), _P(ctypes.c_double), _P(ctypes.c_double),
                                     _size, ctypes.c_int, ctypes.c_uint32, _P(ctypes.c_double)]),
]


# --- helpers ---------------------------------------------------------------------------------

def _text(b):
    return "" if b is None else b.decode("utf-8", errors="replace")


def _path_bytes(path, what="path"):
    try:
        p = os.fspath(path)
    except TypeError:
        raise _invalid("%s must be a path (str, bytes or os.PathLike), not %s" % (what, type(path).__name__))
    return os.fsencode(p)


def _vec3(v, what):
    try:
        t = tuple(float(x) for x in v)
    except (TypeError, ValueError):
        raise _invalid("%s must be three numbers, not %r" % (what, v))
    if len(t) != 3:
        raise _invalid("%s must be three numbers, not %d" % (what, len(t)))
    return t


def _convention(name):
    try:
        return _CONVENTIONS[name]
    except (KeyError, TypeError):
        raise _invalid("convention %r is not one of %s" % (name, ", ".join(sorted(_CONVENTIONS))))


def _method(name):
    try:
        return _METHODS[name]
    except (KeyError, TypeError):
        raise _invalid("method %r is not one of %s" % (name, ", ".join(sorted(_METHODS))))


def _lobe(value):
    """A lobe as the C struct: "diffuse", "mirror", a Phong exponent, "phong_<n>", or
    "ggx_<r>" (the split sum's GGX lobe for Principled roughness r)."""
    if isinstance(value, str):
        if value == "diffuse":
            return _Lobe(_LOBE_DIFFUSE, 1.0, 0.0)
        if value == "mirror":
            return _Lobe(_LOBE_MIRROR, math.inf, 0.0)
        if value.startswith("ggx_"):
            try:
                r = float(value[len("ggx_"):])
            except ValueError:
                raise _invalid("lobe %r is not 'ggx_<roughness>'" % value)
            if not (0.02 <= r <= 1.0):
                raise _invalid("GGX roughness %r must lie in [0.02, 1]" % value)
            return _Lobe(_LOBE_GGX, 0.0, r)
        if value.startswith("phong_"):
            try:
                value = float(value[len("phong_"):])
            except ValueError:
                raise _invalid("lobe %r is not 'diffuse', 'mirror', 'phong_<n>' or a number" % value)
        else:
            raise _invalid("lobe %r is not 'diffuse', 'mirror', 'phong_<n>' or a number" % value)
    if isinstance(value, bool):  # True is an int, but surely not an exponent
        raise _invalid("lobe %r is not 'diffuse', 'mirror', 'phong_<n>' or a number" % value)
    try:
        n = float(value)
    except (TypeError, ValueError):
        raise _invalid("lobe %r is not 'diffuse', 'mirror', 'phong_<n>' or a number" % (value,))
    if not (n >= 0.0) or math.isinf(n):
        raise _invalid("Phong exponent %r must be finite and >= 0" % (value,))
    return _Lobe(_LOBE_PHONG, n, 0.0)


def _lobe_array(lobes):
    if isinstance(lobes, (str, bytes)) or not hasattr(lobes, "__iter__"):
        lobes = [lobes]
    items = [_lobe(l) for l in lobes]
    if not items:
        raise _invalid("no lobes given")
    return (_Lobe * len(items))(*items), len(items)


class _Trampoline:
    """The C progress callback around a Python one. Nothing raised in Python crosses into
    C: the exception is kept, the native call is cancelled, and call() re-raises it."""

    def __init__(self, fn):
        self.fn = fn
        self.error = None
        self.cancelled = False
        self._lock = threading.Lock()
        self.c_fn = _PROGRESS_FN(self._call) if fn is not None else _PROGRESS_FN()

    def _call(self, fraction, _user):
        try:
            with self._lock:
                if self.error is not None or self.cancelled:
                    return 0
                try:
                    r = self.fn(fraction)
                except BaseException as e:  # KeyboardInterrupt included: it must not unwind C
                    self.error = e
                    return 0
                if r is not None and not r:
                    self.cancelled = True
                    return 0
                return 1
        except BaseException:  # anything left (e.g. during interpreter shutdown): stop
            return 0


# --- the handles -----------------------------------------------------------------------------

class _Handle:
    _free_name = None

    def __init__(self, lib, ptr):
        self._lib = lib
        self._ptr = ptr

    def close(self):
        """Frees the native object (idempotent)."""
        ptr, self._ptr = self._ptr, None
        if ptr:
            getattr(self._lib._c, self._free_name)(ptr)

    def _handle(self):
        if not self._ptr:
            raise _invalid("%s is closed" % type(self).__name__)
        return self._ptr

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def __del__(self):
        try:
            self.close()
        except Exception:  # interpreter shutdown: the library may already be gone
            pass


class EnvMap(_Handle):
    """An environment map held by the native library."""

    _free_name = "ibl_envmap_free"

    def __init__(self, lib, ptr):
        super().__init__(lib, ptr)
        info = _EnvmapInfo()
        lib._check(lib._c.ibl_envmap_get_info(ptr, ctypes.byref(info)))
        self.width = info.width
        self.height = info.height
        self.convention = _CONVENTION_NAMES.get(info.convention, str(info.convention))
        self.path = _text(info.path)
        self.format = _text(info.format)
        self.pixel_type = _text(info.pixel_type)
        self.source_channels = info.source_channels
        self.srgb_decoded = bool(info.srgb_decoded)
        self.nonfinite_count = info.nonfinite_count
        self.negative_count = info.negative_count
        self.warnings = []
        for i in range(info.warning_count):
            t = ctypes.c_char_p()
            lib._check(lib._c.ibl_envmap_warning(ptr, i, ctypes.byref(t)))
            self.warnings.append(_text(t.value))

    def pixels(self):
        """The pixels as array('f'): width * height * 3 floats, RGB, rows top-first."""
        n = 3 * self.width * self.height
        out = array.array("f", bytes(4 * n))
        buf = (ctypes.c_float * n).from_buffer(out)
        self._lib._check(self._lib._c.ibl_envmap_copy_pixels(self._handle(), buf, n))
        del buf  # releases the export, so `out` may be resized by the caller
        return out

    def content_hash(self):
        """The FNV-1a hash of the map's size, convention and pixels (16 hex digits)."""
        out = ctypes.create_string_buffer(17)
        self._lib._check(self._lib._c.ibl_envmap_content_hash(self._handle(), out, 17))
        return _text(out.value)

    def __repr__(self):
        return "<EnvMap %dx%d %s>" % (self.width, self.height, self.path)


class Analysis(_Handle):
    """The dominant light (sun) of a map and the residual map without it."""

    _free_name = "ibl_analysis_free"

    def __init__(self, lib, ptr):
        super().__init__(lib, ptr)
        s = _SunInfo()
        lib._check(lib._c.ibl_analysis_get_sun(ptr, ctypes.byref(s)))
        self.has_sun = bool(s.has_sun)
        self.direction = tuple(s.direction)
        self.half_angle = s.half_angle
        self.extent = s.extent
        self.irradiance = tuple(s.irradiance)
        self.share = s.share
        self.spread_half_angle = s.spread_half_angle
        self.input_power = tuple(s.input_power)
        self.residual_power = tuple(s.residual_power)
        self.regions_found = s.regions_found
        self.reason = _text(s.reason)
        self.regions = []
        for i in range(s.region_count):
            r = _RegionInfo()
            lib._check(lib._c.ibl_analysis_region(ptr, i, ctypes.byref(r)))
            self.regions.append({
                "direction": tuple(r.direction), "half_angle": r.half_angle, "extent": r.extent,
                "irradiance": tuple(r.irradiance), "share": r.share,
                "spread_half_angle": r.spread_half_angle, "solid_angle": r.solid_angle,
                "peak_luminance": r.peak_luminance, "peak_contrast": r.peak_contrast,
                "texels": r.texels, "peak_texel": (r.peak_x, r.peak_y)})

    def write_residual(self, path, overwrite=False, half=False):
        """Writes the residual map (.exr or .hdr by the extension), atomically; an existing
        file is replaced only with overwrite=True (else IblError code 10)."""
        s = _SaveSettings(1 if overwrite else 0, 1 if half else 0)
        self._lib._check(self._lib._c.ibl_analysis_write_residual(
            self._handle(), _path_bytes(path), ctypes.byref(s)))

    def residual(self):
        """The residual as a new EnvMap (close it, or use it in a with statement)."""
        out = _ENVMAP()
        self._lib._check(self._lib._c.ibl_analysis_residual(self._handle(), ctypes.byref(out)))
        return EnvMap(self._lib, out)

    def __repr__(self):
        return "<Analysis has_sun=%s %s>" % (self.has_sun, self.reason)


# --- the library -----------------------------------------------------------------------------

def default_library_path():
    """$IBL_C_LIBRARY if set, else lib/libibl_c.so beside this file."""
    env = os.environ.get("IBL_C_LIBRARY")
    if env:
        return env
    return os.path.join(os.path.dirname(os.path.abspath(__file__)), "lib", "libibl_c.so")


def load(path=None):
    """Loads the native library (default_library_path() if path is None) and checks that
    its major version is EXPECTED_VERSION_MAJOR. Raises NativeLibraryError."""
    return Library(default_library_path() if path is None else os.fspath(path))


class Library:
    """The loaded native library. Its methods are safe to call from several threads."""

    def __init__(self, path):
        self.path = path
        if not os.path.exists(path):
            raise NativeLibraryError("%s: no such file (build the ibl_c target, or set IBL_C_LIBRARY)" % path)
        try:
            self._c = ctypes.CDLL(path)
        except OSError as e:
            raise NativeLibraryError("%s: cannot be loaded (%s)" % (path, e))
        for name, restype, argtypes in _SIGNATURES:
            try:
                f = getattr(self._c, name)
            except AttributeError:
                raise NativeLibraryError("%s: has no function %s (not the ibl C library, or too old)" % (path, name))
            f.restype = restype
            f.argtypes = argtypes
        self.version_number = int(self._c.ibl_version())
        self.version = _text(self._c.ibl_version_string())
        major = self.version_number >> 16
        minor = (self.version_number >> 8) & 0xFF
        if major != EXPECTED_VERSION_MAJOR or minor < MINIMUM_VERSION_MINOR:
            raise NativeLibraryError(
                "%s: version %s, but this addon needs major version %d, minor %d or later"
                % (path, self.version, EXPECTED_VERSION_MAJOR, MINIMUM_VERSION_MINOR))

    def __repr__(self):
        return "<ibl Library %s at %s>" % (self.version, self.path)

    # errors
    def _check(self, status, trampoline=None):
        """Raises for a failing status. A callback's own exception comes first: it is why the
        call was cancelled."""
        if trampoline is not None and trampoline.error is not None:
            err = trampoline.error
            trampoline.error = None
            raise err
        if status == OK:
            return
        message = _text(self._c.ibl_last_error())
        name = _text(self._c.ibl_status_name(status))
        if status == CANCELLED:
            raise Cancelled(message or "cancelled", status, name)
        raise IblError(message or name, status, name)

    # maps
    def load_map(self, path, replace_nonfinite=True, max_pixels=0, convention="blender"):
        """Loads an .hdr/.exr/LDR map. max_pixels 0: the library's default budget."""
        s = _LoadSettings()
        self._c.ibl_load_settings_init(ctypes.byref(s))
        s.replace_nonfinite = 1 if replace_nonfinite else 0
        if max_pixels:
            if int(max_pixels) < 0:
                raise _invalid("max_pixels must be >= 0 (0 is the default budget)")
            s.max_pixels = int(max_pixels)
        s.convention = _convention(convention)
        out = _ENVMAP()
        self._check(self._c.ibl_load_map(_path_bytes(path), ctypes.byref(s), ctypes.byref(out)))
        return EnvMap(self, out)

    def make_sky(self, width=1024):
        """The built-in sky, width x width/2."""
        out = _ENVMAP()
        self._check(self._c.ibl_make_sky(int(width), ctypes.byref(out)))
        return EnvMap(self, out)

    def map_from_pixels(self, width, height, rgb, convention="blender"):
        """A map from width * height * 3 floats (RGB, rows top-first), copied."""
        width, height = int(width), int(height)
        n = 3 * max(width, 0) * max(height, 0)
        data = array.array("f", rgb)
        if len(data) != n:
            raise _invalid("map_from_pixels: %d floats for %d x %d x 3 = %d" % (len(data), width, height, n))
        buf = (ctypes.c_float * max(n, 1)).from_buffer(data) if n else (ctypes.c_float * 1)()
        out = _ENVMAP()
        self._check(self._c.ibl_envmap_from_pixels(width, height, buf, _convention(convention),
                                                   ctypes.byref(out)))
        return EnvMap(self, out)

    def save_map(self, envmap, path, overwrite=False, half=False):
        s = _SaveSettings(1 if overwrite else 0, 1 if half else 0)
        self._check(self._c.ibl_envmap_save(_envmap(envmap), _path_bytes(path), ctypes.byref(s)))

    def file_content_hash(self, path):
        """The 64-bit FNV-1a of the file's bytes as 16 hex digits (the manifest's
        "hash_fnv1a64")."""
        out = ctypes.create_string_buffer(17)
        self._check(self._c.ibl_file_content_hash(_path_bytes(path), out, 17))
        return _text(out.value)

    # analysis
    def analyze(self, envmap, progress=None, **settings):
        s = _SunSettings()
        self._c.ibl_sun_settings_init(ctypes.byref(s))
        for key, value in settings.items():
            if key not in dict(_SunSettings._fields_):
                raise _invalid("analyze: unknown setting %r" % key)
            setattr(s, key, value)
        t = _Trampoline(progress)
        out = _ANALYSIS()
        status = self._c.ibl_analyze(_envmap(envmap), ctypes.byref(s), t.c_fn, None, ctypes.byref(out))
        if status == OK and t.error is not None:  # finished before the cancel could land
            self._c.ibl_analysis_free(out)
        self._check(status, t)
        return Analysis(self, out)

    # prefiltering
    def _prefilter_settings(self, tolerance, width, method, verify=True, reader="bilinear"):
        s = _PrefilterSettings()
        self._c.ibl_prefilter_settings_init(ctypes.byref(s))
        if reader not in READERS:
            raise ValueError("reader must be one of %s, got %r" % (", ".join(READERS), reader))
        s.reader = READERS.index(reader)
        s.tolerance = float(tolerance)
        s.width = int(width)
        s.method = _method(method)
        s.verify = 1 if verify else 0
        return s

    def prefilter_to_files(self, envmap, lobes, out_dir, tolerance=0.005, overwrite=False,
                           progress=None, source_path=None, method="auto", width=0, half=False,
                           verify=True, reuse=False, reader="bilinear"):
        arr, n = _lobe_array(lobes)
        s = self._prefilter_settings(tolerance, width, method, verify, reader)
        w = _WriteSettings()
        self._c.ibl_write_settings_init(ctypes.byref(w))
        w.overwrite = 1 if overwrite else 0
        w.half = 1 if half else 0
        source = None if source_path is None else _path_bytes(source_path, "source_path")
        w.source_path = source
        w.reuse = 1 if reuse else 0
        t = _Trampoline(progress)
        out = _SET()
        status = self._c.ibl_prefilter_to_files(_envmap(envmap), arr, n, ctypes.byref(s),
                                                _path_bytes(out_dir, "out_dir"), ctypes.byref(w),
                                                t.c_fn, None, ctypes.byref(out))
        try:
            self._check(status, t)
            return [_info_dict(i) for i in self._set_infos(out)]
        finally:
            self._c.ibl_prefiltered_set_free(out)

    def prefilter_to_buffer(self, envmap, lobe, width=0, tolerance=0.005, progress=None, method="auto"):
        arr, n = _lobe_array([lobe])
        s = self._prefilter_settings(tolerance, width, method, verify=False)
        t = _Trampoline(progress)
        out = _SET()
        status = self._c.ibl_prefilter(_envmap(envmap), arr, n, ctypes.byref(s), t.c_fn, None,
                                       ctypes.byref(out))
        try:
            self._check(status, t)
            info = self._set_infos(out)[0]
            count = 3 * info.width * info.height
            pixels = array.array("f", bytes(4 * count))
            buf = (ctypes.c_float * count).from_buffer(pixels)
            self._check(self._c.ibl_prefiltered_set_copy_pixels(out, 0, buf, count))
            del buf
            return info.width, info.height, pixels
        finally:
            self._c.ibl_prefiltered_set_free(out)

    def _set_infos(self, set_ptr):
        count = _size()
        self._check(self._c.ibl_prefiltered_set_count(set_ptr, ctypes.byref(count)))
        infos = []
        for i in range(count.value):
            info = _PrefilteredInfo()
            self._check(self._c.ibl_prefiltered_set_info(set_ptr, i, ctypes.byref(info)))
            infos.append(info)
        return infos

    def reusable_maps(self, out_dir, source_hash, lobes):
        arr, n = _lobe_array(lobes)
        flags = (ctypes.c_int * n)()
        self._check(self._c.ibl_prefilter_reusable(_path_bytes(out_dir, "out_dir"),
                                                   str(source_hash).encode("ascii", "replace"),
                                                   arr, n, flags))
        return [bool(f) for f in flags]

    # the lobes' facts (the core's lobe.h)
    def lobe_name(self, lobe):
        buf = ctypes.create_string_buffer(64)
        l = _lobe(lobe)
        self._check(self._c.ibl_lobe_name(ctypes.byref(l), buf, len(buf)))
        return _text(buf.value)

    def default_exponents(self):
        count = _size()
        self._check(self._c.ibl_default_exponents(None, 0, ctypes.byref(count)))
        out = (ctypes.c_double * count.value)()
        self._check(self._c.ibl_default_exponents(out, count.value, ctypes.byref(count)))
        return tuple(out)

    def dfg_write(self, path, size=32, overwrite=False):
        """Writes the GGX directional-albedo table (ibl_dfg_write) and returns its stated
        quadrature error."""
        err = ctypes.c_double(0.0)
        self._check(self._c.ibl_dfg_write(_path_bytes(path, "path"), int(size), 1 if overwrite else 0,
                                          ctypes.byref(err)))
        return err.value

    def roughness_to_exponent(self, roughness):
        return float(self._c.ibl_roughness_to_exponent(float(roughness)))

    def exponent_to_roughness(self, exponent):
        return float(self._c.ibl_exponent_to_roughness(float(exponent)))

    def mirror_exponent(self):
        return float(self._c.ibl_mirror_exponent())

    # sun shadows and the catcher
    def catcher_ratio(self, analysis, points, normal=(0, 0, 1), spheres=(), boxes=(), sun_samples=64,
                      env_samples=256, occlusion_distance=math.inf, seed=0, plane_point=None,
                      progress=None):
        pts = [_vec3(p, "point") for p in points]
        if not pts:
            return []
        plane = _Plane(_c_double3(*_vec3(pts[0] if plane_point is None else plane_point, "plane_point")),
                       _c_double3(*_vec3(normal, "normal")))
        scene, keep = _scene(spheres, boxes)
        s = _CatcherSettings()
        self._c.ibl_catcher_settings_init(ctypes.byref(s))
        s.sun_samples = int(sun_samples)
        s.env_samples = int(env_samples)
        s.occlusion_distance = float(occlusion_distance)
        s.seed = int(seed) & 0xFFFFFFFF
        flat = (ctypes.c_double * (3 * len(pts)))(*[x for p in pts for x in p])
        out = (ctypes.c_float * (3 * len(pts)))()
        t = _Trampoline(progress)
        status = self._c.ibl_catcher_ratio(_analysis(analysis), ctypes.byref(plane), ctypes.byref(scene),
                                           ctypes.byref(s), flat, len(pts), out, t.c_fn, None)
        del keep
        self._check(status, t)
        return [(out[3 * i], out[3 * i + 1], out[3 * i + 2]) for i in range(len(pts))]

    def sun_visibility(self, analysis, points, normal=(0, 0, 1), spheres=(), boxes=(), samples=64, seed=0):
        pts = [_vec3(p, "point") for p in points]
        if not pts:
            return []
        scene, keep = _scene(spheres, boxes)
        n = _c_double3(*_vec3(normal, "normal"))
        flat = (ctypes.c_double * (3 * len(pts)))(*[x for p in pts for x in p])
        out = (ctypes.c_double * len(pts))()
        status = self._c.ibl_sun_visibility(_analysis(analysis), ctypes.byref(scene), n, flat, len(pts),
                                            int(samples), int(seed) & 0xFFFFFFFF, out)
        del keep
        self._check(status)
        return list(out)


def _envmap(m):
    if not isinstance(m, EnvMap):
        raise _invalid("expected an EnvMap, not %s" % type(m).__name__)
    return m._handle()


def _analysis(a):
    if not isinstance(a, Analysis):
        raise _invalid("expected an Analysis, not %s" % type(a).__name__)
    return a._handle()


def _scene(spheres, boxes):
    """The C scene and the arrays it points into (keep them alive for the call)."""
    sp = []
    for s in spheres:
        try:
            center, radius = s
        except (TypeError, ValueError):
            raise _invalid("a sphere is ((cx, cy, cz), r), not %r" % (s,))
        sp.append(_Sphere(_c_double3(*_vec3(center, "sphere centre")), float(radius)))
    bx = []
    for b in boxes:
        try:
            lo, hi = b
        except (TypeError, ValueError):
            raise _invalid("a box is ((lx, ly, lz), (hx, hy, hz)), not %r" % (b,))
        bx.append(_Box(_c_double3(*_vec3(lo, "box lo")), _c_double3(*_vec3(hi, "box hi"))))
    sa = (_Sphere * len(sp))(*sp) if sp else None
    ba = (_Box * len(bx))(*bx) if bx else None
    scene = _Scene(ctypes.cast(sa, ctypes.POINTER(_Sphere)) if sa is not None else None, len(sp),
                   ctypes.cast(ba, ctypes.POINTER(_Box)) if ba is not None else None, len(bx))
    return scene, (sa, ba)


def _info_dict(info):
    kind = _KIND_NAMES.get(info.lobe.kind, str(info.lobe.kind))
    verified = bool(info.verified)
    return {
        "name": _text(info.name),
        "kind": kind,
        "exponent": info.lobe.exponent,
        "roughness": info.lobe.roughness if info.lobe.kind == _LOBE_GGX else None,
        "path": _text(info.path),
        "width": info.width,
        "height": info.height,
        "method": _text(info.method),
        "measured_mean": info.measured_mean if verified else None,
        "measured_max": info.measured_max if verified else None,
        "expected_error": info.expected_error,
        "detail": _text(info.detail),
        "seconds": info.seconds,
        "reused": bool(info.reused),
    }
