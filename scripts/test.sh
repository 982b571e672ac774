#!/usr/bin/env bash
# Builds and runs the whole test suite.
#   scripts/test.sh              Release build in build/, every test (Blender and POV-Ray too)
#   scripts/test.sh --quick      skip the tests that render with Blender or POV-Ray
#   scripts/test.sh --sanitize   AddressSanitizer + UBSan build in build-sanitize/, unit and CLI tests
set -euo pipefail
cd "$(dirname "$0")/.."
build=build
cmake_args=()
ctest_args=(--output-on-failure)
for arg in "$@"; do
  case "$arg" in
    --quick) ctest_args+=(-LE "blender|povray") ;;
    --sanitize)
      build=build-sanitize
      # The benchmarks are built (and so kept compiling) by the Release pass only.
      cmake_args+=(-DIBL_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo -DIBL_BUILD_BENCHMARKS=OFF)
      ctest_args+=(-L "unit|cli")
      export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
      export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
      ;;
    *) echo "unknown option: $arg" >&2; exit 2 ;;
  esac
done
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
# ccache (scripts/install-deps.sh) keeps compiled objects between runs, CI's included; it
# hashes the preprocessed source and the flags, so a stale object is never reused. The base
# folder makes hits independent of where the checkout lies.
if command -v ccache >/dev/null; then
  export CCACHE_BASEDIR="$PWD"
  # -g (the sanitizer build) would otherwise put the build folder into every hash, and CI
  # builds each run in a fresh clone elsewhere: no hit, 25 minutes of compiling on 2 cores.
  export CCACHE_NOHASHDIR=1
  cmake_args+=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
cmake -S . -B "$build" "${generator[@]}" "${cmake_args[@]}"
cmake --build "$build" -j "$(nproc)"
ctest --test-dir "$build" -j "$(nproc)" "${ctest_args[@]}"
