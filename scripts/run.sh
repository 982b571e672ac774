#!/usr/bin/env bash
# Set up and run: installs the dependencies, builds, and runs the main job: the five-sphere
# scene (examples/five_spheres.json) on the built-in sky, rendered by the standalone tracer to
# out/five_spheres.exr and out/five_spheres.png (the picture in the README), with its time.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
cmake -S . -B build "${generator[@]}"
cmake --build build -j "$(nproc)"
mkdir -p out
./build/cli/ibl info builtin:sky
./build/cli/ibl render examples/five_spheres.json -o out/five_spheres --width 640 --height 360 --force
