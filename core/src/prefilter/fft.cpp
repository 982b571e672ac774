#include "prefilter/fft.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "ibl/error.h"
#include "ibl/types.h"

namespace ibl::detail {
namespace {

bool is_pow2(int n) { return n >= 1 && (n & (n - 1)) == 0; }

int log2_of_pow2(int n) {
  int bits = 0;
  while ((1 << bits) < n) ++bits;
  return bits;
}

// e^{iπ j/n} for any integer j. The index is reduced in integers, first modulo 2n and then to
// the nearest quarter turn k·π/2 plus a residual angle in [-π/4, π/4]: cos and sin are
// evaluated only on the residual and the quarter turns are applied exactly, so every value
// is accurate to about an ulp whatever j (computing cos(m·φ) from a rounded φ instead would
// lose m ulps), and quarter turns such as the twiddle -i come out exact.
Complex unit_root(long long j, int n) {
  const long long period = 2LL * n;
  long long r = j % period;
  if (r < 0) r += period;
  // Angle π r / n = k π/2 + π d / (2n) with k = round(2r / n) and d = 2r - k n, |d| <= n/2.
  const long long k = (4 * r + n) / (2LL * n);
  const long long d = 2 * r - k * n;
  const double residual = kPi * static_cast<double>(d) / (2.0 * n);
  const double c = std::cos(residual);
  const double s = std::sin(residual);
  switch (k % 4) {
    case 0: return {c, s};
    case 1: return {-s, c};
    case 2: return {-c, -s};
    default: return {s, -c};
  }
}

Complex mul(const Complex& a, const Complex& b) {
  return {a.re * b.re - a.im * b.im, a.re * b.im + a.im * b.re};
}
Complex conj(const Complex& a) { return {a.re, -a.im}; }

// Length of the power-of-two transform a ComplexFft of length n runs on: n itself, or for
// Bluestein the smallest power of two that holds the linear convolution of two length-n
// sequences without wrap-around (2n - 1 values).
int transform_length(int n) {
  if (n < 1) {
    throw Error(ErrorCode::kInvalidArgument, "FFT length must be >= 1, got " + std::to_string(n));
  }
  if (is_pow2(n)) return n;
  int m = 1;
  while (m < 2 * n - 1) m *= 2;
  return m;
}

int inner_length(int n) {
  if (n < 1) {
    throw Error(ErrorCode::kInvalidArgument, "FFT length must be >= 1, got " + std::to_string(n));
  }
  return n % 2 == 0 ? n / 2 : n;
}

}  // namespace

Radix2Fft::Radix2Fft(int n) : n_(n) {
  if (!is_pow2(n)) {
    throw Error(ErrorCode::kInvalidArgument,
                "radix-2 FFT length must be a power of two, got " + std::to_string(n));
  }
  const int bits = log2_of_pow2(n);
  swap_with_.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    int r = 0;
    for (int b = 0; b < bits; ++b) {
      if ((i >> b) & 1) r |= 1 << (bits - 1 - b);
    }
    swap_with_[static_cast<std::size_t>(i)] = r;
  }
  twiddles_.resize(static_cast<std::size_t>(n - 1));
  for (int h = 1; h < n; h *= 2) {
    for (int j = 0; j < h; ++j) {
      // e^{-iπ j/h} = e^{-2πi j/(2h)}: the twiddle of a butterfly pass joining halves of h.
      twiddles_[static_cast<std::size_t>(h - 1 + j)] = conj(unit_root(j, h));
    }
  }
}

void Radix2Fft::transform(Complex* data, int sign) const {
  for (int i = 0; i < n_; ++i) {
    const int j = swap_with_[static_cast<std::size_t>(i)];
    if (i < j) std::swap(data[i], data[j]);
  }
  // The stored twiddles are those of the forward sign; the inverse uses their conjugates.
  const double flip = sign < 0 ? 1.0 : -1.0;
  int h = 1;
  if (n_ >= 4) {
    // The first two passes (h = 1, 2) fused: their twiddles are 1 and ∓i, so they need no
    // multiplications, and the generic loop below would spend most of its time on loop
    // overhead for such short runs.
    for (int start = 0; start < n_; start += 4) {
      Complex* a = data + start;
      const Complex s0{a[0].re + a[1].re, a[0].im + a[1].im};
      const Complex d0{a[0].re - a[1].re, a[0].im - a[1].im};
      const Complex s1{a[2].re + a[3].re, a[2].im + a[3].im};
      const Complex d1{a[2].re - a[3].re, a[2].im - a[3].im};
      // d1 times the pass-2 twiddle e^{∓iπ/2} = ∓i (forward: -i, inverse: +i).
      const Complex t{flip * d1.im, -flip * d1.re};
      a[0] = Complex{s0.re + s1.re, s0.im + s1.im};
      a[2] = Complex{s0.re - s1.re, s0.im - s1.im};
      a[1] = Complex{d0.re + t.re, d0.im + t.im};
      a[3] = Complex{d0.re - t.re, d0.im - t.im};
    }
    h = 4;
  }
  for (; h < n_; h *= 2) {
    const Complex* tw = &twiddles_[static_cast<std::size_t>(h - 1)];
    for (int start = 0; start < n_; start += 2 * h) {
      Complex* a = data + start;
      Complex* b = a + h;
      for (int j = 0; j < h; ++j) {
        const double wr = tw[j].re;
        const double wi = flip * tw[j].im;
        const double tr = wr * b[j].re - wi * b[j].im;
        const double ti = wr * b[j].im + wi * b[j].re;
        b[j].re = a[j].re - tr;
        b[j].im = a[j].im - ti;
        a[j].re += tr;
        a[j].im += ti;
      }
    }
  }
}

ComplexFft::ComplexFft(int n)
    : n_(n), bluestein_(!is_pow2(n)), pow2_(transform_length(n)) {
  if (!bluestein_) return;
  const auto un = static_cast<std::size_t>(n);
  const auto m = static_cast<std::size_t>(pow2_.size());
  chirp_.resize(un);
  for (std::size_t j = 0; j < un; ++j) {
    // e^{-iπ j²/n}: j² is reduced modulo 2n in integers, so large j lose nothing.
    const auto jj = static_cast<long long>(j);
    chirp_[j] = conj(unit_root(jj * jj, n));
  }
  // The convolution kernel b_j = e^{+iπ j²/n} for -n < j < n, laid out circularly in length M;
  // its transform is taken once here, with the inverse's 1/M folded in.
  kernel_.assign(m, Complex{});
  kernel_[0] = conj(chirp_[0]);
  for (std::size_t j = 1; j < un; ++j) {
    kernel_[j] = conj(chirp_[j]);
    kernel_[m - j] = conj(chirp_[j]);
  }
  pow2_.transform(kernel_.data(), -1);
  const double inv_m = 1.0 / static_cast<double>(m);
  for (Complex& k : kernel_) {
    k.re *= inv_m;
    k.im *= inv_m;
  }
}

void ComplexFft::transform(Complex* data, int sign, Complex* work) const {
  if (!bluestein_) {
    pow2_.transform(data, sign);
    return;
  }
  // Bluestein for the forward sign: X_k = c_k Σ_j (x_j c_j) conj(c_{k-j}), c_j = e^{-iπ j²/n}.
  // The inverse is the forward transform conjugated on both sides:
  // Σ_k X_k e^{+2πi jk/n} = conj(Σ_k conj(X_k) e^{-2πi jk/n}).
  const double flip = sign < 0 ? 1.0 : -1.0;
  const auto un = static_cast<std::size_t>(n_);
  const auto m = static_cast<std::size_t>(pow2_.size());
  for (std::size_t j = 0; j < un; ++j) {
    work[j] = mul(Complex{data[j].re, flip * data[j].im}, chirp_[j]);
  }
  std::fill(work + un, work + m, Complex{});
  pow2_.transform(work, -1);
  for (std::size_t k = 0; k < m; ++k) work[k] = mul(work[k], kernel_[k]);
  pow2_.transform(work, +1);
  for (std::size_t k = 0; k < un; ++k) {
    const Complex x = mul(work[k], chirp_[k]);
    data[k] = Complex{x.re, flip * x.im};
  }
}

RealFft::RealFft(int n) : n_(n), inner_(inner_length(n)) {
  if (n % 2 != 0) return;
  const auto half = static_cast<std::size_t>(n / 2);
  twiddles_.resize(half + 1);
  for (std::size_t k = 0; k <= half; ++k) {
    // e^{-2πi k/n} = e^{-iπ k/(n/2)}
    twiddles_[k] = conj(unit_root(static_cast<long long>(k), n / 2));
  }
}

std::size_t RealFft::work_size() const {
  return static_cast<std::size_t>(inner_.size()) + inner_.work_size();
}

void RealFft::forward(const double* x, Complex* spectrum, Complex* work) const {
  const auto n_in = static_cast<std::size_t>(inner_.size());
  Complex* z = work;
  Complex* rest = work + n_in;
  if (n_ % 2 != 0) {
    for (std::size_t j = 0; j < n_in; ++j) z[j] = Complex{x[j], 0.0};
    inner_.forward(z, rest);
    std::copy(z, z + spectrum_size(), spectrum);
    return;
  }
  // z_j = x_{2j} + i x_{2j+1}; its transform Z splits into the even samples' spectrum
  // E_k = (Z_k + conj Z_{h-k}) / 2 and the odd samples' O_k = (Z_k - conj Z_{h-k}) / 2i
  // (both h-periodic), and X_k = E_k + e^{-2πi k/n} O_k for k = 0..h.
  const std::size_t h = n_in;
  for (std::size_t j = 0; j < h; ++j) z[j] = Complex{x[2 * j], x[2 * j + 1]};
  inner_.forward(z, rest);
  for (std::size_t k = 0; k <= h; ++k) {
    const Complex zk = z[k == h ? 0 : k];
    const Complex zc = conj(z[k == 0 ? 0 : h - k]);
    const Complex e{0.5 * (zk.re + zc.re), 0.5 * (zk.im + zc.im)};
    // (a + ib) / 2i = (b - ia) / 2
    const Complex o{0.5 * (zk.im - zc.im), -0.5 * (zk.re - zc.re)};
    const Complex t = mul(twiddles_[k], o);
    spectrum[k] = Complex{e.re + t.re, e.im + t.im};
  }
}

void RealFft::inverse(const Complex* spectrum, double* x, Complex* work) const {
  const auto n_in = static_cast<std::size_t>(inner_.size());
  Complex* z = work;
  Complex* rest = work + n_in;
  if (n_ % 2 != 0) {
    z[0] = Complex{spectrum[0].re, 0.0};
    for (std::size_t k = 1; k < spectrum_size(); ++k) {
      z[k] = spectrum[k];
      z[n_in - k] = conj(spectrum[k]);
    }
    inner_.inverse(z, rest);
    for (std::size_t j = 0; j < n_in; ++j) x[j] = z[j].re;
    return;
  }
  // The transpose of the packing above: with X_{k+h} = conj X_{h-k} (Hermitian),
  //   x_{2j}   = Σ_{k<h} (X_k + X_{k+h}) e^{2πi jk/h},
  //   x_{2j+1} = Σ_{k<h} (X_k - X_{k+h}) e^{2πi k/n} e^{2πi jk/h};
  // both bracketed sequences are Hermitian in h, so one complex inverse transform of
  // (even part) + i (odd part) returns x_{2j} + i x_{2j+1}.
  const std::size_t h = n_in;
  for (std::size_t k = 0; k < h; ++k) {
    Complex xk = spectrum[k];
    Complex xm = conj(spectrum[h - k]);
    if (k == 0) {
      xk.im = 0.0;
      xm.im = 0.0;
    }
    const Complex ev{xk.re + xm.re, xk.im + xm.im};
    const Complex od = mul(Complex{xk.re - xm.re, xk.im - xm.im}, conj(twiddles_[k]));
    z[k] = Complex{ev.re - od.im, ev.im + od.re};
  }
  inner_.inverse(z, rest);
  for (std::size_t j = 0; j < h; ++j) {
    x[2 * j] = z[j].re;
    x[2 * j + 1] = z[j].im;
  }
}

bool LongitudeSeries::choose_fft(int width, int max_order) {
  // Operation counts per channel and row, in units of one multiply-add pair of the direct
  // sum (which costs W·(M+1) of them for the cos and sin halves together). The FFT side:
  // ~2.5 units per radix-2 butterfly (4 multiplies, 6 adds, the permutation's share), three
  // transforms of the convolution length for Bluestein plus its chirp products, and a few
  // units per sample for the packing and per order for the phases. Timed against each other
  // (W = 16..4096, M = 1..256, GCC 12 -O3, x86-64 SSE2, shared machine, best of 5), the
  // measured crossover lies at M ≈ 4-12 for powers of two (this puts it at M ≈ 8-12) and at
  // M ≈ 32-100 for Bluestein widths such as 768, 999 and 1000 (this: M ≈ 40-100); near the
  // crossover both methods cost about the same, so the exact point matters little.
  const double direct = static_cast<double>(width) * (max_order + 1.0);
  const int inner = width % 2 == 0 ? width / 2 : width;
  const int n2 = transform_length(inner);
  const double butterflies = 0.5 * n2 * log2_of_pow2(n2);
  const double passes = is_pow2(inner) ? 1.0 : 3.0;
  const double fft = 2.5 * passes * butterflies + 4.0 * width + 6.0 * (max_order + 1.0) +
                     (is_pow2(inner) ? 0.0 : 4.0 * n2);
  return fft < direct;
}

LongitudeSeries::LongitudeSeries(int width, int max_order, Convention convention, Method method)
    : width_(width),
      max_order_(max_order),
      fft_(false),
      sigma_(convention == Convention::kBlender ? -1 : +1),
      real_(1) {
  if (width < 1 || max_order < 0) {
    throw Error(ErrorCode::kInvalidArgument, "longitude series: width " + std::to_string(width) +
                                                 ", max order " + std::to_string(max_order));
  }
  switch (method) {
    case Method::kAuto: fft_ = choose_fft(width, max_order); break;
    case Method::kDirect: fft_ = false; break;
    case Method::kFft: fft_ = true; break;
  }
  // Angles in units of π/W: m φ_0 is m·W for Blender's φ_0 = π (0 otherwise), and
  // m·σ·2π(x + ½)/W is σ·m·(2x + 1).
  const long long origin = convention == Convention::kBlender ? width : 0;
  const auto orders = static_cast<std::size_t>(max_order) + 1;
  phase_.resize(orders);
  for (std::size_t m = 0; m < orders; ++m) {
    const auto lm = static_cast<long long>(m);
    phase_[m] = unit_root(lm * origin + sigma_ * lm, width);
  }
  if (fft_) {
    real_ = RealFft(width);
    return;
  }
  const auto uw = static_cast<std::size_t>(width);
  cos_tab_.resize(orders * uw);
  sin_tab_.resize(orders * uw);
  for (std::size_t m = 0; m < orders; ++m) {
    const auto lm = static_cast<long long>(m);
    for (std::size_t x = 0; x < uw; ++x) {
      const auto odd = static_cast<long long>(2 * x + 1);
      const Complex u = unit_root(lm * origin + sigma_ * lm * odd, width);
      cos_tab_[m * uw + x] = u.re;
      sin_tab_[m * uw + x] = u.im;
    }
  }
}

std::size_t LongitudeSeries::work_size() const {
  return fft_ ? real_.spectrum_size() + real_.work_size() : 0;
}

void LongitudeSeries::analyse(int channels, const double* v, double* cos_sums, double* sin_sums,
                              Complex* work) const {
  const auto uw = static_cast<std::size_t>(width_);
  const auto orders = static_cast<std::size_t>(max_order_) + 1;
  if (!fft_) {
    for (std::size_t m = 0; m < orders; ++m) {
      const double* ct = &cos_tab_[m * uw];
      const double* st = &sin_tab_[m * uw];
      for (std::size_t c = 0; c < static_cast<std::size_t>(channels); ++c) {
        const double* row = v + c * uw;
        // Four interleaved partial sums: independent dependency chains for the adds (their
        // latency, not the multiplies, bounds a single running sum).
        double ac[4] = {0, 0, 0, 0};
        double as[4] = {0, 0, 0, 0};
        std::size_t x = 0;
        for (; x + 4 <= uw; x += 4) {
          for (std::size_t k = 0; k < 4; ++k) {
            ac[k] += row[x + k] * ct[x + k];
            as[k] += row[x + k] * st[x + k];
          }
        }
        for (; x < uw; ++x) {
          ac[0] += row[x] * ct[x];
          as[0] += row[x] * st[x];
        }
        cos_sums[c * orders + m] = (ac[0] + ac[1]) + (ac[2] + ac[3]);
        sin_sums[c * orders + m] = (as[0] + as[1]) + (as[2] + as[3]);
      }
    }
    return;
  }
  Complex* spec = work;
  Complex* rest = work + real_.spectrum_size();
  for (std::size_t c = 0; c < static_cast<std::size_t>(channels); ++c) {
    real_.forward(v + c * uw, spec, rest);
    for (std::size_t m = 0; m < orders; ++m) {
      // F_{m mod W} from the stored half via F_{W-j} = conj F_j.
      const std::size_t j = m % uw;
      Complex f = 2 * j <= uw ? spec[j] : conj(spec[uw - j]);
      // Σ_x v_x e^{iσ 2π mx/W} is F_m for σ = −1 and conj F_m for σ = +1 (v real).
      if (sigma_ > 0) f = conj(f);
      const Complex t = mul(phase_[m], f);
      cos_sums[c * orders + m] = t.re;
      sin_sums[c * orders + m] = t.im;
    }
  }
}

void LongitudeSeries::synthesise(int channels, const double* a, const double* b, double* v,
                                 Complex* work) const {
  const auto uw = static_cast<std::size_t>(width_);
  const auto orders = static_cast<std::size_t>(max_order_) + 1;
  if (!fft_) {
    for (std::size_t c = 0; c < static_cast<std::size_t>(channels); ++c) {
      double* row = v + c * uw;
      std::fill(row, row + uw, 0.0);
      for (std::size_t m = 0; m < orders; ++m) {
        const double am = a[c * orders + m];
        const double bm = b[c * orders + m];
        const double* ct = &cos_tab_[m * uw];
        const double* st = &sin_tab_[m * uw];
        for (std::size_t x = 0; x < uw; ++x) row[x] += am * ct[x] + bm * st[x];
      }
    }
    return;
  }
  Complex* spec = work;
  Complex* rest = work + real_.spectrum_size();
  const std::size_t ns = real_.spectrum_size();
  for (std::size_t c = 0; c < static_cast<std::size_t>(channels); ++c) {
    std::fill(spec, spec + ns, Complex{});
    for (std::size_t m = 0; m < orders; ++m) {
      // a cos mφ + b sin mφ = Re((a − ib) e^{imφ}) = Re(D e^{iσ 2π mx/W}) with D = (a − ib)·phase;
      // as a term of e^{+2πi jx/W}, j = m mod W, its coefficient is D (σ = +1) or conj D.
      Complex d = mul(Complex{a[c * orders + m], -b[c * orders + m]}, phase_[m]);
      if (sigma_ < 0) d = conj(d);
      // Re(d e^{2πi jx/W}) is the Hermitian pair d/2 at j and conj(d)/2 at W − j; the stored
      // half keeps whichever lies in [0, W/2], and a self-paired j (0 or W/2) keeps Re d.
      const std::size_t j = m % uw;
      if (j == 0 || 2 * j == uw) {
        spec[j].re += d.re;
      } else if (2 * j < uw) {
        spec[j].re += 0.5 * d.re;
        spec[j].im += 0.5 * d.im;
      } else {
        spec[uw - j].re += 0.5 * d.re;
        spec[uw - j].im -= 0.5 * d.im;
      }
    }
    real_.inverse(spec, v + c * uw, rest);
  }
}

}  // namespace ibl::detail
