#!/usr/bin/env bash
# Measures, and charts, speed against accuracy:
#  - every prefilter method and setting on the eight blender-data panoramas:
#    docs/prefilter_bench.csv, docs/prefilter_chart.png (20-40 minutes on 2 cores);
#  - the tracer on the five-sphere scene against the brute-force path tracer, with the
#    built-in sky, sunrise.exr and studio.exr: docs/render_bench.csv, docs/render_chart.png
#    (about 5 minutes);
#  - where methods fail: docs/stability.md (about 15 minutes, most of it the always-exact row);
#  - Cycles (1-1024 samples) and POV-Ray (radiosity counts 100-1600) on the same scene against
#    the same reference: docs/cycles_bench.csv, docs/povray_bench.csv, docs/reference_chart.png
#    (about 40 minutes).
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
cmake --build build -j "$(nproc)" --target ibl_bench_prefilter ibl_microbench ibl_bench_render ibl_bench_stability
csv=docs/prefilter_bench.csv
if [ -e "$csv" ] && [ $force -eq 0 ]; then
  echo "$csv exists: charting it (use --force to measure again)"
else
  rm -f "$csv.new"
  ./build/bench/ibl_bench_prefilter "$csv.new" "$maps"/*.exr
  mv "$csv.new" "$csv"
fi
/usr/bin/python3 scripts/chart_prefilter.py "$csv" docs/prefilter_chart.png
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
