// A brute-force path tracer of the same scenes, as the independent reference the fast
// tracer (tracer.h) is measured against: no prefiltering, no sun split, the input map's
// texels as the only light, light bouncing between objects, and the floor's ratio by many
// samples.
#pragma once

#include <cstdint>
#include <vector>

#include "ibl/envmap.h"
#include "ibl/progress.h"
#include "ibl/scene.h"

namespace ibl {

struct ReferenceSettings {
  int samples = 1024;       // paths per object pixel, spread over the pixel's area
  int max_bounces = 3;      // surface interactions per path
  int floor_samples = 4096; // per strategy, for the floor's ratio
  std::uint32_t seed = 7;
};

struct ReferenceResult {
  int width = 0;
  int height = 0;
  std::vector<Rgb> linear;  // row 0 at the top
  // What the pixel centre's ray sees first: an object index, kFloor or kBackground.
  std::vector<int> object;
  static constexpr int kBackground = -1;
  static constexpr int kFloor = -2;
  double seconds = 0;
};

// Per pixel (what the pixel centre's ray sees decides the kind):
//  - background: the input map (bilinear, as the fast tracer);
//  - an object: paths through points spread over the pixel (Sobol), path tracing with the material as a BRDF whose integrand is the seed's
//      k(w) = (1 - mix) albedo max(0, n.w) / pi + mix spec (n+1)/2pi max(0, r.w)^n, n.w > 0
//    (the mirror follows r), or for a Principled material the BRDF of render/principled.h
//    (GGX sampled through the distribution of normals with probability Y(S) / (Y(S) + Y(W_d)),
//    cosine otherwise; a Principled mirror follows r with that probability, weight S). At each vertex one map sample (EnvSampler, pdf p_e) and one
//    material sample (the mixture: cosine with probability 1 - mix, Phong otherwise, pdf p_m)
//    are combined by the balance heuristic: L k / (p_e + p_m) for each that escapes (Veach
//    1997, 9.2); a material sample that hits an object continues the path with weight k/p_m.
//    Map radiance is the texel value (lookup_nearest: the piecewise-constant map the
//    sampler's pdf describes).
//  - the floor: background * ratio, the ratio of shadow_catcher.h with the whole input map
//    as the environment (the sun stays in its texels) and floor_samples per strategy.
// Environment rotation and intensity as in the fast tracer. Parallel, deterministic,
// cancellable.
ReferenceResult render_reference(const Scene& scene, const EnvMap& input,
                                 const ReferenceSettings& settings = {},
                                 const ProgressFn& progress = {});

// How far a picture of the same scene and size is from the reference over one object: the
// pixels whose 3x3 neighbourhood the reference's centre rays all see as object `id` (edge
// pixels, which mix the object with what lies behind it, are left out; so is the picture's
// one-pixel border). The sums of luminance are kept so that regions can be pooled: add the
// sums of several objects, then take relative().
struct RegionError {
  double abs_diff = 0;   // sum of |L(picture) - L(reference)| over the region
  double reference = 0;  // sum of L(reference) over the region
  int pixels = 0;
  // Mean |L - L_ref| / mean L_ref; 0 for an empty or black region.
  double relative() const { return reference > 0 ? abs_diff / reference : 0.0; }
};

// Throws kInvalidArgument if `picture` does not have the reference's pixel count.
RegionError region_error(const std::vector<Rgb>& picture, const ReferenceResult& reference, int id);

}  // namespace ibl
