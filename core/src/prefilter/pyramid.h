// A resolution pyramid of an environment map, for methods that may read a coarser level.
#pragma once

#include <vector>

#include "ibl/envmap.h"

namespace ibl {

// Halves width and height; each coarse texel is the solid-angle weighted mean of its 2 x 2
// children, so the map's energy (integral of L dw) is kept exactly. Width and height must
// be even (kBadSize otherwise).
EnvMap downsample(const EnvMap& map);

// Level 0 is the map itself (copied); each next level is downsample() of the previous, down
// to the first level with a side of at most `min_height` or an odd side.
std::vector<EnvMap> build_pyramid(const EnvMap& map, int min_height = 4);

// build_pyramid without level 0: element k is level k + 1. For callers that keep the map
// itself, so the full-resolution level is not copied (at 16k that copy is 1.5 GiB).
std::vector<EnvMap> coarser_levels(const EnvMap& map, int min_height = 4);

}  // namespace ibl
