// OpenImageIO as a module loaded on first use: libibl_oiio.so, the only code that calls
// OpenImageIO, reached through a table of C functions found with dlopen/dlsym.
//
// Why: Debian's OpenImageIO links 262 shared libraries, and binding them took 0.42 s of every
// process that linked it (exr_file.h). EXR and PNG output now go through OpenEXR and zlib
// directly, so only the other formats (Radiance HDR, TIFF, JPEG, PNG input) and .hdr output
// need OpenImageIO, and only those pay for it. Loading it lazily also keeps its libraries out
// of Blender's process unless such a file is opened.
//
// The table is plain C (no exceptions, no C++ types cross it): the module catches everything
// and reports failure with a status and a message.
#pragma once

#include <cstddef>
#include <string>

extern "C" {

// What the reader's header says, for the loader's checks (image_io.cpp).
struct IblOiioInfo {
  int width;
  int height;
  int depth;           // > 1 for a volume
  int deep;            // 1 for deep data
  int nchannels;
  int alpha_channel;   // -1 if none
  int integer_type;    // 1 if the pixels are stored as integers (LDR)
  char format[32];     // OpenImageIO's format name: "hdr", "png", ...
  char pixel_type[32]; // "uint8", "half", ...
  char colorspace[64]; // "oiio:ColorSpace"
};

enum IblOiioStatus { kIblOiioOk = 0, kIblOiioFailed = 1, kIblOiioNoMemory = 2 };

// The module's functions. Messages are written, NUL-terminated, into err[0 .. err_size).
struct IblOiioApi {
  int version;  // kIblOiioApiVersion
  // Opens `path` with the one reader named (no fallback to the others), asking for colour
  // unassociated from alpha. Returns a handle, or null with a message.
  void* (*open)(const char* path, const char* reader, IblOiioInfo* info, char* err, std::size_t err_size);
  // Reads channels [chbegin, chend) of the whole image as float into `dest`.
  int (*read)(void* handle, int chbegin, int chend, float* dest, char* err, std::size_t err_size);
  void (*close)(void* handle);
  // Writes a width x height x nchannels float image to the open descriptor `fd` through a
  // checked proxy, in the format of `format_path`'s extension, with oiio:ColorSpace
  // `colorspace`. Returns a status with a message.
  int (*write)(int fd, const char* temporary_path, const char* format_path, int width, int height,
               int nchannels, const float* pixels, const char* colorspace, char* err, std::size_t err_size);
};

constexpr int kIblOiioApiVersion = 1;

// The module's one exported symbol.
const IblOiioApi* ibl_oiio_api(void);
}

namespace ibl {

// The loaded module's table. Looked for at $IBL_OIIO_MODULE alone if set; else libibl_oiio.so
// beside the binary this code is linked into (the CLI, libibl_c.so in the addon's lib/), then,
// for binaries inside the build tree, the path it was built at. Loaded once, thread-safely. Throws Error(kInternal) naming every place
// looked and dlerror's reason, with `why` (the file that needed it) first.
const IblOiioApi& oiio_module(const std::string& why);

}  // namespace ibl
