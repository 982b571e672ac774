#include "ibl/prefilter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "ibl/error.h"
#include "prefilter/exact.h"
#include "ibl/image_io.h"
#include "ibl/sky.h"

namespace ibl {
namespace {

EnvMap filled(int w, int h, const std::function<Rgb(const Vec3&)>& f) {
  EnvMap m(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) m.set(x, y, f(m.texel_direction(x, y)));
  return m;
}

const std::vector<Method> kMethods = {Method::kExact, Method::kPyramid, Method::kSh, Method::kSampled, Method::kAuto};

TEST(Prefilter, FurnaceEveryMethodExponentAndSize) {
  const Rgb c(0.5f, 1.0f, 2.0f);
  const EnvMap m = filled(128, 64, [&](const Vec3&) { return c; });
  std::vector<Lobe> lobes{Lobe::diffuse()};
  for (double n : {0.0, 1.0, 6.35, 64.0, 2048.0, 1e6}) lobes.push_back(Lobe::phong(n));
  lobes.push_back(Lobe::mirror());
  for (Method method : kMethods) {
    for (int width : {0, 16, 64, 200}) {
      PrefilterSettings s;
      s.method = method;
      s.width = width;
      s.max_width = 256;
      s.verify = false;
      s.samples = 16;
      for (const PrefilteredMap& pm : prefilter(m, lobes, s)) {
        double dev = 0;
        for (int y = 0; y < pm.map.height(); ++y)
          for (int x = 0; x < pm.map.width(); ++x)
            for (int k = 0; k < 3; ++k) dev = std::max(dev, std::fabs(pm.map.at(x, y)[k] / c[k] - 1.0));
        // Float rounding of the normalised sums: measured at most 3.6e-7 (3 ulps).
        ASSERT_LE(dev, 1e-6) << method_name(method) << " " << pm.lobe.name() << " width " << width;
        // The report's peak is the map's largest luminance (Rec. 709 weights), the mirror's
        // included (fuzzing found it 0 there).
        EXPECT_NEAR(pm.report.peak, 0.2126 * 0.5 + 0.7152 * 1.0 + 0.0722 * 2.0, 1e-5)
            << method_name(method) << " " << pm.lobe.name();
      }
    }
  }
}

TEST(Prefilter, HalfSkyDiffuseEveryMethod) {
  // L = 1 above the horizon: E/pi = (1 + n_z) / 2. Read back by bilinear lookup.
  const EnvMap m = filled(256, 128, [](const Vec3& d) { return d.z > 0 ? Rgb(1, 1, 1) : Rgb(0, 0, 0); });
  for (Method method : kMethods) {
    PrefilterSettings s;
    s.method = method;
    s.width = 64;
    s.verify = false;
    const PrefilteredMap pm = prefilter(m, {Lobe::diffuse()}, s).front();
    double worst = 0;
    for (int i = 0; i <= 90; ++i) {
      const double el = (i * 2.0 - 90.0) * kPi / 180.0;
      const Vec3 n(std::cos(el) * std::cos(0.3 * i), std::cos(el) * std::sin(0.3 * i), std::sin(el));
      worst = std::max(worst, std::fabs(pm.map.lookup(n).x - 0.5 * (1.0 + n.z)));
    }
    std::printf("[ measured ] half sky, %s: max |error| %.2e\n", method_name(method), worst);
    // Sampled: each sample of the half sky is 0 or 1, so the mean of s.samples of them has a
    // standard deviation of at most 0.5 / sqrt(samples) (0.031 at 256): the stratified
    // samples stay within one such deviation (measured 2.4e-2). The others are quadrature
    // plus bilinear read-back at 64 x 32 (measured 4.7e-4 to 6.0e-4).
    if (method == Method::kSampled) {
      EXPECT_LT(worst, 0.5 / std::sqrt(static_cast<double>(s.samples))) << method_name(method);
    } else {
      EXPECT_LT(worst, 1e-3) << method_name(method);
    }
  }
}

TEST(Prefilter, BrightTexelIsTheClosedFormLobe) {
  // One bright texel of energy E on black: the Phong map is E (n+1)/2pi max(0, r.w0)^n.
  const int w = 512, h = 256;
  EnvMap m(w, h);
  const int tx = 300, ty = 90;
  const double omega = m.texel_solid_angle(ty);
  m.set(tx, ty, Rgb(1000, 1000, 1000));
  const Vec3 w0 = m.texel_direction(tx, ty);
  const double energy = 1000 * omega;
  for (double n : {1.0, 16.0, 200.0}) {
    for (Method method : {Method::kExact, Method::kPyramid}) {
      PrefilterSettings s;
      s.method = method;
      s.width = 256;
      s.verify = false;
      const PrefilteredMap pm = prefilter(m, {Lobe::phong(n)}, s).front();
      const double peak = energy * (n + 1) / kTwoPi;
      double worst = 0;
      for (int y = 0; y < pm.map.height(); ++y)
        for (int x = 0; x < pm.map.width(); ++x) {
          const double t = std::max(0.0, pm.map.texel_direction(x, y).dot(w0));
          worst = std::max(worst, std::fabs(pm.map.at(x, y).x - energy * (n + 1) / kTwoPi * std::pow(t, n)));
        }
      // The texel is a small square, not a point: its spread over 0.7 deg is the difference,
      // measured at most 7.4e-6 of the peak (exact and pyramid, n = 1 to 200).
      std::printf("[ measured ] bright texel %s n %g: %.2e of the peak\n", method_name(method), n, worst / peak);
      EXPECT_LT(worst / peak, 2e-5) << method_name(method) << " n " << n;
    }
  }
}

TEST(Prefilter, ReportIsHonestOnTheBuiltinSky) {
  const EnvMap sky = make_sky(512, 256);
  PrefilterSettings s;
  s.probes = 128;
  for (const PrefilteredMap& pm : prefilter(sky, {Lobe::diffuse(), Lobe::phong(20.2), Lobe::phong(203)}, s)) {
    ASSERT_TRUE(pm.report.verified);
    EXPECT_LE(pm.report.measured_max, s.tolerance) << pm.lobe.name() << " " << pm.report.detail;
    EXPECT_GT(pm.report.probes, 0);
  }
}

TEST(Prefilter, MeasuredErrorIsAgainstAnIndependentExactSum) {
  // The report's measured error must agree with a check made here with the exact sum.
  const EnvMap sky = make_sky(256, 128);
  PrefilterSettings s;
  s.method = Method::kPyramid;
  s.width = 32;  // deliberately coarse: a visible error
  const PrefilteredMap pm = prefilter(sky, {Lobe::phong(64)}, s).front();
  double worst = 0, peak = 0;
  for (int y = 0; y < 128; y += 2)
    for (int x = 0; x < 256; x += 2) {
      const Vec3 d = sky.texel_direction(x, y);
      const double ref = luminance(convolve_exact_at(sky, Lobe::phong(64), d));
      peak = std::max(peak, ref);
      worst = std::max(worst, std::fabs(luminance(pm.map.lookup(d)) - ref));
    }
  EXPECT_GT(pm.report.measured_max, 0.5 * worst / peak);
  EXPECT_GT(pm.report.measured_max, 0.01);  // 32 texels cannot hold an n = 64 highlight
}

TEST(Prefilter, AutoKeepsTheCoarserMapWhenTheFinerMeasuresNoBetter) {
  // The method's own error is forced above the tolerance (the pyramid sums its coarsest
  // level, sh keeps band 1 only) on a map with a sharp edge, so a finer output cannot bring it down: auto doubles the
  // width once, measures no gain, and must keep the map it had. Replayed here at fixed
  // widths, each measured by the same check (deterministic: same probes for the same map).
  // A sharp tilted edge (no bright spots to split off): neither band 1 nor 45-degree
  // texels hold it.
  const Vec3 axis = Vec3(1.0, 0.5, 2.0).normalized();
  const EnvMap sky = filled(256, 128, [&](const Vec3& d) { return d.dot(axis) > 0.3 ? Rgb(1, 1, 1) : Rgb(0.05f, 0.05f, 0.05f); });
  PrefilterSettings s;
  s.tolerance = 0.05;  // a start width below the largest auto allows (twice the source's)
  s.source_level = 99;
  s.sh_bands = 1;
  s.probes = 64;
  const Lobe lobe = Lobe::phong(16);
  const PrefilteredMap got = prefilter(sky, {lobe}, s).front();
  ASSERT_TRUE(got.report.verified);
  PrefilterSettings first = s;
  first.verify = false;
  const int w0 = prefilter(sky, {lobe}, first).front().report.width;
  PrefilterSettings fixed = s;
  fixed.method = got.report.method;
  double best = 1e30;
  int best_width = 0;
  bool refused = false;  // a doubling measured no better
  ASSERT_LT(w0, 512);
  for (int w = w0; w <= 512; w *= 2) {
    fixed.width = w;
    const double m = prefilter(sky, {lobe}, fixed).front().report.measured_max;
    std::printf("[ measured ] %s width %d: max %.5f of the peak\n", method_name(fixed.method), w, m);
    EXPECT_LE(got.report.measured_max, m) << "auto kept a map that measured worse than width " << w;
    if (!(m < best)) {
      refused = true;
      break;
    }
    best = m;
    best_width = w;
    if (m <= s.tolerance) break;
  }
  ASSERT_TRUE(refused) << "the case no longer exercises a doubling that does not help";
  EXPECT_EQ(got.report.width, best_width) << got.report.reason;
  EXPECT_EQ(got.report.measured_max, best);
}

TEST(Prefilter, CubicReaderKeepsAutoWidthsEven) {
  // an odd cap (the C ABI takes any max_width >= 2, and a pixel budget gives odd ones too):
  // the spline pairs column x with x + W/2, so auto must stay even rather than fail late
  PrefilterSettings s;
  s.reader = Reader::kCubic;
  s.max_width = 47;
  s.probes = 16;
  const PrefilteredMap m = prefilter(make_sky(64, 32), {Lobe::phong(2048)}, s).front();
  EXPECT_EQ(m.report.width % 2, 0) << m.report.width;
  EXPECT_LE(m.report.width, 47);
  s.width = 33;
  EXPECT_THROW(prefilter(make_sky(64, 32), {Lobe::phong(64)}, s), Error);
}

TEST(Prefilter, RejectsAbsurdSettings) {
  const EnvMap m(16, 8);
  PrefilterSettings s;
  s.tolerance = 0;
  EXPECT_THROW(prefilter(m, {Lobe::diffuse()}, s), Error);
  s.tolerance = 0.01;
  s.width = -3;
  EXPECT_THROW(prefilter(m, {Lobe::diffuse()}, s), Error);
  EXPECT_THROW(parse_method("fast"), Error);
  EXPECT_THROW(prefilter(EnvMap(), {Lobe::diffuse()}, {}), Error);
}

// The texel sums' work is estimated (exact_work_estimate) and checked against max_work for
// the whole call before any of it starts: just under the estimate is refused without a
// single progress call, just over it runs, and a second lobe that would exceed what is left
// is refused by name.
TEST(Prefilter, WorkLimitHoldsForTheWholeCall) {
  const EnvMap sky = make_sky(256, 128);
  PrefilterSettings s;
  s.method = Method::kExact;
  s.width = 64;
  s.verify = false;
  const double diffuse = exact_work_estimate(sky, Lobe::diffuse(), 64, 32, s.neglect);
  const double phong = exact_work_estimate(sky, Lobe::phong(8), 64, 32, s.neglect);
  ASSERT_GT(diffuse, 64.0 * 32 * 3);  // more than one texel per output texel
  // A narrower lobe covers fewer source texels.
  EXPECT_LT(phong, diffuse);
  // Twice the width along a row doubles the sums but not the weights (one set per output row
  // when the width divides the source's): between 1 and 2 times the work.
  const double wider = exact_work_estimate(sky, Lobe::diffuse(), 128, 32, s.neglect);
  EXPECT_GT(wider, 1.2 * diffuse);
  EXPECT_LT(wider, 2.0 * diffuse);
  // A width that does not divide the source's has one set of weights per phase: more work
  // than the divisible width beside it.
  EXPECT_GT(exact_work_estimate(sky, Lobe::diffuse(), 126, 32, s.neglect), wider);

  int calls = 0;
  const ProgressFn count = [&](double) { ++calls; return true; };
  s.max_work = 0.99 * diffuse;
  try {
    prefilter(sky, {Lobe::diffuse()}, s, count);
    FAIL() << "a sum over the limit ran";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kTooLarge);
    EXPECT_NE(std::string(e.what()).find("diffuse at 64x32 by the exact sum"), std::string::npos) << e.what();
  }
  EXPECT_EQ(calls, 0);
  s.max_work = 1.01 * diffuse;
  EXPECT_EQ(prefilter(sky, {Lobe::diffuse()}, s).size(), 1u);
  s.max_work = diffuse + 0.5 * phong;
  try {
    prefilter(sky, {Lobe::diffuse(), Lobe::phong(8)}, s);
    FAIL() << "the chain ran over the limit";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kTooLarge);
    EXPECT_NE(std::string(e.what()).find("phong_8 at 64x32"), std::string::npos) << e.what();
  }
}

// The work estimate reads the source, whatever state the shared map is in (stop 26's review:
// with an automatic width the error model leaves the map spot-free, whose lower peak gave a
// narrower support and estimates about 30% low, so a chain over the limit ran).
TEST(Prefilter, WorkLimitCountsTheSourceAfterTheSpotSplit) {
  EnvMap map = make_sky(256, 128);
  for (int y = 30; y < 33; ++y)
    for (int x = 60; x < 63; ++x) map.set(x, y, Rgb(2e4f, 1.8e4f, 1.5e4f));
  PrefilterSettings s;
  s.method = Method::kExact;
  s.verify = false;
  const std::vector<Lobe> chain{Lobe::phong(64), Lobe::phong(80)};
  const std::vector<PrefilteredMap> free_run = prefilter(map, chain, s);
  double e[2];
  for (int i = 0; i < 2; ++i) {
    const AccuracyReport& r = free_run[static_cast<std::size_t>(i)].report;
    e[i] = exact_work_estimate(map, chain[static_cast<std::size_t>(i)], r.width, r.height, s.neglect);
  }
  s.max_work = e[0] + 0.9 * e[1];
  try {
    prefilter(map, chain, s);
    FAIL() << "the chain ran over the limit";
  } catch (const Error& err) {
    EXPECT_EQ(err.code(), ErrorCode::kTooLarge);
    EXPECT_NE(std::string(err.what()).find("phong_80"), std::string::npos) << err.what();
  }
}

TEST(Prefilter, CancelThrowsCancelled) {
  const EnvMap sky = make_sky(128, 64);
  int calls = 0;
  try {
    prefilter(sky, default_chain(), {}, [&](double) { return ++calls < 3; });
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kCancelled);
  }
}

// Adding the bright spots (after the method's own progress has reached the end of the map)
// asks the callback again between bands of rows, so a cancel lands there too.
TEST(Prefilter, CancelWhileAddingSpots) {
  EnvMap m(256, 128);
  for (int y = 0; y < 128; ++y)
    for (int x = 0; x < 256; ++x) m.set(x, y, Rgb(0.5f, 0.5f, 0.5f));
  for (int i = 0; i < 8; ++i) m.set(20 + 25 * i, 30 + 5 * i, Rgb(5e4f, 5e4f, 5e4f));  // eight spots
  PrefilterSettings s;
  s.method = Method::kPyramid;
  s.verify = false;
  s.width = 256;  // 128 output rows: four bands of 32
  // The method's own end (the exact sum reports it twice), four band asks, the driver's end
  // of the lobe: seven calls at 1; without the band asks there would be three.
  int at_end = 0;
  prefilter(m, {Lobe::diffuse()}, s, [&](double f) { at_end += f >= 1.0; return true; });
  EXPECT_EQ(at_end, 7);
  // Refusing at the fourth (a band ask) cancels before the driver's own last check.
  at_end = 0;
  try {
    prefilter(m, {Lobe::diffuse()}, s, [&](double f) { return !(f >= 1.0 && ++at_end >= 4); });
    FAIL() << "not cancelled";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kCancelled);
  }
  EXPECT_EQ(at_end, 4);
}

// The accuracy check reports progress between its chunks of probes and honours a cancel there:
// a callback that refuses once the check has begun (past 70% of the only lobe) stops it.
TEST(Prefilter, CancelDuringTheCheck) {
  const EnvMap sky = make_sky(256, 128);
  double last = 0;
  bool saw_check = false;
  try {
    prefilter(sky, {Lobe::phong(64)}, {}, [&](double f) {
      EXPECT_GE(f, last - 1e-12);  // never goes back
      last = f;
      if (f > 0.7 && f < 1.0) saw_check = true;
      return !saw_check;
    });
    FAIL() << "not cancelled";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kCancelled);
  }
  EXPECT_TRUE(saw_check);
  EXPECT_LT(last, 1.0);
}


// One full-resolution map serves as the source and as its spot-free residual (issue 16): the
// call rewrites the spot texels when it moves between the two. A mirror between two pyramid
// lobes must still be the source bit for bit, and each lobe's map and measured error must be
// what a call of its own gives.
TEST(Prefilter, OneMapServesAsSourceAndResidual) {
  EnvMap map = make_sky(256, 128);
  for (int i = 0; i < 6; ++i) map.set(30 + 37 * i, 40 + 5 * i, Rgb(5e3f, 4e3f, 3e3f));
  PrefilterSettings s;
  s.method = Method::kPyramid;
  s.width = 64;
  const std::vector<Lobe> chain{Lobe::diffuse(), Lobe::mirror(), Lobe::phong(64), Lobe::mirror()};
  const std::vector<PrefilteredMap> out = prefilter(map, chain, s);
  ASSERT_EQ(out.size(), chain.size());
  for (std::size_t i : {std::size_t(1), std::size_t(3)}) {
    ASSERT_EQ(out[i].map.texel_count(), map.texel_count());
    EXPECT_EQ(std::memcmp(out[i].map.data(), map.data(), sizeof(float) * 3 * map.texel_count()), 0) << i;
  }
  for (std::size_t i : {std::size_t(0), std::size_t(2)}) {
    const PrefilteredMap alone = prefilter(map, {chain[i]}, s).front();
    ASSERT_EQ(alone.map.texel_count(), out[i].map.texel_count());
    EXPECT_EQ(std::memcmp(alone.map.data(), out[i].map.data(), sizeof(float) * 3 * alone.map.texel_count()), 0)
        << chain[i].name();
    EXPECT_EQ(alone.report.measured_max, out[i].report.measured_max) << chain[i].name();
    EXPECT_GT(out[i].report.spots, 0) << chain[i].name();
  }
  // Moved in, the map gives the same maps as copied in.
  const std::vector<PrefilteredMap> moved = prefilter(EnvMap(map), chain, s);
  for (std::size_t i = 0; i < chain.size(); ++i) {
    EXPECT_EQ(std::memcmp(moved[i].map.data(), out[i].map.data(), sizeof(float) * 3 * out[i].map.texel_count()), 0) << i;
  }
}

}  // namespace
}  // namespace ibl
