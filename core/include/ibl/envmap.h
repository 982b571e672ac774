// An HDR environment map: an equirectangular float RGB image of radiance.
#pragma once

#include <cstddef>
#include <vector>

#include "ibl/convention.h"
#include "ibl/types.h"

namespace ibl {

class EnvMap {
 public:
  EnvMap() = default;
  // A black map. Throws Error(kBadSize) for non-positive sizes.
  EnvMap(int width, int height, Convention convention = Convention::kBlender);

  int width() const { return width_; }
  int height() const { return height_; }
  Convention convention() const { return convention_; }
  bool empty() const { return width_ == 0; }
  std::size_t texel_count() const { return static_cast<std::size_t>(width_) * height_; }

  // Row-major, row 0 is the top row of the image file, 3 floats per texel.
  float* data() { return pixels_.data(); }
  const float* data() const { return pixels_.data(); }

  Rgb at(int x, int y) const {
    const float* p = &pixels_[3 * (static_cast<std::size_t>(y) * width_ + x)];
    return Rgb(p[0], p[1], p[2]);
  }
  void set(int x, int y, const Rgb& c) {
    float* p = &pixels_[3 * (static_cast<std::size_t>(y) * width_ + x)];
    p[0] = c.x;
    p[1] = c.y;
    p[2] = c.z;
  }

  // Direction through a texel centre, and a texel's solid angle (see equirect.h).
  Vec3 texel_direction(int x, int y) const;
  double texel_solid_angle(int y) const;

  // Bilinear lookup between texel centres. It wraps in longitude; between a pole and the
  // centres of the row next to it, it blends toward that row's mean (the value at the pole),
  // so it has one value at each pole and is continuous everywhere on the sphere, including
  // the seam and the poles, for even and odd widths.
  Rgb lookup(const Vec3& dir) const;
  // The value of the texel the direction falls in.
  Rgb lookup_nearest(const Vec3& dir) const;
  // The mean of row y: for the first and last rows, the value lookup() gives at the pole.
  Rgb row_mean(int y) const;

 private:
  int width_ = 0;
  int height_ = 0;
  Convention convention_ = Convention::kBlender;
  std::vector<float> pixels_;
};

}  // namespace ibl
