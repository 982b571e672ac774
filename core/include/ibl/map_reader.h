// How a renderer reads a prefiltered map between its texel centres, which the accuracy check
// measures through and the files are written for:
//   bilinear: the samples blended linearly (EnvMap::lookup: the core's tracer, Blender's
//             Environment Texture "Linear", POV-Ray's interpolate 2);
//   cubic:    the uniform cubic B-spline of interpolation coefficients (bspline_map.h:
//             Blender's "Cubic" interpolation in Cycles and EEVEE, which the addon's node
//             group asks of an Environment Texture), which meets the same
//             error at a quarter to an eighth of the texels (issue 16).
#pragma once

#include <string>

#include "ibl/bspline_map.h"
#include "ibl/envmap.h"

namespace ibl {

enum class Reader : int { kBilinear = 0, kCubic = 1 };
const char* reader_name(Reader r);      // "bilinear", "cubic"
Reader parse_reader(const std::string& name);  // throws Error(kInvalidArgument)

// A map of samples read as `reader` reads it (for cubic, its coefficients are solved once
// here).
class MapReader {
 public:
  MapReader(const EnvMap& samples, Reader reader);
  Rgb lookup(const Vec3& dir) const {
    return reader_ == Reader::kCubic ? spline_.lookup(dir) : samples_->lookup(dir);
  }

 private:
  const EnvMap* samples_;
  Reader reader_;
  BsplineMap spline_;
};

}  // namespace ibl
