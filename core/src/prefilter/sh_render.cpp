// sh_render (prefilter/sh.h): the filtered series rendered at every texel centre of an
// equirect map, row pairs at a time, each row summed over φ by the longitude series.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "prefilter/fft.h"
#include "prefilter/legendre.h"
#include "prefilter/sh.h"
#include "prefilter/sh_checks.h"

namespace ibl {

namespace {

using detail::kLanes;
using detail::kSqrt2;
using detail::kVecs;
using detail::kY00;
using detail::Lane2;
using detail::LegendreRecurrence;

// The filtered coefficients regrouped by order, contiguous in l as the recurrence runs:
// 6 doubles (3 vectors) per (l, m) at rec.column(m) + l - m: f_l k_m c_{l,m} RGB, then
// f_l k_m c_{l,-m} RGB (zero for m = 0), with k_m = √2 for m > 0 (the real basis' factor).
std::vector<Lane2> regroup_by_order(const ShCoeffs& coeffs, const std::vector<double>& f,
                                    const LegendreRecurrence& rec) {
  const int lmax = coeffs.max_band;
  const Lane2 zero = {0.0, 0.0};
  std::vector<Lane2> coef(rec.column(lmax + 1) * 3, zero);
  for (int m = 0; m <= lmax; ++m) {
    const double k = m > 0 ? kSqrt2 : 1.0;
    for (int l = m; l <= lmax; ++l) {
      Lane2* c = &coef[(rec.column(m) + static_cast<std::size_t>(l - m)) * 3];
      const double fl = f[static_cast<std::size_t>(l)] * k;
      const ShRgb& cc = coeffs.at(l, m);
      const ShRgb cs = m > 0 ? coeffs.at(l, -m) : ShRgb(0.0, 0.0, 0.0);
      c[0] = Lane2{fl * cc.x, fl * cc.y};
      c[1] = Lane2{fl * cc.z, fl * cs.x};
      c[2] = Lane2{fl * cs.y, fl * cs.z};
    }
  }
  return coef;
}

// What every batch of the rendering reads.
struct RenderPass {
  const LegendreRecurrence& rec;
  const std::vector<Lane2>& coef;  // regroup_by_order
  const detail::LongitudeSeries& series;
  int lmax;
  int pairs;
  int height;
};

// One task's buffers.
struct RenderScratch {
  RenderScratch(const RenderPass& s, std::size_t width)
      : p((static_cast<std::size_t>(s.lmax) + 1) * kVecs),
        g(2 * kLanes * 3 * (static_cast<std::size_t>(s.lmax) + 1)),
        hs(g.size()),
        row(3 * width),
        work(s.series.work_size()) {}
  std::vector<Lane2> p;
  // Per row of the batch (2·kLanes, north rows then south rows): G then H, 3·(L+1) each,
  // channel-major as the longitude series reads them.
  std::vector<double> g, hs;
  std::vector<double> row;
  std::vector<detail::Complex> work;
};

// The rows of one batch of kLanes pairs: their Fourier coefficients G_m, H_m from the
// recurrence, then each row synthesised over φ into `out`.
void render_batch(const RenderPass& pass, int batch, RenderScratch& t, EnvMap& out, ProgressTracker& tracker) {
  const int lmax = pass.lmax;
  const int height = pass.height;
  const auto ulp = static_cast<std::size_t>(lmax) + 1;
  const auto uw = static_cast<std::size_t>(out.width());
  const LegendreRecurrence& rec = pass.rec;
  const Lane2 zero = {0.0, 0.0};
  std::vector<Lane2>& p = t.p;
  std::vector<double>& g = t.g;
  std::vector<double>& hs = t.hs;
  const int first = batch * kLanes;
  const int lanes = std::min(kLanes, pass.pairs - first);
  Lane2 z[kVecs], s[kVecs], pmm[kVecs];
  for (int v = 0; v < kVecs; ++v) z[v] = s[v] = pmm[v] = zero;
  for (int b = 0; b < lanes; ++b) {
    const Vec3 d = out.texel_direction(0, first + b);
    z[b / 2][b % 2] = d.z;
    s[b / 2][b % 2] = std::hypot(d.x, d.y);
    pmm[b / 2][b % 2] = kY00;
  }
  std::fill(g.begin(), g.end(), 0.0);
  std::fill(hs.begin(), hs.end(), 0.0);
  for (int m = 0; m <= lmax; ++m) {
    if (m > 0) {
      for (int v = 0; v < kVecs; ++v) pmm[v] *= rec.diag(m) * s[v];
    }
    // Once sin^m θ has underflowed in every lane, so has every higher order.
    bool all_zero = true;
    for (int v = 0; v < kVecs; ++v) all_zero = all_zero && pmm[v][0] == 0.0 && pmm[v][1] == 0.0;
    if (all_zero) break;
    rec.columns<kVecs>(m, z, pmm, [&](int j, const Lane2* pj) {
      std::copy(pj, pj + kVecs, &p[static_cast<std::size_t>(j) * kVecs]);
    });
    const auto um = static_cast<std::size_t>(m);
    const std::size_t len = ulp - um;
    const Lane2* cm = &pass.coef[rec.column(m) * 3];
    for (int b = 0; b < lanes; ++b) {
      // Even and odd l - m side by side: 6 independent vector sums.
      Lane2 even[3] = {zero, zero, zero}, odd[3] = {zero, zero, zero};
      const auto v = static_cast<std::size_t>(b / 2);
      const int e = b % 2;
      std::size_t j = 0;
      for (; j + 1 < len; j += 2) {
        const double pe = p[j * kVecs + v][e];
        const double po = p[(j + 1) * kVecs + v][e];
        const Lane2* ce = cm + j * 3;
        for (int c = 0; c < 3; ++c) {
          even[c] += pe * ce[c];
          odd[c] += po * ce[3 + c];
        }
      }
      if (j < len) {
        const double pe = p[j * kVecs + v][e];
        for (int c = 0; c < 3; ++c) even[c] += pe * cm[j * 3 + static_cast<std::size_t>(c)];
      }
      const auto north = static_cast<std::size_t>(b);
      const auto south = static_cast<std::size_t>(kLanes + b);
      for (std::size_t c = 0; c < 3; ++c) {
        // Vector c/2 element c%2 holds cos channel c; sin channel c sits 3 values later.
        const double ec = even[c / 2][c % 2], oc = odd[c / 2][c % 2];
        const double es = even[(c + 3) / 2][(c + 3) % 2], os = odd[(c + 3) / 2][(c + 3) % 2];
        g[(north * 3 + c) * ulp + um] = ec + oc;
        hs[(north * 3 + c) * ulp + um] = es + os;
        g[(south * 3 + c) * ulp + um] = ec - oc;
        hs[(south * 3 + c) * ulp + um] = es - os;
      }
    }
  }
  for (int b = 0; b < lanes; ++b) {
    const int rows[2] = {first + b, height - 1 - (first + b)};
    const int nrows = rows[1] == rows[0] ? 1 : 2;
    for (int r = 0; r < nrows; ++r) {
      const std::size_t slot = static_cast<std::size_t>(r * kLanes + b) * 3 * ulp;
      pass.series.synthesise(3, &g[slot], &hs[slot], t.row.data(), t.work.data());
      float* dst = out.data() + 3 * uw * static_cast<std::size_t>(rows[r]);
      for (std::size_t x = 0; x < uw; ++x) {
        dst[3 * x] = static_cast<float>(t.row[x]);
        dst[3 * x + 1] = static_cast<float>(t.row[uw + x]);
        dst[3 * x + 2] = static_cast<float>(t.row[2 * uw + x]);
      }
    }
    tracker.advance(nrows);
  }
}

}  // namespace

EnvMap sh_render(const ShCoeffs& coeffs, int width, int height, const ShFilter& filter,
                 Convention convention, const ProgressFn& progress) {
  detail::check_sh_coeffs(coeffs);
  EnvMap out(width, height, convention);  // throws kBadSize
  const int lmax = coeffs.max_band;
  const std::vector<double> f = sh_filter_factors(filter, lmax);
  const LegendreRecurrence rec(lmax);
  const std::vector<Lane2> coef = regroup_by_order(coeffs, f, rec);

  // Each row is Σ_m G_m cos mφ + H_m sin mφ with the row's Fourier coefficients
  // G_m = Σ_l f_l k_m P̄_l^m(z) c_{l,m} (H_m likewise with c_{l,-m}); the longitude series sums
  // it over the row (an inverse FFT at high bands). Rows y and H-1-y mirror each other
  // (z -> -z, P̄_l^m(-z) = (-1)^(l+m) P̄_l^m(z)), so one recurrence gives both: with E the sum
  // over even l - m and O over odd, G = E + O in the north row and E - O in the south one.
  // Batches of kLanes pairs run the recurrence side by side (see LegendreRecurrence).
  const detail::LongitudeSeries series(width, lmax, convention);
  const int pairs = (height + 1) / 2;
  const int batches = (pairs + kLanes - 1) / kLanes;
  const RenderPass pass{rec, coef, series, lmax, pairs, height};
  ProgressTracker tracker(progress, height);
  tbb::parallel_for(tbb::blocked_range<int>(0, batches, 1), [&](const tbb::blocked_range<int>& bs) {
    RenderScratch scratch(pass, static_cast<std::size_t>(width));
    for (int batch = bs.begin(); batch != bs.end(); ++batch) {
      if (tracker.cancelled()) return;
      render_batch(pass, batch, scratch, out, tracker);
    }
  });
  tracker.throw_if_cancelled();
  tracker.finish();
  return out;
}

}  // namespace ibl
