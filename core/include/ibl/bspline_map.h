// A map for a reader that weighs a 4 x 4 footprint by the uniform cubic B-spline: Blender's
// "Cubic" interpolation of Image and Environment Textures, in Cycles
// (kernel_tex_image_interp_bicubic) and in EEVEE (the GLSL's B-spline of four bilinear
// fetches) alike. That spline smooths: it
// does not pass through the texels, so a map of samples read this way erred 1.3-1.5x more
// than bilinear (docs/speed.md). Stored as the spline's interpolation coefficients instead
// (Unser, Aldroubi & Eden 1991, "Fast B-spline transforms for continuous image
// representation and interpolation", IEEE TPAMI 13(3)), the same reader passes through every
// sample and its error falls as h^4 rather than h^2: a 256-wide map met 0.4% of the peak
// where bilinear needed 512-2048 (issue 16).
//
// The coefficients c solve (c[k-1] + 4 c[k] + c[k+1]) / 6 = s[k] on the sphere's own periodic
// paths: along each row (longitude wraps) and along each full meridian circle (down column x
// and up column x + W/2), so the spline is smooth over the poles. A reader's footprint
// reaches two rows past the first and last: the file stores them (kPadRows rows above and
// below, the rows across the pole half a turn round), and the reader maps a direction into
// the rows in between, so no wrap or clamp rule of the reader's is ever reached.
#pragma once

#include "ibl/envmap.h"
#include "ibl/types.h"

namespace ibl {

class BsplineMap {
 public:
  static constexpr int kPadRows = 2;  // rows stored above the first and below the last

  BsplineMap() = default;
  // The coefficients of a map of samples (texel centres). Throws Error(kBadSize) for an odd
  // width (a meridian circle pairs column x with x + W/2) or fewer than 2 rows.
  explicit BsplineMap(const EnvMap& samples);
  // From stored coefficients: width x (height + 2 kPadRows). Throws Error(kBadSize) when the
  // size cannot be that, naming it.
  static BsplineMap from_coefficients(EnvMap padded);

  int width() const { return coefficients_.width(); }
  int height() const { return coefficients_.height() - 2 * kPadRows; }  // of the samples
  bool empty() const { return coefficients_.empty(); }
  // width x (height + 2 kPadRows): what a map file holds.
  const EnvMap& coefficients() const { return coefficients_; }

  // The spline at a direction, as the reader returns it.
  Rgb lookup(const Vec3& dir) const;
  // The spline at every texel centre: the samples it was made from, up to rounding.
  EnvMap samples() const;

  // Where the reader reads: image coordinates (s, t) of the padded image, t from the top, for
  // a direction whose plain equirect coordinates are (s, t0): t = (t0 H + kPadRows) / (H + 4).
  static double padded_t(double t0, int height);

 private:
  EnvMap coefficients_;
};

// The uniform cubic B-spline's weights of the four samples around a point a fraction t in
// [0, 1) past the second of them: ((1-t)^3, 3t^3 - 6t^2 + 4, -3t^3 + 3t^2 + 3t + 1, t^3) / 6.
void bspline_weights(double t, double w[4]);

// Periodic interpolation coefficients of one line of n samples of one channel, contiguous,
// in place: the causal and anticausal recursions of the pole z = sqrt(3) - 2, each
// started by the periodic sum (Unser et al. 1991, eq. 2.5 made periodic).
void bspline_line_coefficients(double* line, int n);

}  // namespace ibl
