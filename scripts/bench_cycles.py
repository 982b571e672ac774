#!/usr/bin/python3
"""Speed against accuracy of Blender Cycles on the five-sphere scene, for the render chart.

    /usr/bin/python3 scripts/bench_cycles.py --ibl build-cyc/cli/ibl \
        --bench-csv /tmp/yours/render_bench.csv [--samples 1,4,16,64,256,1024] [--out docs/cycles_bench.csv]

Needs the brute-force references that `bench/ibl_bench_render BENCH.csv examples MAP...` writes
beside its CSV (<stem>_<map>_reference.exr, 320x180, 1024 paths per pixel, 3 bounces). For
sunrise.exr and studio.exr, renders examples/five_spheres.json at 320x180 in Cycles at each
sample count (seed 1; `ibl export-blender`, cached under --cache by a hash of the script, map
and arguments) and measures against the reference, on interior pixels (masks from the scene
geometry, eroded by one pixel):
  sphere_mean_rel_error   mean |L - L_ref| / L_ref of luminance over the five spheres' pixels
  diffuse_sphere_error    the same over the diffuse sphere, mirror_sphere_error the mirror
  satin/glossy/polished_sphere_error  the same over the Phong 8, 32 and 256 spheres (last
                          columns, so that readers of the first ones are unchanged)
  floor_ratio_error       mean |ratio - ratio_ref| over the floor within 1.5 m of a sphere;
                          Cycles' ratio is its Shadow Catcher pass, the reference's is its
                          render over the empty scene's (the background)
`seconds` is Cycles' own render time (scene sync, the world's importance map and the
samples; not Blender's start-up); total_seconds the Blender process. The tracer's rows
(renderer ibl) are `ibl render` runs of the same scene at 1, 4, 16 samples and 4 and 16 with secondary
rays, timed as the whole process (map load, sun split, prefiltering, render). The reference keeps the scene's floor occlusion_distance of 2 m;
Cycles has no such cut-off and its catcher adds the light the spheres reflect onto the floor
(ratio above the reference's near the spheres): its floor error has a floor of its own.
"""
import argparse
import csv
import os
import sys

sys.dont_write_bytecode = True
HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests", "reference", "cycles"))
import numpy as np  # noqa: E402

import cycles_common as cc  # noqa: E402

WIDTH, HEIGHT = 320, 180
SPHERES = ("diffuse", "satin", "glossy", "polished", "mirror")


def measure(img, ratio, ref, ref_ratio, masks):
    def pix(mask):
        lg, lr = cc.luminance(img)[mask], cc.luminance(ref)[mask]
        return float(np.mean(np.abs(lg - lr) / lr))
    spheres = np.zeros_like(masks["diffuse"])
    for n in SPHERES:
        spheres |= masks[n]
    floor = float(np.mean(np.abs(ratio[masks["floor"]] - ref_ratio[masks["floor"]])))
    return (pix(spheres), pix(masks["diffuse"]), pix(masks["mirror"]), floor,
            pix(masks["satin"]), pix(masks["glossy"]), pix(masks["polished"]))


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--ibl", required=True)
    p.add_argument("--bench-csv", required=True, help="the CSV bench/ibl_bench_render wrote (references beside it)")
    p.add_argument("--examples", default=os.path.join(HERE, "..", "examples"))
    p.add_argument("--samples", default="1,4,16,64,256,1024")
    p.add_argument("--maps", default="sunrise,studio")
    p.add_argument("--work", default=None, help="scratch folder (default: beside the bench CSV)")
    p.add_argument("--out", default=os.path.join(HERE, "..", "docs", "cycles_bench.csv"))
    args = p.parse_args()
    blender = cc.require_program("blender")
    stem = os.path.splitext(os.path.abspath(args.bench_csv))[0]
    work = os.path.abspath(args.work or stem + "_cycles")
    os.makedirs(work, exist_ok=True)
    rows = []
    for name in args.maps.split(","):
        map_path = os.path.join(cc.MAPS_DIR, name + ".exr")
        ref_path = f"{stem}_{name}_reference.exr"
        if not os.path.exists(ref_path):
            sys.exit(f"{ref_path} is missing: run bench/ibl_bench_render {args.bench_csv} examples {map_path}")
        scene_path = os.path.join(work, f"{name}.json")
        scene = cc.make_scene(args.examples, map_path, WIDTH, HEIGHT, scene_path)
        empty_path = os.path.join(work, f"{name}_empty.json")
        empty_scene = cc.make_scene(args.examples, map_path, WIDTH, HEIGHT, empty_path, objects=False)
        empty_scene["floor"]["enabled"] = False
        cc.json.dump(empty_scene, open(empty_path, "w"))
        background, _ = cc.ibl_render(args.ibl, empty_path, os.path.join(work, f"{name}_background"))
        ref = cc.rgb_of(cc.read_exr(ref_path))
        ref_ratio = ref / np.maximum(background, 1e-30)
        masks = cc.region_masks(scene)
        for spp, secondary in ((1, False), (4, False), (16, False), (4, True), (16, True)):
            label = f"{spp} samples" + (" + secondary rays" if secondary else "")
            path = os.path.join(work, f"{name}_ours_{spp}{'_secondary' if secondary else ''}.json")
            cc.make_scene(args.examples, map_path, WIDTH, HEIGHT, path, samples=spp, secondary=secondary)
            img, wall = cc.ibl_render(args.ibl, path, path[:-5])
            e = measure(img, img / np.maximum(background, 1e-30), ref, ref_ratio, masks)
            rows.append([name, "ibl", label, wall, wall] + list(e))
            print(f"{name} ibl {label}: {wall:.2f} s, spheres {100 * e[0]:.2f}%, "
                  f"diffuse {100 * e[1]:.2f}%, mirror {100 * e[2]:.2f}%, floor {e[3]:.4f}", flush=True)
        for spp in [int(s) for s in args.samples.split(",")]:
            script = os.path.join(work, f"{name}_{spp}.py")
            cc.export_script(args.ibl, scene_path, script, spp, WIDTH, HEIGHT)
            path, wall, secs, hit = cc.cycles_render(blender, script, os.path.join(work, "cache"))
            if hit:  # the cache keeps the times of the run that made it
                meta = cc.json.load(open(path[:-4] + ".json"))
                wall, secs = meta["wall_seconds"], meta["render_seconds"]
            ch = cc.read_exr(path)
            e = measure(cc.rgb_of(ch, "Combined"), cc.rgb_of(ch, "Shadow Catcher"), ref, ref_ratio, masks)
            rows.append([name, "cycles", f"{spp} samples", secs, wall] + list(e))
            print(f"{name} cycles {spp} spp: {secs:.2f} s render ({wall:.1f} s total), spheres {100 * e[0]:.2f}%, "
                  f"diffuse {100 * e[1]:.2f}%, mirror {100 * e[2]:.2f}%, floor {e[3]:.4f}", flush=True)
    with open(args.out, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["map", "renderer", "setting", "seconds", "total_seconds", "sphere_mean_rel_error",
                    "diffuse_sphere_error", "mirror_sphere_error", "floor_ratio_error",
                    "satin_sphere_error", "glossy_sphere_error", "polished_sphere_error"])
        for r in rows:
            w.writerow(r[:3] + [f"{r[3]:.3f}", f"{r[4]:.3f}"] + [f"{x:.6f}" for x in r[5:]])
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
