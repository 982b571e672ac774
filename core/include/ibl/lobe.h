// The convolution lobes of the prefilter, with the units of DESIGN.md section 3.
//
// Every lobe is a zonal kernel k(t), t = cos(angle to the lobe axis), normalised so that
// its integral over the sphere is 1: a constant map stays that constant.
//   diffuse:  k(t) = max(0, t) / pi            (the map stores E(n) / pi)
//   Phong n:  k(t) = (n + 1) / 2pi max(0, t)^n (around the reflection vector)
//   mirror:   the delta at t = 1 (the map itself)
// Diffuse is Phong n = 1, and Phong n = 0 is the uniform hemisphere.
#pragma once

#include <string>
#include <vector>

namespace ibl {

struct Lobe {
  enum class Kind : int { kDiffuse = 0, kPhong = 1, kMirror = 2 };
  Kind kind = Kind::kDiffuse;
  double exponent = 1.0;  // Phong n; 1 for diffuse; +inf for the mirror

  static Lobe diffuse() { return {Kind::kDiffuse, 1.0}; }
  // Throws Error(kInvalidArgument) for n < 0, NaN, Inf or n > kMaxPhongExponent.
  static Lobe phong(double n);
  static Lobe mirror();

  // k(t) as above (0 for the mirror).
  double kernel(double t) const;
  // 1 - cos(theta_c) of the smallest cone outside which the kernel's weight is at most
  // `fraction` of its total: the integral of k outside theta_c is cos(theta_c)^(n+1)
  // (from (n+1) cos^n sin integrated), so cos(theta_c) = fraction^(1/(n+1)).
  double support_one_minus_cos(double fraction) const;
  // The lobe's angular radius acos(1 - E[1 - cos]) = acos(1 - 1/(n+2)), about the RMS
  // angle sqrt(2 / (n + 2)) for large n (1 - cos ~ theta^2 / 2): sets resolutions.
  double angular_radius() const;

  // "diffuse", "phong_64", "phong_6.35", "mirror": the file stem of its map (the shortest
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

}  // namespace ibl
