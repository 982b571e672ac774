#!/usr/bin/python3
"""POV-Ray's speed against accuracy on the five-sphere scene (issue 7's chart data).

    /usr/bin/python3 scripts/bench_povray.py --ibl build/cli/ibl --examples examples \
        --reference-dir DIR --out /tmp/povray_bench --csv docs/povray_bench.csv \
        [--counts 100 400 1600 6400] MAP...

For each map: `ibl export-pov` at 320x180 (DESIGN.md section 6 radiosity, the count varied),
POV-Ray renders the scene (`-D -A +FE`, one ray per pixel centre) and the scene with black
objects (the floor's ratio as the shadow catcher defines it), each timed. The floor of the
empty scene is one constant (an infinite plane under a distant sky), measured once from a small
render at count 10000. Errors against the brute-force path tracer's picture that
bench/render_bench.cpp writes beside its CSV (DIR/render_bench_<map stem>_reference.exr):
  diffuse_sphere_error, mirror_sphere_error: mean |L - L_ref| / L_ref of luminance over the
    sphere's pixels whose 3x3 neighbourhood is the same sphere (the mirror's away from the sun
    and from reflected neighbours, as in tests/reference/povray_scene.py);
  floor_ratio_error: mean |ratio - ratio_ref| over interior floor pixels, ratio_ref = reference
    / background (ours, bilinear at the pixel centre, as the reference's background).
Note: render_bench.cpp's reference keeps five_spheres.json's floor occlusion_distance of 2 m;
POV-Ray has none (its sky occlusion reaches to infinity), so the floor error has that floor.
One CSV row per render (columns: map, renderer, setting, seconds, diffuse_sphere_error,
mirror_sphere_error, floor_ratio_error); POV-Ray renders are cached (a rerun reuses them and
their recorded times).
"""
import argparse
import csv
import os
import sys

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "reference"))
import numpy as np  # noqa: E402
import povray_scene as ps  # noqa: E402

WIDTH, HEIGHT = 320, 180
DIFFUSE, MIRROR = 0, 4


def pixel_rel_error(test, ref, mask):
    a = ps.luminance(test)[mask]
    b = ps.luminance(ref)[mask]
    return float(np.mean(np.abs(a - b) / np.maximum(b, 1e-6)))


def write_csv(path, rows):
    tmp = path + ".tmp"
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=["map", "renderer", "setting", "seconds", "diffuse_sphere_error",
                                          "mirror_sphere_error", "floor_ratio_error"])
        w.writeheader()
        w.writerows(rows)
    os.replace(tmp, path)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--ibl", required=True)
    p.add_argument("--examples", required=True)
    p.add_argument("--reference-dir", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--csv", required=True)
    p.add_argument("--counts", type=int, nargs="+", default=[100, 400, 1600, 6400])
    p.add_argument("maps", nargs="+")
    args = p.parse_args()
    povray = ps.require_program("povray")
    out = os.path.abspath(args.out)
    cache = os.path.join(out, "cache")
    os.makedirs(out, exist_ok=True)
    rows = []
    for map_path in args.maps:
        stem = os.path.splitext(os.path.basename(map_path))[0]
        ref_path = os.path.join(args.reference_dir, f"render_bench_{stem}_reference.exr")
        ref = ps.read_exr(ref_path)
        d = os.path.join(out, stem)
        os.makedirs(d, exist_ok=True)
        scene = ps.five_spheres(args.examples, os.path.abspath(map_path), WIDTH, HEIGHT)
        empty = ps.five_spheres(args.examples, os.path.abspath(map_path), WIDTH, HEIGHT, samples=1,
                                jitter=False, objects=False)
        ps.write_json(os.path.join(d, "scene.json"), scene)
        ps.write_json(os.path.join(d, "empty_centre.json"), empty)
        background, _ = ps.render_ours(args.ibl, os.path.join(d, "empty_centre.json"), os.path.join(d, "background"))
        label, pos, dirs, t = ps.label_image(scene)

        # The empty scene's floor: one constant, from a small render at the reference count.
        small = ps.five_spheres(args.examples, os.path.abspath(map_path), 32, 18)
        ps.write_json(os.path.join(d, "small.json"), small)
        sun = ps.export_pov(args.ibl, os.path.join(d, "small.json"), os.path.join(d, "pov_small"))
        small_img, small_s, _ = ps.render_pov(povray, os.path.join(d, "pov_small", "scene_empty.pov"), 32, 18, cache)
        small_label = ps.label_image(small)[0]
        floor_constant = float(np.mean(ps.luminance(small_img)[small_label == ps.FLOOR]))
        print(f"{stem}: empty floor {floor_constant:.5f} (32x18 at count 10000, {small_s:.1f} s)")

        sun_dir = sun[0] if sun is not None else None
        m_diffuse = ps.eroded(label, DIFFUSE)
        m_mirror = ps.mirror_clean_mask(scene, label, pos, dirs, t, MIRROR, sun_dir)
        m_floor = ps.eroded(label, ps.FLOOR)
        ref_ratio = ps.luminance(ref) / np.maximum(ps.luminance(background), 1e-9)
        for count in args.counts:
            pd = os.path.join(d, f"pov_{count}")
            ps.export_pov(args.ibl, os.path.join(d, "scene.json"), pd, radiosity_count=count)
            img, s_with, c1 = ps.render_pov(povray, os.path.join(pd, "scene.pov"), WIDTH, HEIGHT, cache)
            occ, s_occ, c2 = ps.render_pov(povray, os.path.join(pd, "scene_occluders.pov"), WIDTH, HEIGHT, cache)
            ratio = ps.luminance(occ) / floor_constant
            floor_err = float(np.mean(np.abs(ratio - ref_ratio)[m_floor]))
            row = {"map": stem, "renderer": "povray", "setting": f"radiosity count {count}",
                   "seconds": f"{s_with + s_occ:.2f}",
                   "diffuse_sphere_error": f"{pixel_rel_error(img, ref, m_diffuse):.6f}",
                   "mirror_sphere_error": f"{pixel_rel_error(img, ref, m_mirror):.6f}",
                   "floor_ratio_error": f"{floor_err:.6f}"}
            rows.append(row)
            write_csv(args.csv, rows)  # after every row: an interrupted run keeps what it measured
            print(f"  count {count:>5}: {s_with:.1f} s + occluders {s_occ:.1f} s"
                  f"{' (cached)' if c1 and c2 else ''}; diffuse {100 * float(row['diffuse_sphere_error']):.2f}%, "
                  f"mirror {100 * float(row['mirror_sphere_error']):.2f}%, floor ratio {floor_err:.4f}", flush=True)
    write_csv(args.csv, rows)
    print(f"wrote {args.csv}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
