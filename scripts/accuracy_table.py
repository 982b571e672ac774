#!/usr/bin/python3
"""The error model against the real error: a Markdown table from ibl_bench_accuracy's CSVs.

    scripts/accuracy_table.py AUDIT.csv... > table.md

For each map and lobe: the width auto chose, the real error (the audit's dense probes
against the exact texel sum), what the check measured (the manifest's stated error), what
the error model predicts (readback_model.h) and what the model before it predicted at the
same width (0.09 h/sigma for n < 4, else 0.45 (h/sigma)^2, calibrated on sunrise.exr at
1024x512), each as a percentage of the peak with real/predicted beside it. The last lines
give the worst ratios: a model is honest where real/predicted <= 1.5.
"""
import csv
import math
import os
import sys


def old_model(lobe, width):
    if lobe == "mirror":
        return 0.0
    n = 1.0 if lobe == "diffuse" else float(lobe.split("_", 1)[1])
    sigma = math.acos(1.0 - 1.0 / (n + 2.0))
    ratio = (2.0 * math.pi / width) / sigma
    return 0.09 * ratio if n < 4.0 else 0.45 * ratio * ratio


def short(name):
    return os.path.basename(name) if not name.startswith("synthetic:") else name


def main(paths):
    rows = []
    for p in paths:
        with open(p, newline="") as f:
            rows.extend(csv.DictReader(f))
    print("| map | size | lobe | width | real | stated (check) | model | real/model | old model | real/old |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    worst = {"check": 0.0, "model": 0.0, "old": 0.0}
    over = 0
    for r in rows:
        real = float(r["real_max"])
        stated = float(r["stated_max"])
        model = float(r["expected_max"])
        old = old_model(r["lobe"], int(r["width"]))
        if real > 0.005:
            over += 1
        for key, v in (("check", stated), ("model", model), ("old", old)):
            if v > 0:
                worst[key] = max(worst[key], real / v)
        print(f"| {short(r['map'])} | {r['source_width']} | {r['lobe']} | {r['width']} | {100 * real:.3f}% | "
              f"{100 * stated:.3f}% | {100 * model:.3f}% | {real / model if model else 0:.2f} | "
              f"{100 * old:.3f}% | {real / old if old else 0:.2f} |")
    print()
    print(f"{len(rows)} maps; over the 0.5% tolerance: {over}. Worst real/stated: check {worst['check']:.2f}, "
          f"model {worst['model']:.2f}, old model {worst['old']:.2f}.")


if __name__ == "__main__":
    main(sys.argv[1:])
