// Google Benchmark timings of the hot loops on the built-in sky (1024 x 512).
#include <benchmark/benchmark.h>

#include "prefilter/exact.h"
#include "ibl/prefilter.h"
#include "ibl/sky.h"
#include "ibl/stats.h"

namespace {

const ibl::EnvMap& sky() {
  static const ibl::EnvMap m = ibl::make_sky(1024, 512);
  return m;
}

void BM_Stats(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(ibl::compute_stats(sky()));
}
BENCHMARK(BM_Stats)->Unit(benchmark::kMillisecond);

void BM_AutoDiffuse(benchmark::State& state) {
  ibl::PrefilterSettings s;
  s.verify = false;
  s.tolerance = 0.01;
  for (auto _ : state) benchmark::DoNotOptimize(ibl::prefilter(sky(), {ibl::Lobe::diffuse()}, s));
}
BENCHMARK(BM_AutoDiffuse)->Unit(benchmark::kMillisecond);

void BM_AutoChain(benchmark::State& state) {
  ibl::PrefilterSettings s;
  s.verify = false;
  s.tolerance = 0.01;
  std::vector<ibl::Lobe> chain;
  for (double n : {2.0, 6.35, 20.2, 64.0, 203.0, 645.0, 2048.0}) chain.push_back(ibl::Lobe::phong(n));
  for (auto _ : state) benchmark::DoNotOptimize(ibl::prefilter(sky(), chain, s));
}
BENCHMARK(BM_AutoChain)->Unit(benchmark::kMillisecond);

void BM_ExactDiffuse128(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(ibl::convolve_exact(sky(), ibl::Lobe::diffuse(), 128, 64));
}
BENCHMARK(BM_ExactDiffuse128)->Unit(benchmark::kMillisecond);

}  // namespace
