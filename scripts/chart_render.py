#!/usr/bin/python3
"""Draws the tracer's speed-vs-accuracy chart from ibl_bench_render's CSV.

    /usr/bin/python3 scripts/chart_render.py docs/render_bench.csv docs/render_chart.png

One panel per map. x: the time of a 320x180 render (lighting included), y: the mean relative
error against the brute-force path-traced reference, for every sphere together and for the
diffuse sphere alone (the mirror's error is the sub-pixel sun speck its few samples alias).
"""
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    rows = [r for r in csv.DictReader(open(sys.argv[1], newline="")) if r["width"] == "320"]
    by_map = defaultdict(list)
    for r in rows:
        by_map[r["map"]].append(r)
    fig, axes = plt.subplots(1, len(by_map), figsize=(5 * len(by_map), 4), squeeze=False)
    for ax, (name, runs) in zip(axes[0], sorted(by_map.items())):
        for r in runs:
            t = float(r["seconds"])
            all_err = 100 * float(r["sphere_mean_rel_error"])
            diffuse = 100 * float(r["per_sphere"].split()[0])
            ax.semilogy([t], [all_err], "o", color="tab:red")
            ax.semilogy([t], [diffuse], "s", color="tab:blue")
            ax.annotate(r["config"], (t, all_err), fontsize=7, xytext=(4, 2), textcoords="offset points")
        ax.plot([], [], "o", color="tab:red", label="all five spheres")
        ax.plot([], [], "s", color="tab:blue", label="diffuse sphere")
        ax.set_xlim(left=0)
        ax.set_title(f"five spheres, {name}, 320x180")
        ax.set_xlabel("time per render, s (2 cores, lighting included)")
        ax.set_ylabel("mean |L - L_ref| / L_ref, % (luminance)")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=110)
    print("wrote", sys.argv[2])


if __name__ == "__main__":
    main()
