// Bounds on what the library accepts and on the work it starts: every input (a file, a scene,
// a parameter) is checked against them before any work or allocation, so a small hostile
// input cannot make the library run or allocate without bound. Each refusal names the
// parameter, its value and the limit; the limits a real job can reach (pixels, render work)
// are parameters the caller can raise, the others are far beyond any real scene.
#pragma once

#include <cstdint>

namespace ibl {

// Images: the input map, each prefiltered map and the rendered image, in pixels (2^27 is a
// 16384 x 8192 panorama). LoadOptions::max_pixels, PrefilterSettings::max_pixels and
// Scene::validate() use it as their default.
constexpr std::int64_t kDefaultMaxPixels = std::int64_t{1} << 27;

// Scene files (JSON) and OBJ meshes, by their size on disk; an OBJ line longer than this is
// refused rather than read whole (a 3 GB line once took 6 GB).
constexpr std::int64_t kMaxSceneFileBytes = std::int64_t{64} << 20;
constexpr std::int64_t kMaxObjFileBytes = std::int64_t{2} << 30;
constexpr std::int64_t kMaxObjLineBytes = 4096;

// Objects in a scene (the tracer tests each ray against every object) and the size of the
// world: coordinates beyond 1e12 leave double precision too little for a ray's hit point and
// overflow the BVH's bounds arithmetic (a mesh scaled by 1e308 ran without end).
constexpr int kMaxSceneObjects = 100000;
constexpr double kMaxCoordinate = 1e12;

// The Mandelbulb's escape-time iterations and sphere-tracing steps per ray.
constexpr int kMaxMandelbulbIterations = 1000;
constexpr int kMaxMandelbulbSteps = 100000;

// A turntable's frames (render_turntable, ibl render --turntable).
constexpr int kMaxTurntableFrames = 3600;
// Traced bounces of secondary rays (RenderSettings::secondary_depth): each can fork in two, so
// the rays a sample may take grow as 2^depth.
constexpr int kMaxSecondaryDepth = 4;

// The environment's intensity multiplier: with kMaxRadiance (image_io.h) it keeps every
// radiance the tracer sums below float overflow.
constexpr double kMaxEnvironmentIntensity = 1e12;

// An exact texel sum's work in kernel-weight multiply-adds (exact_work_estimate in
// core/src/prefilter/exact.h) for the exact and pyramid methods, and output texels x samples
// for sampled, over a whole prefilter call: 1e12 is about 6 minutes on 2 cores;
// PrefilterSettings::max_work (`ibl prefilter --max-work`) raises it.
constexpr double kDefaultMaxPrefilterWork = 1e12;

// A render's work, in sphere-test equivalents (Scene::estimated_work()): 1e12 is about an hour
// on 2 cores; RenderSettings::max_work raises it.
constexpr double kDefaultMaxRenderWork = 1e12;

}  // namespace ibl
