"""Running `ibl` from the CLI tests and telling a clean failure from a crash."""

import os
import subprocess

import numpy as np
import OpenImageIO as oiio

# What AddressSanitizer, LeakSanitizer and UBSan print: with their default exit code (1) a
# report would otherwise pass for a clean "exit 1 with a message".
SANITIZER_MARKS = ("ERROR: AddressSanitizer", "ERROR: LeakSanitizer", "runtime error:",
                   "SUMMARY: AddressSanitizer", "SUMMARY: UndefinedBehaviorSanitizer",
                   "LeakSanitizer has encountered a fatal error")


class Failures:
    """Collects failed checks so that one run reports all of them."""

    def __init__(self):
        self.items = []

    def check(self, ok, what):
        if not ok:
            self.items.append(what)
            print("FAIL:", what, flush=True)
        return ok

    def finish(self, what):
        if self.items:
            print(f"{len(self.items)} failed check(s) in {what}")
            return 1
        print(f"all checks passed: {what}")
        return 0


def run_ibl(ibl, args, timeout=120, env=None):
    """Runs ibl with args (and extra environment variables env); returns (returncode,
    stdout, stderr, problem). problem is None when the process ended on its own with an exit
    code below 128 and no sanitizer report."""
    full_env = dict(os.environ, **(env or {}))
    try:
        p = subprocess.run([ibl] + list(args), capture_output=True, text=True, errors="replace", timeout=timeout,
                           env=full_env)
    except subprocess.TimeoutExpired:
        return None, "", "", f"timed out after {timeout} s"
    problem = None
    if p.returncode < 0:
        problem = f"killed by signal {-p.returncode}"
    elif p.returncode >= 128:
        problem = f"exit code {p.returncode} (a crash or a signal)"
    else:
        for mark in SANITIZER_MARKS:
            if mark in p.stderr or mark in p.stdout:
                problem = f"sanitizer report ({mark})"
                break
    return p.returncode, p.stdout, p.stderr, problem


def read_image(path):
    """(spec, pixels) of an image file: pixels as float64, height x width x channels, row 0 at
    the top. Raises RuntimeError naming the file when it cannot be read."""
    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise RuntimeError(f"{path}: {oiio.geterror()}")
    spec = inp.spec()
    pixels = inp.read_image(0, 0, 0, spec.nchannels, "float")
    inp.close()
    if pixels is None:
        raise RuntimeError(f"{path}: cannot read pixels")
    return spec, np.asarray(pixels, dtype=np.float64).reshape(spec.height, spec.width, spec.nchannels)
