// The sampled prefilter: Monte Carlo estimates of the lobe convolution per output texel.
#pragma once

#include <cstdint>
#include <vector>

#include "ibl/env_sampler.h"
#include "ibl/envmap.h"
#include "ibl/lobe.h"
#include "ibl/progress.h"

namespace ibl {

struct SampledSettings {
  int samples = 256;  // per output texel: 4 independent replicas x 2 strategies (>= 8 used)
  bool filtered_importance = false;  // lobe sampling with pre-blurred lookups instead of MIS
  std::uint32_t seed = 1;
};

// For each output direction r, N samples: half from the lobe (pdf_lobe, sampling.h), half
// from the map (pdf_map, env_sampler.h), combined by the balance heuristic (Veach 1997,
// section 9.2): estimate = sum over both of L(w) k(r.w) / (N/2 (pdf_lobe + pdf_map)),
// self-normalised by the same sum with L = 1 (the kernel integrates to 1), which keeps a
// constant map exactly constant at a bias of O(1/N).
// Points come from Owen-scrambled Sobol sequences, one seed per texel and strategy.
// With filtered importance sampling (Krivanek & Colbert 2008, eq. 13) instead, all N samples
// come from the lobe and each reads the pyramid level whose texel solid angle matches its
// share of the sphere, 1 / (N pdf_lobe): less noise on smooth maps, a blur bias, and on maps
// with a sun the failure its peers report (the sun is found only by chance and then smeared
// over a coarse level). It cannot be mixed with map sampling: a blurred level near a bright
// spot holds the spot's energy where the map's pdf says it is dark, so MIS would count it
// twice. `pyramid` is build_pyramid(source). If max_std_error is given, it receives the
// 90th percentile over the output texels of the standard error of luminance, estimated
// from the spread of 4 independently scrambled replicas (randomised QMC).
EnvMap convolve_sampled(const std::vector<EnvMap>& pyramid, const EnvSampler& map_sampler,
                        const Lobe& lobe, int out_width, int out_height,
                        const SampledSettings& settings, const ProgressFn& progress = {},
                        double* max_std_error = nullptr);

}  // namespace ibl
