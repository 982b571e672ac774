#include "map_source.h"

#include "ibl/error.h"
#include "ibl/memory_budget.h"
#include "ibl/sky.h"

namespace ibl_cli {

ibl::LoadedMap load_map_source(const std::string& source, const MapSourceOptions& options) {
  if (source == kBuiltinSky) {
    ibl::LoadedMap out;
    out.map = ibl::make_sky(options.builtin_width, options.builtin_width / 2);
    out.report.path = source;
    out.report.format = "builtin";
    out.report.pixel_type = "float";
    out.report.source_channels = 3;
    return out;
  }
  try {
    return ibl::load_envmap(source, options.load);
  } catch (const ibl::Error& e) {
    // Say where the budget came from when it is the default, which follows the memory.
    const std::string what = e.what();
    if (e.code() != ibl::ErrorCode::kTooLarge || what.find("pixel budget") == std::string::npos ||
        options.available_memory < 0 || options.load.max_pixels != ibl::memory_pixel_budget(options.available_memory)) {
      throw;
    }
    throw ibl::Error(e.code(), what + " (the default budget is what the " +
                                   ibl::gib_text(static_cast<double>(options.available_memory)) +
                                   " of memory available holds at " +
                                   std::to_string(static_cast<int>(ibl::kPrefilterBytesPerTexel)) +
                                   " bytes a pixel; --max-pixels sets another)");
  }
}

}  // namespace ibl_cli
