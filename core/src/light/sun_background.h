// Rule 1 of ibl/sun.h: the background luminance every texel's brightness is compared with.
#pragma once

#include <vector>

#include "ibl/envmap.h"
#include "light/sun_grid.h"

namespace ibl::sun_detail {

// The background luminance of every texel (row-major, as `lum`): the map cut into a grid of
// at most 64 x 32 cells, each cell's level the solid-angle-weighted median of its texels'
// luminance `lum`, each cell's background the weighted median of the levels of the cells whose
// centres lie within `radius` of its centre, floored at 1e-6 x the map's mean luminance.
std::vector<double> texel_background(const EnvMap& map, const Grid& g, const std::vector<double>& lum,
                                     double radius);

}  // namespace ibl::sun_detail
