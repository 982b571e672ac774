// The accuracy check's reference on a large source (issue 16): the exact texel sum over a
// coarser level of the spot-free map plus the bright spots at full resolution, instead of the
// sum over every texel of the source.
//
// The check compares each map with the exact texel sum at a few hundred probe directions.
// That sum's cost grows with the source's texels: on 2 cores it took 36 s at 8192 x 4096 and
// about 140 s at 16384 x 8192, for eight lobes. Its terms are smooth in the texel's position
// wherever the map is smooth, so a texel block the lobe cannot resolve (a 2^k x 2^k block of
// at most 1/24 of the lobe's radius) sums like its solid-angle-weighted mean: the
// spot-free pyramid's level k (pyramid.h). The bright spots, where the map is not smooth,
// stay exact: every spot at its own texel centre, as the full sum has it. The two parts are
// normalised by the level's discrete kernel weight, which is the full map's to 1e-4 for
// lobes this wide.
//
// What it leaves out is measured, not modelled: the check sums the full source too at a few
// probes (the worst errors and the brightest references) and adds the largest difference
// to the error it states (verify() in prefilter.cpp).
#pragma once

#include <vector>

#include "ibl/envmap.h"
#include "ibl/lobe.h"
#include "prefilter/exact.h"
#include "prefilter/spots.h"

namespace ibl {

// The level of the spot-free pyramid the check sums for `lobe`: 0 (the source itself) while
// the source has at most `full_texels` texels; else each next level while the current one
// has more than `full_texels` texels and the next one's texels are at most 1/24 of the
// lobe's radius (`levels`: how many levels there are, level 0 included). Narrow lobes so
// stay fine, and their support is small.
int check_reference_level(const Lobe& lobe, int source_width, int source_height, int levels,
                          double full_texels);

class CheckReference {
 public:
  // `level_table` is the table of the chosen level (made with the source's support fraction);
  // the spots are the source's (source_width x source_height grid).
  CheckReference(const LuminanceTable& level_table, const std::vector<Spot>& spots, int source_width,
                 int source_height, const Lobe& lobe);
  // The reference luminance at `dir` (thread-safe).
  double at(const Vec3& dir) const;
  int point_count() const { return static_cast<int>(points_.size()); }

 private:
  const LuminanceTable& table_;
  Lobe lobe_;
  std::vector<PointSpot> points_;
  std::vector<double> point_lum_, point_cos_phi_, point_sin_phi_;
};

}  // namespace ibl
