// The C ABI: negative tests (NULL handles, wrong paths, the bad-file corpus, cancels, the pixel
// budget, small buffers, bad enums) and positive tests against the core's own numbers on the
// same input (the built-in sky written to an EXR).
#include "ibl_c.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "ibl/bspline_map.h"
#include "ibl/content_hash.h"
#include "ibl/error.h"
#include "ibl/image_io.h"
#include "ibl/occlusion.h"
#include "ibl/prefilter.h"
#include "ibl/prefilter_set.h"
#include "ibl/shadow_catcher.h"
#include "ibl/sky.h"
#include "ibl/sun.h"

namespace fs = std::filesystem;

namespace {

const std::string kData = IBL_TEST_DATA_DIR;
const std::string kOut = IBL_TEST_OUTPUT_DIR;

// A fresh, empty folder for one test.
std::string scratch(const std::string& name) {
  const fs::path p = fs::path(kOut) / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The built-in sky at 128 x 64, written once as a float EXR: the test input whose sun is known.
// One file per process: ctest runs every test in its own process, in parallel, and a shared
// file could be removed and rewritten by another test while this one reads or hashes it.
const std::string& sky_exr() {
  static const std::string path = [] {
    const std::string dir = scratch("sky_" + std::to_string(::getpid()));
    const std::string p = dir + "/sky.exr";
    ibl::save_envmap(p, ibl::make_sky(128, 64));
    return p;
  }();
  return path;
}

struct MapHandle {
  ibl_envmap* map = nullptr;
  ~MapHandle() { ibl_envmap_free(map); }
};
struct AnalysisHandle {
  ibl_analysis* analysis = nullptr;
  ~AnalysisHandle() { ibl_analysis_free(analysis); }
};
struct SetHandle {
  ibl_prefiltered_set* set = nullptr;
  ~SetHandle() { ibl_prefiltered_set_free(set); }
};

// Cancels when the callback has been called `cancel_at` times; records what it saw.
struct Canceller {
  int cancel_at = 0;
  int calls = 0;
  double last = -1;
  static int call(double fraction, void* user) {
    auto* c = static_cast<Canceller*>(user);
    ++c->calls;
    c->last = fraction;
    return c->calls < c->cancel_at ? 1 : 0;
  }
};

ibl_lobe lobe(int kind, double exponent = 0) {
  ibl_lobe l;
  l.kind = kind;
  l.exponent = exponent;
  l.roughness = 0;
  return l;
}

ibl_lobe ggx(double roughness) {
  ibl_lobe l = lobe(IBL_LOBE_GGX);
  l.roughness = roughness;
  return l;
}

TEST(CApiVersion, PackedAndString) {
  EXPECT_EQ(ibl_version(), (IBL_C_VERSION_MAJOR << 16) | (IBL_C_VERSION_MINOR << 8) | IBL_C_VERSION_PATCH);
  EXPECT_EQ(ibl_version(), IBL_C_VERSION);
  EXPECT_EQ(std::string(ibl_version_string()), std::to_string(IBL_C_VERSION_MAJOR) + "." +
                                                   std::to_string(IBL_C_VERSION_MINOR) + "." +
                                                   std::to_string(IBL_C_VERSION_PATCH));
}

TEST(CApiErrors, StatusNamesMatchTheCore) {
  for (int c = 0; c <= 12; ++c) {
    EXPECT_STREQ(ibl_status_name(c), ibl::error_code_name(static_cast<ibl::ErrorCode>(c)));
  }
  EXPECT_STREQ(ibl_status_name(IBL_ERROR_OUT_OF_MEMORY), "out of memory");
  EXPECT_STREQ(ibl_status_name(IBL_ERROR_BUFFER_TOO_SMALL), "buffer too small");
  EXPECT_STREQ(ibl_status_name(-1), "unknown error");
  EXPECT_STREQ(ibl_status_name(1000), "unknown error");
}

// Every entry point taking a handle refuses NULL with IBL_ERROR_INVALID_ARGUMENT and a message
// naming the function, and never crashes.
TEST(CApiNull, EveryHandleTakingFunctionRefusesNull) {
  char hash[IBL_HASH_SIZE];
  float rgb[3];
  double d3[3] = {0, 0, 1};
  double vis[1];
  ibl_envmap_info info;
  ibl_sun_info sun;
  ibl_region_info region;
  ibl_prefiltered_info pinfo;
  size_t count = 0;
  const char* text = nullptr;
  int flags[1];
  ibl_plane plane{};
  plane.normal[2] = 1;
  const ibl_lobe diffuse = lobe(IBL_LOBE_DIFFUSE);
  ibl_envmap* out_map = reinterpret_cast<ibl_envmap*>(&count);  // garbage that must be cleared
  ibl_analysis* out_analysis = nullptr;
  ibl_prefiltered_set* out_set = nullptr;

  const std::vector<std::pair<std::string, std::function<ibl_status()>>> calls = {
      {"ibl_load_map", [&] { return ibl_load_map(nullptr, nullptr, &out_map); }},
      {"ibl_load_map", [&] { return ibl_load_map(sky_exr().c_str(), nullptr, nullptr); }},
      {"ibl_make_sky", [&] { return ibl_make_sky(16, nullptr); }},
      {"ibl_envmap_from_pixels", [&] { return ibl_envmap_from_pixels(1, 1, nullptr, 0, &out_map); }},
      {"ibl_envmap_get_info", [&] { return ibl_envmap_get_info(nullptr, &info); }},
      {"ibl_envmap_warning", [&] { return ibl_envmap_warning(nullptr, 0, &text); }},
      {"ibl_envmap_copy_pixels", [&] { return ibl_envmap_copy_pixels(nullptr, rgb, 3); }},
      {"ibl_envmap_save", [&] { return ibl_envmap_save(nullptr, "x.exr", nullptr); }},
      {"ibl_file_content_hash", [&] { return ibl_file_content_hash(nullptr, hash, sizeof hash); }},
      {"ibl_envmap_content_hash", [&] { return ibl_envmap_content_hash(nullptr, hash, sizeof hash); }},
      {"ibl_analyze", [&] { return ibl_analyze(nullptr, nullptr, nullptr, nullptr, &out_analysis); }},
      {"ibl_analysis_get_sun", [&] { return ibl_analysis_get_sun(nullptr, &sun); }},
      {"ibl_analysis_region", [&] { return ibl_analysis_region(nullptr, 0, &region); }},
      {"ibl_analysis_residual", [&] { return ibl_analysis_residual(nullptr, &out_map); }},
      {"ibl_analysis_write_residual", [&] { return ibl_analysis_write_residual(nullptr, "x.exr", nullptr); }},
      {"ibl_prefilter", [&] { return ibl_prefilter(nullptr, &diffuse, 1, nullptr, nullptr, nullptr, &out_set); }},
      {"ibl_prefiltered_set_count", [&] { return ibl_prefiltered_set_count(nullptr, &count); }},
      {"ibl_prefiltered_set_info", [&] { return ibl_prefiltered_set_info(nullptr, 0, &pinfo); }},
      {"ibl_prefiltered_set_copy_pixels", [&] { return ibl_prefiltered_set_copy_pixels(nullptr, 0, rgb, 3); }},
      {"ibl_prefilter_to_files",
       [&] { return ibl_prefilter_to_files(nullptr, &diffuse, 1, nullptr, "d", nullptr, nullptr, nullptr, &out_set); }},
      {"ibl_prefilter_reusable", [&] { return ibl_prefilter_reusable(nullptr, "h", &diffuse, 1, flags); }},
      {"ibl_catcher_ratio",
       [&] { return ibl_catcher_ratio(nullptr, &plane, nullptr, nullptr, d3, 1, rgb, nullptr, nullptr); }},
      {"ibl_sun_visibility", [&] { return ibl_sun_visibility(nullptr, nullptr, d3, d3, 1, 4, 0, vis); }},
  };
  for (const auto& [name, call] : calls) {
    EXPECT_EQ(call(), IBL_ERROR_INVALID_ARGUMENT) << name;
    EXPECT_EQ(ibl_last_error_code(), IBL_ERROR_INVALID_ARGUMENT) << name;
    EXPECT_TRUE(contains(ibl_last_error(), name)) << name << ": " << ibl_last_error();
    EXPECT_TRUE(contains(ibl_last_error(), "NULL")) << name << ": " << ibl_last_error();
  }
  EXPECT_EQ(out_map, nullptr);
  EXPECT_EQ(out_analysis, nullptr);
  EXPECT_EQ(out_set, nullptr);
  // Freeing NULL is allowed, and the init functions ignore NULL.
  ibl_envmap_free(nullptr);
  ibl_analysis_free(nullptr);
  ibl_prefiltered_set_free(nullptr);
  ibl_load_settings_init(nullptr);
  ibl_save_settings_init(nullptr);
  ibl_sun_settings_init(nullptr);
  ibl_prefilter_settings_init(nullptr);
  ibl_write_settings_init(nullptr);
  ibl_catcher_settings_init(nullptr);
}

TEST(CApiLoad, WrongPathNamesThePath) {
  const std::string path = kOut + "/no/such/dir/map.exr";
  MapHandle m;
  EXPECT_EQ(ibl_load_map(path.c_str(), nullptr, &m.map), IBL_ERROR_FILE_NOT_FOUND);
  EXPECT_EQ(m.map, nullptr);
  EXPECT_TRUE(contains(ibl_last_error(), path)) << ibl_last_error();
  char hash[IBL_HASH_SIZE];
  EXPECT_EQ(ibl_file_content_hash(path.c_str(), hash, sizeof hash), IBL_ERROR_FILE_NOT_FOUND);
  EXPECT_TRUE(contains(ibl_last_error(), path)) << ibl_last_error();
}

// The bad-file corpus of tests/data (its README gives the expected results) through the ABI:
// the same codes as the core's loader, with the file named in the message.
TEST(CApiLoad, BadFileCorpus) {
  const std::vector<std::pair<std::string, ibl_status>> cases = {
      {"truncated.exr", IBL_ERROR_TRUNCATED},   {"truncated.hdr", IBL_ERROR_TRUNCATED},
      {"lying_header.exr", IBL_ERROR_TRUNCATED}, {"huge_header.exr", IBL_ERROR_TOO_LARGE},
      {"cut_header.exr", IBL_ERROR_NOT_AN_IMAGE}, {"empty.exr", IBL_ERROR_NOT_AN_IMAGE},
      {"text.hdr", IBL_ERROR_NOT_AN_IMAGE},     {"nan.exr", IBL_ERROR_NON_FINITE},
      {"inf.exr", IBL_ERROR_NON_FINITE},        {"rgb_float.exr", IBL_OK},
  };
  for (const auto& [file, expected] : cases) {
    const std::string path = kData + "/" + file;
    MapHandle m;
    EXPECT_EQ(ibl_load_map(path.c_str(), nullptr, &m.map), expected) << file << ": " << ibl_last_error();
    if (expected != IBL_OK) {
      EXPECT_EQ(m.map, nullptr) << file;
      EXPECT_TRUE(contains(ibl_last_error(), file)) << file << ": " << ibl_last_error();
    } else {
      EXPECT_NE(m.map, nullptr) << file;
    }
  }
  MapHandle dir;
  EXPECT_EQ(ibl_load_map(kData.c_str(), nullptr, &dir.map), IBL_ERROR_FILE_UNREADABLE);
}

TEST(CApiLoad, NonFiniteReplacedWhenAsked) {
  ibl_load_settings s;
  ibl_load_settings_init(&s);
  s.replace_nonfinite = 1;
  MapHandle m;
  ASSERT_EQ(ibl_load_map((kData + "/nan.exr").c_str(), &s, &m.map), IBL_OK) << ibl_last_error();
  ibl_envmap_info info;
  ASSERT_EQ(ibl_envmap_get_info(m.map, &info), IBL_OK);
  EXPECT_EQ(info.nonfinite_count, 5);
  EXPECT_GE(info.warning_count, 1u);
  const char* w = nullptr;
  ASSERT_EQ(ibl_envmap_warning(m.map, 0, &w), IBL_OK);
  EXPECT_NE(w, nullptr);
}

TEST(CApiLoad, OverThePixelBudget) {
  ibl_load_settings s;
  ibl_load_settings_init(&s);
  s.max_pixels = 100;  // rgb_float.exr is 16 x 8 = 128 pixels
  MapHandle m;
  const std::string path = kData + "/rgb_float.exr";
  EXPECT_EQ(ibl_load_map(path.c_str(), &s, &m.map), IBL_ERROR_TOO_LARGE);
  EXPECT_EQ(m.map, nullptr);
  EXPECT_TRUE(contains(ibl_last_error(), "rgb_float.exr")) << ibl_last_error();
  s.max_pixels = 128;
  EXPECT_EQ(ibl_load_map(path.c_str(), &s, &m.map), IBL_OK) << ibl_last_error();
  ibl_envmap_free(m.map);
  m.map = nullptr;
  s.max_pixels = 0;
  EXPECT_EQ(ibl_load_map(path.c_str(), &s, &m.map), IBL_ERROR_INVALID_ARGUMENT);
}

TEST(CApiLoad, BadEnumsAndSizes) {
  ibl_load_settings s;
  ibl_load_settings_init(&s);
  s.convention = 7;
  MapHandle m;
  EXPECT_EQ(ibl_load_map(sky_exr().c_str(), &s, &m.map), IBL_ERROR_INVALID_ARGUMENT);
  EXPECT_TRUE(contains(ibl_last_error(), "convention")) << ibl_last_error();
  EXPECT_EQ(ibl_make_sky(1, &m.map), IBL_ERROR_INVALID_ARGUMENT);
  const float px[6] = {1, 2, 3, 4, 5, NAN};
  EXPECT_EQ(ibl_envmap_from_pixels(2, 1, px, 0, &m.map), IBL_ERROR_NON_FINITE);
  EXPECT_EQ(ibl_envmap_from_pixels(-2, 1, px, 0, &m.map), IBL_ERROR_BAD_SIZE);
  EXPECT_EQ(ibl_envmap_from_pixels(2, 1, px, 3, &m.map), IBL_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(m.map, nullptr);

  ASSERT_EQ(ibl_make_sky(16, &m.map), IBL_OK);
  SetHandle set;
  ibl_lobe bad = lobe(5);
  EXPECT_EQ(ibl_prefilter(m.map, &bad, 1, nullptr, nullptr, nullptr, &set.set), IBL_ERROR_INVALID_ARGUMENT);
  bad = lobe(IBL_LOBE_PHONG, -1);
  EXPECT_EQ(ibl_prefilter(m.map, &bad, 1, nullptr, nullptr, nullptr, &set.set), IBL_ERROR_INVALID_ARGUMENT);
  bad = lobe(IBL_LOBE_PHONG, NAN);
  EXPECT_EQ(ibl_prefilter(m.map, &bad, 1, nullptr, nullptr, nullptr, &set.set), IBL_ERROR_INVALID_ARGUMENT);
  const ibl_lobe ok = lobe(IBL_LOBE_DIFFUSE);
  EXPECT_EQ(ibl_prefilter(m.map, &ok, 0, nullptr, nullptr, nullptr, &set.set), IBL_ERROR_INVALID_ARGUMENT);
  ibl_prefilter_settings p;
  ibl_prefilter_settings_init(&p);
  p.method = 9;
  EXPECT_EQ(ibl_prefilter(m.map, &ok, 1, &p, nullptr, nullptr, &set.set), IBL_ERROR_INVALID_ARGUMENT);
  ibl_prefilter_settings_init(&p);
  p.tolerance = 0;
  EXPECT_EQ(ibl_prefilter(m.map, &ok, 1, &p, nullptr, nullptr, &set.set), IBL_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(set.set, nullptr);
}

TEST(CApiLoad, SmallBuffersAreRefused) {
  MapHandle m;
  ASSERT_EQ(ibl_make_sky(16, &m.map), IBL_OK);
  std::vector<float> px(16 * 8 * 3 - 1);
  EXPECT_EQ(ibl_envmap_copy_pixels(m.map, px.data(), px.size()), IBL_ERROR_BUFFER_TOO_SMALL);
  EXPECT_TRUE(contains(ibl_last_error(), "16 x 8")) << ibl_last_error();
  px.resize(16 * 8 * 3);
  EXPECT_EQ(ibl_envmap_copy_pixels(m.map, px.data(), px.size()), IBL_OK);
  const ibl::EnvMap sky = ibl::make_sky(16, 8);
  for (std::size_t i = 0; i < px.size(); ++i) ASSERT_EQ(px[i], sky.data()[i]) << i;
  char hash[IBL_HASH_SIZE];
  EXPECT_EQ(ibl_envmap_content_hash(m.map, hash, 16), IBL_ERROR_BUFFER_TOO_SMALL);
  ASSERT_EQ(ibl_envmap_content_hash(m.map, hash, sizeof hash), IBL_OK);
  EXPECT_EQ(std::string(hash), ibl::map_content_hash(sky));
}

// The message is per thread: another thread's failure does not replace this one's.
TEST(CApiErrors, LastErrorIsPerThread) {
  MapHandle m;
  ASSERT_EQ(ibl_load_map("/nonexistent/a.exr", nullptr, &m.map), IBL_ERROR_FILE_NOT_FOUND);
  std::string other;
  std::thread t([&] {
    ibl_envmap* x = nullptr;
    ibl_make_sky(0, &x);
    other = ibl_last_error();
  });
  t.join();
  EXPECT_TRUE(contains(other, "ibl_make_sky")) << other;
  EXPECT_TRUE(contains(ibl_last_error(), "/nonexistent/a.exr")) << ibl_last_error();
  EXPECT_EQ(ibl_last_error_code(), IBL_ERROR_FILE_NOT_FOUND);
}

TEST(CApiCancel, AnalyzeInTheMiddle) {
  MapHandle m;
  ASSERT_EQ(ibl_load_map(sky_exr().c_str(), nullptr, &m.map), IBL_OK);
  // First count the calls of a full run, then cancel halfway through them.
  Canceller full{1 << 30};
  AnalysisHandle a;
  ASSERT_EQ(ibl_analyze(m.map, nullptr, &Canceller::call, &full, &a.analysis), IBL_OK);
  ASSERT_GE(full.calls, 3);
  EXPECT_EQ(full.last, 1.0);
  Canceller half{full.calls / 2};
  AnalysisHandle b;
  EXPECT_EQ(ibl_analyze(m.map, nullptr, &Canceller::call, &half, &b.analysis), IBL_ERROR_CANCELLED);
  EXPECT_EQ(b.analysis, nullptr);
  EXPECT_EQ(half.calls, half.cancel_at);  // no call after the one that said stop
  EXPECT_LT(half.last, 1.0);
  EXPECT_TRUE(contains(ibl_last_error(), "cancel")) << ibl_last_error();
}

TEST(CApiCancel, PrefilterInTheMiddleWritesNothing) {
  MapHandle m;
  ASSERT_EQ(ibl_load_map(sky_exr().c_str(), nullptr, &m.map), IBL_OK);
  const ibl_lobe lobes[] = {lobe(IBL_LOBE_DIFFUSE), lobe(IBL_LOBE_PHONG, 64), lobe(IBL_LOBE_MIRROR)};
  Canceller full{1 << 30};
  SetHandle s;
  ASSERT_EQ(ibl_prefilter(m.map, lobes, 3, nullptr, &Canceller::call, &full, &s.set), IBL_OK);
  ASSERT_GE(full.calls, 3);

  const std::string dir = scratch("cancel_prefilter");
  Canceller half{full.calls / 2};
  SetHandle t;
  EXPECT_EQ(ibl_prefilter_to_files(m.map, lobes, 3, nullptr, dir.c_str(), nullptr, &Canceller::call,
                                   &half, &t.set),
            IBL_ERROR_CANCELLED);
  EXPECT_EQ(t.set, nullptr);
  EXPECT_EQ(half.calls, half.cancel_at);
  EXPECT_LT(half.last, 1.0);
  EXPECT_TRUE(fs::is_empty(dir));  // every map is made before any file is written

  Canceller first{1};
  EXPECT_EQ(ibl_prefilter(m.map, lobes, 3, nullptr, &Canceller::call, &first, &t.set), IBL_ERROR_CANCELLED);
  EXPECT_EQ(first.calls, 1);
}

TEST(CApiAnalyze, SkyMatchesTheCore) {
  MapHandle m;
  ASSERT_EQ(ibl_load_map(sky_exr().c_str(), nullptr, &m.map), IBL_OK) << ibl_last_error();
  AnalysisHandle a;
  ASSERT_EQ(ibl_analyze(m.map, nullptr, nullptr, nullptr, &a.analysis), IBL_OK) << ibl_last_error();
  ibl_sun_info sun;
  ASSERT_EQ(ibl_analysis_get_sun(a.analysis, &sun), IBL_OK);

  const ibl::LoadedMap loaded = ibl::load_envmap(sky_exr());
  const ibl::SunAnalysis core = ibl::analyze_sun(loaded.map);
  ASSERT_TRUE(core.has_sun);
  ASSERT_EQ(sun.has_sun, 1);
  // The same code on the same input: the same numbers, bit for bit.
  EXPECT_EQ(sun.direction[0], core.sun.direction.x);
  EXPECT_EQ(sun.direction[1], core.sun.direction.y);
  EXPECT_EQ(sun.direction[2], core.sun.direction.z);
  EXPECT_EQ(sun.half_angle, core.sun.half_angle);
  EXPECT_EQ(sun.extent, core.sun.extent);
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(sun.irradiance[k], core.sun.irradiance[k]);
    EXPECT_EQ(sun.input_power[k], core.input_power[k]);
    EXPECT_EQ(sun.residual_power[k], core.residual_power[k]);
  }
  const ibl::BrightRegion& r = core.regions[static_cast<std::size_t>(core.sun_index)];
  EXPECT_EQ(sun.share, r.share);
  EXPECT_EQ(sun.spread_half_angle, r.spread_half_angle);
  EXPECT_EQ(std::string(sun.reason), core.reason);
  EXPECT_EQ(sun.regions_found, core.regions_found);
  ASSERT_EQ(sun.region_count, core.regions.size());
  ibl_region_info ri;
  ASSERT_EQ(ibl_analysis_region(a.analysis, static_cast<size_t>(core.sun_index), &ri), IBL_OK);
  EXPECT_EQ(ri.texels, r.texels);
  EXPECT_EQ(ri.peak_x, r.peak_x);

  // And the sky's own parameters (sky.h): the direction within 0.2 deg, E_sun within 2%.
  const ibl::SkyParams p = ibl::default_sky_params();
  const ibl::Vec3 want = p.sun_direction.normalized();
  const ibl::Vec3 got(sun.direction[0], sun.direction[1], sun.direction[2]);
  EXPECT_LT(std::acos(std::min(1.0, got.dot(want))), 0.2 * ibl::kPi / 180);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(sun.irradiance[k], p.sun_irradiance[k], 0.02 * p.sun_irradiance[k]);

  // The residual, written and read back, is the core's residual.
  const std::string dir = scratch("residual");
  const std::string path = dir + "/residual.exr";
  ASSERT_EQ(ibl_analysis_write_residual(a.analysis, path.c_str(), nullptr), IBL_OK) << ibl_last_error();
  EXPECT_EQ(ibl_analysis_write_residual(a.analysis, path.c_str(), nullptr), IBL_ERROR_FILE_EXISTS);
  ibl_save_settings save;
  ibl_save_settings_init(&save);
  save.overwrite = 1;
  EXPECT_EQ(ibl_analysis_write_residual(a.analysis, path.c_str(), &save), IBL_OK);
  const ibl::LoadedMap back = ibl::load_envmap(path);
  ASSERT_EQ(back.map.width(), core.residual.width());
  for (std::size_t i = 0; i < 3 * back.map.texel_count(); ++i) {
    ASSERT_EQ(back.map.data()[i], core.residual.data()[i]) << i;
  }
  MapHandle res;
  ASSERT_EQ(ibl_analysis_residual(a.analysis, &res.map), IBL_OK);
  std::vector<float> px(3 * core.residual.texel_count());
  ASSERT_EQ(ibl_envmap_copy_pixels(res.map, px.data(), px.size()), IBL_OK);
  for (std::size_t i = 0; i < px.size(); ++i) ASSERT_EQ(px[i], core.residual.data()[i]) << i;
}

TEST(CApiPrefilter, BufferMatchesTheCore) {
  MapHandle m;
  ASSERT_EQ(ibl_load_map(sky_exr().c_str(), nullptr, &m.map), IBL_OK);
  const ibl_lobe lobes[] = {lobe(IBL_LOBE_DIFFUSE), lobe(IBL_LOBE_PHONG, 16)};
  ibl_prefilter_settings s;
  ibl_prefilter_settings_init(&s);
  s.method = IBL_METHOD_EXACT;
  s.width = 32;
  SetHandle set;
  ASSERT_EQ(ibl_prefilter(m.map, lobes, 2, &s, nullptr, nullptr, &set.set), IBL_OK) << ibl_last_error();

  ibl::PrefilterSettings cs;
  cs.method = ibl::Method::kExact;
  cs.width = 32;
  const std::vector<ibl::PrefilteredMap> core =
      ibl::prefilter(ibl::load_envmap(sky_exr()).map, {ibl::Lobe::diffuse(), ibl::Lobe::phong(16)}, cs);
  size_t count = 0;
  ASSERT_EQ(ibl_prefiltered_set_count(set.set, &count), IBL_OK);
  ASSERT_EQ(count, 2u);
  for (size_t i = 0; i < count; ++i) {
    ibl_prefiltered_info info;
    ASSERT_EQ(ibl_prefiltered_set_info(set.set, i, &info), IBL_OK);
    EXPECT_EQ(std::string(info.name), core[i].lobe.name());
    EXPECT_STREQ(info.method, "exact");
    EXPECT_EQ(info.width, 32);
    EXPECT_EQ(info.height, 16);
    EXPECT_EQ(info.verified, 1);
    EXPECT_EQ(info.measured_max, core[i].report.measured_max);
    EXPECT_STREQ(info.path, "");
    std::vector<float> px(3 * 32 * 16);
    ASSERT_EQ(ibl_prefiltered_set_copy_pixels(set.set, i, px.data(), px.size() - 1), IBL_ERROR_BUFFER_TOO_SMALL);
    ASSERT_EQ(ibl_prefiltered_set_copy_pixels(set.set, i, px.data(), px.size()), IBL_OK);
    for (std::size_t k = 0; k < px.size(); ++k) {
      ASSERT_NEAR(px[k], core[i].map.data()[k], 1e-6f * (1 + std::fabs(core[i].map.data()[k]))) << i << " " << k;
    }
  }
  ibl_prefiltered_info info;
  EXPECT_EQ(ibl_prefiltered_set_info(set.set, 2, &info), IBL_ERROR_INVALID_ARGUMENT);
}

TEST(CApiPrefilter, FilesAndManifestAsTheCliWrites) {
  MapHandle m;
  ASSERT_EQ(ibl_load_map(sky_exr().c_str(), nullptr, &m.map), IBL_OK);
  const ibl_lobe lobes[] = {lobe(IBL_LOBE_DIFFUSE), lobe(IBL_LOBE_PHONG, 64), lobe(IBL_LOBE_MIRROR)};
  ibl_prefilter_settings s;
  ibl_prefilter_settings_init(&s);
  s.tolerance = 0.01;
  const std::string dir = scratch("to_files");
  SetHandle set;
  ASSERT_EQ(ibl_prefilter_to_files(m.map, lobes, 3, &s, dir.c_str(), nullptr, nullptr, nullptr, &set.set), IBL_OK)
      << ibl_last_error();
  for (const char* f : {"diffuse.exr", "phong_64.exr", "mirror.exr", "manifest.json"}) {
    EXPECT_TRUE(fs::is_regular_file(fs::path(dir) / f)) << f;
  }
  const ibl::PrefilterManifest man = ibl::read_prefilter_manifest(dir);
  EXPECT_EQ(man.source.path, sky_exr());
  EXPECT_EQ(man.source.hash, ibl::file_content_hash(sky_exr()));
  EXPECT_EQ(man.source.width, 128);
  EXPECT_EQ(man.tolerance, 0.01);
  EXPECT_EQ(man.method_requested, "auto");
  ASSERT_EQ(man.maps.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    ibl_prefiltered_info info;
    ASSERT_EQ(ibl_prefiltered_set_info(set.set, i, &info), IBL_OK);
    EXPECT_EQ(man.maps[i].path, std::string(info.path));
    EXPECT_EQ(man.maps[i].width, info.width);
    EXPECT_EQ(man.maps[i].method, std::string(info.method));
    const ibl::LoadedMap back = ibl::load_envmap(info.path);
    EXPECT_EQ(back.map.width(), info.width);
  }
  EXPECT_EQ(man.maps[1].lobe.exponent, 64);

  // Reuse: same hash and lobe and the file there; another hash or lobe, or a lost file, not.
  char hash[IBL_HASH_SIZE];
  ASSERT_EQ(ibl_file_content_hash(sky_exr().c_str(), hash, sizeof hash), IBL_OK);
  const ibl_lobe ask[] = {lobe(IBL_LOBE_PHONG, 64), lobe(IBL_LOBE_PHONG, 65), lobe(IBL_LOBE_MIRROR)};
  int flags[3] = {-1, -1, -1};
  ASSERT_EQ(ibl_prefilter_reusable(dir.c_str(), hash, ask, 3, flags), IBL_OK);
  EXPECT_EQ(flags[0], 1);
  EXPECT_EQ(flags[1], 0);
  EXPECT_EQ(flags[2], 1);
  fs::remove(fs::path(dir) / "mirror.exr");
  ASSERT_EQ(ibl_prefilter_reusable(dir.c_str(), hash, ask, 3, flags), IBL_OK);
  EXPECT_EQ(flags[2], 0);
  ASSERT_EQ(ibl_prefilter_reusable(dir.c_str(), "feedfacefeedface", ask, 3, flags), IBL_OK);
  EXPECT_EQ(flags[0], 0);

  // Nothing is replaced unless asked, and the refusal comes before the work.
  Canceller never{1 << 30};
  EXPECT_EQ(ibl_prefilter_to_files(m.map, lobes, 3, &s, dir.c_str(), nullptr, &Canceller::call, &never, nullptr),
            IBL_ERROR_FILE_EXISTS);
  EXPECT_EQ(never.calls, 0);
  EXPECT_TRUE(contains(ibl_last_error(), "diffuse.exr")) << ibl_last_error();
  ibl_write_settings w;
  ibl_write_settings_init(&w);
  w.overwrite = 1;
  w.half = 1;
  w.source_path = sky_exr().c_str();
  EXPECT_EQ(ibl_prefilter_to_files(m.map, lobes, 3, &s, dir.c_str(), &w, nullptr, nullptr, nullptr), IBL_OK)
      << ibl_last_error();
  EXPECT_EQ(ibl::load_envmap(dir + "/diffuse.exr").report.pixel_type, "half");
  // A source that cannot be hashed is refused before the work too.
  w.source_path = "/nonexistent/source.hdr";
  EXPECT_EQ(ibl_prefilter_to_files(m.map, lobes, 3, &s, dir.c_str(), &w, &Canceller::call, &never, nullptr),
            IBL_ERROR_FILE_NOT_FOUND);
  EXPECT_EQ(never.calls, 0);
}

TEST(CApiPrefilter, CubicReaderWritesTheSplineCoefficients) {
  MapHandle m;
  ASSERT_EQ(ibl_load_map(sky_exr().c_str(), nullptr, &m.map), IBL_OK);
  const ibl_lobe lobes[] = {lobe(IBL_LOBE_PHONG, 64), lobe(IBL_LOBE_MIRROR)};
  ibl_prefilter_settings s;
  ibl_prefilter_settings_init(&s);
  EXPECT_EQ(s.reader, IBL_READER_BILINEAR);
  s.reader = 7;
  const std::string dir = scratch("cubic");
  EXPECT_EQ(ibl_prefilter_to_files(m.map, lobes, 2, &s, dir.c_str(), nullptr, nullptr, nullptr, nullptr),
            IBL_ERROR_INVALID_ARGUMENT);
  EXPECT_TRUE(contains(ibl_last_error(), "reader 7")) << ibl_last_error();
  s.reader = IBL_READER_CUBIC;
  s.tolerance = 0.01;
  SetHandle set;
  ASSERT_EQ(ibl_prefilter_to_files(m.map, lobes, 2, &s, dir.c_str(), nullptr, nullptr, nullptr, &set.set), IBL_OK)
      << ibl_last_error();
  const ibl::PrefilterManifest man = ibl::read_prefilter_manifest(dir);
  ASSERT_EQ(man.maps.size(), 2u);
  EXPECT_EQ(man.maps[0].reader, ibl::Reader::kCubic);
  EXPECT_EQ(man.maps[1].reader, ibl::Reader::kBilinear);  // the mirror is the source itself
  // The file: the coefficients with two rows across each pole, whose spline at the texel
  // centres is the map the core makes with the same settings.
  const ibl::EnvMap file = ibl::load_envmap(man.maps[0].path).map;
  EXPECT_EQ(file.width(), man.maps[0].width);
  EXPECT_EQ(file.height(), man.maps[0].height + 4);
  ibl::PrefilterSettings core;
  core.reader = ibl::Reader::kCubic;
  core.tolerance = 0.01;
  const std::vector<ibl::PrefilteredMap> made =
      ibl::prefilter(ibl::load_envmap(sky_exr()).map, {ibl::Lobe::phong(64)}, core);
  const ibl::EnvMap back = ibl::BsplineMap::from_coefficients(file).samples();
  ASSERT_EQ(back.width(), made[0].map.width());
  ASSERT_EQ(back.height(), made[0].map.height());
  double worst = 0, peak = 0;
  for (int y = 0; y < back.height(); ++y) {
    for (int x = 0; x < back.width(); ++x) {
      worst = std::max(worst, static_cast<double>(std::fabs(ibl::luminance(back.at(x, y)) - ibl::luminance(made[0].map.at(x, y)))));
      peak = std::max(peak, static_cast<double>(ibl::luminance(made[0].map.at(x, y))));
    }
  }
  EXPECT_LT(worst, 1e-3 * peak);  // the stored rounding (13 mantissa bits) through the solve
  // Maps for one reader are not handed out for the other.
  char hash[IBL_HASH_SIZE];
  ASSERT_EQ(ibl_file_content_hash(sky_exr().c_str(), hash, sizeof hash), IBL_OK);
  int flags[2] = {-1, -1};
  ASSERT_EQ(ibl_prefilter_reusable(dir.c_str(), hash, lobes, 2, flags), IBL_OK);
  EXPECT_EQ(flags[0], 0);
  EXPECT_EQ(flags[1], 1);
}

TEST(CApiPrefilter, MemoryMapsHashTheirPixels) {
  MapHandle m;
  ASSERT_EQ(ibl_make_sky(32, &m.map), IBL_OK);
  const ibl_lobe d = lobe(IBL_LOBE_DIFFUSE);
  const std::string dir = scratch("memory_map");
  ASSERT_EQ(ibl_prefilter_to_files(m.map, &d, 1, nullptr, dir.c_str(), nullptr, nullptr, nullptr, nullptr), IBL_OK)
      << ibl_last_error();
  const ibl::PrefilterManifest man = ibl::read_prefilter_manifest(dir);
  EXPECT_EQ(man.source.path, "builtin:sky");
  EXPECT_EQ(man.source.hash, ibl::map_content_hash(ibl::make_sky(32, 16)));
}

TEST(CApiCatcher, MatchesTheCore) {
  MapHandle m;
  ASSERT_EQ(ibl_load_map(sky_exr().c_str(), nullptr, &m.map), IBL_OK);
  AnalysisHandle a;
  ASSERT_EQ(ibl_analyze(m.map, nullptr, nullptr, nullptr, &a.analysis), IBL_OK);
  const ibl_sphere sphere = {{0, 0, 1}, 1};
  const ibl_box box = {{2, -1, 0}, {3, 1, 2}};
  ibl_scene scene{};
  scene.spheres = &sphere;
  scene.sphere_count = 1;
  scene.boxes = &box;
  scene.box_count = 1;
  ibl_plane plane{};
  plane.normal[2] = 1;
  ibl_catcher_settings cs;
  ibl_catcher_settings_init(&cs);
  cs.sun_samples = 16;
  cs.env_samples = 64;
  cs.seed = 7;
  const std::vector<double> pts = {0, 0, 0, -1.2, -1.5, 0, 1.5, 0, 0, 50, 50, 0, 0.3, 0.2, 5};
  const size_t n = pts.size() / 3;
  std::vector<float> rgb(3 * n);
  ASSERT_EQ(ibl_catcher_ratio(a.analysis, &plane, &scene, &cs, pts.data(), n, rgb.data(), nullptr, nullptr),
            IBL_OK)
      << ibl_last_error();

  const ibl::SunAnalysis an = ibl::analyze_sun(ibl::load_envmap(sky_exr()).map);
  ibl::SimpleScene ss;
  ss.spheres.push_back({{0, 0, 1}, 1});
  ss.boxes.push_back({{2, -1, 0}, {3, 1, 2}});
  ibl::CatcherSettings settings;
  settings.sun_samples = 16;
  settings.env_samples = 64;
  settings.seed = 7;
  const ibl::ShadowCatcher catcher(ibl::horizontal_plane(0), an.sun, an.residual, ibl::make_occlusion(ss), settings);
  std::vector<ibl::Vec3> p;
  for (size_t i = 0; i < n; ++i) p.emplace_back(pts[3 * i], pts[3 * i + 1], pts[3 * i + 2]);
  const std::vector<ibl::Rgb> want = ibl::ratio_map(catcher, p);
  for (size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) EXPECT_EQ(rgb[3 * i + k], want[i][k]) << i << " " << k;
  }
  EXPECT_LT(rgb[0], 0.5f);   // under the sphere
  EXPECT_GT(rgb[9], 0.99f);  // far away

  // Sun visibility: blocked under the sphere, free far away.
  const double up[3] = {0, 0, 1};
  std::vector<double> vis(n);
  ASSERT_EQ(ibl_sun_visibility(a.analysis, &scene, up, pts.data(), n, 32, 3, vis.data()), IBL_OK);
  EXPECT_EQ(vis[0], 0.0);
  EXPECT_EQ(vis[3], 1.0);
  const ibl::OcclusionFn occ = ibl::make_occlusion(ss);
  for (size_t i = 0; i < n; ++i) {
    EXPECT_EQ(vis[i], ibl::sun_visibility(p[i], {0, 0, 1}, an.sun, occ, 32, ibl::point_seed(3, i))) << i;
  }

  // Bad input: a bad sphere, a zero normal, zero samples.
  const ibl_sphere bad = {{0, 0, 1}, -1};
  scene.spheres = &bad;
  EXPECT_EQ(ibl_catcher_ratio(a.analysis, &plane, &scene, &cs, pts.data(), n, rgb.data(), nullptr, nullptr),
            IBL_ERROR_INVALID_ARGUMENT);
  scene.spheres = &sphere;
  plane.normal[2] = 0;
  EXPECT_EQ(ibl_catcher_ratio(a.analysis, &plane, &scene, &cs, pts.data(), n, rgb.data(), nullptr, nullptr),
            IBL_ERROR_INVALID_ARGUMENT);
  plane.normal[2] = 1;
  cs.env_samples = 0;
  EXPECT_EQ(ibl_catcher_ratio(a.analysis, &plane, &scene, &cs, pts.data(), n, rgb.data(), nullptr, nullptr),
            IBL_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(ibl_sun_visibility(a.analysis, &scene, up, pts.data(), n, 0, 3, vis.data()), IBL_ERROR_INVALID_ARGUMENT);

  // Cancelled through the progress callback.
  ibl_catcher_settings_init(&cs);
  std::vector<double> many;
  for (int i = 0; i < 4000; ++i) many.insert(many.end(), {0.01 * i, 0, 0});
  std::vector<float> out(many.size());
  Canceller c{2};
  EXPECT_EQ(ibl_catcher_ratio(a.analysis, &plane, &scene, &cs, many.data(), 4000, out.data(), &Canceller::call, &c),
            IBL_ERROR_CANCELLED);
}

TEST(CApiCatcher, NoSunMeansResidualOnly) {
  // A uniform map has no sun: the catcher still works from the residual (the whole map).
  std::vector<float> px(3 * 32 * 16, 1.0f);
  MapHandle m;
  ASSERT_EQ(ibl_envmap_from_pixels(32, 16, px.data(), 0, &m.map), IBL_OK);
  AnalysisHandle a;
  ASSERT_EQ(ibl_analyze(m.map, nullptr, nullptr, nullptr, &a.analysis), IBL_OK);
  ibl_sun_info sun;
  ASSERT_EQ(ibl_analysis_get_sun(a.analysis, &sun), IBL_OK);
  EXPECT_EQ(sun.has_sun, 0);
  EXPECT_EQ(sun.direction[2], 1.0);
  EXPECT_EQ(sun.irradiance[0], 0.0);
  EXPECT_GT(std::string(sun.reason).size(), 0u);
  ibl_plane plane{};
  plane.normal[2] = 1;
  const double pts[3] = {0, 0, 0};
  float rgb[3];
  ASSERT_EQ(ibl_catcher_ratio(a.analysis, &plane, nullptr, nullptr, pts, 1, rgb, nullptr, nullptr), IBL_OK)
      << ibl_last_error();
  for (float v : rgb) EXPECT_EQ(v, 1.0f);  // nothing occludes
  double vis = 0;
  const double up[3] = {0, 0, 1};
  ASSERT_EQ(ibl_sun_visibility(a.analysis, nullptr, up, pts, 1, 8, 0, &vis), IBL_OK);
  EXPECT_EQ(vis, 1.0);
}

}  // namespace

// GGX lobes through the C ABI (0.5): validated by roughness, named "ggx_<r>", written with
// the manifest's kind and roughness and reported back with both; the DFG table is written
// with its stated error and never replaces a file unasked.
TEST(CApiPrefilter, GgxLobesAndTheDfgTable) {
  MapHandle m;
  ASSERT_EQ(ibl_load_map(sky_exr().c_str(), nullptr, &m.map), IBL_OK);
  char name[32];
  const ibl_lobe g = ggx(0.35);
  ASSERT_EQ(ibl_lobe_name(&g, name, sizeof name), IBL_OK);
  EXPECT_STREQ(name, "ggx_0.35");
  const ibl_lobe bad = ggx(0.01);
  EXPECT_EQ(ibl_lobe_name(&bad, name, sizeof name), IBL_ERROR_INVALID_ARGUMENT);
  EXPECT_TRUE(contains(ibl_last_error(), "GGX roughness")) << ibl_last_error();
  const ibl_lobe lobes[] = {lobe(IBL_LOBE_DIFFUSE), ggx(0.35), ggx(1.0)};
  ibl_prefilter_settings s;
  ibl_prefilter_settings_init(&s);
  s.tolerance = 0.01;
  const std::string dir = scratch("ggx");
  SetHandle set;
  ASSERT_EQ(ibl_prefilter_to_files(m.map, lobes, 3, &s, dir.c_str(), nullptr, nullptr, nullptr, &set.set), IBL_OK)
      << ibl_last_error();
  ibl_prefiltered_info info;
  ASSERT_EQ(ibl_prefiltered_set_info(set.set, 1, &info), IBL_OK);
  EXPECT_EQ(info.lobe.kind, IBL_LOBE_GGX);
  EXPECT_DOUBLE_EQ(info.lobe.roughness, 0.35);
  EXPECT_NEAR(info.lobe.exponent, 1.0 / std::pow(0.35, 4), 1e-9);
  EXPECT_STREQ(info.name, "ggx_0.35");
  EXPECT_LE(info.measured_max, 0.01);
  const ibl::PrefilterManifest man = ibl::read_prefilter_manifest(dir);
  ASSERT_EQ(man.maps.size(), 3u);
  EXPECT_EQ(man.maps[1].lobe.kind, ibl::Lobe::Kind::kGgx);
  EXPECT_EQ(man.maps[1].lobe.roughness, 0.35);
  // Roughness 1 is the diffuse kernel: the two maps agree to the check's tolerance.
  ASSERT_EQ(ibl_prefiltered_set_info(set.set, 2, &info), IBL_OK);
  EXPECT_STREQ(info.name, "ggx_1");

  const std::string dfg = dir + "/dfg.exr";
  double err = -1;
  ASSERT_EQ(ibl_dfg_write(dfg.c_str(), 16, 0, &err), IBL_OK) << ibl_last_error();
  EXPECT_GT(err, 0.0);
  EXPECT_LT(err, 2e-3);
  const ibl::EnvMap table = ibl::load_envmap(dfg).map;
  EXPECT_EQ(table.width(), 16);
  EXPECT_EQ(table.height(), 16);
  // The smoothest row at normal incidence reflects everything: A + B = 1 (G2 -> 1, F = F0 A + B).
  EXPECT_NEAR(table.at(15, 0)[0] + table.at(15, 0)[1], 1.0, 3e-3);
  EXPECT_EQ(ibl_dfg_write(dfg.c_str(), 16, 0, nullptr), IBL_ERROR_FILE_EXISTS);
  EXPECT_EQ(ibl_dfg_write(dfg.c_str(), 1, 1, nullptr), IBL_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(ibl_dfg_write(nullptr, 16, 1, nullptr), IBL_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(ibl_dfg_write((dir + "/dfg.txt").c_str(), 16, 1, nullptr), IBL_ERROR_INVALID_ARGUMENT);
}
