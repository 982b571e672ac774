#!/usr/bin/python3
"""Draws our tracer against Cycles and POV-Ray: error against time on the five-sphere scene.

    /usr/bin/python3 scripts/chart_references.py docs/cycles_bench.csv docs/povray_bench.csv docs/reference_chart.png

Both CSVs hold rows measured the same way (scripts/bench_cycles.py, scripts/bench_povray.py):
320x180, the error against the brute-force path-traced reference of ibl_bench_render, per
region. One row of panels per region (all five spheres, then each: diffuse, Phong 8, 32, 256,
mirror), one column per map; a missing CSV (or a region it does not have: POV-Ray's has the
diffuse and mirror spheres only) is left out.
"""
import csv
import os
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STYLE = {"ibl": ("tab:red", "o", "ours (ibl render)"), "cycles": ("tab:blue", "s", "Cycles"),
         "povray": ("tab:green", "^", "POV-Ray radiosity")}
REGIONS = [("sphere_mean_rel_error", "all five spheres"), ("diffuse_sphere_error", "diffuse sphere"),
           ("satin_sphere_error", "Phong 8 sphere"), ("glossy_sphere_error", "Phong 32 sphere"),
           ("polished_sphere_error", "Phong 256 sphere"), ("mirror_sphere_error", "mirror sphere")]


def rows(paths):
    out = []
    for p in paths:
        if os.path.exists(p):
            out += list(csv.DictReader(open(p, newline="")))
    return out


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    data = rows(sys.argv[1:-1])
    maps = sorted({r["map"] for r in data})
    fig, axes = plt.subplots(len(REGIONS), len(maps), figsize=(5.5 * len(maps), 4 * len(REGIONS)), squeeze=False)
    for col, name in enumerate(maps):
        for row, (key, label) in enumerate(REGIONS):
            ax = axes[row][col]
            series = defaultdict(list)
            for r in data:
                if r["map"] != name or not r.get(key):
                    continue
                series[r["renderer"]].append((float(r["seconds"]), 100 * float(r[key]), r["setting"]))
            for renderer, pts in series.items():
                colour, marker, legend = STYLE.get(renderer, ("grey", "x", renderer))
                pts.sort()
                ax.loglog([p[0] for p in pts], [p[1] for p in pts], marker=marker, color=colour,
                          label=legend, linestyle="-" if renderer != "ibl" else "none")
                for t, e, s in pts:
                    ax.annotate(s.replace(" samples", "").replace("secondary rays", "sec."), (t, e),
                                fontsize=6, xytext=(3, 2), textcoords="offset points")
            ax.set_title(f"{label}, {name}, 320x180")
            ax.set_xlabel("time, s (2 cores)")
            ax.set_ylabel("mean |L - L_ref| / L_ref, %")
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(sys.argv[-1], dpi=100)
    print("wrote", sys.argv[-1])


if __name__ == "__main__":
    main()
