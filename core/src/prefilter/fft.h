// Internal to the core: discrete Fourier transforms in double precision, and the Fourier
// series in longitude of one equirect row built on them (used by sh_project.cpp and
// sh_render.cpp). Not a public header: nothing here is part of the library's surface.
//
// Every transform is a plain object made once per length (twiddles, bit reversal and chirps
// precomputed), used read-only from any number of threads; each call gets its work memory
// from the caller (work_size() values), so nothing is allocated or shared in the hot loops.
#pragma once

#include <cstddef>
#include <vector>

#include "ibl/convention.h"

namespace ibl::detail {

// A plain pair rather than std::complex: without -ffast-math, std::complex's operator* must
// honour C99 Annex G (infinities, NaN recovery) and GCC emits a call to __muldc3 for it, which
// would dominate the butterflies. Our values are always finite.
struct Complex {
  double re = 0.0;
  double im = 0.0;
};

// In-place unnormalised DFT of a power-of-two length n (n >= 1) by the iterative radix-2
// Cooley–Tukey algorithm: a bit-reversal permutation, then log2(n) passes of decimation-in-time
// butterflies (Cooley & Tukey 1965; the loop structure as in Press et al., Numerical Recipes,
// 3rd ed., section 12.2). Twiddles are kept per pass in one contiguous run each, so every pass
// reads them sequentially, and each is computed directly from its exact angle (not by
// repeated rotation, whose error would grow with n).
class Radix2Fft {
 public:
  explicit Radix2Fft(int n);  // throws Error(kInvalidArgument) unless n is a power of two
  int size() const { return n_; }
  // sign = -1: X_k = Σ_j x_j e^{-2πi jk/n} (forward); sign = +1: the same with e^{+2πi jk/n}.
  void transform(Complex* data, int sign) const;

 private:
  int n_;
  std::vector<int> swap_with_;     // bit-reversed index of each index
  std::vector<Complex> twiddles_;  // pass with half-size h: e^{-iπ j/h}, j < h, at offset h - 1
};

// Unnormalised complex DFT of any length n >= 1 (inverse(forward(x)) = n·x):
//   forward  X_k = Σ_j x_j e^{-2πi jk/n},   inverse  x_j = Σ_k X_k e^{+2πi jk/n}.
// Powers of two go straight to Radix2Fft; other lengths use Bluestein's chirp-z algorithm
// (Bluestein 1970; e.g. Oppenheim & Schafer, Discrete-Time Signal Processing, 3rd ed.,
// section 9.6.2): with 2jk = j² + k² − (k − j)², the DFT is a convolution with the chirp
// e^{iπ j²/n}, done circularly by power-of-two FFTs of a length M >= 2n − 1. So any length
// costs O(n log n), about 3 power-of-two transforms of length M.
class ComplexFft {
 public:
  explicit ComplexFft(int n);  // throws Error(kInvalidArgument) for n < 1
  int size() const { return n_; }
  // Complex values of work memory each call needs (0 for powers of two).
  std::size_t work_size() const { return bluestein_ ? static_cast<std::size_t>(pow2_.size()) : 0; }
  void forward(Complex* data, Complex* work) const { transform(data, -1, work); }
  void inverse(Complex* data, Complex* work) const { transform(data, +1, work); }

 private:
  void transform(Complex* data, int sign, Complex* work) const;

  int n_;
  bool bluestein_;
  Radix2Fft pow2_;              // length n, or the convolution length M for Bluestein
  std::vector<Complex> chirp_;  // Bluestein: e^{-iπ j²/n}, j < n
  std::vector<Complex> kernel_; // Bluestein: forward DFT of the circular chirp e^{+iπ j²/n}, / M
};

// DFT of n real values (n >= 1), as its n/2 + 1 (integer division) leading complex values
// X_0..X_{n/2}; the others follow from X_{n-k} = conj X_k. For even n, the standard packing
// trick: the even and odd samples form one complex sequence of length n/2, whose transform is
// split into the two halves' spectra and recombined with the twiddles e^{-2πi k/n} (e.g.
// Press et al., Numerical Recipes, 3rd ed., section 12.3.2, or Brigham, The Fast Fourier
// Transform, 1974, chapter 10). Odd n (only W odd reaches it) transforms at full length.
class RealFft {
 public:
  explicit RealFft(int n);  // throws Error(kInvalidArgument) for n < 1
  int size() const { return n_; }
  std::size_t spectrum_size() const { return static_cast<std::size_t>(n_ / 2 + 1); }
  std::size_t work_size() const;
  // spectrum[k] = Σ_j x_j e^{-2πi jk/n}, k = 0..n/2.
  void forward(const double* x, Complex* spectrum, Complex* work) const;
  // x_j = Σ_{k<n} X_k e^{+2πi jk/n} of the Hermitian extension of spectrum[0..n/2]: the
  // synthesis of a real sequence, unnormalised. The imaginary parts of X_0 and (even n)
  // X_{n/2} are ignored, as a real sequence's spectrum has none there.
  void inverse(const Complex* spectrum, double* x, Complex* work) const;

 private:
  int n_;
  ComplexFft inner_;              // length n/2 (even n) or n (odd n)
  std::vector<Complex> twiddles_; // even n: e^{-2πi k/n}, k = 0..n/2
};

// The Fourier series in longitude of one equirect row: the W texel centres of a row lie at
//   φ_x = φ_0 + σ·2π(x + ½)/W,
// with σ = −1, φ_0 = π in Blender's convention (s = 0.5 − φ/2π) and σ = +1, φ_0 = 0 in
// POV-Ray's and the GLSL one (s = φ/2π), see convention.h. With θ_x = 2π(x + ½)/W,
//   Σ_x v_x e^{imφ_x} = e^{imφ_0} e^{iσπm/W} · Σ_x v_x e^{iσ 2π mx/W},
// a real DFT of the row (conjugated when σ = +1) times a per-m phase that holds the half-texel
// shift and the convention's origin. Orders m >= W alias onto m mod W, which the DFT does by
// itself in analysis and by folding in synthesis, so any order range is exact.
//
// Both methods compute the same sums: kDirect by tables of cos mφ_x and sin mφ_x (O(W·M) per
// row), kFft by RealFft (O(W log W) per row). kAuto picks the cheaper by an operation count
// measured on this code (see choose_fft in fft.cpp).
class LongitudeSeries {
 public:
  enum class Method : int { kAuto = 0, kDirect = 1, kFft = 2 };

  // Orders 0..max_order of rows of the given width. Throws Error(kInvalidArgument) for
  // width < 1 or max_order < 0.
  LongitudeSeries(int width, int max_order, Convention convention, Method method = Method::kAuto);

  int width() const { return width_; }
  int max_order() const { return max_order_; }
  bool uses_fft() const { return fft_; }
  // Complex values of work memory each call needs.
  std::size_t work_size() const;

  // Analysis of `channels` rows stored one after the other (v[c·W + x]):
  //   cos_sums[c·(M+1) + m] = Σ_x v[c·W + x] cos mφ_x,  sin_sums likewise with sin mφ_x.
  void analyse(int channels, const double* v, double* cos_sums, double* sin_sums,
               Complex* work) const;
  // Synthesis, the transpose: v[c·W + x] = Σ_m a[c·(M+1) + m] cos mφ_x + b[…] sin mφ_x.
  void synthesise(int channels, const double* a, const double* b, double* v,
                  Complex* work) const;

  // The operation counts behind kAuto, exposed for the tests and the timing notes.
  static bool choose_fft(int width, int max_order);

 private:
  int width_;
  int max_order_;
  bool fft_;
  std::vector<Complex> phase_;  // e^{imφ_0} e^{iσπm/W}, m = 0..M
  int sigma_;
  // kDirect: cos mφ_x and sin mφ_x, one row of W per m.
  std::vector<double> cos_tab_;
  std::vector<double> sin_tab_;
  // kFft
  RealFft real_;
};

}  // namespace ibl::detail
