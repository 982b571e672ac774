// The convolution lobes of the prefilter, with the units of DESIGN.md section 3.
//
// Every lobe is a zonal kernel k(t), t = cos(angle to the lobe axis), normalised so that
// its integral over the sphere is 1: a constant map stays that constant.
//   diffuse:  k(t) = max(0, t) / pi            (the map stores E(n) / pi)
//   Phong n:  k(t) = (n + 1) / 2pi max(0, t)^n (around the reflection vector)
//   GGX r:    k(t) = D(h) t / (4 N) with n = v = r, alpha = r^2 (the split sum's first
//             factor, Karis 2013; derived and normalised in prefilter/ggx_kernel.h)
//   mirror:   the delta at t = 1 (the map itself)
// Diffuse is Phong n = 1 and GGX r = 1, and Phong n = 0 is the uniform hemisphere.
#pragma once

#include <string>
#include <vector>

namespace ibl {

struct Lobe {
  enum class Kind : int { kDiffuse = 0, kPhong = 1, kMirror = 2, kGgx = 3 };
  Kind kind = Kind::kDiffuse;
  // Phong n; 1 for diffuse; +inf for the mirror. For GGX the Phong exponent of the same
  // curvature at the peak, 1 / alpha^2 (ggx_kernel.h): what sizes its map and its sums.
  double exponent = 1.0;
  double roughness = 0.0;  // GGX only: the Principled BSDF's roughness r (alpha = r^2)

  static Lobe diffuse() { return {Kind::kDiffuse, 1.0, 0.0}; }
  // Throws Error(kInvalidArgument) for n < 0, NaN, Inf or n > kMaxPhongExponent.
  static Lobe phong(double n);
  // Throws Error(kInvalidArgument) for r outside [kMinGgxRoughness, 1] or NaN.
  static Lobe ggx(double roughness);
  static Lobe mirror();

  // k(t) as above (0 for the mirror).
  double kernel(double t) const;
  // k(t) / k(1) for t[0..count) in place (0 where t <= 0): the factor the texel sums weight
  // by, whose constant cancels in their normalisation. Phong by kernel_power_in_place.
  void shape_in_place(double* t, int count) const;
  // 1 - cos(theta_c) of the smallest cone outside which the kernel's weight is at most
  // `fraction` of its total. Phong: the integral of k outside theta_c is cos(theta_c)^(n+1)
  // (from (n+1) cos^n sin integrated), so cos(theta_c) = fraction^(1/(n+1)). GGX: its
  // closed-form tail (ggx_kernel.h), far wider than Phong's for the same peak.
  double support_one_minus_cos(double fraction) const;
  // The kernel's weight outside the cone 1 - cos theta_c = one_minus_cos: (1 - omc)^(n+1)
  // for Phong (and diffuse, n = 1), the closed form of ggx_kernel.h for GGX, 0 for the mirror.
  double weight_outside(double one_minus_cos) const;
  // The lobe's angular radius acos(1 - E[1 - cos]) = acos(1 - 1/(n+2)), about the RMS
  // angle sqrt(2 / (n + 2)) for large n (1 - cos ~ theta^2 / 2): sets resolutions. GGX: that
  // of its peak's Phong exponent (its mean, pulled out by the tail, would ask for too coarse
  // a map for the peak).
  double angular_radius() const;
  // The Funk-Hecke factors Lambda_0..Lambda_max_band of the kernel (zonal.h), Lambda_0 = 1.
  std::vector<double> band_factors(int max_band) const;
  // The smallest band L beyond which every |Lambda_l| < threshold, searched up to
  // `search_to` (search_to + 1 if it may lie beyond).
  int band_limit(double threshold, int search_to) const;

  // "diffuse", "phong_64", "phong_6.35", "ggx_0.3", "mirror": the file stem of its map (the shortest
  // decimal of the exponent that reads back exactly, never in exponent notation above 1). The addon gets it through the C ABI (ibl_lobe_name).
  std::string name() const;
};

// The default Phong exponents: powers of 4 from 1 to 4096, each step halving the lobe's
// angular width (Lobe::angular_radius ~ sqrt(2 / (n + 2))), so a scene with many materials
// needs only a few maps. `ibl prefilter`'s default chain and the addon's quantisation grid.
std::vector<double> default_phong_exponents();

// Principled roughness r -> the reflection-vector Phong exponent with the same highlight:
//   1. GGX width alpha = r^2 (Burley 2012, section 5.4, as Blender's Principled BSDF);
//   2. the Blinn-Phong exponent n_blinn = 2 / alpha^2 - 2 (Walter et al. 2007, eq. 30);
//   3. the reflection-vector lobe is about twice as wide as the half-vector lobe, so its
//      exponent is about a quarter: n = n_blinn / 4.
// So n = (1 / r^4 - 1) / 2: +inf at r = 0, 0 at r >= 1 (r is clamped to [0, 1]).
double phong_exponent_for_roughness(double roughness);
// The inverse: (1 / (2n + 1))^(1/4); 0 for n = +inf, 1 for n <= 0.
double roughness_for_phong_exponent(double n);

// Above this exponent a material is treated as a mirror (its lobe is narrower than a texel
// of a 4096-wide map): roughness below roughness_for_phong_exponent(8192) ~ 0.0886.
constexpr double kMirrorExponent = 8192.0;

// The largest Phong exponent accepted: its lobe's radius sqrt(2/n) is 0.026 degrees, a few
// texels of a 65536-wide map (the widest the prefilter writes); anything sharper is a mirror.
// It also bounds the work (the SH bands and the exact sum's support follow the exponent).
constexpr double kMaxPhongExponent = 1e7;

// The smallest GGX roughness accepted: its peak's exponent 1 / r^4 is 6.25e6, below
// kMaxPhongExponent. A smoother material is a mirror.
constexpr double kMinGgxRoughness = 0.02;

}  // namespace ibl
