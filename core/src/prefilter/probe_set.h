// Where the accuracy check looks: probe directions at which a prefiltered map, read back by
// bilinear lookup (EnvMap::lookup), is compared with the exact texel sum (exact.h).
//
// A uniform set alone misses the largest errors, which sit in small regions: between output
// texel centres where the filtered map bends sharply (around a sun, and for lobes with a
// horizon, along the great circle 90 degrees from it), between the last row's centres and
// the pole, and across the seam. Measured with 3,000+ dense probes on studio.exr upsampled
// to 2048x1024, the uniform-and-hot set of 256 found 0.13% where the real error was 0.97%
// (issue 18). So the set is made of five parts, each stated in the report:
//   uniform    a stratified spherical Fibonacci set with a seeded random rotation;
//   spot       uniform in cones of two lobe radii around the brightest source texels (the
//              split-off spots) and the brightest output texels;
//   curvature  at the output texel corner next to each of the texels whose discrete second
//              difference is largest: bilinear reconstruction errs by about 1/8 of the second
//              difference times the texel size squared, most at the midpoint between centres;
//   pole       between each pole and the centres of the row next to it;
//   seam       on the meridian between the last and the first column, at every latitude;
//   horizon    for lobes with a kink at their horizon (diffuse), on the great circles 90
//              degrees from the brightest texels, where the kink crosses the output grid;
//   truncation (sh maps, added by the prefilter) at the largest values of the bands the
//              series left out, where a truncated series errs most (prefilter.cpp).
#pragma once

#include <cstdint>
#include <vector>

#include "ibl/envmap.h"
#include "ibl/lobe.h"
#include "ibl/types.h"

namespace ibl {

enum class ProbeSite : int { kUniform = 0, kSpot, kCurvature, kPole, kSeam, kHorizon, kTruncation };
const char* probe_site_name(ProbeSite site);

struct ProbeSet {
  std::vector<Vec3> dirs;
  std::vector<ProbeSite> sites;
  void add(const Vec3& d, ProbeSite s) {
    dirs.push_back(d);
    sites.push_back(s);
  }
  std::size_t size() const { return dirs.size(); }
};

// The directions of up to `count` of the brightest texels of `map`, brightest first, each at
// least `min_separation` radians from those before it (so one sun gives one direction, and
// several lamps give one each).
std::vector<Vec3> brightest_directions(const EnvMap& map, int count, double min_separation);

// About `count` probes for checking `out`, the map of `lobe` made from `source`: a quarter
// uniform, a quarter around the brightest texels (half of it on their horizon for lobes with
// a kink there), a quarter at the largest curvature, and an eighth each at the poles and on
// the seam (at least 8 in each part). Deterministic in `seed`.
ProbeSet accuracy_probes(const EnvMap& source, const EnvMap& out, const Lobe& lobe, int count,
                         std::uint32_t seed);

}  // namespace ibl
