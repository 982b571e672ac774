#!/usr/bin/python3
"""`ibl info` on every file of the bad-input corpus (tests/data, see its README.md): exit 0
for the loadable ones, exit 1 with an error naming the file for the bad ones, and never a
crash (a signal, an exit code of 128 or more, a sanitizer report or a hang all fail).

    test_corpus.py --ibl PATH/TO/ibl --data tests/data --scratch BUILD/FOLDER
"""

import argparse
import json
import os
import shutil
import sys
import tempfile

sys.dont_write_bytecode = True  # no __pycache__ in the source tree

from cli_util import Failures, run_ibl

# file -> (exit code without options, exit code with --replace-nonfinite, words the error
# message must contain besides the path)
EXPECTED = {
    "rgb_float.exr": (0, 0, None),
    "tiny_1x1.exr": (0, 0, None),
    "odd_3x7.exr": (0, 0, None),
    "grey1.exr": (0, 0, None),
    "grey_alpha2.exr": (0, 0, None),
    "rgba4.exr": (0, 0, None),
    "half.exr": (0, 0, None),
    "rgbe.hdr": (0, 0, None),
    "srgb8.png": (0, 0, None),
    "srgb16.png": (0, 0, None),
    "rgba8.png": (0, 0, None),
    "negative.exr": (0, 0, None),
    "nan.exr": (1, 0, "NaN, Inf or overflowing"),
    "inf.exr": (1, 0, "NaN, Inf or overflowing"),
    "truncated.exr": (1, 1, "truncated"),
    "truncated.hdr": (1, 1, "truncated"),
    "lying_header.exr": (1, 1, "truncated"),
    "huge_header.exr": (1, 1, "pixel budget"),
    "cut_header.exr": (1, 1, "not a readable image"),
    "empty.exr": (1, 1, "empty"),
    "text.hdr": (1, 1, "not a readable image"),
}


def check_run(ibl, args, path, want_rc, words, fail, label, env=None):
    rc, out, err, problem = run_ibl(ibl, args, timeout=60, env=env)
    if not fail.check(problem is None, f"{label}: {problem}; stderr: {err.strip()[:500]}"):
        return None
    fail.check(rc == want_rc, f"{label}: exit {rc}, expected {want_rc}; stderr: {err.strip()[:300]}")
    if want_rc == 1:
        lines = [l for l in err.splitlines() if l.strip()]
        fail.check(len(lines) >= 1 and lines[0].startswith("ibl: error: "),
                   f"{label}: stderr does not start with 'ibl: error: ': {err!r}")
        fail.check(path in err, f"{label}: the message does not name {path}: {err!r}")
        if words:
            fail.check(words in err, f"{label}: the message does not say {words!r}: {err!r}")
        fail.check(out.strip() == "", f"{label}: printed to stdout on failure: {out[:200]!r}")
    return rc, out, err


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--ibl", required=True)
    ap.add_argument("--data", required=True)
    ap.add_argument("--scratch", required=True)
    args = ap.parse_args()
    fail = Failures()

    present = sorted(f for f in os.listdir(args.data) if f not in ("README.md", "hostile"))
    fail.check(present == sorted(EXPECTED), f"corpus and test disagree: only in the folder "
               f"{sorted(set(present) - set(EXPECTED))}, only here {sorted(set(EXPECTED) - set(present))}")

    for name, (want, want_replaced, words) in sorted(EXPECTED.items()):
        path = os.path.join(args.data, name)
        got = check_run(args.ibl, ["info", path], path, want, words, fail, name)
        if got and want == 0:
            fail.check("size:" in got[1] and path in got[1], f"{name}: unexpected text output {got[1][:200]!r}")
        got = check_run(args.ibl, ["info", "--json", "--replace-nonfinite", path], path, want_replaced,
                        words, fail, name + " --json --replace-nonfinite")
        if got and want_replaced == 0:
            try:
                j = json.loads(got[1])
                fail.check(j["file"] == path, f"{name}: JSON names {j['file']!r}")
            except (json.JSONDecodeError, KeyError) as e:
                fail.check(False, f"{name}: bad JSON output ({e}): {got[1][:200]!r}")
        print(f"{name}: checked (expected exit {want}, {want_replaced} with --replace-nonfinite)", flush=True)

    # Spot checks of what the loader reports through the CLI.
    def info_json(name, *extra):
        path = os.path.join(args.data, name)
        rc, out, _, problem = run_ibl(args.ibl, ["info", "--json", *extra, path])
        fail.check(problem is None, f"{name} {' '.join(extra)}: {problem}")
        return json.loads(out) if rc == 0 and problem is None else None

    j = info_json("odd_3x7.exr")
    fail.check(j is not None and any("aspect is 3x7" in w for w in j["warnings"]), f"odd_3x7.exr: no aspect warning: {j}")
    j = info_json("nan.exr", "--replace-nonfinite")
    fail.check(j is not None and j["nonfinite_replaced"] == 5, f"nan.exr: {j and j['nonfinite_replaced']} replaced, expected 5")
    j = info_json("negative.exr")
    fail.check(j is not None and j["negative_clamped"] == 4, f"negative.exr: {j and j['negative_clamped']} clamped, expected 4")
    j = info_json("srgb8.png")
    fail.check(j is not None and j["srgb_decoded"] is True, f"srgb8.png: srgb_decoded {j and j['srgb_decoded']}")
    # With the budget raised above the claimed 8.6e9 pixels, the reader finds the file's line
    # blocks missing (its 65536 rows are 256 DWAB blocks of 256 rows; 2.5 KB holds none of
    # them) and refuses it as truncated before allocating the 103 GB the header asks for.
    path = os.path.join(args.data, "huge_header.exr")
    rc, out, err, problem = run_ibl(args.ibl, ["info", "--max-pixels", "9000000000", path])
    fail.check(problem is None and rc == 1 and path in err and "truncated" in err,
               f"huge_header.exr with a budget above its size: exit {rc}, {problem}: {err[:300]!r}")

    # Paths that are not files of the corpus.
    if os.path.exists(args.scratch):
        shutil.rmtree(args.scratch)
    os.makedirs(args.scratch)
    missing = os.path.join(args.scratch, "no_such_map.exr")
    check_run(args.ibl, ["info", missing], missing, 1, "no such file", fail, "missing file")
    check_run(args.ibl, ["info", args.scratch], args.scratch, 1, "directory", fail, "a directory")
    if os.path.exists("/dev/zero"):
        check_run(args.ibl, ["info", "/dev/zero"], "/dev/zero", 1, "not a regular file", fail, "/dev/zero")
    fifo = os.path.join(args.scratch, "fifo.exr")
    if hasattr(os, "mkfifo"):
        os.mkfifo(fifo)
        check_run(args.ibl, ["info", fifo], fifo, 1, "not a regular file", fail, "a FIFO")

    # OpenImageIO's module (core/src/io/oiio_module.h), loaded for the Radiance file alone.
    hdr = os.path.join(args.data, "rgbe.hdr")
    wrong = os.path.join(args.scratch, "no_such_module.so")
    rc, out, err, problem = run_ibl(args.ibl, ["info", hdr], env={"IBL_OIIO_MODULE": wrong})
    fail.check(problem is None and rc == 1 and hdr in err and wrong in err and "IBL_OIIO_MODULE" in err,
               f"rgbe.hdr with IBL_OIIO_MODULE={wrong}: exit {rc}, {problem}: {err[:300]!r}")
    rc, out, err, problem = run_ibl(args.ibl, ["info", os.path.join(args.data, "rgb_float.exr")],
                                    env={"IBL_OIIO_MODULE": wrong})
    fail.check(problem is None and rc == 0, f"an EXR needs no module: exit {rc}, {problem}: {err[:300]!r}")
    # A copy of the program outside the build tree, with no module beside it, does not fall
    # back to the build's (nor to anything in the folder it is run from).
    alone = tempfile.mkdtemp(prefix="ibl_alone_")  # the scratch folder is inside the build tree
    shutil.copy2(args.ibl, os.path.join(alone, "ibl"))
    rc, out, err, problem = run_ibl(os.path.join(alone, "ibl"), ["info", hdr])
    fail.check(problem is None and rc == 1 and os.path.join(alone, "libibl_oiio.so") in err,
               f"a copy outside the build tree: exit {rc}, {problem}: {err[:300]!r}")
    module = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(args.ibl))), "core", "libibl_oiio.so")
    if os.path.exists(module):
        shutil.copy2(module, os.path.join(alone, "libibl_oiio.so"))
        rc, out, err, problem = run_ibl(os.path.join(alone, "ibl"), ["info", hdr])
        fail.check(problem is None and rc == 0, f"the copy with its module beside it: exit {rc}, {problem}: {err[:300]!r}")
    shutil.rmtree(alone)
    return fail.finish("ibl info on the corpus")


if __name__ == "__main__":
    sys.exit(main())
