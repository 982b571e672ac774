// Tests of the core's internal FFT (core/src/prefilter/fft.h, an internal header: ibl_core_internal).
#include "prefilter/fft.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "ibl/equirect.h"
#include "ibl/error.h"
#include "ibl/types.h"

namespace ibl::detail {
namespace {

std::vector<Complex> random_complex(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Complex> v(n);
  for (Complex& c : v) c = Complex{u(rng), u(rng)};
  return v;
}

std::vector<double> random_real(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<double> v(n);
  for (double& x : v) x = u(rng);
  return v;
}

// The O(n²) definition in long double, with the angle index jk reduced modulo n in integers,
// so the reference is accurate to about 1e-18 and any error seen is the FFT's.
std::vector<Complex> naive_dft(const std::vector<Complex>& x, int sign) {
  const std::size_t n = x.size();
  const long double pi = 3.141592653589793238462643383279502884L;
  std::vector<long double> cos_t(n), sin_t(n);
  for (std::size_t r = 0; r < n; ++r) {
    const long double a = sign * 2.0L * pi * static_cast<long double>(r) / static_cast<long double>(n);
    cos_t[r] = std::cos(a);
    sin_t[r] = std::sin(a);
  }
  std::vector<Complex> out(n);
  for (std::size_t k = 0; k < n; ++k) {
    long double re = 0.0L, im = 0.0L;
    for (std::size_t j = 0; j < n; ++j) {
      const std::size_t r = (j * k) % n;
      re += x[j].re * cos_t[r] - x[j].im * sin_t[r];
      im += x[j].re * sin_t[r] + x[j].im * cos_t[r];
    }
    out[k] = Complex{static_cast<double>(re), static_cast<double>(im)};
  }
  return out;
}

double max_abs(const std::vector<Complex>& v) {
  double m = 0.0;
  for (const Complex& c : v) m = std::max({m, std::fabs(c.re), std::fabs(c.im)});
  return m;
}

double max_diff(const Complex* a, const Complex* b, std::size_t n) {
  double m = 0.0;
  for (std::size_t i = 0; i < n; ++i)
    m = std::max({m, std::fabs(a[i].re - b[i].re), std::fabs(a[i].im - b[i].im)});
  return m;
}

const std::vector<int>& test_lengths() {
  static const std::vector<int> lengths = [] {
    std::vector<int> v;
    for (int n = 1; n <= 40; ++n) v.push_back(n);
    for (int n : {63, 64, 65, 100, 127, 128, 255, 256, 384, 500, 768, 999, 1000, 1024}) v.push_back(n);
    return v;
  }();
  return lengths;
}

// Radix-2 and Bluestein against the definition, both signs; error relative to the largest
// output. Rounding of an FFT grows like log n (radix-2) or a few times that (Bluestein's three
// transforms of length M < 4n): measured at most 5.5e-16 here, asserted below 1e-14.
TEST(Fft, ComplexMatchesDefinition) {
  double worst = 0.0;
  for (int n : test_lengths()) {
    const ComplexFft fft(n);
    std::vector<Complex> work(fft.work_size());
    const std::vector<Complex> x = random_complex(static_cast<std::size_t>(n), 17u + static_cast<unsigned>(n));
    for (int sign : {-1, +1}) {
      std::vector<Complex> y = x;
      if (sign < 0) fft.forward(y.data(), work.data());
      else fft.inverse(y.data(), work.data());
      const std::vector<Complex> ref = naive_dft(x, sign);
      const double err = max_diff(y.data(), ref.data(), y.size()) / max_abs(ref);
      worst = std::max(worst, err);
      EXPECT_LT(err, 1e-14) << "n=" << n << " sign=" << sign;
    }
  }
  std::printf("[ measured ] complex FFT vs definition: max error %.3g of max |X|\n", worst);
}

TEST(Fft, ComplexRoundTripAndLargeLengths) {
  for (int n : {2048, 3 * 256, 4096, 1536, 2047}) {
    const ComplexFft fft(n);
    std::vector<Complex> work(fft.work_size());
    const std::vector<Complex> x = random_complex(static_cast<std::size_t>(n), 5u);
    std::vector<Complex> y = x;
    fft.forward(y.data(), work.data());
    fft.inverse(y.data(), work.data());
    for (Complex& c : y) {
      c.re /= n;
      c.im /= n;
    }
    EXPECT_LT(max_diff(y.data(), x.data(), x.size()), 1e-14) << n;
  }
  EXPECT_THROW(ComplexFft(0), Error);
  EXPECT_THROW(Radix2Fft(12), Error);
}

// The packed real transform against the complex one of the same data, and its inverse
// against the complex inverse of the Hermitian extension.
TEST(Fft, RealMatchesComplex) {
  for (int n : test_lengths()) {
    const auto un = static_cast<std::size_t>(n);
    const RealFft rfft(n);
    const ComplexFft cfft(n);
    ASSERT_EQ(rfft.spectrum_size(), un / 2 + 1);
    std::vector<Complex> rwork(rfft.work_size()), cwork(cfft.work_size());
    const std::vector<double> x = random_real(un, 3u + static_cast<unsigned>(n));
    std::vector<Complex> spec(rfft.spectrum_size());
    rfft.forward(x.data(), spec.data(), rwork.data());
    std::vector<Complex> full(un);
    for (std::size_t j = 0; j < un; ++j) full[j] = Complex{x[j], 0.0};
    cfft.forward(full.data(), cwork.data());
    EXPECT_LT(max_diff(spec.data(), full.data(), spec.size()), 1e-14 * n) << "n=" << n;

    // Inverse: a random half spectrum (X_0 and X_{n/2} carry imaginary parts that must be
    // ignored), against the complex inverse of its Hermitian extension.
    std::vector<Complex> half = random_complex(rfft.spectrum_size(), 99u + static_cast<unsigned>(n));
    std::vector<Complex> ext(un);
    for (std::size_t k = 0; k < un; ++k) {
      const std::size_t j = std::min(k, un - k);
      ext[k] = k <= un / 2 ? half[k] : Complex{half[j].re, -half[j].im};
    }
    ext[0].im = 0.0;
    if (un % 2 == 0) ext[un / 2].im = 0.0;
    cfft.inverse(ext.data(), cwork.data());
    std::vector<double> y(un);
    rfft.inverse(half.data(), y.data(), rwork.data());
    double err = 0.0;
    for (std::size_t j = 0; j < un; ++j) {
      err = std::max(err, std::fabs(y[j] - ext[j].re));
      EXPECT_LT(std::fabs(ext[j].im), 1e-13 * n);
    }
    EXPECT_LT(err, 1e-14 * n) << "n=" << n;
  }
}

const Convention kConventions[] = {Convention::kBlender, Convention::kPovRay, Convention::kGlsl};

// The direct method's tables are the longitudes of the texel centres as equirect.h defines
// them: analysing a unit impulse at column x returns cos mφ_x and sin mφ_x.
TEST(LongitudeSeries, DirectTablesAreTexelLongitudes) {
  for (Convention c : kConventions) {
    for (int w : {1, 2, 7, 64, 1000}) {
      const int orders = 12;
      const LongitudeSeries direct(w, orders, c, LongitudeSeries::Method::kDirect);
      std::vector<double> impulse(static_cast<std::size_t>(w), 0.0);
      std::vector<double> cs(orders + 1), sn(orders + 1);
      for (int x = 0; x < w; x += std::max(1, w / 9)) {
        std::fill(impulse.begin(), impulse.end(), 0.0);
        impulse[static_cast<std::size_t>(x)] = 1.0;
        direct.analyse(1, impulse.data(), cs.data(), sn.data(), nullptr);
        const Vec3 d = texel_direction(c, w, 3, x, 1);
        const double phi = std::atan2(d.y, d.x);
        for (int m = 0; m <= orders; ++m) {
          // atan2 of a rounded direction: its φ is off by ~1e-16, times m.
          EXPECT_NEAR(cs[static_cast<std::size_t>(m)], std::cos(m * phi), 1e-14);
          EXPECT_NEAR(sn[static_cast<std::size_t>(m)], std::sin(m * phi), 1e-14);
        }
      }
    }
  }
}

struct SeriesCase {
  int width;
  std::vector<int> orders;
};

// The FFT method against the direct one, analysis and synthesis, three channels of random
// data, every convention, orders 1..200 (all of them for the small widths, where orders past
// W/2 alias and synthesis folds them; a spread for the large ones), widths 8..2048 including
// non-powers of two (odd widths, 1000 = 8·125 and 768 = 3·256 go through Bluestein).
// Error relative to the largest value (a near-zero sum has no relative error of its own).
// Measured at most 1.9e-15 (analysis) and 1.5e-15 (synthesis), asserted below 1e-12.
TEST(LongitudeSeries, FftMatchesDirect) {
  std::vector<int> all_orders;
  for (int m = 1; m <= 200; ++m) all_orders.push_back(m);
  const std::vector<int> spread = {1, 2, 3, 7, 16, 17, 31, 64, 100, 127, 165, 199, 200};
  const std::vector<SeriesCase> cases = {
      {8, all_orders},   {9, all_orders},  {12, all_orders}, {16, spread}, {33, spread},
      {100, spread},     {256, spread},    {768, spread},    {999, spread}, {1000, spread},
      {1024, spread},    {2048, spread}};
  const int channels = 3;
  double worst_analysis = 0.0, worst_synthesis = 0.0;
  for (const SeriesCase& sc : cases) {
    const int w = sc.width;
    const auto uw = static_cast<std::size_t>(w);
    const std::vector<double> row = random_real(channels * uw, 7u + static_cast<unsigned>(w));
    double row_scale = 0.0;
    for (double v : row) row_scale = std::max(row_scale, std::fabs(v));
    for (int orders : sc.orders) {
      const auto no = static_cast<std::size_t>(orders) + 1;
      const std::vector<double> a = random_real(channels * no, 11u + static_cast<unsigned>(orders));
      const std::vector<double> b = random_real(channels * no, 13u + static_cast<unsigned>(orders));
      for (Convention c : kConventions) {
        const LongitudeSeries direct(w, orders, c, LongitudeSeries::Method::kDirect);
        const LongitudeSeries fft(w, orders, c, LongitudeSeries::Method::kFft);
        ASSERT_FALSE(direct.uses_fft());
        ASSERT_TRUE(fft.uses_fft());
        std::vector<Complex> work(fft.work_size());

        std::vector<double> cd(channels * no), sd(channels * no), cf(channels * no), sf(channels * no);
        direct.analyse(channels, row.data(), cd.data(), sd.data(), nullptr);
        fft.analyse(channels, row.data(), cf.data(), sf.data(), work.data());
        double scale = 0.0, err = 0.0;
        for (std::size_t i = 0; i < cd.size(); ++i) {
          scale = std::max({scale, std::fabs(cd[i]), std::fabs(sd[i])});
          err = std::max({err, std::fabs(cd[i] - cf[i]), std::fabs(sd[i] - sf[i])});
        }
        scale = std::max(scale, row_scale);
        worst_analysis = std::max(worst_analysis, err / scale);
        ASSERT_LT(err / scale, 1e-12) << "analysis W=" << w << " M=" << orders << " conv=" << static_cast<int>(c);

        std::vector<double> vd(channels * uw), vf(channels * uw);
        direct.synthesise(channels, a.data(), b.data(), vd.data(), nullptr);
        fft.synthesise(channels, a.data(), b.data(), vf.data(), work.data());
        scale = 0.0;
        err = 0.0;
        for (std::size_t i = 0; i < vd.size(); ++i) {
          scale = std::max(scale, std::fabs(vd[i]));
          err = std::max(err, std::fabs(vd[i] - vf[i]));
        }
        worst_synthesis = std::max(worst_synthesis, err / scale);
        ASSERT_LT(err / scale, 1e-12) << "synthesis W=" << w << " M=" << orders << " conv=" << static_cast<int>(c);
      }
    }
  }
  std::printf("[ measured ] FFT vs direct: analysis %.3g, synthesis %.3g of the largest value\n",
              worst_analysis, worst_synthesis);
}

// Synthesis is the transpose of analysis: <analyse(v), (a, b)> = <v, synthesise(a, b)>.
TEST(LongitudeSeries, SynthesisIsTransposeOfAnalysis) {
  for (int w : {10, 64, 1000}) {
    for (int orders : {3, 40, 90}) {
      const LongitudeSeries fft(w, orders, Convention::kBlender, LongitudeSeries::Method::kFft);
      std::vector<Complex> work(fft.work_size());
      const auto uw = static_cast<std::size_t>(w);
      const auto no = static_cast<std::size_t>(orders) + 1;
      const std::vector<double> v = random_real(uw, 1u);
      std::vector<double> a = random_real(no, 2u), b = random_real(no, 3u);
      b[0] = 0.0;  // sin 0φ = 0: b_0 is not part of the series
      std::vector<double> cs(no), sn(no), s(uw);
      fft.analyse(1, v.data(), cs.data(), sn.data(), work.data());
      fft.synthesise(1, a.data(), b.data(), s.data(), work.data());
      double lhs = 0.0, rhs = 0.0;
      for (std::size_t m = 0; m < no; ++m) lhs += cs[m] * a[m] + sn[m] * b[m];
      for (std::size_t x = 0; x < uw; ++x) rhs += v[x] * s[x];
      EXPECT_NEAR(lhs, rhs, 1e-12 * (1.0 + std::fabs(lhs))) << w << " " << orders;
    }
  }
}

TEST(LongitudeSeries, AutoChoice) {
  // Small orders stay direct; the prefilter's high bands take the FFT at every width.
  EXPECT_FALSE(LongitudeSeries::choose_fft(1024, 2));
  EXPECT_FALSE(LongitudeSeries::choose_fft(64, 2));
  EXPECT_FALSE(LongitudeSeries::choose_fft(1000, 16));  // Bluestein costs ~4x a power of two
  for (int w : {512, 768, 1000, 1024, 2048}) EXPECT_TRUE(LongitudeSeries::choose_fft(w, 165)) << w;
  EXPECT_THROW(LongitudeSeries(0, 3, Convention::kBlender), Error);
  EXPECT_THROW(LongitudeSeries(8, -1, Convention::kBlender), Error);
}

}  // namespace
}  // namespace ibl::detail
