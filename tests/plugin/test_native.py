#!/usr/bin/python3
"""The ctypes loader (addon/prefiltered_ibl/native.py) in plain Python, on the built library.

Usage: IBL_C_LIBRARY=.../libibl_c.so test_native.py --scratch DIR --data tests/data [--ibl IBL]
With --ibl, the manifest the plugin writes is compared with the one `ibl prefilter` writes.
Exits 0 when every test passes (unittest's report on stderr).
"""
import argparse
import ctypes
import importlib.util
import math
import os
import shutil
import subprocess
import sys
import threading
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
NATIVE_PY = os.path.join(HERE, "..", "..", "addon", "prefiltered_ibl", "native.py")

ARGS = None
native = None  # the module, loaded by path: the addon package's __init__ needs bpy


def load_native_module():
    spec = importlib.util.spec_from_file_location("ibl_native_under_test", NATIVE_PY)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def scratch(name):
    d = os.path.join(ARGS.scratch, name)
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    return d


def read_json(path):
    import json
    with open(path) as f:
        return json.load(f)


def without_timings(o):
    if isinstance(o, dict):
        # The files' hashes differ with the clock too: OpenEXR's header holds a DateTime.
        return {k: without_timings(v) for k, v in o.items() if k not in ("seconds", "file_hash_fnv1a64")}
    if isinstance(o, list):
        return [without_timings(x) for x in o]
    return o


class Base(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.lib = native.load()
        d = os.path.join(ARGS.scratch, "sky")
        cls.sky_path = os.path.join(d, "sky.exr")
        if not os.path.exists(cls.sky_path):
            os.makedirs(d, exist_ok=True)
            with cls.lib.make_sky(128) as sky:
                cls.lib.save_map(sky, cls.sky_path)


class TestLobes(Base):
    """The lobes' facts come from the core, so the addon never restates them."""

    def test_names_are_the_cores(self):
        self.assertEqual(self.lib.lobe_name("diffuse"), "diffuse")
        self.assertEqual(self.lib.lobe_name(64), "phong_64")
        self.assertEqual(self.lib.lobe_name(6.35), "phong_6.35")
        self.assertEqual(self.lib.lobe_name("mirror"), "mirror")
        with self.assertRaises(native.IblError):
            self.lib.lobe_name(-1.0)

    def test_exponents_and_roughness(self):
        self.assertEqual(self.lib.default_exponents(), (1.0, 4.0, 16.0, 64.0, 256.0, 1024.0, 4096.0))
        self.assertAlmostEqual(self.lib.roughness_to_exponent(0.5), 7.5)  # (1/r^4 - 1)/2
        self.assertEqual(self.lib.roughness_to_exponent(1.0), 0.0)
        self.assertEqual(self.lib.roughness_to_exponent(2.0), 0.0)        # clamped
        self.assertTrue(math.isinf(self.lib.roughness_to_exponent(0.0)))
        self.assertTrue(math.isnan(self.lib.roughness_to_exponent(float("nan"))))
        for r in (0.05, 0.3, 0.7):
            self.assertAlmostEqual(self.lib.exponent_to_roughness(self.lib.roughness_to_exponent(r)), r)
        self.assertEqual(self.lib.mirror_exponent(), 8192.0)


class TestLoading(Base):
    def test_version(self):
        lib = self.lib
        self.assertEqual(lib.version_number >> 16, native.EXPECTED_VERSION_MAJOR)
        major, minor, patch = (int(x) for x in lib.version.split("."))
        self.assertEqual(lib.version_number, (major << 16) | (minor << 8) | patch)
        self.assertEqual(lib.path, os.environ["IBL_C_LIBRARY"])

    def test_default_path(self):
        self.assertEqual(native.default_library_path(), os.environ["IBL_C_LIBRARY"])
        old = os.environ.pop("IBL_C_LIBRARY")
        try:
            p = native.default_library_path()
            self.assertEqual(p, os.path.join(os.path.dirname(os.path.abspath(NATIVE_PY)), "lib", "libibl_c.so"))
        finally:
            os.environ["IBL_C_LIBRARY"] = old

    def test_missing_library(self):
        with self.assertRaises(native.NativeLibraryError) as cm:
            native.load("/nonexistent/libibl_c.so")
        self.assertIn("/nonexistent/libibl_c.so", str(cm.exception))
        self.assertIsInstance(cm.exception, native.IblError)
        self.assertEqual(cm.exception.code, native.NATIVE_LIBRARY_ERROR)

    def test_not_a_library(self):
        path = os.path.join(ARGS.data, "text.hdr")
        with self.assertRaises(native.NativeLibraryError) as cm:
            native.load(path)
        self.assertIn(path, str(cm.exception))
        self.assertIn("cannot be loaded", str(cm.exception))

    def test_version_mismatch(self):
        old = native.EXPECTED_VERSION_MAJOR
        native.EXPECTED_VERSION_MAJOR = old + 7
        try:
            with self.assertRaises(native.NativeLibraryError) as cm:
                native.load()
            self.assertIn("major version %d" % (old + 7), str(cm.exception))
            self.assertIn(os.environ["IBL_C_LIBRARY"], str(cm.exception))
        finally:
            native.EXPECTED_VERSION_MAJOR = old

    def test_minor_version_too_old(self):
        # 0.x minor versions change structs: a library older than the module's minimum is refused.
        old = native.MINIMUM_VERSION_MINOR
        native.MINIMUM_VERSION_MINOR = ((self.lib.version_number >> 8) & 0xFF) + 1
        try:
            with self.assertRaises(native.NativeLibraryError) as cm:
                native.load()
            self.assertIn("minor %d or later" % native.MINIMUM_VERSION_MINOR, str(cm.exception))
        finally:
            native.MINIMUM_VERSION_MINOR = old

    def test_every_function_declared(self):
        names = set()
        with open(os.path.join(HERE, "..", "..", "plugin", "include", "ibl_c.h")) as f:
            for line in f:
                if "IBL_C_API" in line and "(" in line and "#" not in line:
                    names.add(line.split("(")[0].split()[-1].lstrip("*"))
        declared = {n for n, _, _ in native._SIGNATURES}
        self.assertEqual(names, declared)
        for n in declared:
            f = getattr(self.lib._c, n)
            self.assertIsNotNone(f.argtypes, n)


class TestMaps(Base):
    def test_wrong_path(self):
        path = "/nonexistent/dir/map.exr"
        with self.assertRaises(native.IblError) as cm:
            self.lib.load_map(path)
        e = cm.exception
        self.assertEqual(e.code, 2)
        self.assertEqual(e.code_name, "file not found")
        self.assertIn(path, e.message)
        self.assertEqual(str(e), e.message)
        with self.assertRaises(native.IblError) as cm:
            self.lib.file_content_hash(path)
        self.assertIn(path, str(cm.exception))

    def test_corpus(self):
        cases = {"truncated.exr": 5, "huge_header.exr": 7, "text.hdr": 4, "empty.exr": 4,
                 "cut_header.exr": 4, "truncated.hdr": 5}
        for name, code in cases.items():
            path = os.path.join(ARGS.data, name)
            with self.assertRaises(native.IblError, msg=name) as cm:
                self.lib.load_map(path)
            self.assertEqual(cm.exception.code, code, name)
            self.assertIn(name, str(cm.exception))

    # Every map of the hostile corpus through the C ABI, as the addon loads it: the class
    # (ibl_status) below and the words the CLI's test (tests/cli/test_hostile.py) asks of the
    # same file, in a message that names it.
    HOSTILE_CODES = {
        "zeros.exr": 4, "zeros.bin": 4, "random_bytes.hdr": 4, "exr_magic_only.exr": 4,
        "exr_2gb_attribute.exr": 4, "flt_max.exr": 8, "above_1e20.exr": 8, "all_nan.exr": 8,
        "rgbe_exponent255.hdr": 8, "hdr_claims_65536.hdr": 7, "hdr_lying_1024.hdr": 5,
        "hdr_bad_resolution.hdr": 4, "hdr_zero_size.hdr": 6, "png_claims_100000.png": 7,
        "png_claims_16x8_no_data.png": 5, "png_truncated.png": 5, "png_bad_crc.png": 0,
        "tiff_truncated.tif": 4, "jpeg_header_only.jpg": 4, "strip_4097x1.exr": 6,
        "tall_1x64.exr": 6,
    }

    def test_hostile_corpus(self):
        sys.path.insert(0, os.path.join(HERE, "..", "cli"))
        spec = importlib.util.spec_from_file_location(
            "ibl_test_hostile", os.path.join(HERE, "..", "cli", "test_hostile.py"))
        hostile = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(hostile)
        maps = {name: case for name, case in hostile.CORPUS.items() if case[0] == "info"}
        self.assertEqual(set(maps), set(self.HOSTILE_CODES), "a map of the corpus has no class here")
        for name, case in sorted(maps.items()):
            path = os.path.join(ARGS.data, "hostile", name)
            code = self.HOSTILE_CODES[name]
            self.assertEqual(case[1] == 0, code == 0, name)
            if code == 0:
                with self.lib.load_map(path, replace_nonfinite=False) as m:
                    self.assertGreater(m.width, 0, name)
                continue
            with self.assertRaises(native.IblError, msg=name) as cm:
                self.lib.load_map(path, replace_nonfinite=False)
            e = cm.exception
            self.assertEqual(e.code, code, f"{name}: {e.code_name}: {e.message}")
            self.assertIn(path, e.message, name)
            self.assertIn(case[2], e.message, name)
            self.assertNotIn("\n", e.message, name)

    def test_nonfinite(self):
        path = os.path.join(ARGS.data, "nan.exr")
        with self.lib.load_map(path) as m:  # replaced by default
            self.assertEqual(m.nonfinite_count, 5)
            self.assertTrue(m.warnings)
            self.assertTrue(all(isinstance(w, str) for w in m.warnings))
        with self.assertRaises(native.IblError) as cm:
            self.lib.load_map(path, replace_nonfinite=False)
        self.assertEqual(cm.exception.code, 8)

    def test_pixel_budget(self):
        path = os.path.join(ARGS.data, "rgb_float.exr")
        with self.assertRaises(native.IblError) as cm:
            self.lib.load_map(path, max_pixels=100)
        self.assertEqual(cm.exception.code, 7)
        self.assertEqual(cm.exception.code_name, "too large")
        with self.lib.load_map(path, max_pixels=128) as m:
            self.assertEqual((m.width, m.height), (16, 8))
            self.assertEqual(m.warnings, [])
            px = m.pixels()
            self.assertEqual(len(px), 16 * 8 * 3)
            # base values (tests/data/README.md): (1 + x + 16 y + 128 c) / 64
            self.assertEqual(px[3 * (16 * 2 + 5) + 1], (1 + 5 + 32 + 128) / 64)

    def test_aspect_warning(self):
        with self.lib.load_map(os.path.join(ARGS.data, "odd_3x7.exr")) as m:
            self.assertTrue(any("aspect" in w for w in m.warnings), m.warnings)

    def test_closed_and_wrong_handles(self):
        m = self.lib.make_sky(16)
        m.close()
        m.close()  # idempotent
        with self.assertRaises(native.IblError) as cm:
            self.lib.analyze(m)
        self.assertEqual(cm.exception.code, 1)
        with self.assertRaises(native.IblError):
            self.lib.analyze(None)
        with self.assertRaises(native.IblError):
            self.lib.catcher_ratio("not an analysis", [(0, 0, 0)])
        with self.assertRaises(native.IblError):
            self.lib.make_sky(1)

    def test_hash_matches_content(self):
        with open(self.sky_path, "rb") as f:
            data = f.read()
        h = 0xcbf29ce484222325
        for b in data:
            h = ((h ^ b) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
        self.assertEqual(self.lib.file_content_hash(self.sky_path), "%016x" % h)

    def test_from_pixels(self):
        with self.lib.map_from_pixels(4, 2, [0.25] * 24) as m:
            self.assertEqual((m.width, m.height, m.path), (4, 2, "memory"))
            self.assertEqual(list(m.pixels()), [0.25] * 24)
            self.assertEqual(len(m.content_hash()), 16)
        with self.assertRaises(native.IblError):
            self.lib.map_from_pixels(4, 2, [0.25] * 23)
        with self.assertRaises(native.IblError) as cm:
            self.lib.map_from_pixels(1, 1, [0.0, float("nan"), 0.0])
        self.assertEqual(cm.exception.code, 8)


class TestMisuse(Base):
    """The ABI through ctypes as a careless host would call it: freed and foreign handles,
    special files. Nothing may crash the interpreter; each is an error with a message."""

    def test_double_free_and_use_after_free(self):
        c = self.lib._c
        m = self.lib.make_sky(8)
        ptr = m._ptr
        m.close()
        c.ibl_envmap_free(ptr)  # a second free: recorded, not a crash
        self.assertEqual(c.ibl_last_error_code(), 15)
        self.assertIn("ibl_envmap_free: map is not a live ibl_envmap handle", native._text(c.ibl_last_error()))
        info = native._EnvmapInfo()
        self.assertEqual(c.ibl_envmap_get_info(ptr, ctypes.byref(info)), 15)
        self.assertIn("has been freed", native._text(c.ibl_last_error()))
        # A pointer the library never made, and one of the wrong type.
        junk = ctypes.cast(ctypes.c_void_p(0xDEADBEEF), native._ENVMAP)
        self.assertEqual(c.ibl_envmap_get_info(junk, ctypes.byref(info)), 15)
        self.assertIn("never made", native._text(c.ibl_last_error()))
        with self.lib.make_sky(8) as sky, self.lib.analyze(sky) as a:
            as_map = ctypes.cast(a._ptr, native._ENVMAP)
            self.assertEqual(c.ibl_envmap_get_info(as_map, ctypes.byref(info)), 15)
            self.assertIn("it is a live ibl_analysis handle", native._text(c.ibl_last_error()))

    def test_hash_of_special_files_is_refused_at_once(self):
        d = scratch("special")
        fifo = os.path.join(d, "fifo")
        os.mkfifo(fifo)
        for path in ("/dev/zero", fifo, d):
            with self.assertRaises(native.IblError, msg=path) as cm:
                self.lib.file_content_hash(path)
            self.assertEqual(cm.exception.code, 3, path)
            self.assertIn(path, str(cm.exception))

    def test_from_pixels_checked(self):
        c = self.lib._c
        out = native._ENVMAP()
        buf = (ctypes.c_float * 5)(1, 2, 3, 4, 5)
        self.assertEqual(c.ibl_envmap_from_pixels_checked(2, 1, buf, 5, None, ctypes.byref(out)), 14)
        self.assertIn("holds 5 floats", native._text(c.ibl_last_error()))
        self.assertFalse(out)


class TestAnalyze(Base):
    def test_sky_sun(self):
        with self.lib.load_map(self.sky_path) as m, self.lib.analyze(m) as a:
            self.assertTrue(a.has_sun)
            el, az = math.radians(35), math.radians(60)
            want = (math.cos(el) * math.cos(az), math.cos(el) * math.sin(az), math.sin(el))
            dot = sum(x * y for x, y in zip(a.direction, want))
            self.assertLess(math.degrees(math.acos(min(1.0, dot))), 0.2)
            self.assertAlmostEqual(sum(x * x for x in a.direction), 1.0, places=9)
            for got, e in zip(a.irradiance, (12, 10.5, 8.5)):
                self.assertLess(abs(got - e), 0.02 * e)
            self.assertGreater(a.half_angle, 0)
            self.assertAlmostEqual(a.extent, 1 - math.cos(a.half_angle), places=12)
            self.assertGreater(a.share, 0.2)
            self.assertTrue(a.reason)
            for i in range(3):  # sun + residual = input
                self.assertAlmostEqual(a.input_power[i], a.residual_power[i] + a.irradiance[i],
                                       delta=1e-5 * a.input_power[i])
            self.assertTrue(a.regions)

            d = scratch("residual")
            path = os.path.join(d, "residual.exr")
            a.write_residual(path)
            with self.assertRaises(native.IblError) as cm:
                a.write_residual(path)
            self.assertEqual(cm.exception.code, 10)
            a.write_residual(path, overwrite=True)
            a.write_residual(os.path.join(d, "residual.hdr"))
            with self.assertRaises(native.IblError):
                a.write_residual(os.path.join(d, "residual.png"))
            with self.lib.load_map(path) as back, a.residual() as res:
                self.assertEqual(list(back.pixels()), list(res.pixels()))
        self.assertIsNone(a._ptr)  # closed by the with statement

    def test_settings(self):
        with self.lib.load_map(self.sky_path) as m:
            with self.lib.analyze(m, min_share=0.999) as a:
                self.assertFalse(a.has_sun)
                self.assertEqual(a.irradiance, (0.0, 0.0, 0.0))
            with self.assertRaises(native.IblError):
                self.lib.analyze(m, no_such_setting=1)


class TestProgress(Base):
    def _calls(self, run):
        seen = []

        def cb(f):
            seen.append(f)
            return True
        run(cb)
        return seen

    def test_cancel_in_the_middle(self):
        with self.lib.load_map(self.sky_path) as m:
            full = self._calls(lambda cb: self.lib.analyze(m, progress=cb).close())
            self.assertGreaterEqual(len(full), 3)
            self.assertEqual(full[-1], 1.0)
            seen = []

            def stop_halfway(f):
                seen.append(f)
                return len(seen) < len(full) // 2
            with self.assertRaises(native.Cancelled) as cm:
                self.lib.analyze(m, progress=stop_halfway)
            self.assertEqual(cm.exception.code, 11)
            self.assertEqual(len(seen), len(full) // 2)

            d = scratch("cancel")
            with self.assertRaises(native.Cancelled):
                self.lib.prefilter_to_files(m, ["diffuse", 64], d, progress=lambda f: False)
            self.assertEqual(os.listdir(d), [])
            with self.assertRaises(native.Cancelled):
                self.lib.prefilter_to_buffer(m, "diffuse", progress=lambda f: f < 0.3)

    def test_exception_in_callback_is_reraised(self):
        class Boom(Exception):
            pass
        calls = []

        def bad(f):
            calls.append(f)
            raise Boom("from the callback")
        with self.lib.load_map(self.sky_path) as m:
            with self.assertRaises(Boom):
                self.lib.analyze(m, progress=bad)
            self.assertEqual(len(calls), 1)  # cancelled at once, not called again
            with self.assertRaises(Boom):
                self.lib.prefilter_to_buffer(m, 16, progress=bad)
            # The library is still fine afterwards.
            with self.lib.analyze(m, progress=lambda f: None) as a:
                self.assertTrue(a.has_sun)

    def test_worker_thread(self):
        # The way the addon runs it: native work in a thread, progress from native threads.
        out = {}

        def work():
            try:
                with self.lib.load_map(self.sky_path) as m:
                    fractions = []
                    w, h, px = self.lib.prefilter_to_buffer(m, "diffuse", width=64,
                                                            progress=lambda f: fractions.append(f) or True)
                    out["result"] = (w, h, len(px), fractions)
            except BaseException as e:
                out["error"] = e
        t = threading.Thread(target=work)
        t.start()
        t.join(120)
        self.assertNotIn("error", out)
        w, h, n, fractions = out["result"]
        self.assertEqual((w, h, n), (64, 32, 64 * 32 * 3))
        self.assertTrue(fractions)
        self.assertEqual(fractions, sorted(fractions))


class TestPrefilter(Base):
    def test_furnace(self):
        # A constant map stays that constant for every lobe (DESIGN.md section 3).
        with self.lib.map_from_pixels(64, 32, [0.5] * (64 * 32 * 3)) as m:
            for lobe in ("diffuse", 1, 16.0, "phong_256", "mirror"):
                w, h, px = self.lib.prefilter_to_buffer(m, lobe, width=32 if lobe != "mirror" else 0)
                self.assertEqual(len(px), 3 * w * h)
                self.assertLess(max(abs(v - 0.5) for v in px), 2e-3, lobe)

    def test_bad_lobes(self):
        with self.lib.make_sky(16) as m:
            for bad in ("glossy", -1, float("nan"), float("inf"), True, None, "phong_x"):
                with self.assertRaises(native.IblError, msg=repr(bad)) as cm:
                    self.lib.prefilter_to_buffer(m, bad)
                self.assertEqual(cm.exception.code, 1)
            with self.assertRaises(native.IblError):
                self.lib.prefilter_to_files(m, [], scratch("nolobes"))
            with self.assertRaises(native.IblError):
                self.lib.prefilter_to_files(m, ["diffuse", "diffuse"], scratch("twice"))
            with self.assertRaises(native.IblError):
                self.lib.prefilter_to_buffer(m, "diffuse", method="fast")

    def test_files_and_reuse(self):
        d = scratch("set")
        with self.lib.load_map(self.sky_path) as m:
            maps = self.lib.prefilter_to_files(m, ["diffuse", 64, "mirror"], d, tolerance=0.01,
                                               source_path=self.sky_path)
            self.assertEqual([x["name"] for x in maps], ["diffuse", "phong_64", "mirror"])
            self.assertEqual([x["kind"] for x in maps], ["diffuse", "phong", "mirror"])
            self.assertEqual(maps[1]["exponent"], 64.0)
            keys = {"name", "kind", "exponent", "path", "width", "height", "method", "measured_mean",
                    "measured_max"}
            for x in maps:
                self.assertTrue(keys <= set(x), x)
                self.assertTrue(os.path.isfile(x["path"]))
                self.assertEqual(os.path.dirname(x["path"]), d)
                if x["kind"] == "mirror":  # the map itself: nothing to measure
                    self.assertIsNone(x["measured_max"])
                else:  # auto refines until its check is within the tolerance asked for
                    self.assertLessEqual(x["measured_max"], 0.01, x)
            man = read_json(os.path.join(d, "manifest.json"))
            self.assertEqual(man["source"]["hash_fnv1a64"], self.lib.file_content_hash(self.sky_path))
            self.assertEqual([e["file"] for e in man["maps"]], ["diffuse.exr", "phong_64.exr", "mirror.exr"])

            h = self.lib.file_content_hash(self.sky_path)
            self.assertEqual(self.lib.reusable_maps(d, h, ["diffuse", 64, 65, "mirror"]),
                             [True, True, False, True])
            self.assertEqual(self.lib.reusable_maps(d, "0" * 16, ["diffuse"]), [False])
            self.assertEqual(self.lib.reusable_maps(scratch("empty"), h, ["diffuse"]), [False])

            with self.assertRaises(native.IblError) as cm:
                self.lib.prefilter_to_files(m, ["diffuse"], d)
            self.assertEqual(cm.exception.code, 10)
            self.assertIn("diffuse.exr", str(cm.exception))
            again = self.lib.prefilter_to_files(m, ["diffuse"], d, overwrite=True, half=True)
            self.assertEqual(len(again), 1)

    def test_manifest_as_the_cli_writes(self):
        if not ARGS.ibl:
            self.skipTest("no --ibl given")
        cli_dir = scratch("cli_set")
        plugin_dir = scratch("plugin_set")
        r = subprocess.run([ARGS.ibl, "prefilter", self.sky_path, "-o", cli_dir, "--exponents", "4,mirror"],
                           capture_output=True, text=True, timeout=300)
        self.assertEqual(r.returncode, 0, r.stderr)
        with self.lib.load_map(self.sky_path) as m:
            self.lib.prefilter_to_files(m, ["diffuse", 4, "mirror"], plugin_dir, source_path=self.sky_path)
        cli = read_json(os.path.join(cli_dir, "manifest.json"))
        plugin = read_json(os.path.join(plugin_dir, "manifest.json"))
        # The same format and the same numbers; only the timings differ.
        self.assertEqual(without_timings(cli), without_timings(plugin))
        self.assertEqual(cli["source"]["hash_fnv1a64"], self.lib.file_content_hash(self.sky_path))
        self.assertEqual(sorted(os.listdir(cli_dir)), sorted(os.listdir(plugin_dir)))


class TestCatcher(Base):
    def test_ratio_and_visibility(self):
        with self.lib.load_map(self.sky_path) as m, self.lib.analyze(m) as a:
            pts = [(0, 0, 0), (50, 50, 0), (0.2, 0.1, 0)]
            sphere = ((0, 0, 1), 1.0)
            r = self.lib.catcher_ratio(a, pts, spheres=[sphere], sun_samples=16, env_samples=64)
            self.assertEqual(len(r), 3)
            self.assertTrue(all(len(c) == 3 for c in r))
            self.assertLess(max(r[0]), 0.5)
            self.assertGreater(min(r[1]), 0.99)
            # Deterministic: the same seed gives the same numbers.
            self.assertEqual(r, self.lib.catcher_ratio(a, pts, spheres=[sphere], sun_samples=16, env_samples=64))
            nothing = self.lib.catcher_ratio(a, pts, sun_samples=4, env_samples=8)
            self.assertEqual(nothing, [(1.0, 1.0, 1.0)] * 3)
            boxed = self.lib.catcher_ratio(a, [(0, 0, 0)], boxes=[((-1, -1, 0), (1, 1, 1))],
                                           sun_samples=4, env_samples=16)
            self.assertLess(max(boxed[0]), 0.01)  # inside the box: all light blocked
            v = self.lib.sun_visibility(a, pts, spheres=[sphere], samples=16)
            self.assertEqual(v[0], 0.0)
            self.assertEqual(v[1], 1.0)
            self.assertEqual(self.lib.catcher_ratio(a, []), [])
            with self.assertRaises(native.IblError):
                self.lib.catcher_ratio(a, pts, spheres=[((0, 0, 1), -1.0)])
            with self.assertRaises(native.IblError):
                self.lib.catcher_ratio(a, pts, normal=(0, 0, 0))
            with self.assertRaises(native.IblError):
                self.lib.catcher_ratio(a, [(0, 0)])
            with self.assertRaises(native.Cancelled):
                self.lib.catcher_ratio(a, [(0.001 * i, 0, 0) for i in range(2000)], spheres=[sphere],
                                       progress=lambda f: False)


def main():
    global ARGS, native
    p = argparse.ArgumentParser()
    p.add_argument("--scratch", required=True)
    p.add_argument("--data", required=True)
    p.add_argument("--ibl", default=None)
    ARGS, rest = p.parse_known_args()
    if not os.environ.get("IBL_C_LIBRARY"):
        print("set IBL_C_LIBRARY to the built libibl_c.so", file=sys.stderr)
        return 2
    shutil.rmtree(ARGS.scratch, ignore_errors=True)
    os.makedirs(ARGS.scratch)
    native = load_native_module()
    prog = unittest.main(argv=[sys.argv[0]] + rest, exit=False, verbosity=2)
    return 0 if prog.result.wasSuccessful() else 1


if __name__ == "__main__":
    sys.exit(main())
