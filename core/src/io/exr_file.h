// OpenEXR files read and written through the OpenEXR library itself, not OpenImageIO.
//
// Why not OpenImageIO, which reads the other formats (oiio_module.h): EXR is what the maps are
// made from and written as, and Debian's OpenImageIO links 262 shared libraries, whose loading
// and symbol binding took 0.42 s of every `ibl` process (measured: `ibl --help`, perf: 67% in
// ld.so's symbol lookup). OpenEXR alone is 12 libraries and 6 ms. So the common path (an EXR
// in, EXR maps and a PNG out) never loads OpenImageIO.
//
// The reading follows what OpenImageIO's EXR reader gave before, so the loader's rules are
// unchanged: the channels other than the alpha, in the order OpenImageIO gave them (layer by
// layer, the unnamed one first, R, G, B, A first in each: exr_file.cpp), the first three as
// RGB or the first as grey; a lone A is read as grey; "ibl:layout" is reported; half, float and uint channels are read as float. Two differences,
// both deliberate: uint values are read as they are (OpenImageIO scaled them to [0, 1] as if
// they were display codes; EXR data is scene-linear), and a subsampled channel that is not
// read (a 2 x 2 Z beside full RGB) no longer makes the file unreadable.
#pragma once

#include <string>

#include "ibl/envmap.h"
#include "ibl/image_io.h"

namespace ibl {

// The file's colour channels as float into a map of the options' convention, values as stored
// (the caller converts and checks them). Fills report.format ("openexr"), pixel_type ("half",
// "float" or "uint", of the first colour channel), source_channels, layout and the warning for
// channels beyond four; *used is 3 (RGB) or 1 (grey, replicated). The caller has run
// precheck_exr_header. Throws Error naming the file: kNotAnImage (a damaged header, deep
// data), kBadSize/kTooLarge (check_envmap_size), kTruncated (pixels missing or corrupt).
EnvMap read_exr(const std::string& path, const LoadOptions& options, LoadReport& report, int* used);

// Writes `map` as RGB (half or float, PIZ-compressed) into `file`'s temporary with the
// attributes oiio:ColorSpace "Linear", ibl:convention and, if not empty, ibl:layout; every
// byte through a checked pwrite(2). Throws kWriteFailed naming the destination. Does not commit.
void write_exr(AtomicFile& file, const EnvMap& map, bool half, const std::string& layout);

}  // namespace ibl
