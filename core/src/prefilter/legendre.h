// The fully normalised associated Legendre functions of the real SH basis (prefilter/sh.h),
// run by order in SIMD lanes: shared by the basis, the projection and the rendering.
#pragma once

#include <cmath>
#include <cstddef>
#include <vector>

namespace ibl::detail {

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

// Triangular index of the Legendre table, m >= 0.
inline std::size_t tri(int l, int m) { return static_cast<std::size_t>(l * (l + 1) / 2 + m); }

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

}  // namespace ibl::detail
