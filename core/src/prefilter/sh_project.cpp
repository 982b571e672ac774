// sh_project (prefilter/sh.h): the projection of a map onto the real SH basis, in two stages.
// Stage 1 reduces every row over φ into Fourier sums; stage 2 integrates those sums over θ
// against the Legendre functions, order by order.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "ibl/error.h"
#include "prefilter/fft.h"
#include "prefilter/legendre.h"
#include "prefilter/sh.h"
#include "prefilter/sh_checks.h"
#include "prefilter/zonal.h"

namespace ibl {

namespace {

using detail::kLanes;
using detail::kSqrt2;
using detail::kVecs;
using detail::Lane2;
using detail::LegendreRecurrence;

// Orders per task of the projection's second stage: one pow per node per block.
constexpr int kOrderBlock = 8;

// Smallest Gauss–Legendre point count K for which the rule's error bound on one row,
//   h^(2K+1) (K!)^4 / ((2K+1) ((2K)!)^3) · max |f^(2K)|   (Abramowitz & Stegun 25.4.30),
// with Bernstein's |f^(2K)| <= d^(2K) max|f| for the trigonometric polynomial
// f(θ) = P̄_l^m(cos θ) sin θ of degree d <= L + 1, is below 1e-14 · h · max|f|.
int row_quadrature_points(int max_band, int height) {
  const double x = (max_band + 1.0) * kPi / height;  // d·h
  const double log_target = std::log(1e-14);
  for (int k = 1; k < 64; ++k) {
    const double dk = k;
    const double log_bound = 4.0 * std::lgamma(dk + 1.0) - std::log(2.0 * dk + 1.0) -
                             3.0 * std::lgamma(2.0 * dk + 1.0) + 2.0 * dk * std::log(x);
    if (log_bound < log_target) return k;
  }
  return 64;
}

// Stage 1, parallel over pairs of mirrored rows (y, h-1-y): each row's Fourier sums
// Σ_x L(x) cos mφ_x, Σ_x L(x) sin mφ_x (per channel) by the longitude series (an FFT of the
// row at high bands), stored per (pair, m) as 12 doubles: (north + south) cos RGB, sin RGB,
// then (north - south) likewise. Advances `tracker` by `row_units` per row.
std::vector<double> pair_fourier_sums(const EnvMap& map, int max_band, ProgressTracker& tracker,
                                      long long row_units) {
  const int w = map.width();
  const int h = map.height();
  const auto uw = static_cast<std::size_t>(w);
  const auto ulp = static_cast<std::size_t>(max_band) + 1;
  const int pairs = (h + 1) / 2;
  const detail::LongitudeSeries series(w, max_band, map.convention());
  std::vector<double> fourier(static_cast<std::size_t>(pairs) * ulp * 12);
  tbb::parallel_for(tbb::blocked_range<int>(0, pairs), [&](const tbb::blocked_range<int>& range) {
    std::vector<double> chan(3 * uw);
    std::vector<double> cs(2 * 3 * ulp), sn(2 * 3 * ulp);
    std::vector<detail::Complex> work(series.work_size());
    for (int pair = range.begin(); pair != range.end(); ++pair) {
      if (tracker.cancelled()) return;
      const int rows[2] = {pair, h - 1 - pair};
      const int nrows = rows[1] == rows[0] ? 1 : 2;
      std::fill(cs.begin(), cs.end(), 0.0);
      std::fill(sn.begin(), sn.end(), 0.0);
      for (int r = 0; r < nrows; ++r) {
        const float* src = map.data() + 3 * uw * static_cast<std::size_t>(rows[r]);
        for (std::size_t x = 0; x < uw; ++x) {
          chan[x] = src[3 * x];
          chan[uw + x] = src[3 * x + 1];
          chan[2 * uw + x] = src[3 * x + 2];
        }
        const std::size_t off = static_cast<std::size_t>(r) * 3 * ulp;
        series.analyse(3, chan.data(), cs.data() + off, sn.data() + off, work.data());
        tracker.advance(row_units);
      }
      double* out = &fourier[static_cast<std::size_t>(pair) * ulp * 12];
      for (std::size_t m = 0; m < ulp; ++m) {
        for (std::size_t c = 0; c < 3; ++c) {
          const double nc = cs[c * ulp + m], sc = cs[(3 + c) * ulp + m];
          const double ns = sn[c * ulp + m], ss = sn[(3 + c) * ulp + m];
          out[12 * m + c] = nc + sc;
          out[12 * m + 3 + c] = ns + ss;
          out[12 * m + 6 + c] = nc - sc;
          out[12 * m + 9 + c] = ns - ss;
        }
      }
    }
  });
  return fourier;
}

// The θ nodes of every north row: cos θ, sin θ and weight ω with
// Σ_k ω_k f(θ_k) ≈ ∫_row f sin θ dθ, laid out in batches of kLanes pairs, lane fastest:
// node (pair, k) is lane pair % kLanes of the kVecs vectors at ((pair / kLanes)·K + k)·kVecs.
// Lanes past the last pair have zero weight and zero sin θ, so they add exact zeros.
struct ThetaNodes {
  int batches = 0;
  std::size_t vecs = 0;  // kVecs per (batch, k)
  std::vector<Lane2> z, s, w;
};

ThetaNodes theta_nodes(const EnvMap& map, int k_points, bool integral) {
  const int h = map.height();
  const int pairs = (h + 1) / 2;
  const auto uk = static_cast<std::size_t>(k_points);
  const double dphi = kTwoPi / map.width();
  const Lane2 zero = {0.0, 0.0};
  ThetaNodes nodes;
  nodes.batches = (pairs + kLanes - 1) / kLanes;
  nodes.vecs = static_cast<std::size_t>(nodes.batches) * uk * kVecs;
  nodes.z.assign(nodes.vecs, zero);
  nodes.s.assign(nodes.vecs, zero);
  nodes.w.assign(nodes.vecs, zero);
  const GaussLegendreRule rule = gauss_legendre(k_points, -1.0, 1.0);
  const double half = 0.5 * kPi / h;
  for (int y = 0; y < pairs; ++y) {
    const double mid = kPi * (y + 0.5) / h;
    const auto uy = static_cast<std::size_t>(y);
    const int lane = static_cast<int>(uy % 2);
    for (std::size_t k = 0; k < uk; ++k) {
      const std::size_t i = ((uy / kLanes) * uk + k) * kVecs + (uy % kLanes) / 2;
      if (integral) {
        const double theta = mid + half * rule.nodes[k];
        nodes.z[i][lane] = std::cos(theta);
        nodes.s[i][lane] = std::sin(theta);
        nodes.w[i][lane] = half * rule.weights[k] * std::sin(theta);
      } else {
        // Midpoint rule with the exact texel solid angle (divided by Δφ, applied later).
        nodes.z[i][lane] = std::cos(mid);
        nodes.s[i][lane] = std::sin(mid);
        nodes.w[i][lane] = map.texel_solid_angle(y) / dphi;
      }
    }
  }
  return nodes;
}

// What stage 2 reads, shared by every order.
struct OrderPass {
  const LegendreRecurrence& rec;
  const ThetaNodes& nodes;
  const std::vector<double>& fourier;  // stage 1's sums
  int pairs;
  std::size_t ulp;  // bands + 1
  std::size_t uk;   // θ nodes per row
  double dphi;
  bool integral;
};

// One task's buffers for stage 2.
struct OrderScratch {
  explicit OrderScratch(const OrderPass& s)
      : pmm(s.nodes.vecs), q(s.ulp * kVecs), acc(s.ulp * 3) {}
  std::vector<Lane2> pmm;  // P̄_m^m of every node
  std::vector<Lane2> q;    // per l: the θ-integrals of the batch's pairs
  std::vector<Lane2> acc;  // per l: cos RGB, sin RGB as 3 vectors
};

// Adds one batch of pairs to the sums of order m over l = m..m + len - 1.
void add_batch(const OrderPass& s, int m, int batch, std::size_t len, OrderScratch& t) {
  const Lane2 zero = {0.0, 0.0};
  const auto um = static_cast<std::size_t>(m);
  const std::size_t uk = s.uk;
  // q_j = Σ_k ω_k P̄_{m+j}^m(z_k) of each pair of the batch (lanes): the row's
  // θ-integral of each Legendre function.
  std::fill(t.q.begin(), t.q.begin() + static_cast<std::ptrdiff_t>(len * kVecs), zero);
  for (std::size_t k = 0; k < uk; ++k) {
    const std::size_t base = (static_cast<std::size_t>(batch) * uk + k) * kVecs;
    // Past the poles' underflow every lane is an exact zero: nothing to add.
    bool all_zero = true;
    for (int v = 0; v < kVecs; ++v) {
      all_zero = all_zero && t.pmm[base + v][0] == 0.0 && t.pmm[base + v][1] == 0.0;
    }
    if (all_zero) continue;
    Lane2 wl[kVecs];
    std::copy(&s.nodes.w[base], &s.nodes.w[base] + kVecs, wl);
    s.rec.columns<kVecs>(m, &s.nodes.z[base], &t.pmm[base], [&](int j, const Lane2* p) {
      Lane2* qj = &t.q[static_cast<std::size_t>(j) * kVecs];
      for (int v = 0; v < kVecs; ++v) qj[v] += wl[v] * p[v];
    });
  }
  // Each pair's sums with the sign of the parity of l - m: acc_l += Σ_b q_l,b F±_b.
  // Pairs past the last have q = 0 (zero weights) and their sums are read as zero.
  const int lanes = std::min(kLanes, s.pairs - batch * kLanes);
  Lane2 fl[2][kLanes][3];  // [parity][lane][cos RGB, sin RGB]
  std::fill(&fl[0][0][0], &fl[0][0][0] + 2 * kLanes * 3, zero);
  for (int b = 0; b < lanes; ++b) {
    const std::size_t pair = static_cast<std::size_t>(batch * kLanes + b);
    const double* f = &s.fourier[(pair * s.ulp + um) * 12];
    for (int c = 0; c < 3; ++c) {
      fl[0][b][c] = Lane2{f[2 * c], f[2 * c + 1]};
      fl[1][b][c] = Lane2{f[6 + 2 * c], f[6 + 2 * c + 1]};
    }
  }
  for (std::size_t j = 0; j < len; ++j) {
    const Lane2* qj = &t.q[j * kVecs];
    const auto& fj = fl[j % 2];
    Lane2 a[3] = {t.acc[3 * j], t.acc[3 * j + 1], t.acc[3 * j + 2]};
    for (int b = 0; b < kLanes; ++b) {
      const double qb = qj[b / 2][b % 2];
      for (int c = 0; c < 3; ++c) a[c] += qb * fj[b][c];
    }
    std::copy(a, a + 3, &t.acc[3 * j]);
  }
}

// The coefficients (l, ±m) of one order m. P̄_m^m of every node is d_m sin^m θ at the
// block's first order and follows the diagonal recurrence through the block.
void project_order(const OrderPass& s, int m, bool block_start, OrderScratch& t, ShCoeffs& coeffs) {
  const Lane2 zero = {0.0, 0.0};
  if (block_start) {
    const double dscale = s.rec.diagonal_scale(m);
    for (std::size_t i = 0; i < s.nodes.vecs; ++i) {
      t.pmm[i] = Lane2{std::pow(s.nodes.s[i][0], m), std::pow(s.nodes.s[i][1], m)} * dscale;
    }
  } else {
    const double d = s.rec.diag(m);
    for (std::size_t i = 0; i < s.nodes.vecs; ++i) t.pmm[i] *= d * s.nodes.s[i];
  }
  const auto um = static_cast<std::size_t>(m);
  const std::size_t len = s.ulp - um;  // l = m..L
  std::fill(t.acc.begin(), t.acc.begin() + static_cast<std::ptrdiff_t>(len * 3), zero);
  for (int batch = 0; batch < s.nodes.batches; ++batch) add_batch(s, m, batch, len, t);
  // Column integral of cos mφ over a texel of width Δφ centred on φ_x is
  // Δφ sinc(mΔφ/2) cos mφ_x (likewise sin): exact in φ for the piecewise-constant map.
  const double sigma = s.integral ? detail::sinc(0.5 * m * s.dphi) : 1.0;
  const double scale = s.dphi * sigma * (m > 0 ? kSqrt2 : 1.0);
  for (std::size_t j = 0; j < len; ++j) {
    const int l = m + static_cast<int>(j);
    const Lane2* a = &t.acc[3 * j];
    coeffs.at(l, m) = ShRgb(a[0][0], a[0][1], a[1][0]) * scale;
    if (m > 0) coeffs.at(l, -m) = ShRgb(a[1][1], a[2][0], a[2][1]) * scale;
  }
}

}  // namespace

ShCoeffs sh_project(const EnvMap& map, int max_band, const ProgressFn& progress,
                    ShQuadrature quadrature) {
  if (map.empty()) throw Error(ErrorCode::kInvalidArgument, "SH projection of an empty map");
  detail::check_sh_band(max_band);
  const int w = map.width();
  const int h = map.height();
  const int lp = max_band + 1;
  const bool integral = quadrature == ShQuadrature::kTexelIntegral;
  const int k_points = integral ? row_quadrature_points(max_band, h) : 1;

  // Work units: W·(L+1) per row for the Fourier sums, then K·H·(L-m+1) per order m.
  const long long fourier_units = static_cast<long long>(w) * lp;
  const long long total_units = fourier_units * h +
                                static_cast<long long>(k_points) * h * lp * (lp + 1) / 2;
  ProgressTracker tracker(progress, total_units);

  // Rows y and h-1-y mirror each other through the equator: their θ nodes are π - θ of each
  // other (Gauss–Legendre nodes are symmetric), with equal weights, and
  // P̄_l^m(-z) = (-1)^(l+m) P̄_l^m(z) (P_l^m has the parity of l - m). So one set of Legendre
  // values serves both rows of a pair, each row's Fourier sums entering with the sign of its
  // parity: the pair contributes q_l·(F_north + F_south) for even l - m and
  // q_l·(F_north - F_south) for odd l - m. That halves the L² part. The middle row of an odd
  // height is its own mirror: it pairs with nothing (F_south = 0).
  const std::vector<double> fourier = pair_fourier_sums(map, max_band, tracker, fourier_units);
  tracker.throw_if_cancelled();
  const ThetaNodes nodes = theta_nodes(map, k_points, integral);

  // Stage 2, parallel over blocks of kOrderBlock orders m: each m owns its coefficients
  // (l, ±m) and adds the pairs in pair order, so the result does not depend on the thread
  // count or scheduling. P̄_m^m of every node starts at the block's first order as
  // d_m sin^m θ and then follows the diagonal recurrence through the block: one pow per node
  // per block instead of per order, and the same operations for an order whichever thread
  // runs its block.
  ShCoeffs coeffs(max_band);
  const LegendreRecurrence rec(max_band);
  const OrderPass pass{rec, nodes, fourier, (h + 1) / 2, static_cast<std::size_t>(lp),
                       static_cast<std::size_t>(k_points), kTwoPi / w, integral};
  const int blocks = (lp + kOrderBlock - 1) / kOrderBlock;
  tbb::parallel_for(tbb::blocked_range<int>(0, blocks, 1), [&](const tbb::blocked_range<int>& bs) {
    OrderScratch scratch(pass);
    for (int block = bs.begin(); block != bs.end(); ++block) {
      const int m_begin = block * kOrderBlock;
      const int m_end = std::min(lp, m_begin + kOrderBlock);
      for (int m = m_begin; m < m_end; ++m) {
        if (tracker.cancelled()) return;
        project_order(pass, m, m == m_begin, scratch, coeffs);
        tracker.advance(static_cast<long long>(k_points) * h * (lp - m));
      }
    }
  });
  tracker.throw_if_cancelled();
  tracker.finish();
  return coeffs;
}

}  // namespace ibl
