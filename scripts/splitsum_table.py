#!/usr/bin/python3
"""The split sum's error by n.v, from the pairs ibl_bench_splitsum measured.

    /usr/bin/python3 scripts/splitsum_table.py PAIRS.csv OUT.csv CHART.png

For every roughness and n.v bin the error is sum |split - full| / sum full over the bin's
pairs (the mean error relative to the mean, as a sphere's pixels would average it), for a
metal (F0 = 1) and a dielectric (F0 = 0.04), and for three fetch directions:
  reflect:   the mirror direction r (the split sum as Karis 2013 writes it);
  frostbite: Lagarde & de Rousiers 2014's dominant direction;
  fitted:    lerp(n, r, lambda) with lambda per (roughness, bin) chosen on half the maps
             (every other one by name) and measured on the other half only.
OUT.csv has one row per roughness, bin, F0 and fetch (the fitted rows give their lambda);
the chart shows the metal's error by n.v for each fetch.
"""
import csv
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

LAMBDAS = [k / 10 for k in range(11)]


def load(path):
    rows = []
    with open(path) as f:
        for r in csv.DictReader(f):
            rows.append({
                "map": r["map"], "rough": float(r["roughness"]), "nv": float(r["nv"]),
                "a": float(r["full_a"]), "b": float(r["full_b"]), "A": float(r["A"]), "B": float(r["B"]),
                "frostbite": float(r["pre_frostbite"]),
                "lerp": [float(r["pre_lerp_%d" % k]) for k in range(11)],
            })
    return rows


def error(rows, f0, pre_of):
    num = den = 0.0
    for r in rows:
        ref = f0 * r["a"] + r["b"]
        split = pre_of(r) * (f0 * r["A"] + r["B"])
        num += abs(split - ref)
        den += ref
    return num / den if den > 0 else 0.0


def main():
    pairs, out_csv, chart = sys.argv[1], sys.argv[2], sys.argv[3]
    rows = load(pairs)
    maps = sorted({r["map"] for r in rows})
    train = set(maps[0::2])
    groups = defaultdict(list)
    for r in rows:
        groups[(r["rough"], min(9, int(r["nv"] * 10)))].append(r)
    table = []
    for (rough, b), g in sorted(groups.items()):
        g_train = [r for r in g if r["map"] in train]
        g_test = [r for r in g if r["map"] not in train]
        best = min(range(11), key=lambda k: error(g_train, 1.0, lambda r: r["lerp"][k]))
        for f0 in (1.0, 0.04):
            for fetch, pre_of, subset, lam in (
                ("reflect", lambda r: r["lerp"][10], g, 1.0),
                ("frostbite", lambda r: r["frostbite"], g, ""),
                ("reflect_test", lambda r: r["lerp"][10], g_test, 1.0),
                ("frostbite_test", lambda r: r["frostbite"], g_test, ""),
                ("fitted_test", lambda r: r["lerp"][best], g_test, LAMBDAS[best]),
            ):
                table.append({"roughness": rough, "nv_lo": b / 10, "nv_hi": (b + 1) / 10, "f0": f0,
                              "fetch": fetch, "lambda": lam, "pairs": len(subset),
                              "error": round(error(subset, f0, pre_of), 6)})
    with open(out_csv, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(table[0].keys()))
        w.writeheader()
        w.writerows(table)

    # The metal's error by n.v, one panel per fetch, a line per roughness (all maps for reflect
    # and frostbite, the held-out half for fitted).
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5), sharey=True)
    for ax, fetch, title in zip(axes, ("reflect", "frostbite", "fitted_test"),
                                ("mirror direction (Karis)", "Frostbite dominant direction",
                                 "fitted lerp(n, r, lambda), held-out maps")):
        for rough in sorted({t["roughness"] for t in table}):
            pts = [(t["nv_lo"] + 0.05, 100 * t["error"]) for t in table
                   if t["fetch"] == fetch and t["f0"] == 1.0 and t["roughness"] == rough]
            ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label="r = %.1f" % rough)
        ax.set_title(title)
        ax.set_xlabel("n.v")
        ax.set_yscale("log")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("split sum vs full GGX integral, mean |error| / mean (%)")
    axes[2].legend(fontsize=7, ncol=2)
    fig.suptitle("The split sum's own error by n.v (metal, F0 = 1; %d maps, %d pairs)" % (len(maps), len(rows)))
    fig.tight_layout()
    fig.savefig(chart, dpi=110)


if __name__ == "__main__":
    main()
