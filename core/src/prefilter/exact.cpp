#include "prefilter/exact.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "ibl/equirect.h"
#include "ibl/error.h"
#include "prefilter/kernel_power.h"
#include "prefilter/texel_kernel.h"

namespace ibl {

namespace {

using detail::cone_half_width;
using detail::subsamples_for;
using detail::texel_weight;
using detail::ColumnRun;
using detail::column_run;

void check_lobe_and_map(const EnvMap& src, const Lobe& lobe) {
  if (src.empty()) throw Error(ErrorCode::kInvalidArgument, "exact convolution of an empty map");
  if (lobe.kind == Lobe::Kind::kMirror) {
    throw Error(ErrorCode::kInvalidArgument, "the mirror lobe is the map itself, not a convolution");
  }
}

}  // namespace

double support_fraction(const EnvMap& src, double neglect) {
  double mean[3] = {0, 0, 0};
  double peak[3] = {0, 0, 0};
  for (int y = 0; y < src.height(); ++y) {
    const double omega = src.texel_solid_angle(y);
    for (int x = 0; x < src.width(); ++x) {
      const Rgb c = src.at(x, y);
      for (int k = 0; k < 3; ++k) {
        mean[k] += c[k] * omega;
        peak[k] = std::max(peak[k], static_cast<double>(c[k]));
      }
    }
  }
  double fraction = 1.0;
  for (int k = 0; k < 3; ++k) {
    if (peak[k] > 0.0) fraction = std::min(fraction, mean[k] / kFourPi / peak[k]);
  }
  return neglect * fraction;
}

namespace {

// Visits every texel of a w x h grid inside the support cone (cos t_c) around unit r with its
// kernel weight (texel_kernel.h, m sub-samples): f(x, y, k) for k > 0. Returns the sum of k.
template <class F>
double visit_support(int w, int h, Convention c, const Lobe& lobe, const Vec3& r, double t_c, int m, F&& f) {
  const double cos_r = r.z;
  const double sin_r = std::hypot(r.x, r.y);
  const double s_r = direction_to_image(c, r).x;
  const double phi_r = std::atan2(r.y, r.x);
  const double dphi = kTwoPi / w;
  const bool blender = c == Convention::kBlender;
  const double t_sub = detail::subsample_cos(lobe);
  double weight_sum = 0;
  for (int y = 0; y < h; ++y) {
    const double theta = kPi * (y + 0.5) / h;
    const double cos_s = std::cos(theta), sin_s = std::sin(theta);
    const double half = cone_half_width(cos_s, sin_s, cos_r, sin_r, t_c);
    if (half < 0.0) continue;
    const double omega = texel_solid_angle(w, h, y);
    // Columns whose centre lies within half + half a texel of the axis' column.
    const ColumnRun run = column_run(s_r, half, w);
    double row_weight = 0;
    // The azimuth to the axis steps by one texel a column (down in Blender's convention; a
    // wrap adds 2 pi, which changes no cosine): its cosine by the angle-addition recurrence
    // instead of a std::cos per texel (the whole cost of a wide GGX tail's sums, whose texels
    // are mostly beyond the sub-sampled core). Rounding drifts by about 1e-16 a step.
    const double step = blender ? -dphi : dphi;
    const double cs = std::cos(step), ss = std::sin(step);
    double dphi_c = detail::column_azimuth(blender, (run.first + 0.5) / w) - phi_r;
    double cos_d = std::cos(dphi_c), sin_d = std::sin(dphi_c);
    const double a = cos_s * cos_r, b = sin_s * sin_r;
    for (int i = 0, x = run.first; i < run.count; ++i, x = x + 1 == w ? 0 : x + 1) {
      const double t_centre = a + b * cos_d;
      const double k = (m <= 1 || t_centre < t_sub)
                           ? omega * lobe.kernel(t_centre)
                           : texel_weight(lobe, theta, kPi / h, dphi_c, dphi, cos_r, sin_r, m, omega, t_sub);
      const double next_cos = cos_d * cs - sin_d * ss;
      sin_d = sin_d * cs + cos_d * ss;
      cos_d = next_cos;
      dphi_c += step;
      if (k <= 0.0) continue;
      f(x, y, k);
      row_weight += k;
    }
    weight_sum += row_weight;
  }
  return weight_sum;
}

}  // namespace

Rgb convolve_exact_at(const EnvMap& src, const Lobe& lobe, const Vec3& dir, double neglect) {
  check_lobe_and_map(src, lobe);
  if (subsamples_for(lobe, src.height()) == 0) return src.lookup_nearest(dir.normalized());
  return convolve_exact_at_fraction(src, lobe, dir, support_fraction(src, neglect));
}

Rgb convolve_exact_at_fraction(const EnvMap& src, const Lobe& lobe, const Vec3& dir, double fraction) {
  check_lobe_and_map(src, lobe);
  const Vec3 r = dir.normalized();
  const int m = subsamples_for(lobe, src.height());
  if (m == 0) return src.lookup_nearest(r);
  const double t_c = detail::support_cos(lobe, fraction, m, src.width(), src.height());
  double acc[3] = {0, 0, 0};
  const double weight_sum = visit_support(src.width(), src.height(), src.convention(), lobe, r, t_c, m,
                                          [&](int x, int y, double k) {
                                            const Rgb c = src.at(x, y);
                                            for (int ch = 0; ch < 3; ++ch) acc[ch] += k * c[ch];
                                          });
  // Normalise by the discrete weight: see the header.
  const double norm = weight_sum > 0.0 ? 1.0 / weight_sum : 0.0;
  return Rgb(static_cast<float>(acc[0] * norm), static_cast<float>(acc[1] * norm),
             static_cast<float>(acc[2] * norm));
}

double kernel_weight_sum_at(int width, int height, Convention convention, const Lobe& lobe,
                            double fraction, const Vec3& dir) {
  const int m = subsamples_for(lobe, height);
  if (m == 0) return 1.0;
  const double t_c = detail::support_cos(lobe, fraction, m, width, height);
  return visit_support(width, height, convention, lobe, dir.normalized(), t_c, m, [](int, int, double) {});
}

double kernel_weight_sum_near(int width, int height, Convention convention, const Lobe& lobe,
                              const std::function<double(double)>& keep, double t_c, const Vec3& dir) {
  const int m = subsamples_for(lobe, height);
  if (m == 0) return 1.0;
  const Vec3 r = dir.normalized();
  double sum = 0;
  visit_support(width, height, convention, lobe, r, t_c, m, [&](int x, int y, double k) {
    sum += k * keep(texel_direction(convention, width, height, x, y).dot(r));
  });
  return sum;
}

LuminanceTable::LuminanceTable(const EnvMap& src, double neglect)
    : LuminanceTable(src, neglect, support_fraction(src, neglect)) {}

LuminanceTable::LuminanceTable(const EnvMap& src, double neglect, double fraction, bool store_luminance)
    : src_(src), neglect_(neglect), fraction_(fraction) {
  const int w = src.width(), h = src.height();
  if (store_luminance) {
    lum_.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) lum_[static_cast<std::size_t>(y) * w + x] = static_cast<float>(luminance(src.at(x, y)));
  }
  const bool blender = src.convention() == Convention::kBlender;
  for (int x = 0; x < w; ++x) {
    const double phi = detail::column_azimuth(blender, (x + 0.5) / w);
    col_cos_.push_back(std::cos(phi));
    col_sin_.push_back(std::sin(phi));
  }
  for (int y = 0; y < h; ++y) {
    const double theta = kPi * (y + 0.5) / h;
    row_cos_.push_back(std::cos(theta));
    row_sin_.push_back(std::sin(theta));
    row_omega_.push_back(src.texel_solid_angle(y));
  }
}

double convolve_exact_luminance_at(const LuminanceTable& table, const Lobe& lobe, const Vec3& dir) {
  const EnvMap& src = table.source();
  check_lobe_and_map(src, lobe);
  if (subsamples_for(lobe, src.height()) != 1) return luminance(convolve_exact_at_fraction(src, lobe, dir, table.fraction()));
  const ExactLuminanceSums sums = exact_luminance_sums(table, lobe, dir);
  return sums.weight > 0.0 ? sums.acc / sums.weight : 0.0;
}

ExactLuminanceSums exact_luminance_sums(const LuminanceTable& table, const Lobe& lobe, const Vec3& dir) {
  const EnvMap& src = table.src_;
  check_lobe_and_map(src, lobe);
  const int w = src.width(), h = src.height();
  const int m = subsamples_for(lobe, h);
  if (m != 1) throw Error(ErrorCode::kInvalidArgument, "exact_luminance_sums: the lobe needs sub-samples on this map");
  const Vec3 r = dir.normalized();
  const double t_c = detail::support_cos(lobe, table.fraction_, m, w, h);
  const double cos_r = r.z;
  const double sin_r = std::hypot(r.x, r.y);
  const double s_r = direction_to_image(src.convention(), r).x;
  const double phi_r = std::atan2(r.y, r.x);
  const double cpr = std::cos(phi_r), spr = std::sin(phi_r);
  const bool diffuse = lobe.kind == Lobe::Kind::kDiffuse;
  thread_local std::vector<double> tk, lum;
  tk.resize(static_cast<std::size_t>(w) + 2);
  lum.resize(static_cast<std::size_t>(w) + 2);
  // The kernel's constant factor cancels in the normalisation by the weight sum (exact.h).
  double acc = 0, weight_sum = 0;
  for (int y = 0; y < h; ++y) {
    const double cos_s = table.row_cos_[static_cast<std::size_t>(y)];
    const double sin_s = table.row_sin_[static_cast<std::size_t>(y)];
    const double half = cone_half_width(cos_s, sin_s, cos_r, sin_r, t_c);
    if (half < 0.0) continue;
    const double a = cos_s * cos_r, b = sin_s * sin_r;
    const double bc = b * cpr, bs = b * spr;
    const ColumnRun run = column_run(s_r, half, w);
    const int x0 = run.first, count = run.count;
    const float* row = table.lum_.empty() ? nullptr : table.lum_.data() + static_cast<std::size_t>(y) * w;
    const double* cc = table.col_cos_.data();
    const double* ss = table.col_sin_.data();
    // the columns as at most two contiguous runs: [x0, w) and [0, rest)
    int n = 0;
    for (int start = x0, left = count; left > 0; start = 0) {
      const int len = std::min(left, w - start);
      for (int i = 0; i < len; ++i) {
        const int x = start + i;
        const double t = a + bc * cc[x] + bs * ss[x];
        tk[static_cast<std::size_t>(n + i)] = t > 0.0 ? t : 0.0;
      }
      if (row) {
        for (int i = 0; i < len; ++i) lum[static_cast<std::size_t>(n + i)] = row[start + i];
      } else {
        // The luminance as the stored table rounds it (float), read from the map's RGB.
        for (int i = 0; i < len; ++i) {
          lum[static_cast<std::size_t>(n + i)] = static_cast<float>(luminance(src.at(start + i, y)));
        }
      }
      n += len;
      left -= len;
    }
    if (!diffuse) lobe.shape_in_place(tk.data(), n);
    // four partial sums, so the additions need not wait on each other (and may be vectorised
    // without reassociating one sum)
    double pa[4] = {0, 0, 0, 0}, pw[4] = {0, 0, 0, 0};
    const double* kp = tk.data();
    const double* lp = lum.data();
    int i = 0;
    for (; i + 4 <= n; i += 4)
      for (int j = 0; j < 4; ++j) {
        pa[j] += kp[i + j] * lp[i + j];
        pw[j] += kp[i + j];
      }
    for (; i < n; ++i) {
      pa[0] += kp[i] * lp[i];
      pw[0] += kp[i];
    }
    const double row_acc = (pa[0] + pa[1]) + (pa[2] + pa[3]);
    const double row_weight = (pw[0] + pw[1]) + (pw[2] + pw[3]);
    const double omega = table.row_omega_[static_cast<std::size_t>(y)];
    acc += omega * row_acc;
    weight_sum += omega * row_weight;
  }
  ExactLuminanceSums out;
  out.acc = acc;
  out.weight = weight_sum;
  return out;
}

namespace {

// The source and output widths share K = gcd(W_s, W_o) "blocks" of longitude: each block
// holds q = W_s / K source columns and p = W_o / K output columns, and every block looks the
// same from the pole axis. So output column p k + r sees source column q k + j at an azimuth
// offset that depends on (r, j) only, and one set of kernel weights per (output row, source
// row, r) slides along k.
//
// Source rows are stored as q phases (phase i holds columns i, i + q, i + 2q, ...: K values),
// padded by K wrapped values on each side, per channel, so the sliding sum reads contiguous
// memory without a modulo.
class PhaseRows {
 public:
  PhaseRows(const EnvMap& src, int q) : q_(q), k_(src.width() / q), stride_(3 * k_) {
    const int h = src.height();
    data_.resize(static_cast<std::size_t>(h) * 3 * q_ * stride_);
    for (int y = 0; y < h; ++y) {
      for (int ch = 0; ch < 3; ++ch) {
        for (int i = 0; i < q_; ++i) {
          float* dst = data_.data() + index(y, ch, i);
          for (int k = -k_; k < 2 * k_; ++k) {
            const int kk = ((k % k_) + k_) % k_;
            dst[k + k_] = src.at(q_ * kk + i, y)[ch];
          }
        }
      }
    }
  }
  // Pointer to element 0 of phase i (valid from index -K to 2K - 1).
  const float* phase(int y, int ch, int i) const { return data_.data() + index(y, ch, i) + k_; }

 private:
  std::size_t index(int y, int ch, int i) const {
    return ((static_cast<std::size_t>(y) * 3 + ch) * q_ + i) * stride_;
  }
  int q_, k_, stride_;
  std::vector<float> data_;
};

// out[p k + r] += sum_j weights[j - j_lo] * source[q k + j] for k in [0, K), every channel.
void accumulate_phase(const PhaseRows& rows, int ys, int q, int p, int r, int blocks, int j_lo,
                      const std::vector<float>& weights, std::vector<float>& scratch,
                      double* out_row /* 3 x (p K) */) {
  const int wo = p * blocks;
  for (int ch = 0; ch < 3; ++ch) {
    std::fill(scratch.begin(), scratch.end(), 0.0f);
    float* acc = scratch.data();
    for (std::size_t i = 0; i < weights.size(); ++i) {
      const int j = j_lo + static_cast<int>(i);
      const int ph = ((j % q) + q) % q;
      const int off = (j - ph) / q;
      const float* src = rows.phase(ys, ch, ph) + off;
      const float wgt = weights[i];
      for (int k = 0; k < blocks; ++k) acc[k] += wgt * src[k];
    }
    double* dst = out_row + static_cast<std::size_t>(ch) * wo;
    for (int k = 0; k < blocks; ++k) dst[p * k + r] += acc[k];
  }
}

}  // namespace

double exact_work_estimate(const EnvMap& src, const Lobe& lobe, int out_width, int out_height,
                           double neglect) {
  const double out_texels = static_cast<double>(out_width) * static_cast<double>(out_height);
  const int m = subsamples_for(lobe, src.height());
  if (m == 0) return out_texels;
  const double t_c = detail::support_cos(lobe, support_fraction(src, neglect), m, src.width(), src.height());
  const double share = std::clamp((1.0 - t_c) / 2.0, 0.0, 1.0);
  // The source texels under the cone, at least one per output texel however narrow it is.
  const double support = std::max(1.0, share * static_cast<double>(src.texel_count()));
  // convolve_exact's two costs. The sliding sums: 3 channels x each output texel x the texels
  // under its cone. The kernel weights: one set per output row and phase p (out_width over
  // its gcd with the source width: 1 when it divides), each texel of it m x m kernel
  // evaluations. A kernel evaluation (cos, pow) costs about 100 of the vectorised
  // multiply-adds (measured: studio.exr's diffuse at 256 x 128 sums 2.6e10 in 9.5 s; a
  // 4097 x 1 strip's at 64 x 32, p = 64, m = 16, evaluates 1.1e9 in 37 s, on 2 cores).
  const double phases = static_cast<double>(out_width / std::gcd(src.width(), out_width));
  const double sums = 3.0 * out_texels * support;
  const double weights = 100.0 * static_cast<double>(out_height) * phases * support * m * m;
  return sums + weights;
}

EnvMap convolve_exact(const EnvMap& src, const Lobe& lobe, int out_width, int out_height,
                      const ProgressFn& progress, double neglect) {
  check_lobe_and_map(src, lobe);
  if (out_width <= 0 || out_height <= 0) {
    throw Error(ErrorCode::kBadSize, "output size must be positive");
  }
  EnvMap out(out_width, out_height, src.convention());
  ProgressTracker tracker(progress, out_height);
  const int ws = src.width(), hs = src.height();
  const int m = subsamples_for(lobe, hs);
  const double t_sub = detail::subsample_cos(lobe);

  if (m == 0) {
    // A delta for this grid: each output texel reads the texel its centre falls in.
    for (int y = 0; y < out_height; ++y)
      for (int x = 0; x < out_width; ++x) out.set(x, y, src.lookup_nearest(out.texel_direction(x, y)));
    tracker.finish();
    return out;
  }

  const int blocks = std::gcd(ws, out_width);
  const int q = ws / blocks;
  const int p = out_width / blocks;
  const int wo = out_width;
  const PhaseRows rows(src, q);
  const double t_c = detail::support_cos(lobe, support_fraction(src, neglect), m, ws, hs);
  const double dphi = kTwoPi / ws;

  tbb::parallel_for(tbb::blocked_range<int>(0, out_height, 1), [&](const tbb::blocked_range<int>& range) {
    std::vector<double> acc(3 * static_cast<std::size_t>(wo));
    std::vector<float> scratch(blocks);
    std::vector<float> weights;
    std::vector<double> weight_sum(p);  // per output phase: each sees the grid differently
    for (int yo = range.begin(); yo != range.end(); ++yo) {
      if (tracker.cancelled()) return;
      std::fill(acc.begin(), acc.end(), 0.0);
      std::fill(weight_sum.begin(), weight_sum.end(), 0.0);
      const double theta_o = kPi * (yo + 0.5) / out_height;
      const double cos_o = std::cos(theta_o), sin_o = std::sin(theta_o);
      for (int ys = 0; ys < hs; ++ys) {
        const double theta_s = kPi * (ys + 0.5) / hs;
        const double cos_s = std::cos(theta_s), sin_s = std::sin(theta_s);
        const double half = cone_half_width(cos_s, sin_s, cos_o, sin_o, t_c);
        if (half < 0.0) continue;
        const double omega = texel_solid_angle(ws, hs, ys);
        const double reach = half / dphi + 0.5;
        for (int r = 0; r < p; ++r) {
          // Source column q k + j sits (j + 0.5 - q (r + 0.5) / p) source texels in azimuth
          // from output column p k + r; keep |offset| <= half plus half a texel, at most a turn.
          const double centre = q * (r + 0.5) / p - 0.5;
          int j_lo = static_cast<int>(std::ceil(centre - reach));
          int j_hi = static_cast<int>(std::floor(centre + reach));
          if (j_hi - j_lo + 1 > ws) {
            j_lo = static_cast<int>(std::ceil(centre - 0.5 * ws));
            j_hi = j_lo + ws - 1;
          }
          weights.resize(static_cast<std::size_t>(j_hi - j_lo + 1));
          double row_sum = 0;
          for (int j = j_lo; j <= j_hi; ++j) {
            const float wgt = static_cast<float>(texel_weight(
                lobe, theta_s, kPi / hs, (j - centre) * dphi, dphi, cos_o, sin_o, m, omega, t_sub));
            weights[static_cast<std::size_t>(j - j_lo)] = wgt;
            row_sum += wgt;
          }
          weight_sum[r] += row_sum;
          accumulate_phase(rows, ys, q, p, r, blocks, j_lo, weights, scratch, acc.data());
        }
      }
      for (int x = 0; x < wo; ++x) {
        const double ws_x = weight_sum[x % p];
        const double norm = ws_x > 0.0 ? 1.0 / ws_x : 0.0;
        out.set(x, yo, Rgb(static_cast<float>(acc[x] * norm), static_cast<float>(acc[wo + x] * norm),
                           static_cast<float>(acc[2 * wo + x] * norm)));
      }
      tracker.advance();
    }
  });
  tracker.finish();
  return out;
}

}  // namespace ibl
