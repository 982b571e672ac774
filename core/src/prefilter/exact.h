// The exact prefilter: the texel sum over the sphere, the reference for every other method.
//
//   out(r) = sum over texels i of L_i * k(r . w_i) * Omega_i
// with Omega_i the exact texel solid angle and k the lobe's kernel (lobe.h). Texels are
// skipped only outside the cone that holds all but `neglect` of the lobe's weight, scaled so
// the skipped part is provably at most `neglect` times the map's mean radiance (and so of
// the peak filtered value, which is never below the mean): see support_fraction.
//
// The sum is divided by the discrete kernel weight sum_i k(r . w_i) Omega_i, which is 1 up
// to the quadrature error of sampling k at texel centres. This keeps a constant map exactly
// constant (the furnace test) even for lobes barely wider than a texel, where the texel-centre
// quadrature of k alone would be off by percents.
#pragma once

#include <functional>
#include <vector>

#include "ibl/envmap.h"
#include "ibl/lobe.h"
#include "ibl/progress.h"

namespace ibl {

constexpr double kDefaultNeglect = 1e-5;

// The fraction of the lobe's weight that may be skipped so that the skipped radiance is at
// most neglect * mean: neglect * min over channels of (mean / max). The skipped part of a
// lobe sum is at most max * fraction <= neglect * mean <= neglect * peak.
double support_fraction(const EnvMap& src, double neglect = kDefaultNeglect);

// The exact convolution at one direction (any unit direction, any map size).
Rgb convolve_exact_at(const EnvMap& src, const Lobe& lobe, const Vec3& dir,
                      double neglect = kDefaultNeglect);
// The same with the map's support_fraction() given: that is a pass over the whole map, and a
// check summing hundreds of directions paid it at each (issue 16: 0.6 s of the 0.9 s check of
// n = 4096 on a 1024 x 512 map).
Rgb convolve_exact_at_fraction(const EnvMap& src, const Lobe& lobe, const Vec3& dir, double fraction);

// The discrete kernel weight sum_i k(r . w_i) Omega_i that convolve_exact_at() divides by, for
// a width x height grid, over the support of `fraction` (support_fraction()). The bright-spot
// sum (spots.h) divides by it too, so spots and the rest are normalised alike: for lobes
// narrower than two texels, the sub-sampled quadrature's sum strays from 1 by up to 1% near
// the poles (n = 2048 on a 512-wide map, issue 18), and an unnormalised spot sum erred by that.
double kernel_weight_sum_at(int width, int height, Convention convention, const Lobe& lobe,
                            double fraction, const Vec3& dir);
// The same sum with each texel's weight times keep(t) (t: the cosine from dir to the texel's
// centre), over the cone cos t_c, where keep must have fallen to 0: the near part of the
// spots' two scales (spots.cpp), which adds the rest in closed form.
double kernel_weight_sum_near(int width, int height, Convention convention, const Lobe& lobe,
                              const std::function<double(double)>& keep, double t_c, const Vec3& dir);

// What the accuracy check needs of a source map, computed once for all its probes: the
// luminance of every texel (the check compares luminance, and the luminance of a sum is the
// sum of the luminances, so one channel replaces three), each column's cos and sin of azimuth
// and each row's polar angle and solid angle (so the inner loop has no trigonometry), and the
// support fraction of support_fraction() (a whole pass over the map, no longer one per probe).
// The two sums of exact_luminance_sums (below).
struct ExactLuminanceSums {
  double acc = 0, weight = 0;
};

class LuminanceTable {
 public:
  LuminanceTable(const EnvMap& src, double neglect = kDefaultNeglect);
  // With the support fraction given: a coarser level of a map sums over the same support
  // as the map itself (check_reference.h). Without store_luminance the sums read each
  // texel's luminance from the map's RGB (the same float values, a little slower): for the
  // few full-resolution sums of a large source, whose table would be 0.5 GiB at 16k.
  LuminanceTable(const EnvMap& src, double neglect, double fraction, bool store_luminance = true);
  const EnvMap& source() const { return src_; }
  double fraction() const { return fraction_; }
  double neglect() const { return neglect_; }

 private:
  friend ExactLuminanceSums exact_luminance_sums(const LuminanceTable&, const Lobe&, const Vec3&);
  const EnvMap& src_;
  std::vector<float> lum_;
  std::vector<double> col_cos_, col_sin_, row_cos_, row_sin_, row_omega_;
  double neglect_, fraction_;
};

// luminance(convolve_exact_at(src, lobe, dir, neglect)), the same sum over the same support
// with the same normalisation, read from the table: texel centres as the m = 1 case of
// texel_kernel.h, t = cos θ_s cos θ_r + sin θ_s sin θ_r (cos φ cos φ_r + sin φ sin φ_r), and
// the power t^n by kernel_power_in_place (kernel_power.h: whole part by repeated squaring,
// a fraction in vectorised float, within 1e-6 of std::pow). Lobes narrow enough to need
// sub-samples (subsamples_for > 1) or a delta fall back to convolve_exact_at.
double convolve_exact_luminance_at(const LuminanceTable& table, const Lobe& lobe, const Vec3& dir);

// The two sums convolve_exact_luminance_at divides, for a lobe that needs no sub-samples
// (subsamples_for(lobe, height) == 1; kInvalidArgument otherwise): acc = sum of omega t^n
// lum over the support, weight = sum of omega t^n (the kernel's constant factor left out, as
// it cancels), t = cos of the angle to `dir`; n = 1 for diffuse.
ExactLuminanceSums exact_luminance_sums(const LuminanceTable& table, const Lobe& lobe, const Vec3& dir);

// The work of convolve_exact(src, lobe, out_width, out_height, neglect) in multiply-adds,
// estimated before it starts from the source texels inside the support cone (the cone's share
// (1 - cos t_c) / 2 of the sphere's texels): the sliding sums over them for every output
// texel, and the kernel weights computed for them per output row and phase (see the
// definition), or one read per output texel for a delta. Checked against
// PrefilterSettings::max_work (limits.h) so no exact sum runs unbounded (a 316-byte 4097 x 1
// strip asked for 8194 x 4097 outputs of 4097 texels each: over 2 minutes for one lobe).
double exact_work_estimate(const EnvMap& src, const Lobe& lobe, int out_width, int out_height,
                           double neglect = kDefaultNeglect);

// The exact convolution at the texel centres of an out_width x out_height map in the
// source's convention. When out_width divides the source width, each pair of (output row,
// source row) shares one set of kernel weights that slides along the row, so the inner loop
// is a multiply-add over contiguous floats with no trigonometry; otherwise every output
// texel is summed on its own. Parallel over output rows; cancellable through `progress`.
EnvMap convolve_exact(const EnvMap& src, const Lobe& lobe, int out_width, int out_height,
                      const ProgressFn& progress = {}, double neglect = kDefaultNeglect);

}  // namespace ibl
