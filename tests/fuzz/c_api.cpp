// Fuzzes the C ABI's path from a file to prefiltered maps, as the Blender addon drives it
// (plugin/include/ibl_c.h): ibl_load_map -> ibl_analyze -> ibl_prefilter of the residual (of
// the map itself when no sun is found), with every getter called on each handle made.
//
// An input is kParamBytes of settings followed by an image file (written to a temporary file
// named by its magic number, fuzz_support.h). The settings are kept small (maps of at most
// kMaxPixels texels, outputs at most 33 wide, a few probes and samples) so one run is
// bounded by design, and a timeout or an OOM means the library did more than asked.
//
// Checks what ibl_c.h promises: a failing call sets its output handle to NULL and leaves a
// message and the same code for ibl_last_error*(); no call reports IBL_ERROR_INTERNAL ("a
// bug") or runs out of memory on these small maps; the maps it hands back hold finite values,
// >= 0 for a loaded map or a residual and above minus the admitted error for a prefiltered one;
// a sun's irradiance is >= 0; a progress callback's cancel gives IBL_ERROR_CANCELLED.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "fuzz_support.h"
#include "ibl_c.h"

namespace {

constexpr std::size_t kParamBytes = 5;
constexpr std::int64_t kMaxPixels = 4096;  // 90 x 45; the corpus' maps are 16 x 8 to 64 x 32

struct Params {
  int convention = IBL_CONVENTION_BLENDER;
  ibl_prefilter_settings prefilter{};
  double exponent = 64;
  int cancel_after = -1;  // progress calls before a cancel; -1: never
};

Params params_of(const std::uint8_t* p) {
  static const double kExponents[] = {0, 1, 4.5, 16, 64, 700, 8191, 9000};
  static const double kTolerances[] = {0.05, 0.02, 0.01, 0.005};
  Params r;
  // Byte 0: bits 0-1 the convention, 2-4 the method, 5 the check.
  r.convention = (p[0] & 3) % 3;
  ibl_prefilter_settings_init(&r.prefilter);
  r.prefilter.method = ((p[0] >> 2) & 7) % 5;
  r.prefilter.verify = (p[0] >> 5) & 1;
  // 0 lets the tolerance choose, capped at max_width; odd widths and 1 are asked on purpose.
  r.prefilter.width = p[1] % 34;
  r.prefilter.max_width = 32;
  r.exponent = kExponents[p[2] % 8];
  r.prefilter.tolerance = kTolerances[(p[2] >> 3) % 4];
  r.prefilter.probes = 1 + p[3] % 16;
  r.prefilter.samples = 1 + 2 * (p[3] >> 4);
  r.prefilter.seed = p[4] & 0x0f;
  r.cancel_after = (p[4] & 0x80) ? (p[4] >> 4 & 0x7) : -1;
  return r;
}

struct Cancel {
  int calls = 0;
  int after = -1;
};

int progress(double fraction, void* user) {
  if (!(fraction >= 0 && fraction <= 1)) ibl_fuzz::fail("progress " + std::to_string(fraction));
  Cancel* c = static_cast<Cancel*>(user);
  return c->after >= 0 && c->calls++ >= c->after ? 0 : 1;
}

// A call's status against the ABI's rules. Returns whether it succeeded.
bool check(ibl_status s, const char* call, const void* out_handle = nullptr,
           bool has_out = false) {
  if (s == IBL_OK) return true;
  if (has_out && out_handle != nullptr) ibl_fuzz::fail(std::string(call) + ": handle not NULL on failure");
  if (ibl_last_error_code() != s) ibl_fuzz::fail(std::string(call) + ": last_error_code differs");
  if (std::strlen(ibl_last_error()) == 0) ibl_fuzz::fail(std::string(call) + ": no message");
  if (s == IBL_ERROR_INTERNAL || s == IBL_ERROR_OUT_OF_MEMORY) {
    ibl_fuzz::fail(std::string(call) + ": " + ibl_status_name(s) + ": " + ibl_last_error());
  }
  return false;
}

// Values must be finite and, with `floor` 0, >= 0. A prefiltered map may dip below 0 by
// ringing (spherical harmonics), but the true value is >= 0, so a dip is an error and must stay
// within the error the report admits: `floor` is minus that, with slack for the report being
// of luminance and at probes only.
void check_pixels(const std::vector<float>& px, const char* what, double floor = 0) {
  for (std::size_t i = 0; i < px.size(); ++i) {
    if (!std::isfinite(px[i]) || px[i] < floor) {
      ibl_fuzz::fail(std::string(what) + ": value " + std::to_string(px[i]) + " at " +
                     std::to_string(i) + " (least allowed " + std::to_string(floor) + ")");
    }
  }
}

void check_map(const ibl_envmap* map) {
  ibl_envmap_info info;
  if (!check(ibl_envmap_get_info(map, &info), "ibl_envmap_get_info")) ibl_fuzz::fail("no info");
  if (info.width < 1 || info.height < 1 || std::int64_t{info.width} * info.height > kMaxPixels) {
    ibl_fuzz::fail("map size " + std::to_string(info.width) + "x" + std::to_string(info.height));
  }
  for (std::size_t i = 0; i < info.warning_count; ++i) {
    const char* text = nullptr;
    if (!check(ibl_envmap_warning(map, i, &text), "ibl_envmap_warning") || !text) {
      ibl_fuzz::fail("warning missing");
    }
  }
  std::vector<float> px(3 * static_cast<std::size_t>(info.width) * info.height);
  if (!check(ibl_envmap_copy_pixels(map, px.data(), px.size()), "ibl_envmap_copy_pixels")) {
    ibl_fuzz::fail("cannot copy the pixels");
  }
  check_pixels(px, "map");
}

void check_analysis(const ibl_analysis* analysis) {
  ibl_sun_info sun;
  if (!check(ibl_analysis_get_sun(analysis, &sun), "ibl_analysis_get_sun")) ibl_fuzz::fail("no sun info");
  if (!sun.reason) ibl_fuzz::fail("sun reason NULL");
  for (double v : {sun.direction[0], sun.direction[1], sun.direction[2], sun.half_angle,
                   sun.irradiance[0], sun.irradiance[1], sun.irradiance[2], sun.share}) {
    if (!std::isfinite(v)) ibl_fuzz::fail("sun info not finite");
  }
  // Light is never negative: a sun of negative colour would make Blender's Sun lamp subtract
  // light, and the residual (input - E_sun) would hold more energy than the input did.
  if (sun.has_sun && !ibl_fuzz::known("sun_negative")) {
    for (int c = 0; c < 3; ++c) {
      if (sun.irradiance[c] < 0) {
        ibl_fuzz::fail("sun irradiance channel " + std::to_string(c) + " is " +
                       std::to_string(sun.irradiance[c]) + " (" + sun.reason + ")");
      }
    }
  }
  for (std::size_t i = 0; i < sun.region_count; ++i) {
    ibl_region_info region;
    if (!check(ibl_analysis_region(analysis, i, &region), "ibl_analysis_region")) {
      ibl_fuzz::fail("region missing");
    }
  }
}

void check_set(const ibl_prefiltered_set* set, double tolerance) {
  std::size_t count = 0;
  if (!check(ibl_prefiltered_set_count(set, &count), "ibl_prefiltered_set_count")) ibl_fuzz::fail("no count");
  for (std::size_t i = 0; i < count; ++i) {
    ibl_prefiltered_info info;
    if (!check(ibl_prefiltered_set_info(set, i, &info), "ibl_prefiltered_set_info")) {
      ibl_fuzz::fail("no info");
    }
    if (info.width < 1 || info.height < 1) {
      ibl_fuzz::fail("prefiltered size " + std::to_string(info.width) + "x" + std::to_string(info.height));
    }
    std::vector<float> px(3 * static_cast<std::size_t>(info.width) * info.height);
    if (!check(ibl_prefiltered_set_copy_pixels(set, i, px.data(), px.size()),
               "ibl_prefiltered_set_copy_pixels")) {
      ibl_fuzz::fail("cannot copy prefiltered pixels");
    }
    if (std::getenv("IBL_FUZZ_VERBOSE")) {
      float least = 0;
      for (float v : px) least = std::min(least, v);
      std::fprintf(stderr, "%s: %s %dx%d peak %g expected %g measured max %g least %g (%s)\n",
                   info.name, info.method, info.width, info.height, info.peak,
                   info.expected_error, info.measured_max, least, info.detail);
    }
    // The report's peak is the largest luminance of the map (or larger, where the check's
    // probes found more), so never below the map's own.
    double largest = 0;
    for (std::size_t t = 0; t + 2 < px.size(); t += 3) {
      largest = std::max(largest, 0.2126 * px[t] + 0.7152 * px[t + 1] + 0.0722 * px[t + 2]);
    }
    if (info.peak < largest * (1 - 1e-5) && !ibl_fuzz::known("peak")) {
      ibl_fuzz::fail(std::string(info.name) + ": reported peak " + std::to_string(info.peak) +
                     " below the map's largest luminance " + std::to_string(largest));
    }
    const double admitted = std::max({tolerance, info.expected_error, info.measured_max});
    check_pixels(px, info.name ? info.name : "prefiltered", -4 * admitted * info.peak);
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  ibl_fuzz::init();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < kParamBytes) return 0;
  const Params p = params_of(data);
  const std::uint8_t* file = data + kParamBytes;
  const std::size_t file_size = size - kParamBytes;
  const ibl_fuzz::TempInput input(std::string("input") + ibl_fuzz::image_extension(file, file_size),
                                  file, file_size);

  ibl_load_settings load;
  ibl_load_settings_init(&load);
  load.max_pixels = kMaxPixels;
  load.replace_nonfinite = 1;
  load.convention = p.convention;
  ibl_envmap* map = nullptr;
  if (!check(ibl_load_map(input.path().c_str(), &load, &map), "ibl_load_map", map, true)) return 0;
  check_map(map);

  Cancel cancel{0, p.cancel_after};
  ibl_analysis* analysis = nullptr;
  const ibl_status analyzed = ibl_analyze(map, nullptr, progress, &cancel, &analysis);
  ibl_envmap* residual = nullptr;
  if (check(analyzed, "ibl_analyze", analysis, true)) {
    check_analysis(analysis);
    if (!check(ibl_analysis_residual(analysis, &residual), "ibl_analysis_residual", residual, true)) {
      ibl_fuzz::fail("no residual");
    }
    check_map(residual);
  }

  const ibl_lobe lobes[] = {{IBL_LOBE_DIFFUSE, 0, 0}, {IBL_LOBE_PHONG, p.exponent, 0}, {IBL_LOBE_MIRROR, 0, 0}};
  ibl_prefiltered_set* set = nullptr;
  const ibl_status filtered = ibl_prefilter(residual ? residual : map, lobes, 3, &p.prefilter,
                                            progress, &cancel, &set);
  if (check(filtered, "ibl_prefilter", set, true)) check_set(set, p.prefilter.tolerance);
  // A cancel must be reported as such, once the callback has said so.
  if (p.cancel_after >= 0 && cancel.calls > p.cancel_after && filtered == IBL_OK &&
      analyzed == IBL_OK) {
    ibl_fuzz::fail("cancelled but both calls succeeded");
  }

  ibl_prefiltered_set_free(set);
  ibl_envmap_free(residual);
  ibl_analysis_free(analysis);
  ibl_envmap_free(map);
  return 0;
}
