// A structural check of PNG files before OpenImageIO hands them to libpng, so that the C ABI
// and the library keep their promise never to print.
//
// Why it is needed: libpng's png_error() calls the application's error function and, if that
// function returns, its own png_default_error(), which writes "libpng error: <message>" to
// stderr before it longjmps (libpng 1.6 pngerror.c; its manual says the error function must
// not return). OpenImageIO 2.4.7 (Debian 12) installs an error function that records the
// message and returns (PNG_pvt::rderr_handler in png_pvt.h), so every fatal libpng error on
// read reaches stderr: a truncated or corrupt IDAT stream, a bad CRC on a critical chunk, a
// bad filter byte, an unknown critical chunk, an invalid IHDR, a palette image without PLTE.
// Warnings, benign errors included (a bad iCCP profile, a bad ancillary CRC, extra data), go
// to OpenImageIO's empty warning function and are not printed. Neither handler can be
// replaced from outside OpenImageIO (the png_struct is private to its reader), and stderr is
// the host's and process-wide, so the library cannot silence it for one call either.
//
// So a file that starts with the PNG signature is walked here first, chunk by chunk, and its
// image data inflated with zlib and measured, in the order libpng reads it; a file that would
// make libpng fail is refused with the reason, before libpng ever sees it. Non-PNG files are
// left alone.
#pragma once

#include <cstdint>
#include <string>

namespace ibl {

// Does nothing unless `path` (a regular file, already checked) starts with the PNG
// signature. Throws ibl::Error naming the file:
// kNotAnImage for a header or chunk structure libpng rejects, kTruncated for image data that
// ends early or is corrupt. An image over `max_pixels` is left for the loader to refuse by its
// pixel budget (without reading its data here).
void precheck_png(const std::string& path, std::int64_t max_pixels);

}  // namespace ibl
