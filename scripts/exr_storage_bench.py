#!/usr/bin/env python3
"""How to store prefiltered maps: OpenImageIO's EXR writer timed per compression and pixel
type, with the file size and the largest error read back as a fraction of the map's peak.

  /usr/bin/python3 scripts/exr_storage_bench.py OUT.csv MAP.exr...

Variants: every float bit (zip, piz, none), float rounded to 13 mantissa bits (what
map_storage.h does at the default tolerance; piz, zip), half (zip, piz) and the lossy
DWAA. Each time is the best of three writes to /dev/shm with two threads."""
import csv, os, sys, time

import numpy as np
import OpenImageIO as oiio


def rounded(px, bits):
    """px (float32) rounded to `bits` mantissa bits, as core/src/io/map_storage.cpp does."""
    u = px.view(np.uint32).copy()
    drop = 23 - bits
    r = (u + np.uint32(1 << (drop - 1))) & np.uint32(~((1 << drop) - 1) & 0xFFFFFFFF)
    return r.view(np.float32)


VARIANTS = [("float", None, "zip"), ("float", None, "piz"), ("float", None, "none"),
            ("float", 13, "piz"), ("float", 13, "zip"), ("half", None, "zip"),
            ("half", None, "piz"), ("float", None, "dwaa")]


def main():
    out_csv, maps = sys.argv[1], sys.argv[2:]
    oiio.attribute("exr_threads", 2)
    rows = []
    for path in maps:
        inp = oiio.ImageInput.open(path)
        if inp is None:
            sys.exit(f"{path}: {oiio.geterror()}")
        px = np.ascontiguousarray(inp.read_image(oiio.FLOAT)[:, :, :3])
        inp.close()
        h, w = px.shape[:2]
        peak = float(px.max())
        for typ, bits, comp in VARIANTS:
            data = rounded(px, bits) if bits else px
            tmp = "/dev/shm/exr_storage_bench.exr"
            write = read = 1e9
            for _ in range(3):
                spec = oiio.ImageSpec(w, h, 3, oiio.FLOAT if typ == "float" else oiio.HALF)
                spec.attribute("compression", comp)
                t = time.perf_counter()
                o = oiio.ImageOutput.create(tmp)
                o.open(tmp, spec)
                o.write_image(data)
                o.close()
                write = min(write, time.perf_counter() - t)
                t = time.perf_counter()
                i = oiio.ImageInput.open(tmp)
                back = i.read_image(oiio.FLOAT)[:, :, :3]
                i.close()
                read = min(read, time.perf_counter() - t)
            size = os.path.getsize(tmp)
            os.remove(tmp)
            rows.append({"map": path, "width": w, "height": h,
                         "variant": f"{typ}{'' if bits is None else f' {bits} bits'} {comp}",
                         "write_ms": round(write * 1e3, 1), "read_ms": round(read * 1e3, 1),
                         "bytes": size, "max_error_of_peak": float(np.max(np.abs(back - px))) / peak})
            print(",".join(str(v) for v in rows[-1].values()), flush=True)
    with open(out_csv, "w", newline="") as f:
        wr = csv.DictWriter(f, fieldnames=list(rows[0]))
        wr.writeheader()
        wr.writerows(rows)


if __name__ == "__main__":
    main()
