#include "ibl/env_sampler.h"

#include <algorithm>
#include <cmath>

#include "sphere/sampling.h"

namespace ibl {

EnvSampler::EnvSampler(const EnvMap& map)
    : width_(map.width()), height_(map.height()), convention_(map.convention()) {
  const int w = width_, h = height_;
  weight_.assign(static_cast<std::size_t>(w) * h, 0.0);
  col_cdf_.assign(static_cast<std::size_t>(w + 1) * h, 0.0);
  row_cdf_.assign(h + 1, 0.0);
  for (int y = 0; y < h; ++y) {
    const double sin_theta = std::sin(kPi * (y + 0.5) / h);
    double* cdf = &col_cdf_[static_cast<std::size_t>(y) * (w + 1)];
    double sum = 0;
    for (int x = 0; x < w; ++x) {
      const double wt = std::max(0.0, luminance(map.at(x, y))) * sin_theta;
      weight_[static_cast<std::size_t>(y) * w + x] = wt;
      sum += wt;
      cdf[x + 1] = sum;
    }
    if (sum > 0) {
      for (int x = 1; x <= w; ++x) cdf[x] /= sum;
    }
    cdf[w] = 1.0;
    row_cdf_[y + 1] = row_cdf_[y] + sum;
  }
  total_ = row_cdf_[h];
  uniform_ = !(total_ > 0.0) || !std::isfinite(total_);
  if (!uniform_) {
    for (double& c : row_cdf_) c /= total_;
    row_cdf_[h] = 1.0;
  }
}

namespace {

// Index i with cdf[i] <= u < cdf[i+1] over n intervals, skipping empty intervals, and the
// position of u inside it in [0, 1).
int find_interval(const double* cdf, int n, double u, double* frac) {
  const double* it = std::upper_bound(cdf, cdf + n + 1, u);
  int i = static_cast<int>(it - cdf) - 1;
  i = std::clamp(i, 0, n - 1);
  while (i < n - 1 && cdf[i + 1] <= cdf[i]) ++i;  // never land in a zero-width interval
  const double width = cdf[i + 1] - cdf[i];
  *frac = width > 0 ? std::clamp((u - cdf[i]) / width, 0.0, std::nextafter(1.0, 0.0)) : 0.5;
  return i;
}

}  // namespace

DirectionSample EnvSampler::sample(const Vec2& u) const {
  if (uniform_) return {sample_uniform_sphere(u), pdf_uniform_sphere()};
  double fy = 0, fx = 0;
  const int y = find_interval(row_cdf_.data(), height_, u.y, &fy);
  const int x = find_interval(&col_cdf_[static_cast<std::size_t>(y) * (width_ + 1)], width_, u.x, &fx);
  // Keep the point strictly inside its texel: at a texel's top edge (s, t) could round into
  // the next texel, and t = 0 is the pole where sin(theta) = 0. The nudge is 1e-9 of a texel,
  // far below anything a caller can see.
  fx = std::clamp(fx, 1e-9, 1.0 - 1e-9);
  fy = std::clamp(fy, 1e-9, 1.0 - 1e-9);
  const double t = (y + fy) / height_;
  DirectionSample out;
  out.direction = image_to_direction(convention_, (x + fx) / width_, t);
  out.pdf = pdf_texel(x, y, t);
  out.texel_x = x;
  out.texel_y = y;
  return out;
}

double EnvSampler::pdf_texel(int x, int y, double t) const {
  // Probability of the texel, spread uniformly over its 1/(W H) of the unit square.
  const double pdf_st = weight_[static_cast<std::size_t>(y) * width_ + x] / total_ * width_ * height_;
  const double sin_theta = std::sin(kPi * t);
  if (sin_theta <= 0.0) return 0.0;
  return pdf_st / (2.0 * kPi * kPi * sin_theta);
}

double EnvSampler::pdf(const Vec3& dir) const {
  int x, y;
  return pdf(dir, &x, &y);
}

double EnvSampler::pdf(const Vec3& dir, int* texel_x, int* texel_y) const {
  if (uniform_) {
    *texel_x = *texel_y = -1;
    return pdf_uniform_sphere();
  }
  // The texel exactly as direction_to_texel finds it.
  const Vec2 st = direction_to_image(convention_, dir);
  const int x = std::clamp(static_cast<int>(st.x * width_), 0, width_ - 1);
  const int y = std::clamp(static_cast<int>(st.y * height_), 0, height_ - 1);
  *texel_x = x;
  *texel_y = y;
  return pdf_texel(x, y, st.y);
}

}  // namespace ibl
