#!/usr/bin/python3
"""Draws the prefilter speed-vs-accuracy chart from ibl_bench_prefilter's CSV.

    /usr/bin/python3 scripts/chart_prefilter.py docs/prefilter_bench.csv docs/prefilter_chart.png \
        [docs/prefilter_ggx_bench.csv]

Two panels: the diffuse map, and the Phong chain n = 2 ... 2048 (time summed over the
chain's exponents, error the largest over them); with the third file (ibl_bench_prefilter
--ggx) a third, the GGX chain r = 0.1 ... 1 in the same terms. One point per method and setting: the
median over the maps of the time, and the largest over the maps of the max error (so a
point is as good as its worst map), with the mean error as a smaller open marker.
"""
import csv
import statistics
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLOURS = {"auto": "tab:red", "exact": "tab:blue", "pyramid": "tab:green",
           "sh": "tab:purple", "sampled": "tab:orange"}


def load(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def family(config):
    return config.split()[0]


def summarise(rows):
    diffuse = defaultdict(lambda: defaultdict(list))   # config -> map -> [(t, mean, max)]
    chain = defaultdict(lambda: defaultdict(list))
    ggx = defaultdict(lambda: defaultdict(list))
    for r in rows:
        entry = (float(r["seconds"]), float(r["mean_error"]), float(r["max_error"]))
        target = diffuse if r["lobe"] == "diffuse" else ggx if r["lobe"].startswith("ggx") else chain
        target[r["config"]][r["map"]].append(entry)
    out = {}
    for name, table in (("diffuse", diffuse), ("chain", chain), ("ggx", ggx)):
        points = {}
        for config, per_map in table.items():
            times = [sum(e[0] for e in es) for es in per_map.values()]
            means = [max(e[1] for e in es) for es in per_map.values()]
            maxes = [max(e[2] for e in es) for es in per_map.values()]
            points[config] = (statistics.median(times), max(means), max(maxes), len(per_map))
        out[name] = points
    return out


def main():
    if len(sys.argv) not in (3, 4):
        sys.exit(__doc__)
    rows = load(sys.argv[1]) + (load(sys.argv[3]) if len(sys.argv) == 4 else [])
    summary = summarise(rows)
    panels = ["diffuse", "chain"] + (["ggx"] if summary["ggx"] else [])
    fig, axes = plt.subplots(1, len(panels), figsize=(6.5 * len(panels), 5.2))
    titles = {"diffuse": "Diffuse (E/π) map", "chain": "Phong chain n = 2, 6.35, 20.2, 64, 203, 645, 2048",
              "ggx": "GGX chain r = 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1 (cubic reader)"}
    for ax, name in zip(axes, panels):
        for config, (t, mean, worst, maps) in sorted(summary[name].items()):
            colour = COLOURS.get(family(config), "grey")
            ax.loglog(t * 1e3, worst * 100, "o", color=colour, markersize=7)
            ax.loglog(t * 1e3, mean * 100, "o", color=colour, markersize=4, fillstyle="none")
            ax.annotate(config, (t * 1e3, worst * 100), textcoords="offset points", xytext=(5, 3), fontsize=7)
        ax.axhline(1.0, color="grey", lw=0.6, ls="--")
        ax.axhline(0.5, color="grey", lw=0.6, ls=":")
        ax.set_xlabel("time on 2 cores, median over the maps (ms)")
        ax.set_ylabel("error, % of the peak (filled: worst max; open: worst mean)")
        ax.set_title(titles[name])
        ax.grid(True, which="both", lw=0.3)
    handles = [plt.Line2D([], [], marker="o", ls="", color=c, label=k) for k, c in COLOURS.items()]
    fig.legend(handles=handles, loc="upper center", ncol=len(handles))
    fig.tight_layout(rect=(0, 0, 1, 0.94))
    fig.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
