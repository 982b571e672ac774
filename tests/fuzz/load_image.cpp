// Fuzzes the image loader, ibl::load_envmap (core/include/ibl/image_io.h), with file bytes.
// The loader takes only paths, so each input goes to a temporary file named by its magic
// number (fuzz_support.h), which makes OpenImageIO try that format's reader first, as for a
// user's file; when that reader refuses it, OpenImageIO tries its others, as it would then.
//
// Beyond "no crash, no leak, no sanitizer report", it checks what image_io.h promises: only
// ibl::Error escapes, with one of the loader's documented codes, and a loaded map is within
// the pixel budget and holds finite values >= 0 (NaN/Inf replaced, negatives clamped).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "fuzz_support.h"
#include "ibl/error.h"
#include "ibl/image_io.h"

namespace {

// 256 x 256: small enough that an input which makes the loader (or a reader under it) take
// gigabytes or seconds does so through a bug, not through an honest large image.
constexpr std::int64_t kMaxPixels = std::int64_t{1} << 16;

bool documented(ibl::ErrorCode code) {
  switch (code) {
    case ibl::ErrorCode::kFileNotFound:
    case ibl::ErrorCode::kFileUnreadable:
    case ibl::ErrorCode::kNotAnImage:
    case ibl::ErrorCode::kTruncated:
    case ibl::ErrorCode::kBadSize:
    case ibl::ErrorCode::kTooLarge:
    case ibl::ErrorCode::kNonFinite:
      return true;
    default:
      return false;
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  ibl_fuzz::init();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const ibl_fuzz::TempInput input(std::string("input") + ibl_fuzz::image_extension(data, size),
                                  data, size);
  ibl::LoadOptions options;
  options.max_pixels = kMaxPixels;
  // Replacing lets a map with NaN load, so the value checks below see every path to success;
  // the refusal path is the same count compared with 0.
  options.replace_nonfinite = true;
  try {
    const ibl::LoadedMap loaded = ibl::load_envmap(input.path(), options);
    const ibl::EnvMap& map = loaded.map;
    if (map.width() < 1 || map.height() < 1) ibl_fuzz::fail("loaded an empty map");
    if (std::int64_t{map.width()} * map.height() > kMaxPixels) {
      ibl_fuzz::fail("loaded a map over the pixel budget");
    }
    const float* px = map.data();
    for (std::size_t i = 0; i < 3 * map.texel_count(); ++i) {
      if (!std::isfinite(px[i]) || px[i] < 0) {
        ibl_fuzz::fail("texel value " + std::to_string(px[i]) + " at " + std::to_string(i / 3));
      }
    }
    if (loaded.report.source_channels < 1) ibl_fuzz::fail("source_channels < 1");
  } catch (const ibl::Error& e) {
    if (!documented(e.code())) {
      ibl_fuzz::fail(std::string("undocumented code ") + ibl::error_code_name(e.code()) + ": " +
                     e.what());
    }
  } catch (const std::exception& e) {
    ibl_fuzz::fail(std::string("an exception other than ibl::Error: ") + e.what());
  }
  return 0;
}
