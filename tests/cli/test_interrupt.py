#!/usr/bin/python3
"""Nothing lost: `ibl` killed at any moment, or out of disk space, leaves the user's files as
they were and no partial output under the final names.

- A full disk: the file-size limit (RLIMIT_FSIZE, with SIGXFSZ ignored, so every write past it
  fails with EFBIG as on a full disk, and no privileges are needed), below the size of the
  outputs: exit 1, a message naming the file and "File too large", nothing new in the folder
  (no output, no temporary), and an existing file replaced with --force still intact.
- Killed: a long prefilter into a folder that holds a user's file and an earlier complete set,
  sent SIGINT, SIGTERM or SIGKILL after 0.3 to 3 s: the user's file and the earlier set are
  byte for byte what they were, or (if the run finished first) the new set is complete with
  its manifest; after SIGINT and SIGTERM no temporary is left either (after SIGKILL a hidden
  temporary may be, never a file under a final name, and the next run into the folder removes
  it).

    test_interrupt.py --ibl PATH/TO/ibl --map MAP.exr --scratch BUILD/FOLDER
"""

import argparse
import hashlib
import json
import os
import resource
import shutil
import signal
import subprocess
import sys
import time

sys.dont_write_bytecode = True

from cli_util import Failures, run_ibl


def listing(folder):
    """name -> sha256 of every file in `folder`."""
    out = {}
    for name in sorted(os.listdir(folder)):
        with open(os.path.join(folder, name), "rb") as f:
            out[name] = hashlib.sha256(f.read()).hexdigest()
    return out


def limited(max_bytes):
    def setup():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (max_bytes, max_bytes))
    return setup


def run_limited(ibl, args, max_bytes):
    p = subprocess.run([ibl] + args, capture_output=True, text=True, errors="replace", timeout=300,
                       preexec_fn=limited(max_bytes))
    return p.returncode, p.stdout, p.stderr


def full_disk(ibl, map_path, s, fail):
    # prefilter: every map is over 64 KB at 1024 x 512 input.
    out = os.path.join(s, "full_prefilter")
    os.makedirs(out)
    with open(os.path.join(out, "users_notes.txt"), "w") as f:
        f.write("mine\n")
    before = listing(out)
    rc, _, err = run_limited(ibl, ["prefilter", map_path, "-o", out, "--no-verify"], 64 << 10)
    fail.check(rc == 1 and "File too large" in err and out in err,
               f"prefilter on a full disk: exit {rc}, stderr {err.strip()[-300:]!r}")
    fail.check(listing(out) == before, f"prefilter on a full disk changed the folder: {sorted(listing(out))}")

    # render over an existing pair with --force: the old pair stays whole.
    scene = os.path.join(s, "scene.json")
    with open(scene, "w") as f:
        json.dump({"camera": {"position": [0, -7, 1.7], "look_at": [0, 0, 0.45], "width": 64, "height": 36},
                   "environment": {"map": "builtin:sky"}, "materials": {"m": {"albedo": 0.5}},
                   "objects": [{"type": "sphere", "center": [0, 0, 0.5], "radius": 0.5, "material": "m"}],
                   "render": {"samples": 1, "sun_samples": 1}}, f)
    out = os.path.join(s, "full_render")
    os.makedirs(out)
    rc, _, err, _ = run_ibl(ibl, ["render", scene, "-o", os.path.join(out, "r"), "--preview"])
    fail.check(rc == 0, f"render: exit {rc}: {err[-300:]}")
    before = listing(out)
    sizes = sorted(os.path.getsize(os.path.join(out, n)) for n in before)
    # Room for the smaller file (the PNG), not the EXR: the set must fail whole.
    limit = (sizes[0] + sizes[1]) // 2
    rc, stdout, err = run_limited(ibl, ["render", scene, "-o", os.path.join(out, "r"), "--preview", "--force"], limit)
    fail.check(rc == 1 and "File too large" in err, f"render on a full disk: exit {rc}, stderr {err.strip()[-300:]!r}")
    fail.check("wrote" not in stdout, f"render on a full disk said it wrote: {stdout!r}")
    fail.check(listing(out) == before, f"render on a full disk changed the old pair: {sorted(listing(out))}")


def killed(ibl, map_path, s, fail):
    exps = "2,6.35,20.2,64,203,645,2048"
    base = os.path.join(s, "killed_base")
    rc, _, err, _ = run_ibl(ibl, ["prefilter", map_path, "-o", base, "--exponents", exps, "--no-verify"], timeout=600)
    if not fail.check(rc == 0, f"the reference set: exit {rc}: {err[-300:]}"):
        return
    trials = 0
    stale_swept = 0
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
        for delay in (0.3, 1.0, 3.0):
            out = os.path.join(s, f"killed_{sig.name}_{delay}")
            shutil.copytree(base, out)
            with open(os.path.join(out, "users_notes.txt"), "w") as f:
                f.write("mine\n")
            before = listing(out)
            p = subprocess.Popen([ibl, "prefilter", map_path, "-o", out, "--exponents", exps, "--force"],
                                 stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
            time.sleep(delay)
            p.send_signal(sig)
            try:
                p.wait(timeout=60)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
                fail.check(False, f"{sig.name} after {delay} s: still running 60 s later")
                continue
            trials += 1
            after = listing(out)
            label = f"{sig.name} after {delay} s (exit {p.returncode})"
            finished = p.returncode == 0
            hidden = sorted(n for n in after if n.startswith("."))
            visible = {n: h for n, h in after.items() if not n.startswith(".")}
            fail.check(visible.get("users_notes.txt") == before["users_notes.txt"], f"{label}: the user's file changed")
            if finished:
                fail.check(set(visible) == set(before), f"{label}: finished, but the set differs: {sorted(visible)}")
            else:
                fail.check(visible == before, f"{label}: files under the final names changed: "
                           f"{sorted(n for n in visible if visible[n] != before.get(n))}")
            if sig != signal.SIGKILL:
                fail.check(hidden == [], f"{label}: temporaries left: {hidden}")
            else:
                fail.check(all(".tmp-" in n for n in hidden), f"{label}: unexpected hidden files: {hidden}")
                if hidden:
                    # The next run into the folder removes what the killed one left.
                    rc, _, err, _ = run_ibl(ibl, ["prefilter", map_path, "-o", out, "--exponents", exps,
                                                  "--no-verify", "--force"], timeout=600)
                    left = sorted(n for n in listing(out) if n.startswith("."))
                    fail.check(rc == 0 and not any(n in left for n in hidden),
                               f"{label}: the next run (exit {rc}) left the killed run's temporaries: {left}")
                    stale_swept += len(hidden)
    print(f"{trials} interrupted runs checked; {stale_swept} temporaries of killed runs swept by the next")


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--ibl", required=True)
    ap.add_argument("--map", required=True)
    ap.add_argument("--scratch", required=True)
    a = ap.parse_args()
    if not os.path.exists(a.map):
        print(f"missing {a.map}")
        return 77
    shutil.rmtree(a.scratch, ignore_errors=True)
    os.makedirs(a.scratch)
    fail = Failures()
    full_disk(a.ibl, a.map, a.scratch, fail)
    killed(a.ibl, a.map, a.scratch, fail)
    return fail.finish("interrupted and full-disk runs")


if __name__ == "__main__":
    sys.exit(main())
