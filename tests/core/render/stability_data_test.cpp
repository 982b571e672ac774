// SH ringing on a sunny map, and what the sun split does about it (DESIGN.md section 4; the
// numbers are in docs/stability.md): SH9 irradiance of sunrise.exr goes negative and errs by
// several percent of the peak; SH9 of the residual plus the sun's disk in closed form stays
// within 1%.
#include <gtest/gtest.h>

#include <cmath>

#include "blender_data.h"
#include "prefilter/exact.h"
#include "light/hybrid.h"
#include "ibl/image_io.h"
#include "ibl/prefilter.h"
#include "ibl/sun.h"

namespace ibl {
namespace {

TEST(StabilityData, SunSplitRemovesShRinging) {
  const EnvMap map = test::load_blender_data("sunrise");
  const SunAnalysis a = analyze_sun(map);
  ASSERT_TRUE(a.has_sun);
  PrefilterSettings ps;
  ps.method = Method::kSh;
  ps.sh_bands = 2;   // SH9
  ps.max_spots = 0;  // no spot split: plain SH
  ps.verify = false;
  ps.width = 64;
  const EnvMap sh9 = prefilter(map, {Lobe::diffuse()}, ps)[0].map;
  const EnvMap sh9_residual = prefilter(a.residual, {Lobe::diffuse()}, ps)[0].map;
  const int n = 200;
  std::vector<Vec3> dirs;
  std::vector<double> exact;
  double peak = 0;
  for (int i = 0; i < n; ++i) {  // a Fibonacci sphere
    const double z = 1 - (2 * i + 1.0) / n, r = std::sqrt(1 - z * z), phi = i * 2.399963229728653;
    dirs.emplace_back(r * std::cos(phi), r * std::sin(phi), z);
    exact.push_back(luminance(convolve_exact_at(map, Lobe::diffuse(), dirs.back())));
    peak = std::max(peak, exact.back());
  }
  double plain_max = 0, split_max = 0, lowest = 1e30;
  for (int i = 0; i < n; ++i) {
    const double plain = luminance(sh9.lookup(dirs[i]));
    const double split = luminance(sh9_residual.lookup(dirs[i])) + luminance(disk_irradiance(a.sun, dirs[i])) / kPi;
    lowest = std::min(lowest, plain);
    plain_max = std::max(plain_max, std::abs(plain - exact[i]) / peak);
    split_max = std::max(split_max, std::abs(split - exact[i]) / peak);
  }
  std::printf("sunrise SH9: max error %.2f%% of the peak, lowest value %.4f; split: %.3f%%\n",
              100 * plain_max, lowest, 100 * split_max);
  EXPECT_GT(plain_max, 0.05);  // the ringing is real (7.2% measured at 400 directions)
  EXPECT_LT(lowest, 0.0);      // and goes negative on the far side
  EXPECT_LT(split_max, 0.01);  // split first, then fit
}

}  // namespace
}  // namespace ibl
