// Bright spots: the few texels far brighter than the rest (a sun, studio lamps), split off so
// that smooth methods (spherical harmonics, coarse pyramid levels) see a map without them,
// and summed back exactly, texel by texel, for every lobe.
//
// "Split first, then fit" (DESIGN.md section 4): on sunrise.exr SH9 irradiance errs by up to
// 180% locally because the sun carries 59% of the power in 0.01% of the sphere; without it
// the residual is smooth.
#pragma once

#include <functional>
#include <vector>

#include "ibl/envmap.h"
#include "ibl/lobe.h"

namespace ibl {

struct Spot {
  int x = 0;         // source texel
  int y = 0;
  Rgb excess{0, 0, 0};  // radiance above the clamp level (the residual keeps the rest)
  Rgb kept{0, 0, 0};    // the residual's value at this texel
  Rgb source{0, 0, 0};  // the map's own value here, bit for bit (to_source restores it)
};

struct SpotSplit {
  std::vector<Spot> spots;
  EnvMap residual;   // split_spots: the map with each spot texel scaled down to the clamp
                     // luminance; find_spots leaves it empty
  double clamp_luminance = 0;
  Rgb spot_energy;   // sum of excess * solid angle: the power moved out of the residual
};

// Texels whose luminance exceeds `clamp` = max(ratio x the map's solid-angle mean luminance,
// the luminance of the (max_spots + 1)-th brightest texel) become spots; each keeps its hue
// in the residual: residual = L * clamp / lum(L), excess = L - residual, so
// residual + spots = map exactly (per channel, up to float rounding). max_spots = 0 gives no
// spots. find_spots makes no copy of the map (the residual stays empty): with to_spot_free
// and to_source one full-resolution map serves as both (issue 16: a 16k map is 1.5 GiB, and
// the spots are at most one texel in 256). Its working memory is the texels brighter than
// ratio x the mean, not a luminance copy of the map.
SpotSplit find_spots(const EnvMap& map, int max_spots = 2048, double ratio = 16.0);
// find_spots plus the residual as a copy of the map.
SpotSplit split_spots(const EnvMap& map, int max_spots = 2048, double ratio = 16.0);

// Writes each spot's `kept` value into its texel (the map becomes the residual), or its
// `source` value (the map is again the one find_spots saw, bit for bit).
void to_spot_free(EnvMap& map, const std::vector<Spot>& spots);
void to_source(EnvMap& map, const std::vector<Spot>& spots);

// A spot, or a cluster of spots, as a point: its direction (polar angle and world azimuth,
// convention.h) and its power (excess radiance x solid angle, summed over the cluster).
// add_spots merges the spots of a lobe that spans two source texels or more into points of
// at most 1/16 of its radius; the check's coarser reference keeps one per spot.
struct PointSpot {
  double cos_t, sin_t, phi;
  Rgb power;
};

// The prefilter's number of spots (PrefilterSettings::max_spots = -1): one in 256 of the
// map's texels, the same share of the sphere at every size.
int default_spot_cap(const EnvMap& map);

// Adds the spots' convolution with `lobe` to `out` (a map of any size in the same
// convention as the source): out(r) += sum over spots of excess * integral over the spot's
// texel of k(r . w) dw, with the same texel quadrature as the exact sum, over the output
// texels inside each spot's support cone. `source_width/height` are the spots' grid.
// `keep_going` is asked between bands of output rows, from the calling thread; when it
// returns false the sum stops and Error(kCancelled) is thrown (`out` is then partial).
void add_spots(EnvMap& out, const std::vector<Spot>& spots, int source_width, int source_height,
               const Lobe& lobe, double support_fraction, const std::function<bool()>& keep_going = {});

}  // namespace ibl
