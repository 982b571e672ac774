#!/usr/bin/python3
"""Times `ibl prefilter` as a user runs it: whole processes, with and without the accuracy
check, on the eight blender-data maps and on one map from 1k to 16k (issue 16).

    /usr/bin/python3 scripts/process_bench.py --ibl build/cli/ibl --out docs/process_bench.csv \\
        [--chart docs/process_chart.png] [--large-dir DIR] [--sizes 1024,2048,...] [--runs 3]

Each run is `ibl prefilter MAP -o NEW_FOLDER --exponents 2,6.35,20.2,64,203,645,2048`
(seven Phong levels plus diffuse) at the default tolerance, timed as a whole process with
its peak resident memory, by GNU time (`/usr/bin/time -f "%e %M"`). The median of --runs
runs is kept (the runs differ by the machine's noise, not by the work). From the folder's
manifest come the maps' own time (the sum of each map's `seconds`, made in one call), the
check's time (`measured.seconds`), the worst error it states and whether every map met
the tolerance.

The size sweep takes sunrise.exr upsampled with a sharp sun added
(scripts/make_large_map.py), made once into --large-dir (default: the cache folder of
scripts/install-deps.sh) and reused. The check on a 16k map takes minutes; --no-check-above
WIDTH skips it above that width.

Writes the CSV (one row per run kind) and, with --chart, the chart: time against texels
(whole process, the maps alone, the check) and peak memory against texels.
"""

import argparse
import csv
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile

EXPONENTS = "2,6.35,20.2,64,203,645,2048"
WORLD = "/usr/share/blender/datafiles/studiolights/world"
BLENDER_DATA = ["city", "courtyard", "forest", "interior", "night", "studio", "sunrise", "sunset"]
HERE = os.path.dirname(os.path.abspath(__file__))


def fail(message):
    sys.stderr.write(f"process_bench.py: {message}\n")
    sys.exit(1)


def run_once(ibl, source, verify, scratch, reader="bilinear"):
    out = tempfile.mkdtemp(prefix="run-", dir=scratch)
    os.rmdir(out)  # the CLI makes the folder; it must not exist
    timing = os.path.join(scratch, "time.txt")
    cmd = ["/usr/bin/time", "-o", timing, "-f", "%e %M", ibl, "prefilter", source, "-o", out,
           "--exponents", EXPONENTS]
    if not verify:
        cmd.append("--no-verify")
    cmd += ["--reader", reader]
    done = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if done.returncode != 0:
        fail(f"{' '.join(cmd)} failed ({done.returncode}): {done.stderr.strip()}")
    with open(timing) as f:
        wall, rss_kib = f.read().split()[-2:]
    with open(os.path.join(out, "manifest.json")) as f:
        manifest = json.load(f)
    shutil.rmtree(out)
    maps = manifest["maps"]
    worst = 0.0
    for m in maps:
        measured = m.get("measured")
        worst = max(worst, measured["max_error"] if measured else m["expected_max_error"])
    return {
        "seconds": float(wall),
        "peak_mib": int(rss_kib) / 1024.0,
        "maps_seconds": sum(m["seconds"] for m in maps),
        "check_seconds": sum(m["measured"]["seconds"] for m in maps if m.get("measured")),
        "worst_error": worst,
        "tolerance_met": all(m.get("tolerance_met", True) for m in maps),
        "largest_output": max(m["width"] for m in maps),
    }


def measure(ibl, source, verify, runs, scratch, reader="bilinear"):
    results = [run_once(ibl, source, verify, scratch, reader) for _ in range(runs)]
    med = statistics.median(r["seconds"] for r in results)
    best = min(results, key=lambda r: abs(r["seconds"] - med))
    row = dict(best)
    row["seconds"] = med
    row["peak_mib"] = max(r["peak_mib"] for r in results)
    return row


def large_map(width, large_dir):
    path = os.path.join(large_dir, f"sunrise_{width}.exr")
    if not os.path.exists(path):
        subprocess.run(["/usr/bin/python3", os.path.join(HERE, "make_large_map.py"),
                        os.path.join(WORLD, "sunrise.exr"), str(width), path], check=True)
    return path


def chart(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    sweep = [r for r in rows if r["set"] == "size"]
    fig, (ax, am) = plt.subplots(1, 2, figsize=(12, 4.6))
    for verify, style in ((0, "o-"), (1, "s-")):
        pts = sorted((r["texels"], r) for r in sweep if r["verify"] == verify)
        if not pts:
            continue
        x = [p[0] for p in pts]
        label = "whole process, check on" if verify else "whole process, --no-verify"
        ax.plot(x, [p[1]["seconds"] for p in pts], style, label=label)
        if verify:
            ax.plot(x, [p[1]["check_seconds"] for p in pts], "s:", color="tab:orange", alpha=0.7,
                    label="the check alone")
        else:
            ax.plot(x, [p[1]["maps_seconds"] for p in pts], "o:", color="tab:blue", alpha=0.7,
                    label="the maps alone (one call)")
            t0 = pts[0][1]["seconds"]
            ax.plot(x, [t0 * xi / x[0] for xi in x], "k--", lw=0.8, label="linear in texels")
        am.plot(x, [p[1]["peak_mib"] / 1024 for p in pts], style, label=label)
    texels = sorted({r["texels"] for r in sweep})
    if texels:
        am.plot(texels, [t * 12 / 2**30 for t in texels], "k:", label="the float RGB input alone")
        am.axhline(2.5, color="tab:red", lw=0.8, ls="--", label="target at 16k: 2.5 GiB")
    for a in (ax, am):
        a.set_xscale("log")
        a.set_yscale("log")
        a.set_xticks(texels)
        a.set_xticklabels([f"{int(round((2 * t) ** 0.5 / 1024))}k" for t in texels])
        a.set_xlabel("input width (sunrise.exr upsampled, sharp sun added); texels grow 4x a step")
        a.grid(True, which="both", alpha=0.3)
        a.legend(fontsize=8)
    ax.set_ylabel("seconds (2 cores)")
    ax.set_title("ibl prefilter, 7 Phong levels + diffuse, tolerance 0.5%")
    am.set_ylabel("peak resident memory (GiB)")
    am.set_title("peak memory")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ibl", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--chart")
    ap.add_argument("--large-dir", default=os.path.join(
        os.environ.get("IBL_CACHE_DIR", os.path.join(os.environ.get("XDG_CACHE_HOME", os.path.expanduser("~/.cache")),
                                                    "prefiltered-ibl")), "large-maps"))
    ap.add_argument("--sizes", default="1024,2048,4096,8192,16384")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--no-check-above", type=int, default=65536)
    ap.add_argument("--skip-blender-data", action="store_true")
    ap.add_argument("--reader", default="bilinear", choices=("bilinear", "cubic"),
                    help="the reader the maps are made for (ibl prefilter --reader)")
    a = ap.parse_args()
    if not os.access(a.ibl, os.X_OK):
        fail(f"{a.ibl}: not an executable (build it first)")
    if not os.path.isdir(WORLD):
        fail(f"{WORLD}: missing (install blender-data: scripts/install-deps.sh)")
    os.makedirs(a.large_dir, exist_ok=True)
    scratch = tempfile.mkdtemp(prefix="ibl-process-bench-")
    rows = []
    fields = ["set", "reader", "map", "width", "height", "texels", "verify", "runs", "seconds", "maps_seconds",
              "check_seconds", "peak_mib", "worst_error", "tolerance_met", "largest_output"]
    try:
        jobs = []
        if not a.skip_blender_data:
            for name in BLENDER_DATA:
                for verify in (0, 1):
                    jobs.append(("blender-data", name, os.path.join(WORLD, name + ".exr"), 1024, verify))
        for w in (int(s) for s in a.sizes.split(",")):
            for verify in (0, 1):
                if verify and w > a.no_check_above:
                    continue
                jobs.append(("size", f"sunrise_{w}", None, w, verify))
        for kind, name, path, w, verify in jobs:
            if path is None:
                path = large_map(w, a.large_dir)
            runs = a.runs if w <= 4096 else min(a.runs, 2)  # the large runs take seconds to minutes
            r = measure(a.ibl, path, verify, runs, scratch, a.reader)
            row = {"set": kind, "reader": a.reader, "map": name, "width": w, "height": w // 2, "texels": w * (w // 2),
                   "verify": verify, "runs": runs, **r}
            rows.append(row)
            print(f"{kind:12s} {name:14s} {'check' if verify else 'no-verify':9s} {r['seconds']:8.2f} s  "
                  f"maps {r['maps_seconds']:6.2f} s  check {r['check_seconds']:7.2f} s  "
                  f"{r['peak_mib']:8.0f} MiB  worst {100 * r['worst_error']:.3f}%  met {r['tolerance_met']}",
                  flush=True)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    tmp = a.out + ".partial"
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        for r in rows:
            out = dict(r)
            for k in ("seconds", "maps_seconds", "check_seconds"):
                out[k] = f"{r[k]:.3f}"
            out["peak_mib"] = f"{r['peak_mib']:.0f}"
            out["worst_error"] = f"{r['worst_error']:.5f}"
            out["tolerance_met"] = int(r["tolerance_met"])
            w.writerow(out)
    os.replace(tmp, a.out)
    if a.chart:
        chart(rows, a.chart)


if __name__ == "__main__":
    main()
