#!/usr/bin/env bash
# Builds the libFuzzer harnesses (tests/fuzz) in build-fuzz/ if needed and runs each for a
# while on its seed corpus.
#   scripts/fuzz.sh SECONDS [HARNESS...]   each harness (default: all) for SECONDS
#   scripts/fuzz.sh 0 [HARNESS...]         only build them (libFuzzer takes 0 as "no limit")
# Harnesses: load_image scene_file obj c_api. Before fuzzing, each replays the inputs under
# tests/fuzz/regressions/<harness>/ (bugs found before: they must stay fixed).
# Exits non-zero if any harness crashed, leaked, ran out of memory or timed out; the input that
# did is saved under build-fuzz/fuzz/run-<time>/<harness>/ (printed), the log beside it.
# Environment:
#   IBL_FUZZ_JOBS=N        build parallelism (default: nproc)
#   IBL_FUZZ_KEEP_GOING=1  fuzz on past a crash (libFuzzer's fork mode), to find more than one
#   IBL_FUZZ_NICE=N        run the fuzzers under nice -n N (default 0)
#   IBL_FUZZ_BUILD=0       run the harnesses as last built (while the tree does not compile)
#   IBL_FUZZ_LEAK_REPLAY=0 skip the slow leak-checked replay of load_image's and c_api's corpus
#                          (CI's smoke run: 1-9 s an input with full unwinding; the unit tests
#                          under AddressSanitizer check our leaks there)
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ $# -lt 1 || ! "$1" =~ ^[0-9]+$ ]]; then
  echo "usage: scripts/fuzz.sh SECONDS [load_image|scene_file|obj|c_api ...]" >&2
  exit 2
fi
seconds=$1
shift
all=(load_image scene_file obj c_api)
harnesses=("${@:-${all[@]}}")
for h in "${harnesses[@]}"; do
  [[ " ${all[*]} " == *" $h "* ]] || { echo "unknown harness: $h" >&2; exit 2; }
done
build=build-fuzz
out=$build/fuzz

# Debian's clang; libFuzzer and the sanitizers come with it (scripts/install-deps.sh installs it).
for tool in clang clang++; do
  command -v "$tool" >/dev/null || { echo "$tool not found: apt-get install -y clang" >&2; exit 2; }
done
cmake_args=(-DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DIBL_FUZZ=ON
            -DIBL_BUILD_TESTS=OFF -DIBL_BUILD_BENCHMARKS=OFF
            # -O2 for speed, -g for the stacks, and no -DNDEBUG: assertions are checks too.
            -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g"
            "-DCMAKE_C_FLAGS_RELWITHDEBINFO=-O2 -g")
command -v ninja >/dev/null && cmake_args+=(-G Ninja)
# As scripts/test.sh: ccache hits wherever the checkout lies.
if command -v ccache >/dev/null; then
  export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=1
  cmake_args+=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
# A folder configured by another generator cannot be reconfigured with this one: configure
# once, then only build (cmake reruns itself when a CMakeLists.txt changes).
if [[ ! -f $build/CMakeCache.txt ]]; then
  cmake -S . -B "$build" "${cmake_args[@]}"
fi
targets=()
for h in "${harnesses[@]}"; do targets+=(--target "fuzz_$h"); done
if [[ ${IBL_FUZZ_BUILD:-1} != 0 ]]; then
  cmake --build "$build" -j "${IBL_FUZZ_JOBS:-$(nproc)}" "${targets[@]}"
fi
if [[ $seconds -eq 0 ]]; then
  echo "built: ${harnesses[*]} in $build/tests/fuzz/"
  exit 0
fi

# Symbolized stacks; a UBSan report is fatal (the build also says -fno-sanitize-recover) and
# comes with its stack; leaks are checked after each input (libFuzzer's default with ASan).
export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:symbolize=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
# Leaks in the libraries under ours (OpenImageIO), each named in the file; ours still fail.
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/tests/fuzz/lsan.supp:print_suppressions=0}
nice_cmd=(nice -n "${IBL_FUZZ_NICE:-0}")

# Per harness: how long one input may be (the seeds are at most a few KB; a map for the C ABI
# is kept to a few KB so its run stays bounded) and its dictionary, if any.
declare -A max_len=([load_image]=16384 [scene_file]=8192 [obj]=8192 [c_api]=4096)
# Harnesses that reach OpenImageIO's PNG reader, whose leak (tests/fuzz/lsan.supp) shows in
# a fast-unwound stack only as operator new under std::string, so its suppression cannot match
# while fuzzing: they fuzz without the leak check, then replay their whole corpus with it and
# full (slow) unwinding, where the suppression matches and a leak of ours still fails.
declare -A leak_replay=([load_image]=1 [c_api]=1)
# The inputs go to a RAM folder of this run (fuzz_support.cpp), removed at the end even where
# a crashed or killed fuzzer could not remove its own.
export IBL_FUZZ_TMP
IBL_FUZZ_TMP=$(mktemp -d "${TMPDIR:-/dev/shm}/ibl-fuzz-run.XXXXXX" 2>/dev/null || mktemp -d)
trap 'rm -rf "$IBL_FUZZ_TMP"' EXIT
# A folder per run, so an old run's crash neither fails this one nor is overwritten by it.
run=$out/run-$(date +%Y%m%d-%H%M%S)
failed=()
for h in "${harnesses[@]}"; do
  bin=$build/tests/fuzz/fuzz_$h
  seeds=tests/fuzz/corpus/$h
  regressions=tests/fuzz/regressions/$h
  crashes=$run/$h
  # New inputs go to a corpus under the build folder (the first folder given); the source tree's
  # seeds are only read.
  work=$out/corpus/$h
  mkdir -p "$crashes" "$work"
  log=$run/$h.log
  # -timeout: 25 s per input. Under the fuzzer's instrumentation and AddressSanitizer an input
  # runs 20-30 times slower than in a release build: the slowest c_api inputs (a sun fit on a
  # 16 x 8 map with 1e17 values) take 6 s here against 0.24 s in `ibl analyze`. A real hang
  # still ends as a timeout- artifact, which fails the run; a slow-unit- report does not.
  flags=(-rss_limit_mb=2048 -timeout=25 "-max_len=${max_len[$h]}" -print_final_stats=1
         "-artifact_prefix=$crashes/")
  [[ -f tests/fuzz/dict/$h.dict ]] && flags+=("-dict=tests/fuzz/dict/$h.dict")

  if [[ -d $regressions ]] && compgen -G "$regressions/*" >/dev/null; then
    echo "== $h: replaying $regressions"
    if ! "${nice_cmd[@]}" "$bin" "${flags[@]}" "$regressions"/* >"$run/$h.regressions.log" 2>&1; then
      echo "FAIL $h: a saved regression input fails again; see $run/$h.regressions.log" >&2
      failed+=("$h(regression)")
    fi
  fi

  echo "== $h: fuzzing for $seconds s; crashes go to $crashes/, the log to $log"
  mode=()
  [[ ${IBL_FUZZ_KEEP_GOING:-0} == 1 ]] && mode=(-fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1)
  # Off in libFuzzer (after each input) and in LeakSanitizer (at exit, where it would report
  # the suppressed leak and fork mode would count a crash).
  asan=$ASAN_OPTIONS
  [[ -n ${leak_replay[$h]:-} ]] && mode+=(-detect_leaks=0) && asan=$asan:detect_leaks=0
  status=0
  ASAN_OPTIONS=$asan "${nice_cmd[@]}" "$bin" "${flags[@]}" "${mode[@]}" -max_total_time="$seconds" \
    "$work" "$seeds" >"$log" 2>&1 || status=$?
  if [[ -n ${leak_replay[$h]:-} && ${IBL_FUZZ_LEAK_REPLAY:-1} != 0 ]]; then
    echo "   $h: replaying the corpus with the leak check"
    # Full unwinding on every allocation makes each input several times slower again: the
    # replay's timeout is 120 s (a hang is the fuzzing's 25 s timeout above to find).
    ASAN_OPTIONS=$ASAN_OPTIONS:fast_unwind_on_malloc=0 "${nice_cmd[@]}" "$bin" "${flags[@]}" \
      -timeout=120 -detect_leaks=1 -runs=0 "$work" "$seeds" >"$run/$h.leaks.log" 2>&1 || status=$?
    grep -q "LeakSanitizer" "$run/$h.leaks.log" && echo "   $h: leak: see $run/$h.leaks.log" >&2
  fi
  # libFuzzer's last status line ("#RUNS ... exec/s: RATE"), which fork mode prints too.
  last=$(grep -E '^#[0-9]+' "$log" | tail -n 1 || true)
  runs=$(sed -E 's/^#([0-9]+).*/\1/' <<<"$last")
  rate=$(sed -nE 's/.*exec\/s:? ([0-9]+).*/\1/p' <<<"$last")
  echo "   $h: ${runs:-?} runs, ${rate:-?} exec/s, exit $status"
  for slow in "$crashes"/slow-unit-*; do
    [[ -e $slow ]] && echo "   $h: slow input (reported, not a failure): $slow"
  done
  if [[ $status -ne 0 ]] || [[ -n $(find "$crashes" -type f ! -name 'slow-unit-*' -print -quit) ]]; then
    echo "FAIL $h: see $log and the inputs in $crashes/" >&2
    grep -m 3 -E "ERROR: |runtime error|ibl fuzz property broken|SUMMARY" "$log" >&2 || true
    failed+=("$h")
  fi
done
if [[ ${#failed[@]} -gt 0 ]]; then
  echo "fuzzing failed: ${failed[*]}" >&2
  exit 1
fi
echo "fuzzing passed: ${harnesses[*]} for $seconds s each"
