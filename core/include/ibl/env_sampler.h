// Importance sampling of an environment map by its luminance.
#pragma once

#include <vector>

#include "ibl/envmap.h"

namespace ibl {

struct DirectionSample {
  Vec3 direction;
  double pdf = 0;  // with respect to solid angle
  // The texel the direction lies in (what lookup_nearest would read), or -1 for the uniform
  // fallback: callers read the radiance there without a second direction conversion.
  int texel_x = -1;
  int texel_y = -1;
};

// Piecewise-constant 2D distribution over the texels, weight = luminance x sin(theta at the
// texel centre), sampled as a marginal over rows and a conditional within the row, each
// continuous inside its texel (pbrt-v3, section 14.2.4, infinite area lights). Then
//   pdf_omega = pdf_st / (2 pi^2 sin theta),
// with sin theta at the sampled point. A map with no luminance at all falls back to uniform
// sphere sampling (pdf 1/4pi) so callers never divide by zero.
class EnvSampler {
 public:
  explicit EnvSampler(const EnvMap& map);

  DirectionSample sample(const Vec2& u) const;
  // The pdf with which sample() produces `dir` (unit).
  double pdf(const Vec3& dir) const;
  // The same, and the texel `dir` lies in (the texel lookup_nearest reads; -1 for the
  // uniform fallback), from one direction conversion.
  double pdf(const Vec3& dir, int* texel_x, int* texel_y) const;

  int width() const { return width_; }
  int height() const { return height_; }

 private:
  double pdf_texel(int x, int y, double t) const;

  int width_ = 0;
  int height_ = 0;
  Convention convention_ = Convention::kBlender;
  bool uniform_ = false;
  std::vector<double> row_cdf_;    // height + 1 entries, 0 .. 1
  std::vector<double> col_cdf_;    // height x (width + 1), each row 0 .. 1
  std::vector<double> weight_;     // width x height
  double total_ = 0;
};

}  // namespace ibl
