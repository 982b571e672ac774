// Google Benchmark timings of the hot loops on the built-in sky (1024 x 512).
#include <benchmark/benchmark.h>

#include <random>

#include "prefilter/exact.h"
#include "prefilter/readback_model.h"
#include "prefilter/spots.h"
#include "prefilter/sh.h"
#include "prefilter/zonal.h"
#include "ibl/prefilter.h"
#include "ibl/sky.h"
#include "ibl/stats.h"

namespace {

// Coefficients uniform in [-1, 1) per channel up to `band` (a smooth test map when rendered).
ibl::ShCoeffs random_coeffs(int band, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ibl::ShCoeffs c(band);
  for (auto& v : c.c) v = ibl::ShRgb(u(rng), u(rng), u(rng));
  return c;
}

const ibl::EnvMap& sh_source() {
  static const ibl::EnvMap m = ibl::sh_render(random_coeffs(8, 1), 1024, 512);
  return m;
}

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

// The error model's prediction for one lobe at one width (auto tries a few widths per lobe):
// the sky's split spots as clusters, each read back as a point on the output grid.
void BM_ReadbackModel(benchmark::State& state) {
  static const ibl::SpotSplit split = ibl::split_spots(sky(), ibl::default_spot_cap(sky()));
  static const ibl::ReadbackModel model = ibl::make_readback_model(split.residual, split);
  const ibl::Lobe lobe = state.range(0) == 1 ? ibl::Lobe::diffuse() : ibl::Lobe::phong(static_cast<double>(state.range(0)));
  for (auto _ : state) {
    model.cache.clear();  // the first ask of a width, as auto makes it
    benchmark::DoNotOptimize(ibl::predicted_readback_error(model, lobe, 512, -1.0));
  }
}
BENCHMARK(BM_ReadbackModel)->Arg(1)->Arg(64)->Arg(2048)->Unit(benchmark::kMicrosecond);

// One probe of the accuracy check: the exact luminance sum at a direction, for exponent
// arg / 100 (100: diffuse). kernel_power.h: the whole part of n by squaring, a fraction by
// the vectorised float power (with std::pow, n = 6.35 took 3.95 ms here against 0.56 ms for
// n = 6; now 1.28 ms).
void BM_ExactLuminanceAt(benchmark::State& state) {
  static const ibl::LuminanceTable table(sky());
  const double n = static_cast<double>(state.range(0)) / 100.0;
  const ibl::Lobe lobe = state.range(0) == 100 ? ibl::Lobe::diffuse() : ibl::Lobe::phong(n);
  const ibl::Vec3 dir = ibl::Vec3(0.3, -0.5, 0.6).normalized();
  for (auto _ : state) benchmark::DoNotOptimize(ibl::convolve_exact_luminance_at(table, lobe, dir));
}
BENCHMARK(BM_ExactLuminanceAt)->Arg(100)->Arg(200)->Arg(600)->Arg(635)->Arg(2000)->Arg(2020)->Arg(64000)->Arg(64500)->Unit(benchmark::kMicrosecond);

void BM_ExactDiffuse128(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(ibl::convolve_exact(sky(), ibl::Lobe::diffuse(), 128, 64));
}
BENCHMARK(BM_ExactDiffuse128)->Unit(benchmark::kMillisecond);

// SH projection of a 1024 x 512 map up to band L: the low bands of irradiance up to the
// high bands the prefilter uses for sharp Phong lobes (about 170).
void BM_ShProject(benchmark::State& state) {
  const int lmax = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(ibl::sh_project(sh_source(), lmax));
}
BENCHMARK(BM_ShProject)->Arg(2)->Arg(8)->Arg(16)->Arg(32)->Arg(64)->Arg(165)->Unit(benchmark::kMillisecond);

// SH rendering of band-8 irradiance to 128 x 64 (the diffuse map's size).
void BM_ShRenderIrradiance(benchmark::State& state) {
  const ibl::ShCoeffs c = random_coeffs(8, 1);
  const ibl::ShFilter f{ibl::irradiance_factors(8), ibl::ShWindow::kNone, 0.0};
  for (auto _ : state) benchmark::DoNotOptimize(ibl::sh_render(c, 128, 64, f));
}
BENCHMARK(BM_ShRenderIrradiance)->Unit(benchmark::kMillisecond);

// SH rendering at band 165 (a Phong lobe of n = 3000) to widths 512 to 2048.
void BM_ShRenderHighBand(benchmark::State& state) {
  const int w = static_cast<int>(state.range(0));
  const ibl::ShCoeffs c = random_coeffs(165, 2);
  const ibl::ShFilter f{ibl::phong_factors(3000.0, 165), ibl::ShWindow::kNone, 0.0};
  for (auto _ : state) benchmark::DoNotOptimize(ibl::sh_render(c, w, w / 2, f));
}
BENCHMARK(BM_ShRenderHighBand)->Arg(512)->Arg(1024)->Arg(2048)->Unit(benchmark::kMillisecond);

}  // namespace
