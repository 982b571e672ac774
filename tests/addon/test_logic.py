"""The addon's bpy-free modules in plain Python (no Blender): ctest label `addon`.

    /usr/bin/python3 tests/addon/test_logic.py ADDON_DIR
ADDON_DIR holds the prefiltered_ibl package (the source tree's addon/).
"""
import json
import math
import os
import random
import sys
import tempfile
import threading
import time
import unittest

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
if len(sys.argv) > 1 and not sys.argv[1].startswith("-"):
    sys.path.insert(0, os.path.abspath(sys.argv.pop(1)))
else:
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "addon"))

import prefiltered_ibl  # noqa: E402  (must import without bpy)
from prefiltered_ibl import (balance, jobs, live_link, lobes, manifest, paths, pipeline, preview,  # noqa: E402
                            rotation, world_source)


class LobesTest(unittest.TestCase):
    def test_formula_and_inverse(self):
        # n = (1/r^4 - 1)/2
        self.assertAlmostEqual(lobes.roughness_to_exponent(0.5), 7.5)
        self.assertEqual(lobes.roughness_to_exponent(1.0), 0.0)
        self.assertTrue(math.isinf(lobes.roughness_to_exponent(0.0)))
        for r in (0.05, 0.2, 0.37, 0.8):
            self.assertAlmostEqual(lobes.exponent_to_roughness(lobes.roughness_to_exponent(r)), r)

    def test_quantized_levels(self):
        self.assertEqual(lobes.lobe_for_roughness(1.0), 1.0)
        self.assertEqual(lobes.lobe_for_roughness(0.5), 4.0)     # 7.5 -> 4 (log-nearest of 4, 16)
        self.assertEqual(lobes.lobe_for_roughness(0.3), 64.0)    # 61.2
        self.assertEqual(lobes.lobe_for_roughness(0.0), "mirror")
        self.assertEqual(lobes.lobe_for_roughness(0.05), "mirror")
        self.assertEqual(lobes.lobe_for_roughness(0.1), 4096.0)  # 5000 -> cap
        for n in lobes.exponents():
            self.assertEqual(lobes.lobe_for_roughness(lobes.exponent_to_roughness(n)), n)

    def test_scene_set(self):
        got = lobes.lobes_for_roughnesses([0.5, 0.5, 0.3, None, float("nan"), "x", 0.0, 0.31])
        self.assertEqual(got, ["diffuse", 4.0, 64.0, "mirror"])
        self.assertEqual(lobes.lobes_for_roughnesses([]), ["diffuse"])

    def test_names_match_core(self):
        self.assertEqual(lobes.lobe_name(64.0), "phong_64")
        self.assertEqual(lobes.lobe_name(6.35), "phong_6.35")
        self.assertEqual(lobes.lobe_name("diffuse"), "diffuse")
        self.assertEqual(lobes.parse_lobe("phong_16"), 16.0)
        self.assertEqual(lobes.parse_lobe("mirror"), "mirror")
        with self.assertRaises(ValueError):
            lobes.parse_lobe("phong_x")

    def test_ggx_levels(self):
        # the 0.05 grid, named as the core names them; below half a step a mirror
        self.assertEqual(lobes.ggx_lobe_for_roughness(0.3), "ggx_0.3")
        self.assertEqual(lobes.ggx_lobe_for_roughness(0.31), "ggx_0.3")
        self.assertEqual(lobes.ggx_lobe_for_roughness(0.33), "ggx_0.35")
        self.assertEqual(lobes.ggx_lobe_for_roughness(1.0), "ggx_1")
        self.assertEqual(lobes.ggx_lobe_for_roughness(1.7), "ggx_1")
        self.assertEqual(lobes.ggx_lobe_for_roughness(0.02), "mirror")
        got = lobes.ggx_lobes_for_roughnesses([0.6, 0.3, 0.31, None, float("nan"), "x", 0.0, 1.0])
        self.assertEqual(got, ["diffuse", "ggx_0.3", "ggx_0.6", "ggx_1", "mirror"])
        self.assertEqual(lobes.ggx_roughness("ggx_0.35"), 0.35)
        self.assertEqual(lobes.parse_lobe("ggx_0.5"), "ggx_0.5")
        self.assertEqual(lobes.artist_name("ggx_0.5"), "GGX 0.50")
        for bad in ("ggx_0.01", "ggx_x", "phong_0.3"):
            with self.assertRaises(ValueError):
                lobes.ggx_roughness(bad)
        # a manifest entry of kind ggx reads back as its lobe
        self.assertEqual(manifest.entry_lobe({"kind": "ggx", "roughness": 0.3, "lobe": "ggx_0.3"}), "ggx_0.3")


def rand_unit(rng):
    while True:
        v = (rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1))
        n = rotation.norm(v)
        if 0.1 < n <= 1:
            return rotation.scale(v, 1 / n)


class RotationTest(unittest.TestCase):
    def assertVec(self, a, b, tol=1e-9):
        for x, y in zip(a, b):
            self.assertAlmostEqual(x, y, delta=tol, msg="%r != %r" % (a, b))

    def test_euler_order(self):
        # XYZ Euler: X first. Rotating +X by (0, 0, 90 deg) gives +Y; (90, 0, 90): X is fixed by
        # the X rotation, then Z turns it to +Y.
        r = rotation.euler_xyz((0, 0, math.pi / 2))
        self.assertVec(rotation.mat_vec(r, (1, 0, 0)), (0, 1, 0))
        r = rotation.euler_xyz((math.pi / 2, 0, math.pi / 2))
        self.assertVec(rotation.mat_vec(r, (0, 1, 0)), (0, 0, 1))
        self.assertVec(rotation.mat_vec(r, (1, 0, 0)), (0, 1, 0))
        self.assertVec(rotation.mat_vec(rotation.axis_angle((0, 0, 1), math.pi / 2), (1, 0, 0)), (0, 1, 0))

    def test_inverse(self):
        m = ((2, 1, 0), (0, 1, 3), (1, 0, 1))
        p = rotation.mat_mul(m, rotation.inverse(m))
        for i in range(3):
            self.assertVec(p[i], rotation.IDENTITY[i])

    def test_point_and_texture_are_inverse(self):
        rng = random.Random(1)
        rot = (0.3, -1.1, 2.0)
        for _ in range(20):
            d = rand_unit(rng)
            p = rotation.apply_stage({"kind": "mapping", "type": "POINT", "rotation": rot}, d)
            t = rotation.apply_stage({"kind": "mapping", "type": "TEXTURE", "rotation": rot}, p)
            self.assertVec(t, d)
            p = rotation.apply_stage({"kind": "tex_mapping", "type": "POINT", "rotation": rot}, d)
            t = rotation.apply_stage({"kind": "tex_mapping", "type": "TEXTURE", "rotation": rot}, p)
            self.assertVec(t, d)

    def test_vector_rotate(self):
        st = {"kind": "vector_rotate", "type": "Z_AXIS", "angle": math.pi / 2}
        self.assertVec(rotation.apply_stage(st, (1, 0, 0)), (0, 1, 0))
        st["invert"] = True
        self.assertVec(rotation.apply_stage(st, (1, 0, 0)), (0, -1, 0))
        st = {"kind": "vector_rotate", "type": "EULER_XYZ", "rotation": (0.2, 0.4, 0.6)}
        m = rotation.euler_xyz((0.2, 0.4, 0.6))
        self.assertVec(rotation.apply_stage(st, (0.1, 0.2, 0.3)), rotation.mat_vec(m, (0.1, 0.2, 0.3)))

    def test_axis_remap(self):
        st = {"kind": "tex_mapping", "type": "POINT", "mapping": ("Y", "X", "NONE")}
        self.assertVec(rotation.apply_stage(st, (1, 2, 3)), (2, 1, 0))

    def test_map_to_world_inverts(self):
        rng = random.Random(7)
        chains = [
            [],
            [{"kind": "mapping", "type": "POINT", "rotation": (0.0, 0.0, 1.0)}],
            [{"kind": "mapping", "type": "TEXTURE", "rotation": (0.4, 0.1, -2.0)},
             {"kind": "tex_mapping", "type": "POINT", "rotation": (0.0, 0.5, 0.3)}],
            [{"kind": "mapping", "type": "VECTOR", "rotation": (1.0, 0.2, 0.3), "scale": (1, 2, 0.5)}],
            [{"kind": "mapping", "type": "NORMAL", "rotation": (1.0, 0.2, 0.3), "scale": (1, 2, 0.5)}],
            [{"kind": "mapping", "type": "POINT", "location": (0.2, -0.1, 0.3), "rotation": (0.1, 0.2, 0.3)}],
            [{"kind": "vector_rotate", "type": "AXIS_ANGLE", "axis": (1, 1, 0), "angle": 0.7},
             {"kind": "tex_mapping", "type": "VECTOR", "rotation": (0.0, 0.0, -0.5)}],
        ]
        for stages in chains:
            for _ in range(10):
                m = rand_unit(rng)
                d = rotation.map_to_world(stages, m)
                self.assertAlmostEqual(rotation.norm(d), 1.0, places=12)
                back = rotation.world_to_map(stages, d)
                self.assertLess(rotation.angle_between(back, m), 1e-7, (stages, m, d))

    def test_sun_lamp(self):
        rng = random.Random(3)
        for d in [(0, 0, 1), (0, 0, -1), (1, 0, 0), (0, -1, 0)] + [rand_unit(rng) for _ in range(20)]:
            e = rotation.sun_lamp_euler(d)
            self.assertVec(rotation.lamp_direction(e), rotation.normalize(d))


def graph(nodes, links):
    return {"nodes": nodes, "links": links}


class WorldSourceTest(unittest.TestCase):
    IMG = {"name": "sunrise.exr", "filepath": "/x/sunrise.exr"}

    def test_simple(self):
        g = graph({"Out": {"type": "OUTPUT_WORLD", "is_active_output": True},
                   "Bg": {"type": "BACKGROUND", "inputs": {"Strength": 2.0}},
                   "Env": {"type": "TEX_ENVIRONMENT", "image": self.IMG,
                           "tex_mapping": {"type": "POINT", "rotation": (0, 0, 0.5)}}},
                  [["Env", "Color", "Bg", "Color"], ["Bg", "Background", "Out", "Surface"]])
        src = world_source.find_environment(g)
        self.assertEqual(src["env_node"], "Env")
        self.assertEqual(src["strength"], 2.0)
        self.assertEqual([s["kind"] for s in src["stages"]], ["tex_mapping"])
        self.assertEqual(src["warnings"], [])

    def test_mapping_chain_and_mix(self):
        g = graph({"Out": {"type": "OUTPUT_WORLD", "is_active_output": True},
                   "Mix": {"type": "MIX_SHADER"},
                   "Bg": {"type": "BACKGROUND", "inputs": {"Strength": 1.0}},
                   "Env": {"type": "TEX_ENVIRONMENT", "image": self.IMG},
                   "Map1": {"type": "MAPPING", "vector_type": "POINT", "inputs": {"Rotation": (0, 0, 1)}},
                   "Rot": {"type": "VECT_ROTATE", "rotation_type": "Z_AXIS", "inputs": {"Angle": 0.3}},
                   "TC": {"type": "TEX_COORD"}},
                  [["TC", "Generated", "Map1", "Vector"], ["Map1", "Vector", "Rot", "Vector"],
                   ["Rot", "Vector", "Env", "Vector"], ["Env", "Color", "Bg", "Color"],
                   ["Bg", "Background", "Mix", "Shader"], ["Mix", "Shader", "Out", "Surface"]])
        src = world_source.find_environment(g)
        self.assertEqual([s.get("node") for s in src["stages"]], ["Map1", "Rot"])

    def test_errors(self):
        with self.assertRaises(world_source.SourceError):
            world_source.find_environment(graph({}, []))
        g = graph({"Out": {"type": "OUTPUT_WORLD"}, "Bg": {"type": "BACKGROUND"}},
                  [["Bg", "Background", "Out", "Surface"]])
        with self.assertRaisesRegex(world_source.SourceError, "Environment Texture"):
            world_source.find_environment(g)
        g["nodes"]["Env"] = {"type": "TEX_ENVIRONMENT", "image": None}
        g["links"].append(["Env", "Color", "Bg", "Color"])
        with self.assertRaisesRegex(world_source.SourceError, "no image"):
            world_source.find_environment(g)

    def test_unknown_node_warns(self):
        g = graph({"Out": {"type": "OUTPUT_WORLD"}, "Bg": {"type": "BACKGROUND"},
                   "Env": {"type": "TEX_ENVIRONMENT", "image": self.IMG},
                   "Noise": {"type": "TEX_NOISE"}},
                  [["Noise", "Color", "Env", "Vector"], ["Env", "Color", "Bg", "Color"],
                   ["Bg", "Background", "Out", "Surface"]])
        src = world_source.find_environment(g)
        self.assertTrue(any("not understood" in w for w in src["warnings"]))


class PathsTest(unittest.TestCase):
    def test_relative(self):
        blend = "/proj/shots/a.blend"
        d = paths.maps_dir(blend, "/hdri/sun rise.exr", "0123456789abcdef")
        self.assertEqual(d, "/proj/shots/a_ibl/sun_rise_0123456789ab")
        rel = paths.to_blender_relative(os.path.join(d, "diffuse.exr"), blend)
        self.assertEqual(rel, "//a_ibl/sun_rise_0123456789ab/diffuse.exr")
        self.assertEqual(paths.from_blender_path(rel, blend), os.path.join(d, "diffuse.exr"))
        self.assertEqual(paths.to_blender_relative("/hdri/x.exr", blend), "//../../hdri/x.exr")

    def test_unsaved(self):
        with self.assertRaises(paths.UnsavedBlendError):
            paths.maps_dir("", "/x.exr", "ab")


class FakeAnalysis:
    def __init__(self, sun):
        self.has_sun = sun
        self.direction = (0.0, 0.6, 0.8)
        self.half_angle = 0.02
        self.extent = 1 - math.cos(0.02)
        self.irradiance = (10.0, 9.0, 8.0)
        self.share = 0.6 if sun else 0.01
        self.reason = "test"
        self.input_power = (1.0, 1.0, 1.0)
        self.residual_power = (0.5, 0.5, 0.5)
        self.closed = False

    def write_residual(self, path, overwrite=False, half=False):
        if os.path.exists(path) and not overwrite:
            raise OSError("exists")
        with open(path, "w") as f:
            f.write("residual")

    def close(self):
        self.closed = True


class FakeMap:
    width, height, warnings, pixel_type = 64, 32, [], "float"

    def __init__(self, width=64, height=32, pixel_type="float", pixels=None):
        self.width, self.height, self.pixel_type = width, height, pixel_type
        self._pixels = pixels

    def pixels(self):
        import array
        if self._pixels is not None:
            return array.array("f", self._pixels)
        return array.array("f", [0.5] * (3 * self.width * self.height))

    def __enter__(self):
        return self

    def __exit__(self, *a):
        pass

    def close(self):
        pass


class Cancelled(Exception):
    pass


class FakeLib:
    """The native.Library API, writing placeholder files and a CLI-format manifest."""

    def __init__(self, sun=True):
        self.sun = sun
        self.calls = []

    def file_content_hash(self, path):
        with open(path, "rb") as f:
            return "%016x" % (hash(f.read()) & (2 ** 64 - 1))

    def load_map(self, path, replace_nonfinite=True, max_pixels=0):
        self.calls.append(("load", path))
        return FakeMap()

    def analyze(self, envmap, progress=None, **settings):
        self.calls.append(("analyze",))
        self.settings = settings
        if progress and not progress(0.5):
            raise Cancelled()
        return FakeAnalysis(self.sun)

    def prefilter_to_files(self, envmap, lobe_list, out_dir, tolerance=0.005, overwrite=False,
                           progress=None, source_path=None, reuse=False, verify=True, reader="bilinear"):
        """Stands in for the core's prefilter_into_folder: a lobe already written is reused
        (the rules themselves are tested in tests/core/prefilter/prefilter_folder_test.cpp)."""
        self.calls.append(("prefilter", list(lobe_list), reuse, overwrite))
        self.reader = reader
        infos, entries = [], []
        for i, l in enumerate(lobe_list):
            if progress and not progress(i / len(lobe_list)):
                raise Cancelled()
            name = lobes.lobe_name(l)
            path = os.path.join(out_dir, name + ".exr")
            reused = reuse and os.path.isfile(path)
            if not reused:
                with open(path, "w") as f:
                    f.write(name)
            infos.append({"name": name, "path": path, "reused": reused, "expected_error": 0.003,
                          "measured_max": 0.001 if verify else None})
            e = {"file": name + ".exr", "lobe": name, "kind": "diffuse" if l == "diffuse" else "phong"}
            if l != "diffuse":
                e["exponent"] = float(l)
            entries.append(e)
        m = {"source": {"path": source_path, "hash_fnv1a64": self.file_content_hash(source_path)},
             "tolerance": tolerance, "maps": entries}
        with open(os.path.join(out_dir, "manifest.json"), "w") as f:
            json.dump(m, f)
        return infos


class PipelineTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.src = os.path.join(self.tmp.name, "map.exr")
        with open(self.src, "w") as f:
            f.write("pixels")
        self.folder = os.path.join(self.tmp.name, "out")

    def tearDown(self):
        self.tmp.cleanup()

    def test_analyze_caches(self):
        lib = FakeLib()
        a = pipeline.analyze(lib, self.src, self.folder)
        self.assertTrue(a["has_sun"])
        self.assertFalse(a["cached"])
        self.assertTrue(os.path.isfile(a["residual"]))
        b = pipeline.analyze(lib, self.src, self.folder)
        self.assertTrue(b["cached"])
        self.assertEqual([c[0] for c in lib.calls], ["load", "analyze"])
        with open(self.src, "w") as f:
            f.write("other pixels")
        c = pipeline.analyze(lib, self.src, self.folder)
        self.assertFalse(c["cached"])

    def test_analysis_cache_keyed_by_settings(self):
        lib = FakeLib()
        pipeline.analyze(lib, self.src, self.folder, settings=pipeline.analysis_settings(False, 0.2))
        b = pipeline.analyze(lib, self.src, self.folder, settings=pipeline.analysis_settings(True))
        self.assertFalse(b["cached"])  # forcing a sun is a new analysis, not the cached one
        self.assertEqual(lib.settings, {"min_share": pipeline.FORCED_MIN_SHARE})
        c = pipeline.analyze(lib, self.src, self.folder, settings=pipeline.analysis_settings(True))
        self.assertTrue(c["cached"])

    def test_prefilter_reports_each_maps_error(self):
        r = pipeline.prefilter(FakeLib(), self.src, self.folder, ["diffuse", 16.0], verify=False)
        self.assertEqual(r["errors"]["diffuse"], {"value": 0.003, "measured": False})
        r = pipeline.prefilter(FakeLib(), self.src, self.folder, [4.0], verify=True)
        self.assertEqual(r["errors"]["phong_4"], {"value": 0.001, "measured": True})

    def test_tiny_map_refused_with_its_size(self):
        with self.assertRaises(pipeline.InputError) as cm:
            pipeline.check_map(FakeMap(16, 8), "/x/tiny.exr")
        self.assertIn("'tiny.exr' is 16 x 8 pixels", str(cm.exception))
        self.assertEqual(pipeline.check_map(FakeMap(64, 32), "/x/ok.exr"), [])

    def test_8bit_clipped_sun_named(self):
        px = [0.3] * (3 * 64 * 32)
        px[300:303] = [1.0, 1.0, 1.0]  # the clipped sun
        w = pipeline.check_map(FakeMap(64, 32, "uint8", px), "/x/sky.png")
        self.assertEqual(len(w), 1)
        self.assertIn("'sky.png' is a 8-bit image", w[0])
        self.assertIn("clipped at 1.0", w[0])
        w = pipeline.check_map(FakeMap(64, 32, "uint8", [0.3] * (3 * 64 * 32)), "/x/dim.png")
        self.assertIn("low dynamic range", w[0])

    def test_copy_source(self):
        os.makedirs(self.folder)
        c = pipeline.copy_source(self.src, self.folder)
        self.assertEqual(c, os.path.join(self.folder, "source.exr"))
        with open(c) as f:
            self.assertEqual(f.read(), "pixels")
        before = os.stat(c).st_mtime_ns
        time.sleep(0.01)
        pipeline.copy_source(self.src, self.folder)  # same bytes: kept, not rewritten
        self.assertEqual(os.stat(c).st_mtime_ns, before)
        self.assertNotEqual(os.stat(c).st_ino, os.stat(self.src).st_ino)  # a copy, not a link

    def test_analyze_without_folder(self):
        a = pipeline.analyze(FakeLib(sun=False), self.src)
        self.assertFalse(a["has_sun"])
        self.assertIsNone(a["residual"])

    def test_prefilter_reuses(self):
        lib = FakeLib()
        r = pipeline.prefilter(lib, self.src, self.folder, ["diffuse", 16.0, "mirror"])
        # the mirror is the source map itself; the core is asked to reuse and may replace
        self.assertEqual(lib.calls[-1], ("prefilter", ["diffuse", 16.0], True, True))
        # made for the node group's reader, Image Texture "Cubic"
        self.assertEqual(lib.reader, "cubic")
        self.assertEqual(sorted(r["made"]), ["diffuse", "phong_16"])
        self.assertEqual(sorted(r["maps"]), ["diffuse", "phong_16"])
        r = pipeline.prefilter(lib, self.src, self.folder, ["diffuse", 16.0, 256.0])
        self.assertEqual(r["made"], ["phong_256"])
        self.assertEqual(r["reused"], ["diffuse", "phong_16"])
        self.assertEqual(r["maps"]["phong_256"], os.path.join(self.folder, "phong_256.exr"))
        self.assertEqual(sorted(r["entries"]), ["diffuse", "phong_16", "phong_256"])

    def test_prefilter_cancel_leaves_nothing(self):
        job = jobs.Job(lambda p: pipeline.prefilter(FakeLib(), self.src, self.folder, ["diffuse", 4.0],
                                                    progress=p))
        job.cancel()
        with self.assertRaises(Cancelled):
            job.run_sync()
        self.assertEqual(os.listdir(self.folder), [])


class MapFileTest(unittest.TestCase):
    def test_what_is_wrong_is_named(self):
        with tempfile.TemporaryDirectory() as d:
            cases = {d: "is a folder, not an image file", os.path.join(d, "none.exr"): "does not exist"}
            empty = os.path.join(d, "empty.exr")
            open(empty, "w").close()
            cases[empty] = "is empty (0 bytes)"
            fifo = os.path.join(d, "pipe.exr")
            os.mkfifo(fifo)
            cases[fifo] = "is not a regular file"
            for path, words in cases.items():
                with self.assertRaises(paths.MapFileError) as cm:
                    paths.check_map_file(path, "the map file")
                self.assertIn("'%s' %s" % (path, words), str(cm.exception))

    def test_write_if_changed(self):
        with tempfile.TemporaryDirectory() as d:
            p = os.path.join(d, "sub", "a.bin")
            paths.write_if_changed(p, b"abc")
            self.assertEqual(open(p, "rb").read(), b"abc")
            paths.write_if_changed(p, b"abcd")
            self.assertEqual(open(p, "rb").read(), b"abcd")
            self.assertEqual(os.listdir(os.path.dirname(p)), ["a.bin"])  # no temporary left


def random_stage(rng, env):
    kind = rng.choice(["mapping", "tex_mapping", "vector_rotate"])
    rot = tuple(rng.uniform(-math.pi, math.pi) for _ in range(3))
    s = rng.uniform(0.2, 3.0)
    if kind == "mapping":
        return {"kind": "mapping", "type": rng.choice(["POINT", "TEXTURE", "VECTOR", "NORMAL"]),
                "location": (0.0, 0.0, 0.0), "rotation": rot, "scale": (s, s, s), "node": "Mapping"}
    if kind == "tex_mapping":
        return {"kind": "tex_mapping", "type": rng.choice(["POINT", "TEXTURE", "VECTOR", "NORMAL"]),
                "location": (0.0, 0.0, 0.0), "rotation": rot, "scale": (s, s, s),
                "mapping": ("X", "Y", "Z")}
    return {"kind": "vector_rotate", "node": "Rot",
            "type": rng.choice(["AXIS_ANGLE", "X_AXIS", "Y_AXIS", "Z_AXIS", "EULER_XYZ"]),
            "invert": rng.random() < 0.5, "center": (0.0, 0.0, 0.0), "axis": rand_unit(rng),
            "angle": rng.uniform(-4, 4), "rotation": rot}


class LiveLinkTest(unittest.TestCase):
    def test_pivots_reproduce_map_to_world(self):
        """The driven Empties' chain (pivot_matrix per Blender rotation mode) carries the map's
        sun to where rotation.map_to_world, checked by rendering in the Blender tests, puts it."""
        rng = random.Random(7)
        for _ in range(400):
            stages = [random_stage(rng, "Env") for _ in range(rng.randint(1, 4))]
            m = rand_unit(rng)
            pivots, reason = live_link.plan(stages, "Env")
            self.assertIsNone(reason, stages)
            d = live_link.world_direction(pivots, m)
            ref = rotation.map_to_world(stages, m)
            self.assertLess(rotation.angle_between(d, ref), 1e-9, (stages, d, ref))
            # every driven channel copies its source value with its sign, from its own node
            for p, st in zip(pivots, stages):
                for c in p.channels:
                    self.assertIn(c.expression, ("var", "-var"))
                    node = st.get("node", "Env") if st["kind"] != "tex_mapping" else "Env"
                    self.assertIn('nodes["%s"]' % node, c.source)

    def test_refuses_what_is_not_a_rotation(self):
        base = {"kind": "mapping", "type": "POINT", "rotation": (0.1, 0.2, 0.3), "node": "Mapping"}
        for change, words in (({"location": (1.0, 0, 0)}, "has a Location"),
                              ({"scale": (1.0, 2.0, 1.0)}, "scales unevenly"),
                              ({"scale": (-1.0, -1.0, -1.0)}, "negative"),
                              ({"linked": ["Location"]}, "Location of"),
                              ({"linked": ["Rotation"]}, "is linked")):
            st = dict(base, **change)
            pivots, reason = live_link.plan([st], "Env")
            self.assertIsNone(pivots)
            self.assertIn(words, reason)
        # a Location does not move a VECTOR mapping's directions
        pivots, reason = live_link.plan([dict(base, type="VECTOR", location=(1.0, 0, 0))], "Env")
        self.assertIsNone(reason)

    def test_data_paths(self):
        self.assertEqual(live_link.socket_path('My "Map"', "Rotation"),
                         'node_tree.nodes["My \\"Map\\""].inputs["Rotation"].default_value')
        self.assertEqual(live_link.strength_expression(2.5), "var*2.5")


class BalanceTest(unittest.TestCase):
    def test_total_kept(self):
        for p in (0.05, 0.3, 0.72, 0.95):
            for b in (-0.99, -0.5, 0.0, 0.3, 0.99):
                s_sun, s_sky = balance.scales(p, b)
                self.assertAlmostEqual(p * s_sun + (1 - p) * s_sky, 1.0, places=12)
                self.assertAlmostEqual(p * s_sun, balance.target_share(p, b), places=12)
                self.assertGreater(s_sky, 0.0)
        self.assertEqual(balance.scales(0.4, 0.0), (1.0, 1.0))
        s_sun, s_sky = balance.scales(0.4, 0.5, exposure=1.0)
        self.assertAlmostEqual(0.4 * s_sun + 0.6 * s_sky, 2.0, places=12)
        self.assertEqual(balance.scales(0.0, 0.8, exposure=-1.0), (0.5, 0.5))  # no sun: all sky


class PreviewTest(unittest.TestCase):
    def test_ring_around_the_sun(self):
        import numpy as np
        w, h = 512, 256
        sun = rotation.normalize((0.3, -0.5, 0.6))
        rgb = np.full((h, w, 3), 0.2, np.float32)
        c, r = preview.direction_to_pixel(sun, w, h)
        rgb[int(r), int(c)] = 5000.0
        out = preview.preview_rgba(rgb.reshape(-1), w, h, 128, (sun, 0.004))
        oh, ow = out.shape[:2]
        self.assertEqual((oh, ow), (64, 128))
        ring = np.all(out[..., :3] == np.array(preview.RING, np.float32), axis=-1)
        self.assertGreater(ring.sum(), 8)
        radius = preview.ring_radius(0.004, ow)
        texel = 2 * math.pi / ow
        for row, col in zip(*np.nonzero(ring)):
            d = preview.pixel_direction(col, row, ow, oh)
            self.assertLess(abs(rotation.angle_between(d, sun) - radius), 1.5 * texel)
        # the sun's bright texel is inside the ring
        bright = np.unravel_index(np.argmax(np.where(ring, 0, out[..., 0])), (oh, ow))
        d = preview.pixel_direction(bright[1], bright[0], ow, oh)
        self.assertLess(rotation.angle_between(d, sun), radius)


class JobsTest(unittest.TestCase):
    def test_thread_progress_cancel(self):
        started = threading.Event()

        def work(progress):
            started.set()
            for i in range(1000):
                if not progress(i / 1000):
                    raise Cancelled()
                time.sleep(0.001)
            return "done"

        job = jobs.Job(work).start()
        started.wait(5)
        time.sleep(0.05)
        job.cancel()
        self.assertTrue(job.wait(5))
        self.assertIsInstance(job.error, Cancelled)
        self.assertGreater(job.fraction, 0.0)
        self.assertLess(job.fraction, 1.0)

        job = jobs.Job(lambda p: (p(0.5), 42)[1]).start()
        job.wait(5)
        self.assertEqual(job.result, 42)
        self.assertIsNone(job.error)
        self.assertEqual(job.fraction, 0.5)

    def test_staged(self):
        seen = []
        sp = jobs.StagedProgress(lambda f: seen.append(f) or True, [1, 3])
        sp.stage(0)(1.0)
        sp.stage(1)(0.5)
        self.assertEqual(seen, [0.25, 0.625])


class PackageTest(unittest.TestCase):
    def test_bl_info(self):
        self.assertEqual(prefiltered_ibl.bl_info["blender"], (3, 4, 0))
        self.assertEqual(prefiltered_ibl.bl_info["category"], "Lighting")

    def manifest(self):
        import tomllib
        path = os.path.join(os.path.dirname(prefiltered_ibl.__file__), "blender_manifest.toml")
        with open(path, "rb") as f:
            return tomllib.load(f)

    def test_manifest_agrees_with_bl_info(self):
        """3.x reads bl_info, 4.2+ the manifest: the same add-on either way."""
        m = self.manifest()
        info = prefiltered_ibl.bl_info
        self.assertEqual(m["schema_version"], "1.0.0")
        self.assertEqual(m["id"], os.path.basename(os.path.dirname(prefiltered_ibl.__file__)))
        self.assertEqual(m["type"], "add-on")
        self.assertEqual(m["name"], info["name"])
        self.assertEqual(tuple(int(x) for x in m["version"].split(".")), info["version"])
        self.assertEqual(m["maintainer"], info["author"])

    def test_manifest_fields_as_blender_validates_them(self):
        """The rules of Blender's `extension validate` (4.2 manual, Extensions > Getting
        started): a tagline of at most 64 characters without a final full stop, SPDX licences,
        a platform list that matches the bundled library, a reason for each permission."""
        m = self.manifest()
        self.assertLessEqual(len(m["tagline"]), 64)
        self.assertFalse(m["tagline"].endswith("."))
        self.assertTrue(all(x.startswith("SPDX:") for x in m["license"]))
        self.assertEqual(m["platforms"], ["linux-x64"])
        self.assertEqual(set(m["permissions"]), {"files"})
        self.assertTrue(all(v and not v.endswith(".") and len(v) <= 64 for v in m["permissions"].values()))
        lo = tuple(int(x) for x in m["blender_version_min"].split("."))
        hi = tuple(int(x) for x in m["blender_version_max"].split("."))
        self.assertEqual(lo, (4, 2, 0))
        self.assertLess(lo, hi)
        # every version tested from PyPI (scripts/blender-versions.txt) lies in the range
        versions = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scripts",
                                "blender-versions.txt")
        with open(versions) as f:
            tested = [l.split() for l in f if l[:1].isdigit()]
        for version, source, _ in tested:
            if source == "pypi":
                v = tuple(int(x) for x in version.split("."))
                self.assertTrue(lo <= v < hi, version)


if __name__ == "__main__":
    unittest.main(verbosity=2)
