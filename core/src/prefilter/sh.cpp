#include "prefilter/sh.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>

#include "prefilter/fft.h"
#include "ibl/error.h"
#include "prefilter/zonal.h"

namespace ibl {
namespace {

constexpr double kSqrt2 = 1.41421356237309504880;
// P̄_0^0 = Y_00 = 1 / sqrt(4π).
constexpr double kY00 = 0.28209479177387814347;

// Two doubles as one value, a GCC/Clang vector extension (the compiler lowers it to the
// target's SIMD registers, one SSE2 register on x86-64, or to scalar code). Written out
// because GCC 12 -O3 left the fixed-size lane loops below scalar (measured: mulsd only).
typedef double Lane2 __attribute__((vector_size(16)));
// Row pairs (or Gauss–Legendre nodes) whose Legendre recurrences run side by side: 8 lanes
// are 4 SSE2 vectors, enough independent chains to cover the recurrence's latency.
constexpr int kLanes = 8;
constexpr int kVecs = kLanes / 2;
// Orders per task of the projection's second stage: one pow per node per block.
constexpr int kOrderBlock = 8;

void check_band(int max_band) {
  if (max_band < 0 || max_band > kShMaxBand) {
    throw Error(ErrorCode::kInvalidArgument, "SH band must lie in [0, " +
                                                 std::to_string(kShMaxBand) + "], got " +
                                                 std::to_string(max_band));
  }
}

void check_coeffs(const ShCoeffs& coeffs) {
  if (coeffs.max_band < 0) throw Error(ErrorCode::kInvalidArgument, "SH coefficients are empty");
  check_band(coeffs.max_band);
  if (coeffs.c.size() != static_cast<std::size_t>(sh_count(coeffs.max_band))) {
    throw Error(ErrorCode::kInvalidArgument,
                "SH coefficients: expected " + std::to_string(sh_count(coeffs.max_band)) +
                    " values for band " + std::to_string(coeffs.max_band) + ", got " +
                    std::to_string(coeffs.c.size()));
  }
}

std::size_t idx(int l, int m) { return static_cast<std::size_t>(sh_index(l, m)); }
// Triangular index of the Legendre table, m >= 0.
std::size_t tri(int l, int m) { return static_cast<std::size_t>(l * (l + 1) / 2 + m); }

// The fully normalised associated Legendre functions P̄_l^m(z) = K_lm P_l^m(z) (no
// Condon–Shortley phase), so that Y_lm = √2 P̄_l^m cos mφ etc. They are computed by the
// standard normalised recurrences (e.g. Holmes & Featherstone 2002, J. Geodesy 76, eqs. 11-13,
// there with a 4π normalisation instead of our 1):
//   P̄_0^0 = 1/√(4π),  P̄_m^m = √((2m+1)/(2m)) sin θ · P̄_{m-1}^{m-1},
//   P̄_{m+1}^m = √(2m+3) z P̄_m^m,
//   P̄_l^m = a_lm (z P̄_{l-1}^m - b_lm P̄_{l-2}^m),
//   a_lm = √((4l²-1)/(l²-m²)),  b_lm = √(((l-1)²-m²)/(4(l-1)²-1)).
// Every quantity stays O(√l): no factorials, nothing overflows at any band we accept. The
// only loss is harmless underflow of sin^m θ for large m right at the poles, where the true
// values are below 1e-300.
//
// The factors a_lm, b_lm are stored by order m, each column contiguous in l (offset
// column(m) + l - m), since every loop runs the recurrence up one column. columns<V>() runs
// 2V columns of the same m at once, at 2V different z, in V vectors: the lanes share the
// factors, and the V independent dependency chains hide the latency of the recurrence's
// three dependent operations per step (a single chain would be latency bound).
class LegendreRecurrence {
 public:
  explicit LegendreRecurrence(int max_band)
      : max_band_(max_band),
        a_(column(max_band + 1)),
        b_(column(max_band + 1)),
        diag_(static_cast<std::size_t>(max_band) + 1),
        sub_(static_cast<std::size_t>(max_band) + 1) {
    for (int m = 0; m <= max_band; ++m) {
      const double dm = m;
      diag_[static_cast<std::size_t>(m)] = m > 0 ? std::sqrt((2.0 * dm + 1.0) / (2.0 * dm)) : 1.0;
      sub_[static_cast<std::size_t>(m)] = std::sqrt(2.0 * dm + 3.0);
      const std::size_t c = column(m) - static_cast<std::size_t>(m);
      for (int l = m + 2; l <= max_band; ++l) {
        const double dl = l;
        a_[c + static_cast<std::size_t>(l)] = std::sqrt((4.0 * dl * dl - 1.0) / (dl * dl - dm * dm));
        b_[c + static_cast<std::size_t>(l)] =
            std::sqrt(((dl - 1.0) * (dl - 1.0) - dm * dm) / (4.0 * (dl - 1.0) * (dl - 1.0) - 1.0));
      }
    }
  }

  int max_band() const { return max_band_; }
  double diag(int m) const { return diag_[static_cast<std::size_t>(m)]; }

  // Offset of order m's column in any array laid out by order: columns m' < m hold
  // L + 1 - m' values each.
  std::size_t column(int m) const {
    if (m == 0) return 0;
    const auto um = static_cast<std::size_t>(m);
    return um * (static_cast<std::size_t>(max_band_) + 1) - um * (um - 1) / 2;
  }

  // P̄_l^m(z) for every l <= max_band, 0 <= m <= l, into out[tri(l, m)]; s = sin θ >= 0.
  void all(double z, double s, double* out) const {
    double pmm = kY00;
    const Lane2 zv = {z, 0.0};
    for (int m = 0; m <= max_band_; ++m) {
      if (m > 0) pmm *= diag_[static_cast<std::size_t>(m)] * s;
      const Lane2 pv = {pmm, 0.0};
      columns<1>(m, &zv, &pv, [&](int j, const Lane2* p) { out[tri(m + j, m)] = p[0][0]; });
    }
  }

  // P̄_l^m(z_b) for l = m..max_band and the 2V lanes of z (V vectors), from each lane's
  // P̄_m^m: calls emit(j, p) with p = P̄_{m+j}^m of every lane for j = 0..max_band - m, in
  // increasing j.
  template <int V, typename Emit>
  void columns(int m, const Lane2* z, const Lane2* pmm, Emit&& emit) const {
    // Lanes in local arrays, so no store by emit() can alias them.
    Lane2 zl[V];
    Lane2 p0[V];
    Lane2 p1[V];
    for (int v = 0; v < V; ++v) {
      zl[v] = z[v];
      p0[v] = pmm[v];
    }
    emit(0, p0);
    if (m == max_band_) return;
    const double sub = sub_[static_cast<std::size_t>(m)];
    for (int v = 0; v < V; ++v) p1[v] = sub * zl[v] * p0[v];
    emit(1, p1);
    const double* a = &a_[column(m)];
    const double* bf = &b_[column(m)];
    const int n = max_band_ - m;
    for (int j = 2; j <= n; ++j) {
      const double aj = a[j];
      const double bj = bf[j];
      Lane2 p2[V];
      for (int v = 0; v < V; ++v) {
        p2[v] = aj * (zl[v] * p1[v] - bj * p0[v]);
        p0[v] = p1[v];
        p1[v] = p2[v];
      }
      emit(j, p2);
    }
  }

  // P̄_m^m / sin^m θ: the product of the diagonal factors.
  double diagonal_scale(int m) const {
    double d = kY00;
    for (int k = 1; k <= m; ++k) d *= diag_[static_cast<std::size_t>(k)];
    return d;
  }

 private:
  int max_band_;
  std::vector<double> a_;
  std::vector<double> b_;
  std::vector<double> diag_;
  std::vector<double> sub_;
};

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

double sinc(double x) { return x == 0.0 ? 1.0 : std::sin(x) / x; }

}  // namespace

ShCoeffs::ShCoeffs(int band) : max_band(band) {
  check_band(band);
  c.assign(static_cast<std::size_t>(sh_count(band)), ShRgb(0.0, 0.0, 0.0));
}

void sh_basis(int max_band, const Vec3& dir, double* out) {
  check_band(max_band);
  const double len = dir.length();
  if (!std::isfinite(len) || len == 0.0) {
    throw Error(ErrorCode::kInvalidArgument, "SH basis: direction must be finite and non-zero");
  }
  const Vec3 d = dir / len;
  const double s = std::hypot(d.x, d.y);  // sin θ without cancellation near the poles
  // cos φ, sin φ; at the poles any φ will do since every m > 0 term carries sin^m θ = 0.
  const double cphi = s > 0.0 ? d.x / s : 1.0;
  const double sphi = s > 0.0 ? d.y / s : 0.0;
  const LegendreRecurrence rec(max_band);
  std::vector<double> p(tri(max_band + 1, 0));
  rec.all(d.z, s, p.data());
  // cos mφ, sin mφ by the rotation recurrence (angle addition); error grows like m·ε only.
  double cm = 1.0;
  double sm = 0.0;
  for (int m = 0; m <= max_band; ++m) {
    for (int l = m; l <= max_band; ++l) {
      const double v = p[tri(l, m)];
      if (m == 0) {
        out[idx(l, 0)] = v;
      } else {
        out[idx(l, m)] = kSqrt2 * v * cm;
        out[idx(l, -m)] = kSqrt2 * v * sm;
      }
    }
    const double cn = cm * cphi - sm * sphi;
    sm = sm * cphi + cm * sphi;
    cm = cn;
  }
}

std::vector<double> sh_basis(int max_band, const Vec3& dir) {
  check_band(max_band);
  std::vector<double> out(static_cast<std::size_t>(sh_count(max_band)));
  sh_basis(max_band, dir, out.data());
  return out;
}

ShCoeffs sh_project(const EnvMap& map, int max_band, const ProgressFn& progress,
                    ShQuadrature quadrature) {
  if (map.empty()) throw Error(ErrorCode::kInvalidArgument, "SH projection of an empty map");
  check_band(max_band);
  const int w = map.width();
  const int h = map.height();
  const int lp = max_band + 1;
  const auto uw = static_cast<std::size_t>(w);
  const auto ulp = static_cast<std::size_t>(lp);
  const bool integral = quadrature == ShQuadrature::kTexelIntegral;
  const int k_points = integral ? row_quadrature_points(max_band, h) : 1;
  const auto uk = static_cast<std::size_t>(k_points);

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
  const int pairs = (h + 1) / 2;
  const auto upairs = static_cast<std::size_t>(pairs);

  // Stage 1, parallel over pairs: each row's Fourier sums Σ_x L(x) cos mφ_x, Σ_x L(x) sin mφ_x
  // (per channel) by the longitude series (an FFT of the row at high bands), stored per
  // (pair, m) as 12 doubles: (north + south) cos RGB, sin RGB, then (north - south) likewise.
  const detail::LongitudeSeries series(w, max_band, map.convention());
  std::vector<double> fourier(upairs * ulp * 12);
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
        tracker.advance(fourier_units);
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
  tracker.throw_if_cancelled();

  // The θ nodes of every north row: cos θ, sin θ and weight ω with
  // Σ_k ω_k f(θ_k) ≈ ∫_row f sin θ dθ, laid out in batches of kLanes pairs, lane fastest:
  // node (pair, k) is lane pair % kLanes of the kVecs vectors at ((pair / kLanes)·K + k)·kVecs.
  // Lanes past the last pair have zero weight and zero sin θ, so they add exact zeros.
  const double dphi = kTwoPi / w;
  const int batches = (pairs + kLanes - 1) / kLanes;
  const std::size_t vecs = static_cast<std::size_t>(batches) * uk * kVecs;
  const Lane2 zero = {0.0, 0.0};
  std::vector<Lane2> node_z(vecs, zero), node_s(vecs, zero), node_w(vecs, zero);
  {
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
          node_z[i][lane] = std::cos(theta);
          node_s[i][lane] = std::sin(theta);
          node_w[i][lane] = half * rule.weights[k] * std::sin(theta);
        } else {
          // Midpoint rule with the exact texel solid angle (divided by Δφ, applied later).
          node_z[i][lane] = std::cos(mid);
          node_s[i][lane] = std::sin(mid);
          node_w[i][lane] = map.texel_solid_angle(y) / dphi;
        }
      }
    }
  }

  // Stage 2, parallel over blocks of kOrderBlock orders m: each m owns its coefficients
  // (l, ±m) and adds the pairs in pair order, so the result does not depend on the thread
  // count or scheduling. P̄_m^m of every node starts at the block's first order as
  // d_m sin^m θ and then follows the diagonal recurrence through the block: one pow per node
  // per block instead of per order, and the same operations for an order whichever thread
  // runs its block.
  ShCoeffs coeffs(max_band);
  const LegendreRecurrence rec(max_band);
  const int blocks = (lp + kOrderBlock - 1) / kOrderBlock;
  tbb::parallel_for(tbb::blocked_range<int>(0, blocks, 1), [&](const tbb::blocked_range<int>& bs) {
    std::vector<Lane2> pmm(vecs);
    std::vector<Lane2> q(ulp * kVecs);
    std::vector<Lane2> acc(ulp * 3);  // per l: cos RGB, sin RGB as 3 vectors
    for (int block = bs.begin(); block != bs.end(); ++block) {
      const int m_begin = block * kOrderBlock;
      const int m_end = std::min(lp, m_begin + kOrderBlock);
      for (int m = m_begin; m < m_end; ++m) {
        if (tracker.cancelled()) return;
        if (m == m_begin) {
          const double dscale = rec.diagonal_scale(m);
          for (std::size_t i = 0; i < vecs; ++i) {
            pmm[i] = Lane2{std::pow(node_s[i][0], m), std::pow(node_s[i][1], m)} * dscale;
          }
        } else {
          const double d = rec.diag(m);
          for (std::size_t i = 0; i < vecs; ++i) pmm[i] *= d * node_s[i];
        }
        const auto um = static_cast<std::size_t>(m);
        const std::size_t len = ulp - um;  // l = m..L
        std::fill(acc.begin(), acc.begin() + static_cast<std::ptrdiff_t>(len * 3), zero);
        for (int batch = 0; batch < batches; ++batch) {
          // q_j = Σ_k ω_k P̄_{m+j}^m(z_k) of each pair of the batch (lanes): the row's
          // θ-integral of each Legendre function.
          std::fill(q.begin(), q.begin() + static_cast<std::ptrdiff_t>(len * kVecs), zero);
          for (std::size_t k = 0; k < uk; ++k) {
            const std::size_t base = (static_cast<std::size_t>(batch) * uk + k) * kVecs;
            // Past the poles' underflow every lane is an exact zero: nothing to add.
            bool all_zero = true;
            for (int v = 0; v < kVecs; ++v) {
              all_zero = all_zero && pmm[base + v][0] == 0.0 && pmm[base + v][1] == 0.0;
            }
            if (all_zero) continue;
            Lane2 wl[kVecs];
            std::copy(&node_w[base], &node_w[base] + kVecs, wl);
            rec.columns<kVecs>(m, &node_z[base], &pmm[base], [&](int j, const Lane2* p) {
              Lane2* qj = &q[static_cast<std::size_t>(j) * kVecs];
              for (int v = 0; v < kVecs; ++v) qj[v] += wl[v] * p[v];
            });
          }
          // Each pair's sums with the sign of the parity of l - m: acc_l += Σ_b q_l,b F±_b.
          // Pairs past the last have q = 0 (zero weights) and their sums are read as zero.
          const int lanes = std::min(kLanes, pairs - batch * kLanes);
          Lane2 fl[2][kLanes][3];  // [parity][lane][cos RGB, sin RGB]
          std::fill(&fl[0][0][0], &fl[0][0][0] + 2 * kLanes * 3, zero);
          for (int b = 0; b < lanes; ++b) {
            const std::size_t pair = static_cast<std::size_t>(batch * kLanes + b);
            const double* f = &fourier[(pair * ulp + um) * 12];
            for (int c = 0; c < 3; ++c) {
              fl[0][b][c] = Lane2{f[2 * c], f[2 * c + 1]};
              fl[1][b][c] = Lane2{f[6 + 2 * c], f[6 + 2 * c + 1]};
            }
          }
          for (std::size_t j = 0; j < len; ++j) {
            const Lane2* qj = &q[j * kVecs];
            const auto& fj = fl[j % 2];
            Lane2 a[3] = {acc[3 * j], acc[3 * j + 1], acc[3 * j + 2]};
            for (int b = 0; b < kLanes; ++b) {
              const double qb = qj[b / 2][b % 2];
              for (int c = 0; c < 3; ++c) a[c] += qb * fj[b][c];
            }
            std::copy(a, a + 3, &acc[3 * j]);
          }
        }
        // Column integral of cos mφ over a texel of width Δφ centred on φ_x is
        // Δφ sinc(mΔφ/2) cos mφ_x (likewise sin): exact in φ for the piecewise-constant map.
        const double sigma = integral ? sinc(0.5 * m * dphi) : 1.0;
        const double scale = dphi * sigma * (m > 0 ? kSqrt2 : 1.0);
        for (std::size_t j = 0; j < len; ++j) {
          const int l = m + static_cast<int>(j);
          const Lane2* a = &acc[3 * j];
          coeffs.at(l, m) = ShRgb(a[0][0], a[0][1], a[1][0]) * scale;
          if (m > 0) coeffs.at(l, -m) = ShRgb(a[1][1], a[2][0], a[2][1]) * scale;
        }
        tracker.advance(static_cast<long long>(k_points) * h * (lp - m));
      }
    }
  });
  tracker.throw_if_cancelled();
  tracker.finish();
  return coeffs;
}

std::vector<double> sh_filter_factors(const ShFilter& filter, int max_band) {
  check_band(max_band);
  const auto n = static_cast<std::size_t>(max_band) + 1;
  if (!filter.band_factors.empty() && filter.band_factors.size() < n) {
    throw Error(ErrorCode::kInvalidArgument,
                "SH filter: " + std::to_string(filter.band_factors.size()) +
                    " band factors for band " + std::to_string(max_band));
  }
  if (!std::isfinite(filter.window_width) || filter.window_width < 0.0) {
    throw Error(ErrorCode::kInvalidArgument, "SH filter: window width must be finite and >= 0");
  }
  const double width = filter.window_width > 0.0 ? filter.window_width : max_band + 1.0;
  std::vector<double> f(n);
  for (std::size_t l = 0; l < n; ++l) {
    double v = filter.band_factors.empty() ? 1.0 : filter.band_factors[l];
    const double dl = static_cast<double>(l);
    const double x = kPi * dl / width;
    // Sloan 2008, "Stupid SH Tricks", windowing: σ-factors vanish at and past the width.
    switch (filter.window) {
      case ShWindow::kNone:
        break;
      case ShWindow::kHanning:
        v *= dl < width ? 0.5 * (1.0 + std::cos(x)) : 0.0;
        break;
      case ShWindow::kLanczos:
        v *= dl < width ? sinc(x) : 0.0;
        break;
    }
    f[l] = v;
  }
  return f;
}

ShCoeffs sh_apply(const ShCoeffs& coeffs, const ShFilter& filter) {
  check_coeffs(coeffs);
  const std::vector<double> f = sh_filter_factors(filter, coeffs.max_band);
  ShCoeffs out = coeffs;
  for (int l = 0; l <= coeffs.max_band; ++l) {
    for (int m = -l; m <= l; ++m) out.at(l, m) *= f[static_cast<std::size_t>(l)];
  }
  return out;
}

ShRgb sh_evaluate(const ShCoeffs& coeffs, const Vec3& dir, const ShFilter& filter) {
  check_coeffs(coeffs);
  const std::vector<double> f = sh_filter_factors(filter, coeffs.max_band);
  const std::vector<double> y = sh_basis(coeffs.max_band, dir);
  ShRgb sum(0.0, 0.0, 0.0);
  for (int l = 0; l <= coeffs.max_band; ++l) {
    ShRgb band(0.0, 0.0, 0.0);
    for (int m = -l; m <= l; ++m) band += coeffs.at(l, m) * y[idx(l, m)];
    sum += band * f[static_cast<std::size_t>(l)];
  }
  return sum;
}

EnvMap sh_render(const ShCoeffs& coeffs, int width, int height, const ShFilter& filter,
                 Convention convention, const ProgressFn& progress) {
  check_coeffs(coeffs);
  EnvMap out(width, height, convention);  // throws kBadSize
  const int lmax = coeffs.max_band;
  const std::vector<double> f = sh_filter_factors(filter, lmax);
  const auto ulp = static_cast<std::size_t>(lmax) + 1;
  const auto uw = static_cast<std::size_t>(width);
  const LegendreRecurrence rec(lmax);

  // The filtered coefficients regrouped by order, contiguous in l as the recurrence runs:
  // 6 doubles (3 vectors) per (l, m) at rec.column(m) + l - m: f_l k_m c_{l,m} RGB, then
  // f_l k_m c_{l,-m} RGB (zero for m = 0), with k_m = √2 for m > 0 (the real basis' factor).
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

  // Each row is Σ_m G_m cos mφ + H_m sin mφ with the row's Fourier coefficients
  // G_m = Σ_l f_l k_m P̄_l^m(z) c_{l,m} (H_m likewise with c_{l,-m}); the longitude series sums
  // it over the row (an inverse FFT at high bands). Rows y and H-1-y mirror each other
  // (z -> -z, P̄_l^m(-z) = (-1)^(l+m) P̄_l^m(z)), so one recurrence gives both: with E the sum
  // over even l - m and O over odd, G = E + O in the north row and E - O in the south one.
  // Batches of kLanes pairs run the recurrence side by side (see LegendreRecurrence).
  const detail::LongitudeSeries series(width, lmax, convention);
  const int pairs = (height + 1) / 2;
  const int batches = (pairs + kLanes - 1) / kLanes;
  ProgressTracker tracker(progress, height);
  tbb::parallel_for(tbb::blocked_range<int>(0, batches, 1), [&](const tbb::blocked_range<int>& bs) {
    std::vector<Lane2> p(ulp * kVecs);
    // Per row of the batch (2·kLanes, north rows then south rows): G then H, 3·(L+1) each,
    // channel-major as the longitude series reads them.
    std::vector<double> g(2 * kLanes * 3 * ulp), hs(2 * kLanes * 3 * ulp);
    std::vector<double> row(3 * uw);
    std::vector<detail::Complex> work(series.work_size());
    for (int batch = bs.begin(); batch != bs.end(); ++batch) {
      if (tracker.cancelled()) return;
      const int first = batch * kLanes;
      const int lanes = std::min(kLanes, pairs - first);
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
        const Lane2* cm = &coef[rec.column(m) * 3];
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
          series.synthesise(3, &g[slot], &hs[slot], row.data(), work.data());
          float* dst = out.data() + 3 * uw * static_cast<std::size_t>(rows[r]);
          for (std::size_t x = 0; x < uw; ++x) {
            dst[3 * x] = static_cast<float>(row[x]);
            dst[3 * x + 1] = static_cast<float>(row[uw + x]);
            dst[3 * x + 2] = static_cast<float>(row[2 * uw + x]);
          }
        }
        tracker.advance(nrows);
      }
    }
  });
  tracker.throw_if_cancelled();
  tracker.finish();
  return out;
}

}  // namespace ibl
