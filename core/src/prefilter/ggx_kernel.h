// The GGX lobe of the split-sum approximation as a zonal kernel: what a GGX prefiltered map
// stores.
//
// The split sum (Karis 2013, "Real shading in Unreal Engine 4", eqs. 3-4) writes the specular
// integral as the product of a prefiltered radiance and the BRDF's directional albedo:
//   int L(l) f(l, v) (n.l) dl  ~  [int L(l) D(h) (n.l) dl / int D(h) (n.l) dl] * int f (n.l) dl,
// and makes the first factor a map of one direction only by taking n = v = r. The second is
// dfg.h. Karis's estimator samples l through D (pdf D(h) (n.h) / (4 v.h)) and weights each
// sample by n.l; with n = v the pdf is D(h) / 4, so the map is L convolved with
//   k(t) = D(h) t / (4 N),  t = r.l > 0,  n.h = cos(theta_l / 2) = sqrt((1 + t) / 2),
// normalised so that its integral over the sphere is 1 (a constant map stays constant, the
// convention of lobe.h; Lagarde & de Rousiers 2014 drop the n.l weight, which this kernel
// keeps, as Karis, Filament and the Khronos sampler do):
//   N = int_{t > 0} D(h) t / 4 dw.
// In x = (1 - t) / 2 = sin^2(theta_l / 2) in [0, 1/2] and with b = 1 - alpha^2,
//   (alpha^2 - 1) (n.h)^2 + 1 = alpha^2 + b x =: q,   dw = 4 pi dx (the sphere's dt = 2 dx),
//   k = alpha^2 (1 - 2x) / (4 pi N q^2),   N = int_0^{1/2} alpha^2 (1 - 2x) / q^2 dx,
// and by q = alpha^2 + b x the antiderivative of alpha^2 (1 - 2x) / q^2 is
//   (alpha^2 / b^2) (-(1 + alpha^2) / q - 2 ln q),
// so the weight outside 1 - t > 2 x_c is
//   I(x_c) = (alpha^2 / b^2) ((1 + alpha^2) / q_c - 2 - 2 ln(q_h / q_c)),  q_h = (1 + alpha^2) / 2,
// and N = I(0). Where b < 0.05 (roughness above 0.987) that form cancels, and the integrand,
// within 5% of constant, is summed by Gauss-Legendre instead. At alpha = 1 the kernel is the
// diffuse one, t / pi.
//
// Its peak: k(t) / k(1) = t alpha^4 / q^2 = 1 - (1/alpha^2) theta^2 / 2 + O(theta^4), the
// curvature of a Phong lobe of exponent 1 / alpha^2 (Lobe::exponent for GGX). Its tail falls
// only as alpha^2 / x^2 where Phong's falls as a Gaussian: a roughness 0.1 lobe puts 1.3% of
// its weight beyond 10 degrees.
#pragma once

#include <vector>

namespace ibl {

class GgxKernel {
 public:
  explicit GgxKernel(double alpha);  // alpha in (0, 1]

  double alpha() const { return alpha_; }
  // k(t) as above, 0 for t <= 0.
  double at(double t) const;
  // k(t) / k(1) = max(0, t) alpha^4 / q^2, the factor every texel sum needs (the constant
  // cancels in their normalisation).
  double shape(double t) const;
  // k(1) = 1 / (4 pi alpha^2 N).
  double peak() const { return peak_; }
  // The kernel's weight where 1 - t > one_minus_cos (I(x_c) / N above).
  double outside(double one_minus_cos) const;
  // The smallest cone 1 - cos theta_c outside which the weight is at most `fraction`
  // (bisection on outside(); 1, the hemisphere, for fraction <= 0).
  double support_one_minus_cos(double fraction) const;
  // Funk-Hecke factors Lambda_0..Lambda_max_band (zonal.h), Lambda_0 = 1, by Gauss-Legendre
  // on panels in theta that double in width from the peak's and are at most half a period
  // of P_max_band wide (10 points each).
  std::vector<double> factors(int max_band) const;
  // The smallest L such that |Lambda_l| < threshold for every l > L, searched up to
  // `search_to`; search_to + 1 when a factor beyond it may still be above.
  int band_limit(double threshold, int search_to) const;

 private:
  double integral_outside(double x_c) const;  // I(x_c), un-normalised
  double alpha_, a2_, b_, norm_, peak_;
};

}  // namespace ibl
