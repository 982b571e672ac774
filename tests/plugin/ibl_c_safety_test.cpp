// The C ABI against misuse by its host (issue 17, the audit): handles checked on every call
// (double free, use after free, garbage, the wrong type, from many threads), the sized
// from-pixels entry point and its agreement with the file loader, paths that are not regular
// files, counts at INT_MAX, and nothing printed to stderr by libpng. Under the sanitizers the
// deliberate misuse must stay silent too: the point of the registry is that a bad pointer is
// looked up, never dereferenced.
#include "ibl_c.h"

#include <OpenImageIO/imageio.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <future>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include "ibl/image_io.h"

namespace fs = std::filesystem;

namespace {

const std::string kData = IBL_TEST_DATA_DIR;
const std::string kOut = IBL_TEST_OUTPUT_DIR;

// A fresh, empty folder per test and process (ctest runs the tests in parallel processes).
std::string scratch(const std::string& name) {
  const fs::path p = fs::path(kOut) / (name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

std::string last_error() { return ibl_last_error(); }

ibl_envmap* sky(int width = 16) {
  ibl_envmap* m = nullptr;
  EXPECT_EQ(ibl_make_sky(width, &m), IBL_OK) << ibl_last_error();
  return m;
}

ibl_analysis* analysis_of(ibl_envmap* m) {
  ibl_analysis* a = nullptr;
  EXPECT_EQ(ibl_analyze(m, nullptr, nullptr, nullptr, &a), IBL_OK) << ibl_last_error();
  return a;
}

// A pointer the library never made. Never dereferenced by anyone: only passed in.
template <class T>
T* garbage(std::uintptr_t value) {
  return reinterpret_cast<T*>(value);
}

// --------------------------------------------------------------------------------------
// Handles

TEST(CApiHandles, DoubleFreeIsRecordedNotACrash) {
  ibl_envmap* m = sky();
  ibl_envmap_free(m);
  ibl_envmap_free(m);  // the second free: a no-op that records why
  EXPECT_EQ(ibl_last_error_code(), IBL_ERROR_INVALID_HANDLE);
  EXPECT_TRUE(contains(last_error(), "ibl_envmap_free: map is not a live ibl_envmap handle")) << last_error();
  EXPECT_TRUE(contains(last_error(), "freed")) << last_error();

  ibl_analysis* a = nullptr;
  {
    ibl_envmap* s = sky();
    a = analysis_of(s);
    ibl_envmap_free(s);
  }
  ibl_analysis_free(a);
  ibl_analysis_free(a);
  EXPECT_TRUE(contains(last_error(), "ibl_analysis_free: analysis is not a live ibl_analysis handle")) << last_error();
  EXPECT_STREQ(ibl_status_name(IBL_ERROR_INVALID_HANDLE), "invalid handle");
}

TEST(CApiHandles, UseAfterFreeIsAnError) {
  ibl_envmap* m = sky();
  ibl_envmap_free(m);
  ibl_envmap_info info;
  EXPECT_EQ(ibl_envmap_get_info(m, &info), IBL_ERROR_INVALID_HANDLE);
  EXPECT_TRUE(contains(last_error(), "ibl_envmap_get_info: map is not a live ibl_envmap handle: it was an "
                                     "ibl_envmap handle and has been freed"))
      << last_error();
  std::vector<float> px(16 * 8 * 3);
  EXPECT_EQ(ibl_envmap_copy_pixels(m, px.data(), px.size()), IBL_ERROR_INVALID_HANDLE);
  ibl_analysis* a = nullptr;
  EXPECT_EQ(ibl_analyze(m, nullptr, nullptr, nullptr, &a), IBL_ERROR_INVALID_HANDLE);
  EXPECT_EQ(a, nullptr);
  EXPECT_TRUE(contains(last_error(), "ibl_analyze: map")) << last_error();

  // Tokens are never reused: a freed handle stays dead after many new ones are made.
  std::vector<ibl_envmap*> fresh;
  for (int i = 0; i < 64; ++i) fresh.push_back(sky(4));
  for (ibl_envmap* f : fresh) EXPECT_NE(f, m);
  EXPECT_EQ(ibl_envmap_get_info(m, &info), IBL_ERROR_INVALID_HANDLE);
  for (ibl_envmap* f : fresh) ibl_envmap_free(f);

  ibl_envmap* s = sky();
  ibl_analysis* an = analysis_of(s);
  ibl_prefiltered_set* set = nullptr;
  const ibl_lobe diffuse{IBL_LOBE_DIFFUSE, 0, 0};
  ASSERT_EQ(ibl_prefilter(s, &diffuse, 1, nullptr, nullptr, nullptr, &set), IBL_OK) << last_error();
  ibl_analysis_free(an);
  ibl_prefiltered_set_free(set);
  ibl_sun_info sun;
  EXPECT_EQ(ibl_analysis_get_sun(an, &sun), IBL_ERROR_INVALID_HANDLE);
  size_t count = 0;
  EXPECT_EQ(ibl_prefiltered_set_count(set, &count), IBL_ERROR_INVALID_HANDLE);
  EXPECT_TRUE(contains(last_error(), "ibl_prefiltered_set_count: set is not a live ibl_prefiltered_set handle"))
      << last_error();
  ibl_envmap_free(s);
}

TEST(CApiHandles, GarbagePointersAreNeverDereferenced) {
  int on_the_stack = 0;
  const std::uintptr_t values[] = {1, 0xdeadbeef, reinterpret_cast<std::uintptr_t>(&on_the_stack),
                                   reinterpret_cast<std::uintptr_t>(&values), ~std::uintptr_t{0} - 7};
  for (const std::uintptr_t v : values) {
    ibl_envmap_info info;
    EXPECT_EQ(ibl_envmap_get_info(garbage<ibl_envmap>(v), &info), IBL_ERROR_INVALID_HANDLE) << v;
    EXPECT_TRUE(contains(last_error(), "the library never made it")) << last_error();
    ibl_envmap_free(garbage<ibl_envmap>(v));
    EXPECT_EQ(ibl_last_error_code(), IBL_ERROR_INVALID_HANDLE);
    ibl_analysis_free(garbage<ibl_analysis>(v));
    ibl_prefiltered_set_free(garbage<ibl_prefiltered_set>(v));
    ibl_sun_info sun;
    EXPECT_EQ(ibl_analysis_get_sun(garbage<ibl_analysis>(v), &sun), IBL_ERROR_INVALID_HANDLE);
    size_t n = 0;
    EXPECT_EQ(ibl_prefiltered_set_count(garbage<ibl_prefiltered_set>(v), &n), IBL_ERROR_INVALID_HANDLE);
    const double point[3] = {0, 0, 0};
    const double normal[3] = {0, 0, 1};
    double vis = -1;
    EXPECT_EQ(ibl_sun_visibility(garbage<ibl_analysis>(v), nullptr, normal, point, 1, 4, 0, &vis),
              IBL_ERROR_INVALID_HANDLE);
  }
  EXPECT_EQ(on_the_stack, 0);
  // NULL stays what it was: an invalid argument, and a no-op for free.
  ibl_envmap_info info;
  EXPECT_EQ(ibl_envmap_get_info(nullptr, &info), IBL_ERROR_INVALID_ARGUMENT);
  ibl_envmap_free(nullptr);
}

TEST(CApiHandles, WrongTypeIsNamed) {
  ibl_envmap* m = sky();
  ibl_analysis* a = analysis_of(m);
  ibl_envmap_info info;
  EXPECT_EQ(ibl_envmap_get_info(reinterpret_cast<ibl_envmap*>(a), &info), IBL_ERROR_INVALID_HANDLE);
  EXPECT_TRUE(contains(last_error(), "ibl_envmap_get_info: map is not a live ibl_envmap handle: it is a live "
                                     "ibl_analysis handle"))
      << last_error();
  ibl_sun_info sun;
  EXPECT_EQ(ibl_analysis_get_sun(reinterpret_cast<ibl_analysis*>(m), &sun), IBL_ERROR_INVALID_HANDLE);
  EXPECT_TRUE(contains(last_error(), "it is a live ibl_envmap handle")) << last_error();
  // A free of the wrong type frees nothing: both stay usable.
  ibl_envmap_free(reinterpret_cast<ibl_envmap*>(a));
  EXPECT_EQ(ibl_last_error_code(), IBL_ERROR_INVALID_HANDLE);
  ibl_prefiltered_set_free(reinterpret_cast<ibl_prefiltered_set*>(m));
  EXPECT_EQ(ibl_analysis_get_sun(a, &sun), IBL_OK) << last_error();
  EXPECT_EQ(ibl_envmap_get_info(m, &info), IBL_OK) << last_error();
  ibl_analysis_free(a);
  ibl_envmap_free(m);
}

// Many threads make, use and free handles, and free each other's while they are in use.
TEST(CApiHandles, ConcurrentUseAndFree) {
  constexpr int kThreads = 6;
  constexpr int kRounds = 200;
  std::atomic<int> failures{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t) {
    threads.emplace_back([&failures] {
      for (int r = 0; r < kRounds; ++r) {
        ibl_envmap* m = nullptr;
        if (ibl_make_sky(8, &m) != IBL_OK) ++failures;
        ibl_envmap_info info;
        if (ibl_envmap_get_info(m, &info) != IBL_OK || info.width != 8) ++failures;
        ibl_envmap_free(m);
        if (ibl_envmap_get_info(m, &info) != IBL_ERROR_INVALID_HANDLE) ++failures;
        ibl_envmap_free(m);  // a double free in a crowd
      }
    });
  }
  for (std::thread& t : threads) t.join();
  EXPECT_EQ(failures.load(), 0);

  // A free while another thread's call runs on the handle: the call finishes on its object.
  ibl_envmap* m = sky(64);
  std::atomic<bool> started{false};
  ibl_prefiltered_set* set = nullptr;
  ibl_status status = IBL_ERROR_INTERNAL;
  std::thread worker([&] {
    const ibl_lobe l{IBL_LOBE_PHONG, 16, 0};
    ibl_prefilter_settings s;
    ibl_prefilter_settings_init(&s);
    s.method = IBL_METHOD_EXACT;
    auto progress = [](double, void* user) {
      static_cast<std::atomic<bool>*>(user)->store(true);
      return 1;
    };
    status = ibl_prefilter(m, &l, 1, &s, progress, &started, &set);
  });
  while (!started.load()) std::this_thread::yield();
  ibl_envmap_free(m);
  worker.join();
  EXPECT_EQ(status, IBL_OK) << "the prefilter lost its map";
  size_t count = 0;
  EXPECT_EQ(ibl_prefiltered_set_count(set, &count), IBL_OK);
  EXPECT_EQ(count, 1u);
  ibl_prefiltered_set_free(set);
  ibl_envmap_info info;
  EXPECT_EQ(ibl_envmap_get_info(m, &info), IBL_ERROR_INVALID_HANDLE);
}

// --------------------------------------------------------------------------------------
// Pixels from memory

TEST(CApiFromPixels, ShortBufferRefused) {
  std::vector<float> px(4 * 2 * 3 - 1, 0.5f);
  ibl_envmap* m = nullptr;
  EXPECT_EQ(ibl_envmap_from_pixels_checked(4, 2, px.data(), px.size(), nullptr, &m), IBL_ERROR_BUFFER_TOO_SMALL);
  EXPECT_EQ(m, nullptr);
  EXPECT_TRUE(contains(last_error(), "holds 23 floats; 4 x 2 x 3 needs 24")) << last_error();
  px.push_back(0.5f);
  ASSERT_EQ(ibl_envmap_from_pixels_checked(4, 2, px.data(), px.size(), nullptr, &m), IBL_OK) << last_error();
  ibl_envmap_free(m);
  // A larger buffer is a capacity: only the first width * height * 3 floats are read.
  px.resize(100, 7.0f);
  ASSERT_EQ(ibl_envmap_from_pixels_checked(4, 2, px.data(), px.size(), nullptr, &m), IBL_OK) << last_error();
  std::vector<float> back(24);
  ASSERT_EQ(ibl_envmap_copy_pixels(m, back.data(), back.size()), IBL_OK);
  for (float v : back) EXPECT_EQ(v, 0.5f);
  ibl_envmap_free(m);
  EXPECT_EQ(ibl_envmap_from_pixels_checked(4, 2, nullptr, 24, nullptr, &m), IBL_ERROR_INVALID_ARGUMENT);
}

TEST(CApiFromPixels, AbsurdSizesRefusedBeforeAllocating) {
  const float px[3] = {1, 1, 1};
  ibl_envmap* m = nullptr;
  EXPECT_EQ(ibl_envmap_from_pixels_checked(INT_MAX, INT_MAX, px, 3, nullptr, &m), IBL_ERROR_TOO_LARGE);
  EXPECT_TRUE(contains(last_error(), "pixel budget")) << last_error();
  EXPECT_EQ(ibl_envmap_from_pixels(INT_MAX, INT_MAX, px, 0, &m), IBL_ERROR_TOO_LARGE);
  ibl_load_settings s;
  ibl_load_settings_init(&s);
  s.max_pixels = 10;
  EXPECT_EQ(ibl_envmap_from_pixels_checked(4, 3, px, SIZE_MAX, &s, &m), IBL_ERROR_TOO_LARGE);
  EXPECT_EQ(ibl_envmap_from_pixels_checked(0, 3, px, 3, nullptr, &m), IBL_ERROR_BAD_SIZE);
  EXPECT_EQ(m, nullptr);
}

// The raw floats of a file, as stored (before the loader's clamping), by OpenImageIO.
std::vector<float> raw_rgb(const std::string& path, int* width, int* height) {
  auto in = OIIO::ImageInput::open(path);
  EXPECT_TRUE(in) << path;
  const OIIO::ImageSpec& spec = in->spec();
  *width = spec.width;
  *height = spec.height;
  std::vector<float> px(static_cast<size_t>(spec.width) * spec.height * 3);
  EXPECT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, px.data()));
  return px;
}

std::vector<std::string> warnings_of(ibl_envmap* m, const std::string& name) {
  ibl_envmap_info info;
  EXPECT_EQ(ibl_envmap_get_info(m, &info), IBL_OK);
  std::vector<std::string> out;
  for (size_t i = 0; i < info.warning_count; ++i) {
    const char* w = nullptr;
    EXPECT_EQ(ibl_envmap_warning(m, i, &w), IBL_OK);
    std::string s = w;
    const std::string quoted = "'" + name + "'";
    if (s.compare(0, quoted.size(), quoted) == 0) s = "'<source>'" + s.substr(quoted.size());
    out.push_back(s);
  }
  return out;
}

// The same pixels through the file and through memory: the same map, counts and warnings.
void expect_same_as_loader(const std::string& file, bool replace) {
  const std::string path = kData + "/" + file;
  int w = 0;
  int h = 0;
  const std::vector<float> raw = raw_rgb(path, &w, &h);
  ibl_load_settings s;
  ibl_load_settings_init(&s);
  s.replace_nonfinite = replace ? 1 : 0;
  ibl_envmap* from_file = nullptr;
  ibl_envmap* from_memory = nullptr;
  const ibl_status a = ibl_load_map(path.c_str(), &s, &from_file);
  const ibl_status b = ibl_envmap_from_pixels_checked(w, h, raw.data(), raw.size(), &s, &from_memory);
  ASSERT_EQ(a, b) << file << ": " << last_error();
  if (a != IBL_OK) return;
  ibl_envmap_info fi;
  ibl_envmap_info mi;
  ASSERT_EQ(ibl_envmap_get_info(from_file, &fi), IBL_OK);
  ASSERT_EQ(ibl_envmap_get_info(from_memory, &mi), IBL_OK);
  EXPECT_EQ(fi.nonfinite_count, mi.nonfinite_count) << file;
  EXPECT_EQ(fi.negative_count, mi.negative_count) << file;
  EXPECT_EQ(warnings_of(from_file, path), warnings_of(from_memory, "memory")) << file;
  std::vector<float> pf(raw.size());
  std::vector<float> pm(raw.size());
  ASSERT_EQ(ibl_envmap_copy_pixels(from_file, pf.data(), pf.size()), IBL_OK);
  ASSERT_EQ(ibl_envmap_copy_pixels(from_memory, pm.data(), pm.size()), IBL_OK);
  for (size_t i = 0; i < pf.size(); ++i) ASSERT_EQ(pf[i], pm[i]) << file << " value " << i;
  ibl_envmap_free(from_file);
  ibl_envmap_free(from_memory);
}

TEST(CApiFromPixels, NegativeAndNonFiniteAsTheLoader) {
  expect_same_as_loader("negative.exr", false);
  expect_same_as_loader("nan.exr", false);  // both refuse
  expect_same_as_loader("nan.exr", true);
  expect_same_as_loader("inf.exr", true);
  expect_same_as_loader("odd_3x7.exr", false);  // the aspect warning
  expect_same_as_loader("rgb_float.exr", false);
}

TEST(CApiFromPixels, UncheckedEntryPointClampsToo) {
  const float px[6] = {-1.0f, 2.0f, 3.0f, 4.0f, -0.0f, 6.0f};
  ibl_envmap* m = nullptr;
  ASSERT_EQ(ibl_envmap_from_pixels(2, 1, px, IBL_CONVENTION_BLENDER, &m), IBL_OK) << last_error();
  ibl_envmap_info info;
  ASSERT_EQ(ibl_envmap_get_info(m, &info), IBL_OK);
  EXPECT_EQ(info.negative_count, 1);
  float back[6];
  ASSERT_EQ(ibl_envmap_copy_pixels(m, back, 6), IBL_OK);
  EXPECT_EQ(back[0], 0.0f);
  EXPECT_EQ(back[1], 2.0f);
  ibl_envmap_free(m);
}

// --------------------------------------------------------------------------------------
// Paths that are not regular files

// Runs `call` in a thread and waits at most 20 s: a FIFO that blocks fails the test instead of
// hanging it (the writer opened afterwards releases the blocked reader). The message is per
// thread, so the worker's is copied back into *message.
std::string g_message;
template <class F>
ibl_status quickly(F call, const std::string& fifo = "") {
  auto result = std::async(std::launch::async, [call] {
    const ibl_status st = call();
    g_message = ibl_last_error();
    return st;
  });
  if (result.wait_for(std::chrono::seconds(20)) != std::future_status::ready) {
    ADD_FAILURE() << "blocked";
    if (!fifo.empty()) {
      const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
      if (fd >= 0) ::close(fd);
    }
  }
  return result.get();
}

TEST(CApiPaths, SpecialFilesRefusedQuickly) {
  const std::string dir = scratch("special");
  const std::string fifo = dir + "/fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"/dev/zero", "a character device"}, {fifo, "a FIFO"}, {dir, "a directory"}};
  const auto last_error = [] { return g_message; };
  for (const auto& [path, kind] : cases) {
    char hash[IBL_HASH_SIZE];
    EXPECT_EQ(quickly([&] { return ibl_file_content_hash(path.c_str(), hash, sizeof hash); }, fifo),
              IBL_ERROR_FILE_UNREADABLE)
        << path;
    EXPECT_TRUE(contains(last_error(), "ibl_file_content_hash: path '" + path + "' is " + kind)) << last_error();
    ibl_envmap* m = nullptr;
    EXPECT_EQ(quickly([&] { return ibl_load_map(path.c_str(), nullptr, &m); }, fifo), IBL_ERROR_FILE_UNREADABLE)
        << path;
    EXPECT_TRUE(contains(last_error(), path)) << last_error();
  }

  ibl_envmap* m = sky();
  ibl_save_settings save;
  ibl_save_settings_init(&save);
  save.overwrite = 1;
  EXPECT_EQ(quickly([&] { return ibl_envmap_save(m, fifo.c_str(), &save); }, fifo), IBL_ERROR_WRITE_FAILED);
  EXPECT_TRUE(contains(last_error(), "is a FIFO")) << last_error();
  EXPECT_EQ(fs::status(fifo).type(), fs::file_type::fifo) << "the FIFO was replaced";
  EXPECT_EQ(quickly([&] { return ibl_envmap_save(m, dir.c_str(), &save); }), IBL_ERROR_WRITE_FAILED);
  EXPECT_TRUE(contains(last_error(), "is a directory")) << last_error();

  const ibl_lobe diffuse{IBL_LOBE_DIFFUSE, 0, 0};
  EXPECT_EQ(quickly([&] {
              return ibl_prefilter_to_files(m, &diffuse, 1, nullptr, fifo.c_str(), nullptr, nullptr, nullptr,
                                            nullptr);
            }, fifo),
            IBL_ERROR_WRITE_FAILED);
  EXPECT_TRUE(contains(last_error(), "dir '" + fifo + "' is a FIFO, not a directory")) << last_error();
  ibl_write_settings ws;
  ibl_write_settings_init(&ws);
  ws.source_path = fifo.c_str();
  const std::string out = dir + "/maps";
  EXPECT_EQ(quickly([&] {
              return ibl_prefilter_to_files(m, &diffuse, 1, nullptr, out.c_str(), &ws, nullptr, nullptr, nullptr);
            }, fifo),
            IBL_ERROR_FILE_UNREADABLE);
  EXPECT_TRUE(contains(last_error(), "write_settings->source_path")) << last_error();

  // A manifest that is a FIFO: no blocking, and nothing to reuse.
  const std::string with_fifo = dir + "/with_fifo";
  fs::create_directories(with_fifo);
  ASSERT_EQ(::mkfifo((with_fifo + "/manifest.json").c_str(), 0600), 0);
  int flag = -1;
  const ibl_status st = quickly(
      [&] { return ibl_prefilter_reusable(with_fifo.c_str(), "0123456789abcdef", &diffuse, 1, &flag); },
      with_fifo + "/manifest.json");
  if (st == IBL_OK) {
    EXPECT_EQ(flag, 0);
  } else {
    EXPECT_TRUE(contains(last_error(), "manifest.json")) << last_error();
  }
  ibl_envmap_free(m);
}

// --------------------------------------------------------------------------------------
// Counts at INT_MAX

void expect_capped(ibl_status status, const std::string& field, const std::string& limit) {
  EXPECT_EQ(status, IBL_ERROR_INVALID_ARGUMENT) << field;
  EXPECT_TRUE(contains(last_error(), field + " " + std::to_string(INT_MAX) + " is over the limit of " + limit))
      << last_error();
}

TEST(CApiLimits, IntMaxCountsRefused) {
  ibl_envmap* m = sky();
  const ibl_lobe diffuse{IBL_LOBE_DIFFUSE, 0, 0};
  ibl_prefiltered_set* set = nullptr;
  const auto prefilter_with = [&](auto change) {
    ibl_prefilter_settings p;
    ibl_prefilter_settings_init(&p);
    change(p);
    return ibl_prefilter(m, &diffuse, 1, &p, nullptr, nullptr, &set);
  };
  expect_capped(prefilter_with([](ibl_prefilter_settings& p) { p.samples = INT_MAX; }), "settings->samples", "1048576");
  expect_capped(prefilter_with([](ibl_prefilter_settings& p) { p.probes = INT_MAX; }), "settings->probes", "100000");
  expect_capped(prefilter_with([](ibl_prefilter_settings& p) { p.width = INT_MAX; }), "settings->width", "65536");
  expect_capped(prefilter_with([](ibl_prefilter_settings& p) { p.max_width = INT_MAX; }), "settings->max_width",
                "65536");
  EXPECT_EQ(set, nullptr);
  // The lobe count is checked before the array is read (it holds one lobe).
  EXPECT_EQ(ibl_prefilter(m, &diffuse, SIZE_MAX, nullptr, nullptr, nullptr, &set), IBL_ERROR_INVALID_ARGUMENT);
  EXPECT_TRUE(contains(last_error(), "lobe_count")) << last_error();

  ibl_envmap* big = nullptr;
  expect_capped(ibl_make_sky(INT_MAX, &big), "width", "32768");

  ibl_sun_settings sun;
  ibl_sun_settings_init(&sun);
  sun.max_regions = INT_MAX;
  ibl_analysis* a = nullptr;
  expect_capped(ibl_analyze(m, &sun, nullptr, nullptr, &a), "settings->max_regions", "65536");
  a = analysis_of(m);

  const ibl_plane plane{{0, 0, 0}, {0, 0, 1}};
  const double point[3] = {0.5, 0.5, 0};
  float ratio[3];
  ibl_catcher_settings c;
  ibl_catcher_settings_init(&c);
  c.sun_samples = INT_MAX;
  expect_capped(ibl_catcher_ratio(a, &plane, nullptr, &c, point, 1, ratio, nullptr, nullptr),
                "settings->sun_samples", "65536");
  ibl_catcher_settings_init(&c);
  c.env_samples = INT_MAX;
  expect_capped(ibl_catcher_ratio(a, &plane, nullptr, &c, point, 1, ratio, nullptr, nullptr),
                "settings->env_samples", "65536");
  EXPECT_EQ(ibl_catcher_ratio(a, &plane, nullptr, nullptr, point, SIZE_MAX / 4, ratio, nullptr, nullptr),
            IBL_ERROR_INVALID_ARGUMENT);
  EXPECT_TRUE(contains(last_error(), "point_count")) << last_error();
  const double normal[3] = {0, 0, 1};
  double vis = 0;
  expect_capped(ibl_sun_visibility(a, nullptr, normal, point, 1, INT_MAX, 0, &vis), "samples", "65536");
  // At the limits themselves the calls still run (one point, so quickly).
  ibl_catcher_settings_init(&c);
  c.sun_samples = 65536;
  c.env_samples = 1;
  EXPECT_EQ(ibl_catcher_ratio(a, &plane, nullptr, &c, point, 1, ratio, nullptr, nullptr), IBL_OK) << last_error();
  ibl_analysis_free(a);
  ibl_envmap_free(m);
}

// --------------------------------------------------------------------------------------
// Nothing on stderr

// Everything written to fd 2 while `call` runs.
template <class F>
std::string stderr_of(F call) {
  std::fflush(stderr);
  const std::string path = kOut + "/stderr_" + std::to_string(::getpid()) + ".txt";
  const int saved = ::dup(2);
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  ::dup2(fd, 2);
  ::close(fd);
  call();
  std::fflush(stderr);
  ::dup2(saved, 2);
  ::close(saved);
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

std::vector<char> bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write_bytes(const std::string& path, const std::vector<char>& b) {
  std::ofstream(path, std::ios::binary).write(b.data(), static_cast<std::streamsize>(b.size()));
}

// A PNG whose IDAT libpng rejects (OpenImageIO 2.4.7 lets libpng print "libpng error: ..."
// for it): refused before decoding, with nothing on stderr; a good PNG still loads silently.
TEST(CApiStderr, DamagedPngLoadsPrintNothing) {
  const std::string dir = scratch("png");
  const std::string good = dir + "/good.png";
  std::vector<std::uint8_t> rgb(32 * 16 * 3);
  for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<std::uint8_t>(i * 7);
  ibl::save_png(good, 32, 16, rgb);
  const std::vector<char> png = bytes_of(good);
  ASSERT_GT(png.size(), 60u);

  // IDAT: the chunk after IHDR (8 signature + 25 IHDR bytes) unless there are others first;
  // find it, then damage its data (CRC error), cut it short, and garble the zlib stream.
  const std::string text(png.begin(), png.end());
  const size_t idat = text.find("IDAT");
  ASSERT_NE(idat, std::string::npos);
  std::vector<char> crc_error = png;
  crc_error[idat + 6] = static_cast<char>(crc_error[idat + 6] ^ 0x55);
  const std::vector<char> cut(png.begin(), png.begin() + static_cast<long>(idat + 10));
  std::vector<char> not_png_named_exr = crc_error;
  const std::vector<std::pair<std::string, std::vector<char>>> damaged = {
      {"crc.png", crc_error}, {"cut.png", cut}, {"crc_named.exr", not_png_named_exr}};
  for (const auto& [name, content] : damaged) {
    const std::string path = dir + "/" + name;
    write_bytes(path, content);
    ibl_envmap* m = nullptr;
    ibl_status st = IBL_OK;
    const std::string printed = stderr_of([&] { st = ibl_load_map(path.c_str(), nullptr, &m); });
    EXPECT_EQ(printed, "") << name;
    EXPECT_TRUE(st == IBL_ERROR_TRUNCATED || st == IBL_ERROR_NOT_AN_IMAGE) << name << ": " << st;
    EXPECT_TRUE(contains(last_error(), path)) << last_error();
    EXPECT_EQ(m, nullptr);
  }
  ibl_envmap* m = nullptr;
  ibl_status st = IBL_ERROR_INTERNAL;
  EXPECT_EQ(stderr_of([&] { st = ibl_load_map(good.c_str(), nullptr, &m); }), "");
  EXPECT_EQ(st, IBL_OK) << last_error();
  ibl_envmap_free(m);
}

}  // namespace
