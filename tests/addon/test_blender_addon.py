"""The addon in headless Blender: install the zip, click through the panel, render, compare.

    /usr/bin/python3 test_blender_addon.py --zip build/prefiltered_ibl.zip --case sun \
        --map .../sunrise.exr --out build/tests/addon/sun [--samples 256] \
        [--blender BINARY | --bpy VENV/bin/python] [--expect-version 4.5.17]

Runs blender_addon_checks.py inside `blender -b --factory-startup` (the binary, Debian's 3.4)
or under a bpy wheel's Python through bpy_run.py, with fresh user config, scripts and
extensions folders (so the zip is really installed), then prints every check and exits non-zero
if one failed, Blender failed, or it wrote no results. A bpy environment that is missing or
reports another version fails the test with the reason: it never skips.
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import time

sys.dont_write_bytecode = True


def blender_command(args, script, script_args, blend=None):
    """The command that runs a Blender script headless, with the binary or the bpy module."""
    here = os.path.dirname(os.path.abspath(__file__))
    if args.bpy:
        return [args.bpy, os.path.join(here, "bpy_run.py"), blend or "-", script, "--"] + script_args
    return ([args.blender, "-b", "--factory-startup"] + ([blend] if blend else [])
            + ["--python-exit-code", "1", "--python", script, "--"] + script_args)


def blender_version(args, env):
    """The version string the Blender that runs the tests reports, or raises with the reason."""
    if args.bpy:
        if not os.path.isfile(args.bpy):
            venv = os.path.dirname(os.path.dirname(args.bpy))
            reason = "run scripts/install-deps.sh"
            if os.path.isfile(venv + ".failed"):
                with open(venv + ".failed") as f:
                    reason = "scripts/install-deps.sh could not install it: " + f.read().strip()
            raise RuntimeError("the bpy environment %s does not exist: %s" % (venv, reason))
        cmd = [args.bpy, "-c", "import bpy; print('VERSION', bpy.app.version_string)"]
    else:
        cmd = [args.blender, "-b", "--factory-startup", "--python-expr",
               "import bpy; print('VERSION', bpy.app.version_string)"]
    res = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=60)
    for line in res.stdout.splitlines():
        if line.startswith("VERSION "):
            return line.split()[1]
    raise RuntimeError("%s cannot import bpy (exit %d): %s" % (cmd[0], res.returncode, res.stderr[-500:]))


def farm_checks(args, out, env, project=None, farm_job=None):
    """Copy the saved .blend and its maps folder elsewhere and render it without the addon.

    project: the folder holding scene.blend (default out); the copy goes two folders deeper
    than it, under out/farm/, so a path that leaves the maps folder cannot resolve."""
    project = project or out
    farm = os.path.join(out, "farm", "deeper", "level") if farm_job else os.path.join(out, "farm")
    os.makedirs(farm)
    shutil.copy2(os.path.join(project, "scene.blend"), os.path.join(farm, "scene.blend"))
    shutil.copytree(os.path.join(project, "scene_ibl"), os.path.join(farm, "scene_ibl"))
    result = os.path.join(farm, "checks.json")
    env = dict(env)
    # the addon is not installed: fresh user folders of the farm's own
    for var, sub in (("BLENDER_USER_SCRIPTS", "no_addons"), ("BLENDER_USER_CONFIG", "no_config"),
                     ("BLENDER_USER_EXTENSIONS", "no_extensions")):
        env[var] = os.path.join(farm, sub)
    here = os.path.dirname(os.path.abspath(__file__))
    res = subprocess.run(blender_command(args, os.path.join(here, "blender_farm_check.py"),
                                         [result] + ([farm_job] if farm_job else []),
                                         blend=os.path.join(farm, "scene.blend")),
                         capture_output=True, text=True, env=env, timeout=120)
    with open(os.path.join(farm, "blender.log"), "w") as f:
        f.write(res.stdout + res.stderr)
    if res.returncode != 0 or not os.path.isfile(result):
        return [{"name": "render-farm copy renders without the addon", "ok": False,
                 "detail": "blender exited %d: %s" % (res.returncode, res.stderr[-500:])}]
    with open(result) as f:
        return [dict(c, name="farm copy: " + c["name"]) for c in json.load(f)["checks"]]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--zip", required=True)
    ap.add_argument("--case", required=True, choices=["sun", "nosun", "errors", "ui", "smoke", "compat", "eevee", "artist",
                                                        "principled"])
    ap.add_argument("--map", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--samples", type=int, default=256)
    ap.add_argument("--size", type=int, default=64)
    ap.add_argument("--wrong-library", default="/lib/x86_64-linux-gnu/libm.so.6")
    ap.add_argument("--blender", default=shutil.which("blender") or "blender")
    ap.add_argument("--timeout", type=int, default=280, help="seconds Blender may take")
    ap.add_argument("--bpy", help="the Python of a bpy wheel's environment, instead of --blender")
    ap.add_argument("--expect-version",
                    help="fail unless Blender reports this version: 4.5.17, or 3.4 for any 3.4.x")
    args = ap.parse_args()
    for p in (args.zip, args.map):
        if not os.path.isfile(p):
            sys.stderr.write("FAIL: %s does not exist\n" % p)
            return 1
    out = os.path.abspath(args.out)
    shutil.rmtree(out, ignore_errors=True)  # never read a stale render or reuse old maps
    os.makedirs(out)
    user = os.path.join(out, "user_scripts")
    os.makedirs(os.path.join(user, "addons"))
    job = {"case": args.case, "zip": os.path.abspath(args.zip), "map": os.path.abspath(args.map),
           "out": out, "samples": args.samples, "size": args.size,
           "wrong_library": args.wrong_library}
    job_path = os.path.join(out, "job.json")
    with open(job_path, "w") as f:
        json.dump(job, f, indent=2)
    here = os.path.dirname(os.path.abspath(__file__))
    env = dict(os.environ)
    env["BLENDER_USER_SCRIPTS"] = user
    env["BLENDER_USER_CONFIG"] = os.path.join(out, "user_config")
    env["BLENDER_USER_EXTENSIONS"] = os.path.join(out, "user_extensions")
    env.pop("IBL_C_LIBRARY", None)
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    try:
        version = blender_version(args, env)
    except (RuntimeError, OSError, subprocess.TimeoutExpired) as e:
        sys.stderr.write("FAIL: %s\n" % e)
        return 1
    print("Blender %s (%s)" % (version, args.bpy or args.blender))
    want = (args.expect_version or "").split(".")
    if args.expect_version and version.split(".")[:len(want)] != want:
        sys.stderr.write("FAIL: expected Blender %s, %s reports %s\n" % (
            args.expect_version, args.bpy or args.blender, version))
        return 1
    if args.case == "ui":
        if args.bpy:
            sys.stderr.write("FAIL: the UI case needs the Blender binary (a window), not bpy\n")
            return 1
        # A real window under Xvfb; opening a saved .blend skips the splash screen.
        xvfb = shutil.which("xvfb-run")
        if xvfb is None:
            sys.stderr.write("FAIL: xvfb-run is not installed (Debian package xvfb)\n")
            return 1
        blend = os.path.join(out, "ui.blend")
        subprocess.run([args.blender, "-b", "--factory-startup", "--python-expr",
                        "import bpy; bpy.ops.wm.save_as_mainfile(filepath=%r)" % blend],
                       capture_output=True, check=True, env=env)
        cmd = [xvfb, "-a", "-s", "-screen 0 1920x1080x24", args.blender, "--factory-startup",
               "--enable-event-simulate", "--python-exit-code", "1", blend, "--python",
               os.path.join(here, "blender_ui_checks.py"), "--", job_path]
    else:
        script = {"compat": "blender_compat_checks.py",
                  "eevee": "blender_eevee_checks.py",
                  "artist": "blender_artist_checks.py",
                  "principled": "blender_principled_checks.py"}.get(args.case, "blender_addon_checks.py")
        cmd = blender_command(args, os.path.join(here, script), [job_path])
    start = time.monotonic()
    try:
        res = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=args.timeout)
    except subprocess.TimeoutExpired as e:
        sys.stderr.write("FAIL: Blender did not finish in %d s\n" % args.timeout)
        return 1
    elapsed = time.monotonic() - start
    with open(os.path.join(out, "blender.log"), "w") as f:
        f.write(res.stdout)
        f.write(res.stderr)
    results_path = os.path.join(out, "results.json")
    if not os.path.isfile(results_path):
        sys.stderr.write("FAIL: Blender (exit %d) wrote no results\n%s\n%s\n" % (
            res.returncode, res.stdout[-3000:], res.stderr[-3000:]))
        return 1
    with open(results_path) as f:
        results = json.load(f)
    if args.case in ("sun", "nosun") and res.returncode == 0:
        results["checks"].extend(farm_checks(args, out, env))
    if args.case == "artist" and res.returncode == 0 and os.path.isfile(os.path.join(out, "farm_job.json")):
        results["checks"].extend(farm_checks(args, out, env, os.path.join(out, "project"),
                                             os.path.join(out, "farm_job.json")))
    failed = 0
    for c in results["checks"]:
        failed += not c["ok"]
        line = "%s  %s" % ("PASS" if c["ok"] else "FAIL", c["name"])
        if c.get("value") is not None:
            v = c["value"]
            line += "  value %s" % (("%.4g" % v) if isinstance(v, float) else v)
        if c.get("limit") is not None:
            line += "  limit %s" % c["limit"]
        if c.get("detail"):
            line += "  (%s)" % c["detail"]
        print(line)
    print("Blender ran %.1f s, exit %d" % (elapsed, res.returncode))
    if res.returncode != 0:
        sys.stderr.write("FAIL: blender exited %d\n%s\n" % (res.returncode, res.stderr[-3000:]))
        return 1
    if not results["checks"]:
        sys.stderr.write("FAIL: no checks ran\n")
        return 1
    print("%d passed, %d failed" % (len(results["checks"]) - failed, failed))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
