#include "prefilter/sampled.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "ibl/error.h"
#include "ibl/ggx.h"
#include "sphere/sampling.h"
#include "sphere/sequence.h"

namespace ibl {

namespace {

constexpr int kReplicas = 4;

// Trilinear read: bilinear on the two levels around `lod`, blended.
Rgb read_level(const std::vector<EnvMap>& pyramid, double lod, const Vec3& dir) {
  const double max_lod = static_cast<double>(pyramid.size() - 1);
  lod = std::clamp(lod, 0.0, max_lod);
  const int l0 = static_cast<int>(std::floor(lod));
  const int l1 = std::min(l0 + 1, static_cast<int>(pyramid.size()) - 1);
  const float f = static_cast<float>(lod - l0);
  const Rgb a = pyramid[static_cast<std::size_t>(l0)].lookup(dir);
  if (f == 0.0f || l1 == l0) return a;
  return a * (1.0f - f) + pyramid[static_cast<std::size_t>(l1)].lookup(dir) * f;
}

std::uint32_t texel_seed(std::uint32_t seed, int x, int y, int strategy) {
  std::uint32_t h = seed * 0x9E3779B9u ^ static_cast<std::uint32_t>(x) * 0x85EBCA6Bu ^
                    static_cast<std::uint32_t>(y) * 0xC2B2AE35u ^ static_cast<std::uint32_t>(strategy) * 0x27D4EB2Fu;
  h ^= h >> 15;
  h *= 0x2C1B3C6Du;
  h ^= h >> 12;
  return h;
}

// The lobe's own sampler, and its pdf over solid angle around the axis r:
//   diffuse: cosine-weighted, pdf t / pi (= the kernel);
//   Phong n: pdf (n + 1) / 2pi t^n (= the kernel);
//   GGX: normals from D (n.h) about n = v = r, reflected (ggx.h), pdf D(h) / 4 (with n = v,
//        v.h = n.h): the kernel D t / (4 N) is that pdf times t / N.
Vec3 sample_lobe(const Lobe& lobe, const Vec3& r, const Vec2& u) {
  switch (lobe.kind) {
    case Lobe::Kind::kDiffuse: return sample_cosine_hemisphere(r, u);
    case Lobe::Kind::kGgx: return sample_ggx_reflection(ggx_alpha(lobe.roughness), r, r, u);
    default: return sample_phong_lobe(r, lobe.exponent, u);
  }
}
double pdf_lobe(const Lobe& lobe, const Vec3& r, const Vec3& w) {
  if (lobe.kind == Lobe::Kind::kGgx) return pdf_ggx_reflection(ggx_alpha(lobe.roughness), r, r, w);
  return lobe.kernel(r.dot(w));
}

}  // namespace

EnvMap convolve_sampled(const std::vector<EnvMap>& pyramid, const EnvSampler& map_sampler,
                        const Lobe& lobe, int out_width, int out_height,
                        const SampledSettings& settings, const ProgressFn& progress,
                        double* max_std_error) {
  if (pyramid.empty() || lobe.kind == Lobe::Kind::kMirror || settings.samples < 2 ||
      out_width <= 0 || out_height <= 0) {
    throw Error(ErrorCode::kInvalidArgument,
                "sampled prefilter needs a map, a non-mirror lobe, >= 2 samples and a positive size");
  }
  const EnvMap& base = pyramid.front();
  EnvMap out(out_width, out_height, base.convention());
  // samples = kReplicas x per_replica x 2 strategies (rounded down, at least one each).
  const int per_replica = std::max(1, settings.samples / (2 * kReplicas));
  const double n_total = 2.0 * kReplicas * per_replica;
  // Texel solid angle of level 0 at the equator: the reference for the level of detail.
  const double texel_omega = (kTwoPi / base.width()) * (kPi / base.height());
  ProgressTracker tracker(progress, out_height);
  std::vector<double> std_error(static_cast<std::size_t>(out_height) * out_width, 0.0);


  tbb::parallel_for(0, out_height, [&](int y) {
    if (tracker.cancelled()) return;
    for (int x = 0; x < out_width; ++x) {
      const Vec3 r = out.texel_direction(x, y);
      // The samples are split into kReplicas independently scrambled Sobol sets: the spread
      // of their estimates is the randomised-QMC error estimate (Owen 2013, "Monte Carlo
      // theory, methods and examples", section 17.2), honest for Sobol points where the
      // independent-sample variance formula overstates the error many times.
      double acc[kReplicas][3] = {};
      double weight[kReplicas] = {};
      for (int rep = 0; rep < kReplicas; ++rep) {
        const std::uint32_t seed_lobe = texel_seed(settings.seed, x, y, 2 * rep);
        const std::uint32_t seed_map = texel_seed(settings.seed, x, y, 2 * rep + 1);
        double* a = acc[rep];
        double& wsum = weight[rep];
        if (settings.filtered_importance) {
          // Lobe sampling only, every sample reading the level its footprint asks for.
          // (Mixing in map sampling would double-count: a blurred level near a bright spot
          // holds the spot's energy while the map's pdf there says it is dark.)
          for (int i = 0; i < 2 * per_replica; ++i) {
            const Vec2 u = sobol_2d(static_cast<std::uint32_t>(i), seed_lobe);
            const Vec3 w = sample_lobe(lobe, r, u);
            const double p_lobe = pdf_lobe(lobe, r, w);
            const double k_val = lobe.kernel(r.dot(w));
            if (!(p_lobe > 0.0) || !(k_val > 0.0)) continue;
            const double footprint = 1.0 / (n_total * p_lobe);
            const Rgb c = read_level(pyramid, 0.5 * std::log2(std::max(1.0, footprint / texel_omega)), w);
            const double f = k_val / p_lobe;  // 1 for diffuse and Phong: the lobe is its own pdf
            for (int k = 0; k < 3; ++k) a[k] += c[k] * f;
            wsum += f;
          }
          continue;
        }
        for (int i = 0; i < per_replica; ++i) {
          // Strategy 1: the lobe's sampler (sample_lobe). Balance heuristic: each sample of
          // either strategy adds k / (p_lobe + p_map).
          {
            const Vec2 u = sobol_2d(static_cast<std::uint32_t>(i), seed_lobe);
            const Vec3 w = sample_lobe(lobe, r, u);
            const double p_lobe = pdf_lobe(lobe, r, w);
            const double k_val = lobe.kernel(r.dot(w));
            const double sum = p_lobe + map_sampler.pdf(w);
            if (k_val > 0.0 && sum > 0.0) {
              const Rgb c = base.lookup_nearest(w);
              const double f = k_val / sum;
              for (int k = 0; k < 3; ++k) a[k] += c[k] * f;
              wsum += f;
            }
          }
          // Strategy 2: the map's luminance.
          {
            const DirectionSample smp = map_sampler.sample(sobol_2d(static_cast<std::uint32_t>(i), seed_map));
            const double k_val = lobe.kernel(r.dot(smp.direction));
            const double sum = pdf_lobe(lobe, r, smp.direction) + smp.pdf;
            if (k_val > 0.0 && sum > 0.0) {
              const Rgb c = base.lookup_nearest(smp.direction);
              const double f = k_val / sum;
              for (int k = 0; k < 3; ++k) a[k] += c[k] * f;
              wsum += f;
            }
          }
        }
      }
      // Self-normalised: divided by the estimate of the kernel's own integral (1), so a
      // constant map stays exactly constant; the bias is O(1/N) and vanishes with N.
      double pooled[3] = {0, 0, 0}, wall = 0;
      for (int rep = 0; rep < kReplicas; ++rep) {
        for (int k = 0; k < 3; ++k) pooled[k] += acc[rep][k];
        wall += weight[rep];
      }
      const double inv = wall > 0.0 ? 1.0 / wall : 0.0;
      out.set(x, y, Rgb(static_cast<float>(pooled[0] * inv), static_cast<float>(pooled[1] * inv),
                        static_cast<float>(pooled[2] * inv)));
      double mean = 0, sq = 0;
      for (int rep = 0; rep < kReplicas; ++rep) {
        const double w = weight[rep] > 0.0 ? 1.0 / weight[rep] : 0.0;
        const double l = w * (0.2126 * acc[rep][0] + 0.7152 * acc[rep][1] + 0.0722 * acc[rep][2]);
        mean += l;
        sq += l * l;
      }
      mean /= kReplicas;
      const double var = std::max(0.0, sq / kReplicas - mean * mean) * kReplicas / (kReplicas - 1);
      std_error[static_cast<std::size_t>(y) * out_width + x] = std::sqrt(var / kReplicas);
    }
    tracker.advance();
  });
  tracker.finish();
  if (max_std_error) {
    // The 90th percentile, not the maximum: with four replicas a texel's own estimate is
    // itself noisy (a chi-square of 3 degrees of freedom: its 90th percentile is 1.44 times
    // the true value), and the largest over thousands of texels is an outlier of that noise.
    auto nth = std_error.begin() + static_cast<std::ptrdiff_t>(0.90 * static_cast<double>(std_error.size() - 1));
    std::nth_element(std_error.begin(), nth, std_error.end());
    *max_std_error = *nth;
  }
  return out;
}

}  // namespace ibl
