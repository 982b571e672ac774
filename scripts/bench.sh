#!/usr/bin/env bash
# Measures, and charts, speed against accuracy:
#  - every prefilter method and setting on the eight blender-data panoramas:
#    docs/prefilter_bench.csv, docs/prefilter_chart.png (20-40 minutes on 2 cores);
#    docs/prefilter_ggx_bench.csv, the GGX chain's panel of that chart (about 8 minutes);
#  - the tracer on the five-sphere scene against the brute-force path tracer, with the
#    built-in sky, sunrise.exr and studio.exr: docs/render_bench.csv, docs/render_chart.png
#    (about 5 minutes);
#  - where methods fail: docs/stability.md (about 15 minutes, most of it the always-exact row);
#  - Cycles (1-1024 samples) and POV-Ray (radiosity counts 100-1600) on the same scene against
#    the same reference: docs/cycles_bench.csv, docs/povray_bench.csv, docs/reference_chart.png
#    (about 40 minutes);
#  - `ibl prefilter` as whole processes, with and without the check, on the eight maps and on
#    sunrise.exr from 1k to 16k (made once into the cache by scripts/make_large_map.py), with
#    peak memory: docs/process_bench.csv, docs/process_chart.png (about 3 minutes, 2 GB of
#    large maps in the cache); the same on the eight maps for the cubic reader:
#    docs/process_bench_cubic.csv (about a minute);
#  - the split sum's own error by n.v against the full GGX integral of the map, on the eight
#    maps and the six residuals: docs/splitsum_error.csv, docs/splitsum_residual_error.csv and
#    their charts (about 15 minutes);
#  - how wide a map must be for bilinear and for Blender's Cubic: docs/interpolation_bench.csv
#    (about 5 minutes);
#  - the addon's Prefilter button in headless Blender (the newest bpy environment of
#    scripts/install-deps.sh): docs/addon_prefilter_bench.json (about a minute).
# Existing results are kept unless --force.
set -euo pipefail
cd "$(dirname "$0")/.."
force=0
[ "${1:-}" = "--force" ] && force=1
maps=/usr/share/blender/datafiles/studiolights/world
[ -d "$maps" ] || { echo "no $maps: install blender-data (scripts/install-deps.sh)" >&2; exit 1; }
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
cmake -S . -B build "${generator[@]}" >/dev/null
cmake --build build -j "$(nproc)" --target ibl ibl_c addon_zip ibl_bench_prefilter ibl_microbench ibl_bench_render ibl_bench_stability
csv=docs/prefilter_bench.csv
if [ -e "$csv" ] && [ $force -eq 0 ]; then
  echo "$csv exists: charting it (use --force to measure again)"
else
  rm -f "$csv.new"
  ./build/bench/ibl_bench_prefilter "$csv.new" "$maps"/*.exr
  mv "$csv.new" "$csv"
fi
ggx_csv=docs/prefilter_ggx_bench.csv
if [ -e "$ggx_csv" ] && [ $force -eq 0 ]; then
  echo "$ggx_csv exists: charting it (use --force to measure again)"
else
  rm -f "$ggx_csv.new"
  ./build/bench/ibl_bench_prefilter --ggx "$ggx_csv.new" "$maps"/*.exr
  mv "$ggx_csv.new" "$ggx_csv"
fi
/usr/bin/python3 scripts/chart_prefilter.py "$csv" docs/prefilter_chart.png "$ggx_csv"
./build/bench/ibl_microbench --benchmark_min_time=0.5 | tee docs/microbench.txt
render_csv=docs/render_bench.csv
if [ -e "$render_csv" ] && [ $force -eq 0 ]; then
  echo "$render_csv exists: charting it (use --force to measure again)"
else
  mkdir -p build/bench/render
  ./build/bench/ibl_bench_render build/bench/render/render_bench.csv examples builtin:sky \
      "$maps"/sunrise.exr "$maps"/studio.exr
  cp build/bench/render/render_bench.csv "$render_csv"
fi
/usr/bin/python3 scripts/chart_render.py "$render_csv" docs/render_chart.png
if [ ! -e docs/stability.md ] || [ $force -eq 1 ]; then
  ./build/bench/ibl_bench_stability docs/stability.md examples "$maps"/sunrise.exr
fi
if [ ! -e docs/cycles_bench.csv ] || [ ! -e docs/povray_bench.csv ] || [ $force -eq 1 ]; then
  [ -e build/bench/render/render_bench.csv ] || ./build/bench/ibl_bench_render build/bench/render/render_bench.csv \
      examples builtin:sky "$maps"/sunrise.exr "$maps"/studio.exr
  /usr/bin/python3 scripts/bench_cycles.py --ibl build/cli/ibl --bench-csv build/bench/render/render_bench.csv \
      --out docs/cycles_bench.csv
  /usr/bin/python3 scripts/bench_povray.py --ibl build/cli/ibl --examples examples \
      --reference-dir build/bench/render --out build/bench/povray --csv docs/povray_bench.csv \
      "$maps"/sunrise.exr "$maps"/studio.exr --counts 100 400 1600
fi
/usr/bin/python3 scripts/chart_references.py docs/cycles_bench.csv docs/povray_bench.csv docs/reference_chart.png
if [ ! -e docs/process_bench.csv ] || [ $force -eq 1 ]; then
  /usr/bin/python3 scripts/process_bench.py --ibl build/cli/ibl --out docs/process_bench.csv \
      --chart docs/process_chart.png
fi
if [ ! -e docs/process_bench_cubic.csv ] || [ $force -eq 1 ]; then
  # the same on the eight maps, made for the cubic reader (the addon's)
  /usr/bin/python3 scripts/process_bench.py --ibl build/cli/ibl --out docs/process_bench_cubic.csv \
      --reader cubic --sizes 1024
fi
if [ ! -e docs/splitsum_error.csv ] || [ $force -eq 1 ]; then
  # the split sum's own error by n.v against the full GGX integral, on the eight maps and on
  # the residuals of the six with a sun (`ibl analyze`), about 15 minutes
  cmake --build build --target ibl_bench_splitsum >/dev/null
  mkdir -p build/bench/residual
  build/bench/ibl_bench_splitsum build/bench/splitsum_pairs.csv --pairs 16 "$maps"/*.exr
  /usr/bin/python3 scripts/splitsum_table.py build/bench/splitsum_pairs.csv docs/splitsum_error.csv docs/splitsum_chart.png
  residuals=()
  for m in "$maps"/*.exr; do
    name=$(basename "$m" .exr)
    build/cli/ibl analyze "$m" -o "build/bench/residual/$name" --force >/dev/null 2>&1 || true
    if [ -e "build/bench/residual/$name/residual.exr" ]; then
      ln -sf "$PWD/build/bench/residual/$name/residual.exr" "build/bench/residual/${name}_residual.exr"
      residuals+=("build/bench/residual/${name}_residual.exr")
    fi
  done
  build/bench/ibl_bench_splitsum build/bench/splitsum_residual_pairs.csv --pairs 16 "${residuals[@]}"
  /usr/bin/python3 scripts/splitsum_table.py build/bench/splitsum_residual_pairs.csv docs/splitsum_residual_error.csv \
      docs/splitsum_residual_chart.png
fi
if [ ! -e docs/interpolation_bench.csv ] || [ $force -eq 1 ]; then
  /usr/bin/python3 scripts/interpolation_bench.py --ibl build/cli/ibl "$maps"/sunrise.exr \
      --out docs/interpolation_bench.csv
fi
if [ ! -e docs/addon_prefilter_bench.json ] || [ $force -eq 1 ]; then
  cache="${IBL_CACHE_DIR:-${XDG_CACHE_HOME:-$HOME/.cache}/prefiltered-ibl}"
  version=$(awk '$2 == "pypi" {v = $1} END {print v}' scripts/blender-versions.txt)
  home=$(mktemp -d)
  BLENDER_USER_CONFIG="$home/config" BLENDER_USER_SCRIPTS="$home/scripts" BLENDER_USER_EXTENSIONS="$home/extensions" \
    "$cache/bpy-$version/bin/python" tests/addon/bpy_run.py - scripts/addon_prefilter_bench.py -- \
      build/prefiltered_ibl.zip "$maps"/sunrise.exr docs/addon_prefilter_bench.json 3
  rm -rf "$home"
fi
