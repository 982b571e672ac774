// 8-bit RGB PNG files written by the project itself, with zlib (PNG specification, ISO/IEC
// 15948:2004 / W3C PNG 2nd edition): a signature, IHDR, sRGB, IDAT and IEND.
//
// Why not OpenImageIO's writer: a render's picture is the one output of nearly every `ibl
// render`, and loading OpenImageIO costs every process 0.42 s (exr_file.h says why); PNG's
// writing side is small and fully specified, so it needs no library beyond zlib.
#pragma once

#include <cstdint>
#include <vector>

namespace ibl {

class AtomicFile;

// The PNG byte stream of a width x height RGB picture (rows top first, 3 bytes a pixel).
// Each row is filtered by the filter type (None, Sub, Up, Average, Paeth; spec section 9)
// whose output has the smallest sum of absolute values, the usual heuristic (spec 12.8).
std::vector<std::uint8_t> encode_png(int width, int height, const std::uint8_t* rgb);

// encode_png into `file`'s temporary, closed; throws kWriteFailed naming the destination
// (also when memory runs out: encoding holds the filtered rows and the deflated stream).
void write_png_file(AtomicFile& file, int width, int height, const std::uint8_t* rgb);

}  // namespace ibl
