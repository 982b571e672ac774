// The standalone IBL tracer: the seed's shading model on the prefiltered maps, with the
// split-off sun added back analytically, cone-sampled sun shadows and the shadow-catcher
// floor (DESIGN.md section 1, "standalone tracer").
//
// A camera ray that misses every object shows the background (the input map). A hit shades
//   L = (1 - mix) albedo [D(n) + E_sun <max(0, n.w) V(w)> / pi]
//     +      mix  spec   [P_n(r) + E_sun <(n+1)/2pi max(0, r.w)^n V(w) [n.w > 0]>]
// with D the diffuse map (E / pi) of the residual at the normal, P_n its Phong map of the
// material's exponent at the reflection vector r, and <.> the mean over `sun_samples`
// directions w uniform in the sun's cone (Global Illumination Compendium formula 34,
// pdf 1 / (2pi extent), so E_sun <f> estimates the integral of L_sun f over the disk);
// V(w) = 1 when no object blocks w. A mirror (n = inf) looks the input map up at r.
// A Principled material (scene.h; the BRDF of render/principled.h) shades by the split sum:
//   L = W_d [D(n) + E_sun <max(0, n.w) V(w)> / pi] + S(mu, F0) G_r(d)
//     + E_sun <f_spec(w) (n.w) V(w)>
// with G_r the GGX map of its roughness (lobe.h) read at Frostbite's direction d, S the
// compensated directional albedo from the DFG table (dfg.h), and f_spec the GGX lobe itself
// at the sun's cone samples; a Principled mirror reads the input map at r times S.
// The floor is invisible: where a camera ray meets it first, the pixel is
// background(ray) * ratio (shadow_catcher.h).
//
// Options (off by default, as in the seed):
//  - secondary rays: a control variate on the prefiltered value. For K directions w_k drawn
//    from the lobe itself (cosine for diffuse, pdf cos/pi; the normalised Phong lobe for
//    glossy, pdf (n+1)/2pi cos^n), D(n) is replaced by
//        D(n) - (1/K) sum over blocked w_k of [L_res(w_k) - L_hit(w_k)],
//    where L_hit is the blocked object's radiance shaded by this same model (no further
//    bounce); a glossy direction below the surface is blocked by the surface itself
//    (L_hit = 0), which removes the plain lookup's below-horizon bias. Unblocked directions cost nothing and add no noise; the estimate is unbiased
//    for the one-bounce integral because the lobe pdf equals the lobe. The mirror traces its
//    one ray.
//  - bent normals: D(bent) * AO with AO the unblocked fraction of K cosine directions and
//    bent their normalised mean (Landis 2002); ignored when secondary rays are on.
//  - a clamp on the luminance of each sample's specular term (biased, removes fireflies).
//  - tonemapping before averaging the sub-pixel samples (the PNG only).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "ibl/envmap.h"
#include "ibl/light.h"
#include "ibl/prefilter.h"
#include "ibl/progress.h"
#include "ibl/scene.h"
#include "ibl/shadow_catcher.h"

namespace ibl {

// What the renderer reads of the environment, in the map's own frame (no rotation, no
// intensity: both are applied at lookup time, so one set of maps serves any rotation).
struct Lighting {
  EnvMap background;  // the input map: background and mirror lookups
  EnvMap residual;    // the input without the sun (the input if no sun was split off)
  bool has_sun = false;
  DiskLight sun;      // toward the sun, map frame
  std::string sun_reason;
  EnvMap diffuse;     // E / pi of the residual; empty if no material needs it
  std::vector<std::pair<double, EnvMap>> phong;  // exponent -> Phong map of the residual
  std::vector<std::pair<double, EnvMap>> ggx;    // roughness -> GGX map of the residual
  std::vector<AccuracyReport> reports;           // one per prefiltered map
  std::vector<std::string> report_names;         // their Lobe::name()
  double seconds = 0;

  // The Phong map of exponent n, or nullptr.
  const EnvMap* phong_map(double n) const;
  // The GGX map of roughness r, or nullptr.
  const EnvMap* ggx_map(double roughness) const;
  // Takes prefiltered maps of the residual (from prefilter() or prefilter_into_folder()).
  void add_maps(std::vector<PrefilteredMap> maps);
};

struct LightingOptions {
  double tolerance = 0.005;        // the prefilter's target (max error / peak)
  Method method = Method::kAuto;
  bool verify = true;              // measure each map's error (AccuracyReport)
  double spot_ratio = 64.0;        // PrefilterSettings::spot_ratio for the residual (tracer.cpp)
};

// The lobes the scene's objects use, in this order: diffuse if any material has a diffuse
// part, one Phong map per distinct finite exponent of a Phong material with mix > 0, and one
// GGX map per distinct roughness of a Principled material that is not a mirror.
std::vector<Lobe> scene_lobes(const Scene& scene);

// The prefilter settings for the residual.
PrefilterSettings lighting_prefilter_settings(const LightingOptions& options);

// Splits the sun off `input` if the scene asks and one is found: the background, the residual
// and the sun, without prefiltered maps. Cancellable; throws Error.
Lighting split_lighting(EnvMap input, const Scene& scene, const ProgressFn& progress = {});

// split_lighting(), then prefilter() of the residual for scene_lobes() with
// lighting_prefilter_settings(). Cancellable; throws Error.
Lighting prepare_lighting(EnvMap input, const Scene& scene, const LightingOptions& options = {},
                          const ProgressFn& progress = {});

struct RenderResult {
  int width = 0;
  int height = 0;
  std::vector<Rgb> linear;            // the average of the sub-pixel samples, row 0 at top
  std::vector<std::uint8_t> display;  // sRGB 8-bit RGB after exposure and tonemap
  double seconds = 0;
  long long primary_rays = 0;
};

// Renders `scene` with `lighting` (made by prepare_lighting for this scene, or any Lighting
// holding the maps it needs). Parallel over rows (oneTBB); every pixel has its own seeds
// (point_seed of the scene's seed and the pixel index), so the image does not depend on the
// thread schedule. Cancellable (Error(kCancelled)); throws Error(kInvalidArgument) for a
// scene that fails validate() or a map that is missing from `lighting`.
RenderResult render(const Scene& scene, const Lighting& lighting, const ProgressFn& progress = {});

// The lookdev turntable: `frames` renders of `scene` with the environment turned a full circle,
// frame k at rotation + 2 pi k / frames, each handed to on_frame(k, result) as it is made.
// The lighting is used as given (the sun split and the maps are made once, by the caller),
// and what the frames share is made once too (the footprints' pyramid, the floor's sky
// tables): the frames differ only in the rotation applied at lookup. Each frame is the image
// render() makes of the turned scene, bit for bit. Returns the frames' render seconds summed.
// Throws as render(), and Error(kInvalidArgument) for frames outside [1, kMaxTurntableFrames];
// `progress` runs over all the frames.
using FrameFn = std::function<void(int frame, const RenderResult& result)>;
double render_turntable(const Scene& scene, const Lighting& lighting, int frames, const FrameFn& on_frame,
                        const ProgressFn& progress = {});

// The scene's camera as the pinhole of shadow_catcher.h, whose camera_ray() both tracers use.
CatcherCamera catcher_camera(const Camera& camera);

}  // namespace ibl
