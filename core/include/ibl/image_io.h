// Loading and saving environment maps through OpenImageIO, with validation.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "ibl/envmap.h"

namespace ibl {

class AtomicFile;

struct LoadOptions {
  // NaN and Inf pixels are an error (kNonFinite) unless this is set; then they become 0
  // and are counted in LoadReport::nonfinite_count.
  bool replace_nonfinite = false;
  // Refuse, before allocating, images with more pixels than this. The default allows
  // 16384 x 8192 (1.5 GiB as float RGB).
  std::int64_t max_pixels = std::int64_t{16384} * 8192;
  // An equirectangular map is 2:1. Other aspects load with a warning, but one more than 8
  // times off (wider than 16:1 or taller than 1:4, such as a 4097 x 1 strip) is refused
  // (kBadSize) unless this is set: it is not a panorama, and its few rows made the prefilter's
  // work unbounded.
  bool any_aspect = false;
  // How the file's pixels map to directions. Files we write are always Blender's.
  Convention convention = Convention::kBlender;
  // Keep negative values (signed data: a cubic map's B-spline coefficients dip below 0 beside
  // a sharp peak, bspline_map.h) instead of clamping them to 0 and counting them.
  bool keep_negative = false;
};

struct LoadReport {
  std::string path;
  std::string format;          // OpenImageIO's format name: "openexr", "hdr", "png", ...
  std::string pixel_type;      // the file's channel type: "half", "float", "uint8", ...
  int source_channels = 0;     // 1 is grey, 2 grey + alpha, 3 RGB, 4 RGBA (alpha dropped)
  bool srgb_decoded = false;   // integer (LDR) files are sRGB-decoded to linear
  std::int64_t nonfinite_count = 0;  // NaN or Inf values replaced by 0
  std::int64_t negative_count = 0;   // negative values clamped to 0
  std::vector<std::string> warnings; // e.g. an aspect other than 2:1
  std::string layout;          // the file's "ibl:layout" ("" for plain samples)
};

struct LoadedMap {
  EnvMap map;
  LoadReport report;
};

// Loads .hdr, .exr (half or float; 1 channel is grey, 4 drop alpha) and 8/16-bit LDR
// images (colour kept as stored, never multiplied by alpha). Throws Error with a message
// naming the file for: missing (kFileNotFound), unreadable, a directory or not a regular
// file such as a device or FIFO (kFileUnreadable), not an image (kNotAnImage), truncated or corrupt pixel data
// (kTruncated), zero size (kBadSize), over the pixel budget (kTooLarge), NaN/Inf
// (kNonFinite, unless replace_nonfinite). Negative values are clamped to 0 and counted.
LoadedMap load_envmap(const std::string& path, const LoadOptions& options = {});

// The loader's checks of a map's size, made before anything is allocated: zero or negative
// (kBadSize), over options.max_pixels (kTooLarge), more than 8 times off 2:1 unless
// options.any_aspect (kBadSize); any other aspect than 2:1 adds a warning. `name` is what the
// messages name.
void check_envmap_size(const std::string& name, std::int64_t width, std::int64_t height,
                       const LoadOptions& options, std::vector<std::string>* warnings);

// A map from pixels in memory (width x height RGB floats, rows top-first, `float_count` the
// number of floats `rgb` holds) under exactly load_envmap's rules, so pixels handed over by a
// host (the C ABI, Blender) and the same pixels read from a file give the same map and report:
// the size checks above; NaN, Inf and values above kMaxRadiance refused (kNonFinite) unless
// replace_nonfinite, then 0 and counted; subnormals flushed to 0; negatives clamped to 0 and
// counted; a warning if every texel is 0. A null or short buffer is kInvalidArgument.
LoadedMap envmap_from_pixels(const std::string& name, int width, int height, const float* rgb,
                             std::size_t float_count, const LoadOptions& options = {});

// The cheap part of load_envmap's checks, for callers that hand the file to another program
// (the Blender and POV-Ray exporters): a regular, non-empty file starting like one of the
// image formats read. Throws the same errors.
void check_image_file(const std::string& path);

// The largest radiance a map may hold: 1e20 leaves float sums over a 16k map (2^27 texels
// times 4 pi) and squared errors far from overflow, while the brightest real sun in a linear
// HDR is below 1e10. Larger values are treated as Inf by load_envmap().
constexpr float kMaxRadiance = 1e20f;

enum class PixelType : int { kHalf = 0, kFloat = 1 };

struct SaveOptions {
  // For .exr. .hdr is always RGBE. Half cannot hold values above 65504: saving such a map
  // as half is refused (kInvalidArgument) rather than silently turned into Inf.
  PixelType pixel_type = PixelType::kFloat;
  // An existing file is never replaced unless this is set (kFileExists otherwise).
  bool overwrite = false;
  // Written as the EXR attribute "ibl:layout" when not empty: kBsplineLayout for a cubic
  // map's coefficients, so a reader of the bare file is told (LoadReport::layout).
  std::string layout;
};

// "ibl:layout" of a file of cubic B-spline coefficients (bspline_map.h).
constexpr const char* kBsplineLayout = "cubic-bspline-coefficients";

// Writes .exr or .hdr, atomically: the pixels go to a temporary file in the same folder,
// which is then renamed (overwrite) or hard-linked without replacing (no overwrite) to
// `path`, so a failure or a cancel never leaves a half-written file or loses an old one.
void save_envmap(const std::string& path, const EnvMap& map, const SaveOptions& options = {});

// Refuses (kInvalidArgument) a name save_envmap would refuse, before any work is done.
void check_envmap_name(const std::string& path);

// The same into `file`'s temporary, without moving it in place: for outputs written as one
// AtomicFileSet (atomic_file.h), which moves them together.
void write_envmap(AtomicFile& file, const EnvMap& map, const SaveOptions& options = {});

// Writes an 8-bit sRGB-encoded RGB picture (row-major, row 0 at the top) as .png, atomically
// as save_envmap, never replacing an existing file unless `overwrite`.
void save_png(const std::string& path, int width, int height,
              const std::vector<std::uint8_t>& rgb, bool overwrite = false);
void write_png(AtomicFile& file, int width, int height, const std::vector<std::uint8_t>& rgb);

}  // namespace ibl
