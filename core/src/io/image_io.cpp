#include "ibl/image_io.h"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <new>
#include <sstream>
#include <vector>

#include "ibl/atomic_file.h"
#include "ibl/error.h"
#include "exr_file.h"
#include "exr_precheck.h"
#include "oiio_module.h"
#include "png_file.h"
#include "png_precheck.h"

namespace fs = std::filesystem;

namespace ibl {

namespace {

std::string quoted(const std::string& path) { return "'" + path + "'"; }

// The sRGB electro-optical transfer function (IEC 61966-2-1), encoded [0, 1] -> linear.
float srgb_to_linear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return ext;
}

// Validation of the path, before any reader sees it: it exists, is a regular file (a FIFO, a
// socket or a device such as /dev/zero would block or never end while OpenImageIO tries
// every reader on it), can be opened and is not empty.
void check_file(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) {
    const int err = errno;
    if (err == ENOENT || err == ENOTDIR) {
      throw Error(ErrorCode::kFileNotFound, quoted(path) + ": no such file");
    }
    // A symbolic link loop (ELOOP), a name too long, a folder without permission: say which.
    throw Error(ErrorCode::kFileUnreadable, quoted(path) + ": cannot be opened (" + std::strerror(err) + ")");
  }
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (fs::is_directory(status)) {
    throw Error(ErrorCode::kFileUnreadable, quoted(path) + ": is a directory, not an image");
  }
  if (!fs::is_regular_file(status)) {
    throw Error(ErrorCode::kFileUnreadable,
                quoted(path) + ": is not a regular file (a device, FIFO or socket)");
  }
  errno = 0;
  std::ifstream probe(path, std::ios::binary);
  if (!probe) {
    const int err = errno;
    throw Error(ErrorCode::kFileUnreadable,
                quoted(path) + ": cannot be opened for reading (" +
                    (err != 0 ? std::strerror(err) : "reason unknown") + ")");
  }
  if (probe.peek() == std::ifstream::traits_type::eof()) {
    throw Error(ErrorCode::kNotAnImage, quoted(path) + ": the file is empty (0 bytes)");
  }
}

// The formats a panorama comes in, told by their first bytes (the files' magic numbers, from
// each format's specification), and the OpenImageIO reader for each. Only these readers are
// ever tried: left to itself, OpenImageIO tries every reader it has on a file it does not
// recognise, and some crawl (its DICOM reader read a megabyte of zeros at 2 MB/s).
struct ImageFormat {
  const char* reader;       // OpenImageIO's format name
  const char* description;  // in messages
};

const ImageFormat* format_of_magic(const unsigned char* b, std::size_t n) {
  static const ImageFormat kExr{"openexr", "OpenEXR"};
  static const ImageFormat kHdr{"hdr", "Radiance HDR"};
  static const ImageFormat kPng{"png", "PNG"};
  static const ImageFormat kTiff{"tiff", "TIFF"};
  static const ImageFormat kJpeg{"jpeg", "JPEG"};
  auto starts = [&](const char* magic, std::size_t len) { return n >= len && std::memcmp(b, magic, len) == 0; };
  if (starts("\x76\x2f\x31\x01", 4)) return &kExr;                    // OpenEXR 20000630
  if (starts("#?RADIANCE", 10) || starts("#?RGBE", 6)) return &kHdr;      // Radiance header
  if (starts("\x89PNG\r\n\x1a\n", 8)) return &kPng;
  if (starts("II*\0", 4) || starts("MM\0*", 4) || starts("II+\0", 4) || starts("MM\0+", 4)) {
    return &kTiff;                                                       // TIFF and BigTIFF
  }
  if (starts("\xff\xd8\xff", 3)) return &kJpeg;
  return nullptr;
}

// The format of `path` told by its first bytes, or kNotAnImage.
const ImageFormat& format_of_file(const std::string& path) {
  unsigned char magic[16] = {};
  std::size_t n = 0;
  {
    std::ifstream f(path, std::ios::binary);
    f.read(reinterpret_cast<char*>(magic), sizeof magic);
    n = static_cast<std::size_t>(f.gcount());
  }
  const ImageFormat* format = format_of_magic(magic, n);
  if (!format) {
    throw Error(ErrorCode::kNotAnImage,
                quoted(path) + ": not a readable image (its first bytes are not those of an OpenEXR, "
                               "Radiance HDR, PNG, TIFF or JPEG file)");
  }
  return *format;
}

// An image open in OpenImageIO's module (oiio_module.h), closed with the object.
struct ModuleImage {
  const IblOiioApi* api = nullptr;
  void* handle = nullptr;
  IblOiioInfo info{};
  ModuleImage() = default;
  ModuleImage(const ModuleImage&) = delete;
  ModuleImage& operator=(const ModuleImage&) = delete;
  ~ModuleImage() {
    if (handle) api->close(handle);
  }
};

void open_image(const std::string& path, const ImageFormat& format, std::int64_t max_pixels, ModuleImage& image) {
  // libpng prints its fatal errors to stderr from inside OpenImageIO (png_precheck.h says
  // why); a PNG that would make it print is refused before libpng sees it.
  if (std::strcmp(format.reader, "png") == 0) precheck_png(path, max_pixels);
  image.api = &oiio_module(quoted(path));
  char err[1024] = {};
  image.handle = image.api->open(path.c_str(), format.reader, &image.info, err, sizeof err);
  if (!image.handle) {
    throw Error(ErrorCode::kNotAnImage, quoted(path) + ": not a readable image (a damaged " +
                                            format.description + " file: " + err + ")");
  }
}

// Validation of the header: a 2D image of non-zero size within the pixel budget (check_size).
// Warns of channels beyond the first three.
void check_spec(const std::string& path, const IblOiioInfo& spec, const LoadOptions& options,
                LoadReport& report) {
  if (spec.deep) {
    throw Error(ErrorCode::kNotAnImage, quoted(path) + ": deep images are not supported");
  }
  if (spec.depth > 1) {
    throw Error(ErrorCode::kBadSize, quoted(path) + ": a volume image (depth " +
                                         std::to_string(spec.depth) + "), not a 2D map");
  }
  if (spec.nchannels <= 0) {
    throw Error(ErrorCode::kBadSize, quoted(path) + ": image has zero size (" +
                                         std::to_string(spec.width) + "x" +
                                         std::to_string(spec.height) + ", " +
                                         std::to_string(spec.nchannels) + " channels)");
  }
  check_envmap_size(path, spec.width, spec.height, options, &report.warnings);
  if (spec.nchannels > 4) {
    report.warnings.push_back(quoted(path) + ": " + std::to_string(spec.nchannels) +
                              " channels; using the first three as RGB");
  }
}

// Which channels of the file become the map's RGB.
struct ChannelPlan {
  std::vector<int> colour;  // file channels of R, G, B, or the one grey channel
  int used = 0;             // 3 (RGB) or 1 (grey, replicated)
  int chbegin = 0;          // the range read from the file
  int chend = 0;
  int nread() const { return chend - chbegin; }
  bool direct() const { return colour.back() - colour.front() == used - 1 && used == 3; }
};

// The colour channels: every channel but alpha, in file order (OpenImageIO puts R, G, B, A
// first). Three or more give RGB from the first three; one or two (grey, grey + alpha)
// give grey replicated.
ChannelPlan plan_channels(const IblOiioInfo& spec) {
  const int nch = spec.nchannels;
  ChannelPlan plan;
  for (int c = 0; c < nch; ++c) {
    if (c != spec.alpha_channel) plan.colour.push_back(c);
  }
  if (plan.colour.empty()) plan.colour.push_back(0);  // a lone alpha channel: read it as grey
  plan.used = plan.colour.size() >= 3 ? 3 : 1;
  plan.colour.resize(static_cast<std::size_t>(plan.used));
  // Read only the channels used when they are adjacent (the usual case): a file with many
  // extra channels then costs no more memory than RGB.
  const bool adjacent = plan.colour.back() - plan.colour.front() == plan.used - 1;
  plan.chbegin = adjacent ? plan.colour.front() : 0;
  plan.chend = adjacent ? plan.colour.front() + plan.used : nch;
  return plan;
}

// Reading: the planned channels as float into a map (directly when they are R, G, B side by
// side, else through a buffer gathered into RGB or replicated grey).
EnvMap read_pixels(const std::string& path, ModuleImage& in, const ChannelPlan& plan,
                   const LoadOptions& options) {
  const IblOiioInfo& spec = in.info;
  const std::int64_t pixels = std::int64_t{spec.width} * spec.height;
  const int nread = plan.nread();
  EnvMap map;
  std::vector<float> raw;
  try {
    map = EnvMap(spec.width, spec.height, options.convention);
    if (!plan.direct()) raw.resize(static_cast<std::size_t>(pixels) * nread);
  } catch (const std::bad_alloc&) {
    throw Error(ErrorCode::kTooLarge, quoted(path) + ": not enough memory for " +
                                          std::to_string(spec.width) + "x" +
                                          std::to_string(spec.height) + " pixels");
  }
  float* out = map.data();
  float* dest = raw.empty() ? out : raw.data();
  char err[1024] = {};
  const int status = in.api->read(in.handle, plan.chbegin, plan.chend, dest, err, sizeof err);
  if (status == kIblOiioNoMemory) {
    throw Error(ErrorCode::kTooLarge, quoted(path) + ": the reader could not allocate its buffers for " +
                                          std::to_string(spec.width) + "x" + std::to_string(spec.height) +
                                          " pixels (a header that claims more than the file holds?)");
  }
  if (status != kIblOiioOk) {
    throw Error(ErrorCode::kTruncated, quoted(path) + ": pixel data is truncated or corrupt (" + err + ")");
  }
  if (!raw.empty()) {
    // Gather the colour channels (or replicate grey) into the map.
    for (std::int64_t i = 0; i < pixels; ++i) {
      const float* src = &raw[static_cast<std::size_t>(i) * nread];
      float* o = &out[3 * static_cast<std::size_t>(i)];
      for (int k = 0; k < 3; ++k) o[k] = src[plan.colour[plan.used == 3 ? k : 0] - plan.chbegin];
    }
  }
  return map;
}

// Integer files are display-referred sRGB unless they say they are linear.
bool is_srgb_encoded(const IblOiioInfo& spec) {
  std::string colorspace = spec.colorspace;
  for (char& ch : colorspace) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  const bool says_linear = colorspace == "linear" || colorspace == "lin_srgb" ||
                           colorspace == "scene_linear";
  return spec.integer_type != 0 && !says_linear;
}

// Conversion to linear radiance: integer files are display-referred sRGB unless they say they
// are linear; NaN, Inf and negative values become 0 and are counted (NaN and Inf throw unless
// options.replace_nonfinite).
// `in` holds the map's 3 x width x height values (it may be the map's own storage).
void convert_values(const std::string& path, const float* in, int used, const LoadOptions& options,
                    EnvMap& map, LoadReport& report) {
  std::int64_t nonfinite = 0;
  std::int64_t negative = 0;
  float* out = map.data();
  const std::size_t n = 3 * map.texel_count();
  for (std::size_t i = 0; i < n; ++i) {
    float& v = out[i];
    v = in[i];
    // Beyond kMaxRadiance a value is as good as Inf: the sums over a map (power, SH
    // coefficients, squared errors) would overflow float range.
    if (!std::isfinite(v) || v > kMaxRadiance) {
      ++nonfinite;
      v = 0.0f;
    } else if (std::fpclassify(v) == FP_SUBNORMAL) {
      v = 0.0f;  // below 1.2e-38: no light, and subnormal arithmetic is slow and underflows
    } else if (v < 0.0f && !options.keep_negative) {
      ++negative;
      v = 0.0f;
    } else if (report.srgb_decoded) {
      v = srgb_to_linear(v);
    }
  }
  if (nonfinite == 0 && std::all_of(out, out + n, [](float v) { return v == 0.0f; })) {
    report.warnings.push_back(quoted(path) + ": every texel is 0 (the map holds no light)");
  }
  // A grey image counts each bad value once per replicated channel; report per source value.
  if (used == 1) {
    nonfinite /= 3;
    negative /= 3;
  }
  if (nonfinite > 0 && !options.replace_nonfinite) {
    throw Error(ErrorCode::kNonFinite,
                quoted(path) + ": " + std::to_string(nonfinite) +
                    " NaN, Inf or overflowing values (above 1e20; ask to replace them by 0 to load anyway)");
  }
  report.nonfinite_count = nonfinite;
  report.negative_count = negative;
  if (nonfinite > 0) {
    report.warnings.push_back(quoted(path) + ": " + std::to_string(nonfinite) +
                              " NaN, Inf or overflowing values replaced by 0");
  }
  if (negative > 0) {
    report.warnings.push_back(quoted(path) + ": " + std::to_string(negative) +
                              " negative values clamped to 0");
  }
}

}  // namespace

void check_envmap_size(const std::string& name, std::int64_t width, std::int64_t height,
                       const LoadOptions& options, std::vector<std::string>* warnings) {
  if (width <= 0 || height <= 0) {
    throw Error(ErrorCode::kBadSize, quoted(name) + ": image has zero size (" + std::to_string(width) +
                                         "x" + std::to_string(height) + ")");
  }
  // Both below 2^31 from any reader or the C ABI, so the product does not overflow; larger
  // values come only from a caller's mistake and are over any budget.
  if (width > std::numeric_limits<std::int32_t>::max() || height > std::numeric_limits<std::int32_t>::max() ||
      width * height > options.max_pixels) {
    throw Error(ErrorCode::kTooLarge, quoted(name) + ": " + std::to_string(width) + "x" +
                                          std::to_string(height) + " is over the pixel budget of " +
                                          std::to_string(options.max_pixels) + " pixels");
  }
  const double aspect = static_cast<double>(width) / static_cast<double>(height);
  if (!options.any_aspect && (aspect > 16.0 || aspect < 0.25)) {
    throw Error(ErrorCode::kBadSize, quoted(name) + ": aspect is " + std::to_string(width) + "x" +
                                         std::to_string(height) +
                                         ", far from the 2:1 of an equirectangular panorama "
                                         "(ask to load any aspect to read it anyway)");
  }
  if (width != 2 * height && warnings) {
    warnings->push_back(quoted(name) + ": aspect is " + std::to_string(width) + "x" +
                        std::to_string(height) + ", not 2:1; read as equirectangular anyway");
  }
}

LoadedMap envmap_from_pixels(const std::string& name, int width, int height, const float* rgb,
                             std::size_t float_count, const LoadOptions& options) {
  LoadedMap result;
  LoadReport& report = result.report;
  report.path = name;
  report.format = "memory";
  report.pixel_type = "float";
  report.source_channels = 3;
  check_envmap_size(name, width, height, options, &report.warnings);
  const std::size_t need = 3 * static_cast<std::size_t>(std::int64_t{width} * height);
  if (!rgb || float_count < need) {
    throw Error(ErrorCode::kInvalidArgument,
                quoted(name) + ": the buffer holds " + std::to_string(rgb ? float_count : 0) +
                    " floats; " + std::to_string(width) + " x " + std::to_string(height) +
                    " x 3 needs " + std::to_string(need));
  }
  try {
    result.map = EnvMap(width, height, options.convention);
  } catch (const std::bad_alloc&) {
    throw Error(ErrorCode::kTooLarge, quoted(name) + ": not enough memory for " + std::to_string(width) +
                                          "x" + std::to_string(height) + " pixels");
  }
  convert_values(name, rgb, 3, options, result.map, report);
  return result;
}

void check_image_file(const std::string& path) {
  check_file(path);
  unsigned char magic[16] = {};
  std::ifstream f(path, std::ios::binary);
  f.read(reinterpret_cast<char*>(magic), sizeof magic);
  if (!format_of_magic(magic, static_cast<std::size_t>(f.gcount()))) {
    throw Error(ErrorCode::kNotAnImage,
                quoted(path) + ": not a readable image (its first bytes are not those of an OpenEXR, "
                               "Radiance HDR, PNG, TIFF or JPEG file)");
  }
}

// Validate the file, open it, validate the header, read the colour channels, convert.
LoadedMap load_envmap(const std::string& path, const LoadOptions& options) {
  LoadedMap result;
  LoadReport& report = result.report;
  report.path = path;
  check_file(path);
  const ImageFormat& format = format_of_file(path);
  EnvMap map;
  int used = 3;
  if (std::strcmp(format.reader, "openexr") == 0) {
    // OpenEXR allocates each header attribute at the size the file declares (exr_precheck.h).
    precheck_exr_header(path, options.max_pixels);
    map = read_exr(path, options, report, &used);  // EXR is scene-linear: never sRGB-decoded
  } else {
    ModuleImage in;
    open_image(path, format, options.max_pixels, in);
    const IblOiioInfo& spec = in.info;
    report.format = spec.format;
    report.pixel_type = spec.pixel_type;
    report.source_channels = spec.nchannels;
    check_spec(path, spec, options, report);
    const ChannelPlan plan = plan_channels(spec);
    map = read_pixels(path, in, plan, options);
    used = plan.used;
    report.srgb_decoded = is_srgb_encoded(spec);
  }
  if (report.layout == kBsplineLayout && !options.keep_negative) {
    report.warnings.push_back(quoted(path) + ": holds cubic B-spline coefficients with two rows across "
                              "each pole (made for the cubic reader), not samples: "
                              "read as a map it is sharpened and its negative values are clamped; read it "
                              "through its spline (its manifest's reader) or make it with --reader bilinear");
  }
  convert_values(path, map.data(), used, options, map, report);
  result.map = std::move(map);
  return result;
}

namespace {

// Writes a float RGB image into `file`'s temporary through OpenImageIO's module, whose checked
// proxy (fd_write_proxy.h) makes a write the format's writer does not check still fail here.
// Does not commit.
void write_through_module(AtomicFile& file, int width, int height, const float* pixels) {
  const std::string& path = file.destination();
  const IblOiioApi& api = oiio_module(quoted(path));
  char err[1024] = {};
  if (api.write(file.fd(), file.temporary_path().c_str(), path.c_str(), width, height, 3, pixels,
                "Linear", err, sizeof err) != kIblOiioOk) {
    file.fail(err);
  }
  file.close_temporary();
}

}  // namespace

void write_envmap(AtomicFile& file, const EnvMap& map, const SaveOptions& options) {
  const std::string& path = file.destination();
  if (map.empty()) {
    throw Error(ErrorCode::kInvalidArgument, quoted(path) + ": refusing to save an empty map");
  }
  check_envmap_name(path);
  const std::string ext = lower_extension(path);
  const bool half = ext == ".exr" && options.pixel_type == PixelType::kHalf;
  const float* px = map.data();
  const std::size_t n = 3 * map.texel_count();
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(px[i])) {
      throw Error(ErrorCode::kNonFinite,
                  quoted(path) + ": the map holds NaN or Inf values; not writing it");
    }
    if (half && std::fabs(px[i]) > 65504.0f) {
      throw Error(ErrorCode::kInvalidArgument,
                  quoted(path) + ": value " + std::to_string(px[i]) +
                      " is beyond half-float range (65504); save as float instead");
    }
  }

  if (ext == ".exr") {
    write_exr(file, map, half, options.layout);
  } else {
    write_through_module(file, map.width(), map.height(), px);  // .hdr: RGBE
  }
}

void save_envmap(const std::string& path, const EnvMap& map, const SaveOptions& options) {
  check_envmap_name(path);
  AtomicFile file(path, options.overwrite);
  write_envmap(file, map, options);
  file.commit();
}

void check_envmap_name(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext != ".exr" && ext != ".hdr") {
    throw Error(ErrorCode::kInvalidArgument,
                quoted(path) + ": unsupported output format '" + ext + "' (use .exr or .hdr)");
  }
}

void write_png(AtomicFile& file, int width, int height, const std::vector<std::uint8_t>& rgb) {
  const std::string& path = file.destination();
  if (width < 1 || height < 1 ||
      rgb.size() != 3 * static_cast<std::size_t>(width) * static_cast<std::size_t>(height)) {
    throw Error(ErrorCode::kInvalidArgument,
                quoted(path) + ": the pixel buffer does not match " + std::to_string(width) + "x" +
                    std::to_string(height) + " RGB");
  }
  if (lower_extension(path) != ".png") {
    throw Error(ErrorCode::kInvalidArgument, quoted(path) + ": expected a .png file name");
  }
  write_png_file(file, width, height, rgb.data());
}

void save_png(const std::string& path, int width, int height,
              const std::vector<std::uint8_t>& rgb, bool overwrite) {
  if (lower_extension(path) != ".png") {
    throw Error(ErrorCode::kInvalidArgument, quoted(path) + ": expected a .png file name");
  }
  AtomicFile file(path, overwrite);
  write_png(file, width, height, rgb);
  file.commit();
}

}  // namespace ibl
