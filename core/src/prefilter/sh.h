// Real spherical harmonics of any band: basis, projection of an environment map,
// reconstruction (at a direction or as a whole equirect map), per-band filtering.
//
// Basis (orthonormal on the unit sphere, θ the polar angle from +Z, φ = atan2(y, x)):
//   Y_l0  =        K_l0 P_l^0(cos θ)
//   Y_lm  = √2 ·   K_lm P_l^m(cos θ) cos(m φ)     for m > 0
//   Y_l-m = √2 ·   K_lm P_l^m(cos θ) sin(m φ)     for m > 0
//   K_lm  = sqrt((2l+1)/4π · (l-m)!/(l+m)!)
// Phase: the associated Legendre functions here carry NO Condon–Shortley factor (-1)^m, so
// P_1^1(cos θ) = +sin θ and Y_11 = +0.488603 x, Y_1-1 = +0.488603 y, Y_21 = +1.092548 xz.
// This is the real basis of Ramamoorthi & Hanrahan 2001 (their eq. 3 and table), which their
// irradiance constants c1..c5 assume. (Equivalently: the complex Y_l^m with the CS phase, made
// real by √2 (-1)^m Re/Im; Sloan's "Stupid SH Tricks" 2008 keeps the sign, so his odd-m
// coefficients are the negatives of ours.)
// Index of (l, m) in every coefficient array: l*l + l + m, m in [-l, l]; bands 0..L hold
// (L+1)^2 values.
#pragma once

#include <Imath/ImathColor.h>

#include <vector>

#include "ibl/convention.h"
#include "ibl/envmap.h"
#include "ibl/progress.h"
#include "ibl/types.h"

namespace ibl {

// RGB triple in double precision for coefficients and reconstructed values: coefficient sums
// over millions of texels should not round at float precision.
using ShRgb = Imath::Color3<double>;

// Largest band any function here accepts (a guard against absurd allocations; the normalised
// recurrences themselves stay accurate far beyond it).
constexpr int kShMaxBand = 1024;

constexpr int sh_index(int l, int m) { return l * l + l + m; }
// Number of coefficients of bands 0..max_band.
constexpr int sh_count(int max_band) { return (max_band + 1) * (max_band + 1); }

// Every Y_lm(dir) for l <= max_band, written to out[sh_index(l, m)] (out holds
// sh_count(max_band) doubles). dir need not be normalised but must be non-zero.
// Throws Error(kInvalidArgument) for max_band outside [0, kShMaxBand] or a zero/non-finite dir.
void sh_basis(int max_band, const Vec3& dir, double* out);
std::vector<double> sh_basis(int max_band, const Vec3& dir);

// RGB coefficients of bands 0..max_band.
struct ShCoeffs {
  int max_band = -1;         // -1: empty
  std::vector<ShRgb> c;      // sh_count(max_band) entries, index sh_index(l, m)

  ShCoeffs() = default;
  explicit ShCoeffs(int band);  // all zero; throws Error(kInvalidArgument) if out of range
  ShRgb& at(int l, int m) { return c[static_cast<std::size_t>(sh_index(l, m))]; }
  const ShRgb& at(int l, int m) const { return c[static_cast<std::size_t>(sh_index(l, m))]; }
};

// How texels are integrated against the basis.
enum class ShQuadrature : int {
  // The exact integral of each Y_lm over each texel, the map read as piecewise constant
  // (the same reading as the exact texel solid angles): exact in φ (the column integral of
  // cos mφ is a closed-form sinc factor), and in θ a per-row Gauss–Legendre rule whose point
  // count is chosen so its error bound is below 1e-14 of the integrand. A constant map gives
  // c_00 only (other coefficients vanish to rounding), so constants survive any filter.
  kTexelIntegral = 0,
  // Y_lm at the texel centre times texel_solid_angle(y): the plain midpoint rule, O(h^2)
  // error per band (about l(l+1)h^2/24 relative, h = π/H); kept for comparison.
  kTexelCentre = 1,
};

// Projects a map onto bands 0..max_band: c_lm = ∫ L(ω) Y_lm(ω) dω, per channel.
// Cost O(H·(W·L + K·L²)) with K the Gauss–Legendre points per row (1 for kTexelCentre):
// each row is first reduced over φ into Fourier sums, then combined with the Legendre values
// of that row. Parallel (oneTBB) and deterministic: every coefficient sums its rows in row
// order. Temporary memory: 16·W·(L+1) bytes of cos/sin table and 48·H·(L+1) of row sums.
// The progress callback may cancel (Error(kCancelled)).
// Throws Error(kInvalidArgument) for an empty map or max_band outside [0, kShMaxBand].
ShCoeffs sh_project(const EnvMap& map, int max_band, const ProgressFn& progress = {},
                    ShQuadrature quadrature = ShQuadrature::kTexelIntegral);

// Windows against ringing (Gibbs) of a truncated series, as σ-factors per band. After Sloan,
// "Stupid Spherical Harmonics (SH) Tricks", GDC 2008, section "Windowing", with width w:
//   Hanning  h_l = (1 + cos(π l / w)) / 2   for l < w, else 0
//   Lanczos  σ_l = sin(π l / w) / (π l / w) for l < w, else 0   (σ_0 = 1)
// Both are 1 at l = 0, so a constant map stays constant.
enum class ShWindow : int { kNone = 0, kHanning = 1, kLanczos = 2 };

struct ShFilter {
  // Per-band factors (a zonal convolution, e.g. from zonal.h): band l is multiplied by
  // band_factors[l]. Empty: all ones. Otherwise it needs at least max_band + 1 entries.
  std::vector<double> band_factors;
  ShWindow window = ShWindow::kNone;
  // Window width w; 0 means max_band + 1 (the highest band kept is then not zeroed).
  double window_width = 0.0;
};

// The combined factor of every band 0..max_band (band factor × window).
// Throws Error(kInvalidArgument) for too few band factors or a negative/non-finite width.
std::vector<double> sh_filter_factors(const ShFilter& filter, int max_band);
// Coefficients with the filter applied (band l scaled by its factor).
ShCoeffs sh_apply(const ShCoeffs& coeffs, const ShFilter& filter);

// Σ_lm c_lm Y_lm(dir) of the filtered coefficients.
ShRgb sh_evaluate(const ShCoeffs& coeffs, const Vec3& dir, const ShFilter& filter = {});

// Renders the filtered series at every texel centre of a width x height equirect map in the
// given convention (Blender by default). Cost O(H·(L² + W·L)), parallel over rows,
// cancellable. Throws Error(kBadSize) for non-positive sizes, Error(kInvalidArgument) for
// empty coefficients.
EnvMap sh_render(const ShCoeffs& coeffs, int width, int height, const ShFilter& filter = {},
                 Convention convention = Convention::kBlender, const ProgressFn& progress = {});

}  // namespace ibl
