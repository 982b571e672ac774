// Loading and saving maps: every file of the corpus in tests/data (see its README.md) gets
// its documented result, and saving is exact, atomic and refuses what it must.
#include "ibl/image_io.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <vector>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <OpenImageIO/imageio.h>

#include "ibl/error.h"

namespace fs = std::filesystem;

namespace {

const int kW = 16;
const int kH = 8;

std::string data_path(const std::string& name) {
  return (fs::path(IBL_TEST_DATA_DIR) / name).string();
}

// A fresh, empty folder for one test under the build tree.
fs::path output_folder() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::path(IBL_TEST_OUTPUT_DIR) / "image_io" /
                       (std::string(info->test_suite_name()) + "." + info->name());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::set<std::string> folder_listing(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.insert(entry.path().filename().string());
  return names;
}

std::string file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// The closed formulas of tests/data/README.md.
float base_value(int x, int y, int c) { return static_cast<float>((1 + x + 16 * y + 128 * c) / 64.0); }

float half_value(int x, int y, int c) {
  const int m = 1 + (x * 7 + y * 131 + c * 517) % 2047;
  const int e = (x + 3 * y + 5 * c) % 19 - 14;
  return static_cast<float>(std::ldexp(static_cast<double>(m), e));
}

double rgbe_value(int x, int y, int c) {
  const int k = (x + kW * y) * 3 + c;
  return 0.01 * std::pow(10.0, 5.0 * k / (3 * kW * kH - 1));
}

double srgb_eotf(double v) {
  return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

int srgb8_code(int i, int c) { return (i * 3 + c) % 256; }

int srgb16_code(int i, int c) {
  const int k = i * 3 + c;
  if (k == 0) return 0;
  if (k == 3 * kW * kH - 1) return 65535;
  return (k * 4099) % 65536;
}

bool has_warning(const ibl::LoadReport& r, const std::string& part) {
  return std::any_of(r.warnings.begin(), r.warnings.end(),
                     [&](const std::string& w) { return w.find(part) != std::string::npos; });
}

// Loads `path` expecting an ibl::Error of `code` whose message names the file.
void expect_load_error(const std::string& path, ibl::ErrorCode code,
                       const ibl::LoadOptions& options = {}) {
  SCOPED_TRACE(path);
  try {
    ibl::load_envmap(path, options);
    ADD_FAILURE() << "loaded without an error; expected " << ibl::error_code_name(code);
  } catch (const ibl::Error& e) {
    EXPECT_EQ(e.code(), code) << "got " << ibl::error_code_name(e.code()) << ": " << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos)
        << "the message does not name the file: " << e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw something other than ibl::Error: " << e.what();
  }
}

void expect_base_values(const ibl::EnvMap& map, int width, int height) {
  ASSERT_EQ(map.width(), width);
  ASSERT_EQ(map.height(), height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      for (int c = 0; c < 3; ++c) ASSERT_EQ(map.at(x, y)[c], base_value(x, y, c)) << x << "," << y << "," << c;
}

// A map with values spread over many decades, deterministic.
ibl::EnvMap random_map(int width, int height, float lo, float hi) {
  std::mt19937 rng(1234);
  std::uniform_real_distribution<double> exponent(std::log10(lo), std::log10(hi));
  ibl::EnvMap map(width, height);
  float* p = map.data();
  for (std::size_t i = 0; i < 3 * map.texel_count(); ++i) {
    p[i] = static_cast<float>(std::pow(10.0, exponent(rng)));
  }
  return map;
}

// ---------------------------------------------------------------------------------------
// Loading the corpus.

TEST(LoadCorpus, FloatRgbExact) {
  const ibl::LoadedMap m = ibl::load_envmap(data_path("rgb_float.exr"));
  expect_base_values(m.map, kW, kH);
  EXPECT_EQ(m.report.format, "openexr");
  EXPECT_EQ(m.report.pixel_type, "float");
  EXPECT_EQ(m.report.source_channels, 3);
  EXPECT_FALSE(m.report.srgb_decoded);
  EXPECT_EQ(m.report.nonfinite_count, 0);
  EXPECT_EQ(m.report.negative_count, 0);
  EXPECT_TRUE(m.report.warnings.empty());
  EXPECT_EQ(m.report.path, data_path("rgb_float.exr"));
}

TEST(LoadCorpus, OneByOne) {
  const ibl::LoadedMap m = ibl::load_envmap(data_path("tiny_1x1.exr"));
  ASSERT_EQ(m.map.width(), 1);
  ASSERT_EQ(m.map.height(), 1);
  EXPECT_EQ(m.map.at(0, 0), ibl::Rgb(0.5f, 2.0f, 8.0f));
  EXPECT_TRUE(has_warning(m.report, "aspect is 1x1"));
}

TEST(LoadCorpus, ThreeBySevenWarnsAboutAspect) {
  const ibl::LoadedMap m = ibl::load_envmap(data_path("odd_3x7.exr"));
  expect_base_values(m.map, 3, 7);
  EXPECT_TRUE(has_warning(m.report, "aspect is 3x7, not 2:1"));
  EXPECT_TRUE(has_warning(m.report, data_path("odd_3x7.exr")));
}

TEST(LoadCorpus, GreyIsReplicated) {
  const ibl::LoadedMap m = ibl::load_envmap(data_path("grey1.exr"));
  EXPECT_EQ(m.report.source_channels, 1);
  ASSERT_EQ(m.map.width(), kW);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const float g = base_value(x, y, 0);
      ASSERT_EQ(m.map.at(x, y), ibl::Rgb(g, g, g)) << x << "," << y;
    }
}

TEST(LoadCorpus, GreyAlphaDropsAlpha) {
  const ibl::LoadedMap m = ibl::load_envmap(data_path("grey_alpha2.exr"));
  EXPECT_EQ(m.report.source_channels, 2);
  ASSERT_EQ(m.map.width(), kW);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const float g = base_value(x, y, 0);
      ASSERT_EQ(m.map.at(x, y), ibl::Rgb(g, g, g)) << x << "," << y;
    }
}

TEST(LoadCorpus, RgbaDropsAlpha) {
  const ibl::LoadedMap m = ibl::load_envmap(data_path("rgba4.exr"));
  EXPECT_EQ(m.report.source_channels, 4);
  expect_base_values(m.map, kW, kH);
}

TEST(LoadCorpus, HalfIsExact) {
  const ibl::LoadedMap m = ibl::load_envmap(data_path("half.exr"));
  EXPECT_EQ(m.report.pixel_type, "half");
  ASSERT_EQ(m.map.width(), kW);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      for (int c = 0; c < 3; ++c) ASSERT_EQ(m.map.at(x, y)[c], half_value(x, y, c)) << x << "," << y << "," << c;
}

TEST(LoadCorpus, RgbeWithinItsPrecision) {
  const ibl::LoadedMap m = ibl::load_envmap(data_path("rgbe.hdr"));
  EXPECT_EQ(m.report.format, "hdr");
  EXPECT_FALSE(m.report.srgb_decoded);
  ASSERT_EQ(m.map.width(), kW);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const double peak = std::max({rgbe_value(x, y, 0), rgbe_value(x, y, 1), rgbe_value(x, y, 2)});
      for (int c = 0; c < 3; ++c) {
        ASSERT_NEAR(m.map.at(x, y)[c], rgbe_value(x, y, c), 0.01 * peak) << x << "," << y << "," << c;
      }
    }
}

TEST(LoadCorpus, Srgb8DecodedToLinear) {
  const ibl::LoadedMap m = ibl::load_envmap(data_path("srgb8.png"));
  EXPECT_EQ(m.report.format, "png");
  EXPECT_EQ(m.report.pixel_type, "uint8");
  EXPECT_TRUE(m.report.srgb_decoded);
  ASSERT_EQ(m.map.width(), kW);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      for (int c = 0; c < 3; ++c) {
        const double expected = srgb_eotf(srgb8_code(y * kW + x, c) / 255.0);
        ASSERT_NEAR(m.map.at(x, y)[c], expected, 1e-4) << x << "," << y << "," << c;
      }
}

TEST(LoadCorpus, Srgb16DecodedToLinear) {
  const ibl::LoadedMap m = ibl::load_envmap(data_path("srgb16.png"));
  EXPECT_EQ(m.report.pixel_type, "uint16");
  EXPECT_TRUE(m.report.srgb_decoded);
  ASSERT_EQ(m.map.width(), kW);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      for (int c = 0; c < 3; ++c) {
        const double expected = srgb_eotf(srgb16_code(y * kW + x, c) / 65535.0);
        ASSERT_NEAR(m.map.at(x, y)[c], expected, 1e-4) << x << "," << y << "," << c;
      }
  EXPECT_EQ(m.map.at(0, 0).x, 0.0f);
  EXPECT_NEAR(m.map.at(kW - 1, kH - 1).z, 1.0f, 1e-6);
}

TEST(LoadCorpus, PngAlphaIsDroppedNotMultipliedIn) {
  const ibl::LoadedMap with_alpha = ibl::load_envmap(data_path("rgba8.png"));
  const ibl::LoadedMap without = ibl::load_envmap(data_path("srgb8.png"));
  EXPECT_EQ(with_alpha.report.source_channels, 4);
  ASSERT_EQ(with_alpha.map.width(), kW);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) ASSERT_EQ(with_alpha.map.at(x, y), without.map.at(x, y)) << x << "," << y;
  // Texel 0 has alpha 0 and colour codes (0, 1, 2): premultiplying would make it black.
  EXPECT_GT(with_alpha.map.at(0, 0).z, 0.0f);
}

TEST(LoadCorpus, NanIsAnErrorByDefault) {
  expect_load_error(data_path("nan.exr"), ibl::ErrorCode::kNonFinite);
}

TEST(LoadCorpus, NanReplacedAndCountedWhenAsked) {
  ibl::LoadOptions opt;
  opt.replace_nonfinite = true;
  const ibl::LoadedMap m = ibl::load_envmap(data_path("nan.exr"), opt);
  EXPECT_EQ(m.report.nonfinite_count, 5);
  EXPECT_TRUE(has_warning(m.report, "5 NaN, Inf or overflowing values replaced by 0"));
  const std::set<std::vector<int>> bad = {{3, 2, 0}, {10, 5, 1}, {0, 7, 0}, {0, 7, 1}, {0, 7, 2}};
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      for (int c = 0; c < 3; ++c) {
        const float expected = bad.count({x, y, c}) ? 0.0f : base_value(x, y, c);
        ASSERT_EQ(m.map.at(x, y)[c], expected) << x << "," << y << "," << c;
      }
}

TEST(LoadCorpus, InfIsAnErrorByDefault) {
  expect_load_error(data_path("inf.exr"), ibl::ErrorCode::kNonFinite);
}

TEST(LoadCorpus, InfReplacedAndCountedWhenAsked) {
  ibl::LoadOptions opt;
  opt.replace_nonfinite = true;
  const ibl::LoadedMap m = ibl::load_envmap(data_path("inf.exr"), opt);
  EXPECT_EQ(m.report.nonfinite_count, 2);
  EXPECT_EQ(m.map.at(5, 1).z, 0.0f);
  EXPECT_EQ(m.map.at(15, 0).x, 0.0f);
  EXPECT_EQ(m.map.at(5, 1).x, base_value(5, 1, 0));
}

TEST(LoadCorpus, NegativeClampedAndCounted) {
  const ibl::LoadedMap m = ibl::load_envmap(data_path("negative.exr"));
  EXPECT_EQ(m.report.negative_count, 4);
  EXPECT_EQ(m.report.nonfinite_count, 0);
  EXPECT_TRUE(has_warning(m.report, "4 negative values clamped to 0"));
  const std::set<std::vector<int>> bad = {{1, 1, 0}, {2, 2, 1}, {3, 3, 2}, {4, 4, 0}};
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      for (int c = 0; c < 3; ++c) {
        const float expected = bad.count({x, y, c}) ? 0.0f : base_value(x, y, c);
        ASSERT_EQ(m.map.at(x, y)[c], expected) << x << "," << y << "," << c;
      }
}

TEST(LoadCorpus, TruncatedExr) { expect_load_error(data_path("truncated.exr"), ibl::ErrorCode::kTruncated); }

TEST(LoadCorpus, TruncatedHdr) { expect_load_error(data_path("truncated.hdr"), ibl::ErrorCode::kTruncated); }

TEST(LoadCorpus, HeaderClaimsMoreThanTheFileHolds) {
  expect_load_error(data_path("lying_header.exr"), ibl::ErrorCode::kTruncated);
}

TEST(LoadCorpus, HugeHeaderRefusedBeforeAllocating) {
  // 131072 x 65536 claimed in a 2.5 KB file: refused from the header alone.
  expect_load_error(data_path("huge_header.exr"), ibl::ErrorCode::kTooLarge);
}

TEST(LoadCorpus, CutHeader) { expect_load_error(data_path("cut_header.exr"), ibl::ErrorCode::kNotAnImage); }

TEST(LoadCorpus, EmptyFile) {
  expect_load_error(data_path("empty.exr"), ibl::ErrorCode::kNotAnImage);
  try {
    ibl::load_envmap(data_path("empty.exr"));
  } catch (const ibl::Error& e) {
    EXPECT_NE(std::string(e.what()).find("empty"), std::string::npos) << e.what();
  }
}

TEST(LoadCorpus, TextFileNamedHdr) { expect_load_error(data_path("text.hdr"), ibl::ErrorCode::kNotAnImage); }

TEST(LoadCorpus, PixelBudget) {
  ibl::LoadOptions opt;
  opt.max_pixels = kW * kH - 1;
  expect_load_error(data_path("rgb_float.exr"), ibl::ErrorCode::kTooLarge, opt);
  opt.max_pixels = kW * kH;
  EXPECT_NO_THROW(ibl::load_envmap(data_path("rgb_float.exr"), opt));
}

TEST(LoadCorpus, EveryFileInTheFolderIsCovered) {
  // A file added to tests/data without a test here would go unchecked.
  const std::set<std::string> covered = {
      "README.md",      "rgb_float.exr",   "tiny_1x1.exr",     "odd_3x7.exr",    "grey1.exr",
      "grey_alpha2.exr", "rgba4.exr",      "half.exr",         "rgbe.hdr",       "srgb8.png",
      "srgb16.png",     "rgba8.png",       "nan.exr",          "inf.exr",        "negative.exr",
      "truncated.exr",  "truncated.hdr",   "lying_header.exr", "huge_header.exr", "cut_header.exr",
      "empty.exr",      "text.hdr",
      "hostile"};  // the hostile corpus, checked by tests/cli/test_hostile.py
  EXPECT_EQ(folder_listing(IBL_TEST_DATA_DIR), covered);
}

TEST(LoadChannels, ExtraChannelsAfterRgbaAreIgnoredWithAWarning) {
  const fs::path dir = output_folder();
  const std::string path = (dir / "five.exr").string();
  OIIO::ImageSpec spec(kW, kH, 5, OIIO::TypeDesc::FLOAT);
  spec.channelnames = {"R", "G", "B", "A", "Z"};
  std::vector<float> px(static_cast<std::size_t>(kW) * kH * 5);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      for (int c = 0; c < 5; ++c) px[(static_cast<std::size_t>(y) * kW + x) * 5 + c] = c < 3 ? base_value(x, y, c) : -7.0f;
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out && out->open(path, spec));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
  ASSERT_TRUE(out->close());
  const ibl::LoadedMap m = ibl::load_envmap(path);
  EXPECT_EQ(m.report.source_channels, 5);
  expect_base_values(m.map, kW, kH);
  EXPECT_EQ(m.report.negative_count, 0);  // the -7 in A and Z are not read
  EXPECT_TRUE(has_warning(m.report, "5 channels"));
}

TEST(LoadPaths, MissingFile) {
  expect_load_error(data_path("no_such_map.exr"), ibl::ErrorCode::kFileNotFound);
}

TEST(LoadPaths, Directory) { expect_load_error(IBL_TEST_DATA_DIR, ibl::ErrorCode::kFileUnreadable); }

TEST(LoadPaths, DeviceIsRefusedNotReadForever) {
  ASSERT_TRUE(fs::exists("/dev/zero")) << "a device file is part of this test: /dev/zero is missing";
  expect_load_error("/dev/zero", ibl::ErrorCode::kFileUnreadable);
}

// ---------------------------------------------------------------------------------------
// Saving.

// ---------------------------------------------------------------------------------------
// Pixels from memory follow the loader's rules (the C ABI and the addon hand maps over so).

// The file's float pixels as OpenImageIO reads them, without any of our rules.
static std::vector<float> raw_pixels(const std::string& path, int* width, int* height) {
  auto in = OIIO::ImageInput::open(path);
  EXPECT_TRUE(in) << path;
  if (!in) return {};
  *width = in->spec().width;
  *height = in->spec().height;
  std::vector<float> px(3 * static_cast<std::size_t>(*width) * *height);
  EXPECT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, px.data()));
  return px;
}

TEST(FromPixels, SameMapAndCountsAsTheLoader) {
  for (const char* name : {"nan.exr", "inf.exr", "negative.exr", "rgb_float.exr"}) {
    SCOPED_TRACE(name);
    int w = 0, h = 0;
    const std::vector<float> px = raw_pixels(data_path(name), &w, &h);
    ibl::LoadOptions opt;
    opt.replace_nonfinite = true;
    const ibl::LoadedMap file = ibl::load_envmap(data_path(name), opt);
    const ibl::LoadedMap mem = ibl::envmap_from_pixels("memory", w, h, px.data(), px.size(), opt);
    EXPECT_EQ(mem.report.nonfinite_count, file.report.nonfinite_count);
    EXPECT_EQ(mem.report.negative_count, file.report.negative_count);
    EXPECT_EQ(mem.report.warnings.size(), file.report.warnings.size());
    ASSERT_EQ(mem.map.texel_count(), file.map.texel_count());
    for (std::size_t i = 0; i < 3 * mem.map.texel_count(); ++i) ASSERT_EQ(mem.map.data()[i], file.map.data()[i]) << i;
    if (file.report.nonfinite_count > 0) {
      opt.replace_nonfinite = false;
      try {
        ibl::envmap_from_pixels("memory", w, h, px.data(), px.size(), opt);
        ADD_FAILURE() << "NaN/Inf pixels accepted without replace_nonfinite";
      } catch (const ibl::Error& e) {
        EXPECT_EQ(e.code(), ibl::ErrorCode::kNonFinite) << e.what();
      }
    }
  }
}

TEST(FromPixels, OverflowSubnormalAndZeroValues) {
  // Above kMaxRadiance counts as Inf; a subnormal is flushed to 0 uncounted; -0 and 0 stay 0.
  std::vector<float> px = {2e20f, 1e-40f, -0.0f, 1.0f, 65504.0f, -3.0f};
  ibl::LoadOptions opt;
  opt.replace_nonfinite = true;
  const ibl::LoadedMap m = ibl::envmap_from_pixels("memory", 2, 1, px.data(), px.size(), opt);
  EXPECT_EQ(m.report.nonfinite_count, 1);
  EXPECT_EQ(m.report.negative_count, 1);
  const std::vector<float> expected = {0.0f, 0.0f, 0.0f, 1.0f, 65504.0f, 0.0f};
  for (std::size_t i = 0; i < px.size(); ++i) EXPECT_EQ(m.map.data()[i], expected[i]) << i;
  std::vector<float> zeros(6, 0.0f);
  EXPECT_TRUE(has_warning(ibl::envmap_from_pixels("memory", 2, 1, zeros.data(), 6).report, "every texel is 0"));
}

TEST(FromPixels, SizeAndBufferRefused) {
  std::vector<float> px(3 * 64, 1.0f);
  auto code_of = [&](int w, int h, std::size_t n, const ibl::LoadOptions& opt) {
    try {
      ibl::envmap_from_pixels("memory", w, h, px.data(), n, opt);
      return ibl::ErrorCode::kOk;
    } catch (const ibl::Error& e) {
      EXPECT_NE(std::string(e.what()).find("'memory'"), std::string::npos) << e.what();
      return e.code();
    }
  };
  const ibl::LoadOptions def;
  EXPECT_EQ(code_of(8, 4, 3 * 32 - 1, def), ibl::ErrorCode::kInvalidArgument);  // short buffer
  EXPECT_EQ(code_of(0, 4, px.size(), def), ibl::ErrorCode::kBadSize);
  EXPECT_EQ(code_of(-8, 4, px.size(), def), ibl::ErrorCode::kBadSize);
  EXPECT_EQ(code_of(64, 1, px.size(), def), ibl::ErrorCode::kBadSize);  // 64:1 is no panorama
  ibl::LoadOptions any = def;
  any.any_aspect = true;
  EXPECT_EQ(code_of(64, 1, px.size(), any), ibl::ErrorCode::kOk);
  ibl::LoadOptions small = def;
  small.max_pixels = 31;
  EXPECT_EQ(code_of(8, 4, px.size(), small), ibl::ErrorCode::kTooLarge);
  EXPECT_EQ(code_of(std::numeric_limits<int>::max(), std::numeric_limits<int>::max(), px.size(), def),
            ibl::ErrorCode::kTooLarge);
}

TEST(Save, FloatExrRoundTripIsExact) {
  const fs::path dir = output_folder();
  // Up to kMaxRadiance, the largest value the loader accepts (above it counts as Inf).
  const ibl::EnvMap map = random_map(32, 16, 1e-30f, 1e20f);
  const std::string path = (dir / "round.exr").string();
  ibl::save_envmap(path, map);
  const ibl::LoadedMap back = ibl::load_envmap(path);
  EXPECT_EQ(back.report.pixel_type, "float");
  ASSERT_EQ(back.map.width(), 32);
  ASSERT_EQ(back.map.height(), 16);
  for (std::size_t i = 0; i < 3 * map.texel_count(); ++i) ASSERT_EQ(back.map.data()[i], map.data()[i]) << i;
  EXPECT_EQ(folder_listing(dir), std::set<std::string>{"round.exr"});
}

TEST(Save, HalfExrWithinHalfPrecision) {
  const fs::path dir = output_folder();
  const ibl::EnvMap map = random_map(32, 16, 1e-3f, 6e4f);
  const std::string path = (dir / "half.exr").string();
  ibl::SaveOptions opt;
  opt.pixel_type = ibl::PixelType::kHalf;
  ibl::save_envmap(path, map, opt);
  const ibl::LoadedMap back = ibl::load_envmap(path);
  EXPECT_EQ(back.report.pixel_type, "half");
  for (std::size_t i = 0; i < 3 * map.texel_count(); ++i) {
    const float v = map.data()[i];
    // Round to nearest with an 11-bit significand: relative error at most 2^-11.
    ASSERT_NEAR(back.map.data()[i], v, v * std::ldexp(1.0, -11) * 1.0001) << i;
  }
}

TEST(Save, HalfKeepsTheLargestHalfValue) {
  const fs::path dir = output_folder();
  ibl::EnvMap map(4, 2);
  map.set(1, 1, ibl::Rgb(65504.0f, 1.0f, 0.0f));
  ibl::SaveOptions opt;
  opt.pixel_type = ibl::PixelType::kHalf;
  const std::string path = (dir / "max.exr").string();
  ibl::save_envmap(path, map, opt);
  EXPECT_EQ(ibl::load_envmap(path).map.at(1, 1), ibl::Rgb(65504.0f, 1.0f, 0.0f));
}

TEST(Save, HalfRefusesValuesBeyondItsRange) {
  const fs::path dir = output_folder();
  ibl::EnvMap map(4, 2);
  map.set(2, 0, ibl::Rgb(1.0f, 65505.0f, 1.0f));
  ibl::SaveOptions opt;
  opt.pixel_type = ibl::PixelType::kHalf;
  const std::string path = (dir / "big.exr").string();
  try {
    ibl::save_envmap(path, map, opt);
    ADD_FAILURE() << "saved a value above 65504 as half";
  } catch (const ibl::Error& e) {
    EXPECT_EQ(e.code(), ibl::ErrorCode::kInvalidArgument) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_TRUE(folder_listing(dir).empty());
  // As float the same map is fine.
  EXPECT_NO_THROW(ibl::save_envmap(path, map));
}

TEST(Save, HdrWithinRgbePrecision) {
  const fs::path dir = output_folder();
  const ibl::EnvMap map = random_map(32, 16, 1e-3f, 1e5f);
  const std::string path = (dir / "round.hdr").string();
  ibl::save_envmap(path, map);
  const ibl::LoadedMap back = ibl::load_envmap(path);
  EXPECT_EQ(back.report.format, "hdr");
  ASSERT_EQ(back.map.width(), 32);
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 32; ++x) {
      const ibl::Rgb a = map.at(x, y);
      const ibl::Rgb b = back.map.at(x, y);
      // RGBE shares one exponent and 8-bit mantissas: each channel is within ~1% of the
      // texel's largest one (OpenImageIO truncates when encoding, so errors reach -0.78%).
      const float peak = std::max({a.x, a.y, a.z});
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(b[c], a[c], 0.01 * peak) << x << "," << y << "," << c;
    }
  EXPECT_EQ(folder_listing(dir), std::set<std::string>{"round.hdr"});
}

TEST(Save, RefusesToReplaceAnExistingFile) {
  const fs::path dir = output_folder();
  const fs::path path = dir / "keep.exr";
  {
    std::ofstream old(path, std::ios::binary);
    old << "the old file's bytes";
  }
  const std::string before = file_bytes(path);
  try {
    ibl::save_envmap(path.string(), random_map(8, 4, 0.1f, 10.0f));
    ADD_FAILURE() << "replaced an existing file";
  } catch (const ibl::Error& e) {
    EXPECT_EQ(e.code(), ibl::ErrorCode::kFileExists) << e.what();
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
  EXPECT_EQ(file_bytes(path), before);
  EXPECT_EQ(folder_listing(dir), std::set<std::string>{"keep.exr"});
}

TEST(Save, ReplacesWhenAsked) {
  const fs::path dir = output_folder();
  const fs::path path = dir / "new.exr";
  ibl::save_envmap(path.string(), random_map(8, 4, 0.1f, 10.0f));
  const ibl::EnvMap second = random_map(16, 8, 1.0f, 2.0f);
  ibl::SaveOptions opt;
  opt.overwrite = true;
  ibl::save_envmap(path.string(), second, opt);
  const ibl::LoadedMap back = ibl::load_envmap(path.string());
  ASSERT_EQ(back.map.width(), 16);
  for (std::size_t i = 0; i < 3 * second.texel_count(); ++i) ASSERT_EQ(back.map.data()[i], second.data()[i]);
  EXPECT_EQ(folder_listing(dir), std::set<std::string>{"new.exr"});
}

TEST(Save, FailureAfterWritingLeavesNoTemporaryFile) {
  const fs::path dir = output_folder();
  // The destination is a folder: the pixels are written to the temporary file, then
  // moving it into place fails.
  const fs::path path = dir / "folder.exr";
  fs::create_directory(path);
  ibl::SaveOptions opt;
  opt.overwrite = true;
  try {
    ibl::save_envmap(path.string(), random_map(8, 4, 0.1f, 10.0f), opt);
    ADD_FAILURE() << "saved over a folder";
  } catch (const ibl::Error& e) {
    EXPECT_EQ(e.code(), ibl::ErrorCode::kWriteFailed) << e.what();
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
  EXPECT_EQ(folder_listing(dir), std::set<std::string>{"folder.exr"});
  EXPECT_TRUE(fs::is_empty(path));
}

TEST(Save, MissingFolder) {
  const fs::path dir = output_folder();
  const std::string path = (dir / "no" / "such" / "folder" / "map.exr").string();
  try {
    ibl::save_envmap(path, random_map(8, 4, 0.1f, 10.0f));
    ADD_FAILURE() << "saved into a missing folder";
  } catch (const ibl::Error& e) {
    EXPECT_EQ(e.code(), ibl::ErrorCode::kWriteFailed) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_TRUE(folder_listing(dir).empty());
}

TEST(Save, UnsupportedExtension) {
  const fs::path dir = output_folder();
  for (const char* name : {"map.png", "map.tif", "map", "map.exr.txt"}) {
    const std::string path = (dir / name).string();
    try {
      ibl::save_envmap(path, random_map(8, 4, 0.1f, 10.0f));
      ADD_FAILURE() << "saved " << name;
    } catch (const ibl::Error& e) {
      EXPECT_EQ(e.code(), ibl::ErrorCode::kInvalidArgument) << e.what();
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
  EXPECT_TRUE(folder_listing(dir).empty());
}

TEST(Save, UppercaseExtensionIsAccepted) {
  const fs::path dir = output_folder();
  ibl::save_envmap((dir / "MAP.EXR").string(), random_map(8, 4, 0.1f, 10.0f));
  EXPECT_EQ(folder_listing(dir), std::set<std::string>{"MAP.EXR"});
}

TEST(Save, NonFiniteAndEmptyMapsAreRefused) {
  const fs::path dir = output_folder();
  ibl::EnvMap map(4, 2);
  map.set(0, 0, ibl::Rgb(std::numeric_limits<float>::quiet_NaN(), 0.0f, 0.0f));
  try {
    ibl::save_envmap((dir / "nan.exr").string(), map);
    ADD_FAILURE() << "saved a NaN";
  } catch (const ibl::Error& e) {
    EXPECT_EQ(e.code(), ibl::ErrorCode::kNonFinite) << e.what();
  }
  try {
    ibl::save_envmap((dir / "empty.exr").string(), ibl::EnvMap());
    ADD_FAILURE() << "saved an empty map";
  } catch (const ibl::Error& e) {
    EXPECT_EQ(e.code(), ibl::ErrorCode::kInvalidArgument) << e.what();
  }
  EXPECT_TRUE(folder_listing(dir).empty());
}

TEST(Save, SavedFileLoadsWithItsConvention) {
  const fs::path dir = output_folder();
  const std::string path = (dir / "conv.exr").string();
  ibl::save_envmap(path, random_map(8, 4, 0.1f, 10.0f));
  const ibl::LoadedMap back = ibl::load_envmap(path);
  EXPECT_EQ(back.map.convention(), ibl::Convention::kBlender);
  EXPECT_TRUE(back.report.warnings.empty());
}

}  // namespace

// An EXR header's data window over the pixel budget is refused by the header walk
// (exr_precheck.h), before OpenEXR opens the file and sizes its line buffers from it (found
// by fuzzing: 893 bytes declaring 117440528 x 1 reserved 1.4 GB, which AddressSanitizer
// then fills on free: 2.5-36 s). The message says it is the
// header's claim, which only the walk knows.
TEST(LoadCorpus, ExrDataWindowOverTheBudgetRefusedBeforeOpening) {
  const std::string path = (fs::path(IBL_TEST_DATA_DIR) / ".." / "fuzz" / "regressions" / "load_image" /
                            "exr_data_window_117440528x1.exr").string();
  ibl::LoadOptions small;
  small.max_pixels = std::int64_t{1} << 20;
  try {
    ibl::load_envmap(path, small);
    ADD_FAILURE() << "loaded";
  } catch (const ibl::Error& e) {
    EXPECT_EQ(e.code(), ibl::ErrorCode::kTooLarge) << e.what();
    EXPECT_NE(std::string(e.what()).find("its header declares 117440528x1, over the pixel budget"),
              std::string::npos) << e.what();
  }
  // Within a larger budget the header passes the walk; the reader then finds that the
  // file cannot hold the uncompressed pixels its header declares (io/exr_file.cpp) and
  // refuses it before anything is allocated: an ibl::Error naming the file, under
  // AddressSanitizer too (whose allocator used to abort on OpenEXR's 360 GB request).
  ibl::LoadOptions big;
  big.max_pixels = std::int64_t{1} << 28;
  big.any_aspect = true;
  try {
    ibl::load_envmap(path, big);
    ADD_FAILURE() << "loaded";
  } catch (const ibl::Error& e) {
    EXPECT_EQ(e.code(), ibl::ErrorCode::kTruncated) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("uncompressed pixels take"), std::string::npos) << e.what();
  }
}

// EXR is read by OpenEXR itself (io/exr_file.h); files written by another writer,
// OpenImageIO's, in the layouts the corpus lacks, load as OpenImageIO's reader loaded them.
namespace {

void write_with_oiio(const std::string& path, OIIO::ImageSpec spec, OIIO::TypeDesc type, const void* px) {
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out && out->open(path, spec)) << OIIO::geterror();
  ASSERT_TRUE(out->write_image(type, px)) << out->geterror();
  ASSERT_TRUE(out->close()) << out->geterror();
}

std::vector<float> base_pixels() {
  std::vector<float> px(static_cast<std::size_t>(kW) * kH * 3);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      for (int c = 0; c < 3; ++c) px[(static_cast<std::size_t>(y) * kW + x) * 3 + c] = base_value(x, y, c);
  return px;
}

}  // namespace

TEST(LoadExr, TiledZipWithAnOffsetDataWindow) {
  const fs::path dir = output_folder();
  const std::string path = (dir / "tiled.exr").string();
  OIIO::ImageSpec spec(kW, kH, 3, OIIO::TypeDesc::FLOAT);
  spec.x = 5;
  spec.y = -3;
  spec.tile_width = 8;
  spec.tile_height = 4;
  spec.attribute("compression", "zip");
  const std::vector<float> px = base_pixels();
  write_with_oiio(path, spec, OIIO::TypeDesc::FLOAT, px.data());
  const ibl::LoadedMap m = ibl::load_envmap(path);
  EXPECT_EQ(m.report.format, "openexr");
  EXPECT_EQ(m.report.pixel_type, "float");
  expect_base_values(m.map, kW, kH);
}

TEST(LoadExr, UintChannelsAreReadAsTheirValuesNotDecoded) {
  // EXR holds scene-linear data whatever its channel type: uint is not sRGB-decoded.
  const fs::path dir = output_folder();
  const std::string path = (dir / "uint.exr").string();
  std::vector<std::uint32_t> px(static_cast<std::size_t>(kW) * kH * 3);
  for (std::size_t i = 0; i < px.size(); ++i) px[i] = static_cast<std::uint32_t>(i * 977u);
  write_with_oiio(path, OIIO::ImageSpec(kW, kH, 3, OIIO::TypeDesc::UINT32), OIIO::TypeDesc::UINT32, px.data());
  const ibl::LoadedMap m = ibl::load_envmap(path);
  EXPECT_EQ(m.report.pixel_type, "uint");
  EXPECT_FALSE(m.report.srgb_decoded);
  for (std::size_t i = 0; i < px.size(); ++i) ASSERT_EQ(m.map.data()[i], static_cast<float>(px[i])) << i;
}

TEST(LoadExr, CompressedFileCutShortIsTruncated) {
  // PIZ blocks past the cut are missing from the offset table or end early: either way
  // kTruncated, never zeros read as if they were the map.
  const fs::path dir = output_folder();
  const std::string whole = (dir / "whole.exr").string();
  ibl::save_envmap(whole, random_map(64, 32, 0.1f, 10.0f));
  const std::string bytes = file_bytes(whole);
  for (const double keep : {0.5, 0.9, 0.99}) {
    const std::string cut = (dir / ("cut" + std::to_string(static_cast<int>(keep * 100)) + ".exr")).string();
    std::ofstream(cut, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(static_cast<double>(bytes.size()) * keep));
    expect_load_error(cut, ibl::ErrorCode::kTruncated);
  }
}

TEST(LoadExr, LayeredChannelsComeInOpenImageIOsOrder) {
  // OpenEXR stores channel names sorted (B before G before R); layers are read R, G, B,
  // A first, the first alpha dropped: Blender's multilayer "ViewLayer.Combined.*" gives its
  // colour, not its alpha as red.
  const fs::path dir = output_folder();
  const std::vector<float> rgb = base_pixels();
  {
    const std::string path = (dir / "layer.exr").string();
    OIIO::ImageSpec spec(kW, kH, 3, OIIO::TypeDesc::FLOAT);
    spec.channelnames = {"diffuse.R", "diffuse.G", "diffuse.B"};
    write_with_oiio(path, spec, OIIO::TypeDesc::FLOAT, rgb.data());
    expect_base_values(ibl::load_envmap(path).map, kW, kH);
  }
  {
    const std::string path = (dir / "blender.exr").string();
    OIIO::ImageSpec spec(kW, kH, 5, OIIO::TypeDesc::FLOAT);
    spec.channelnames = {"ViewLayer.Combined.R", "ViewLayer.Combined.G", "ViewLayer.Combined.B",
                         "ViewLayer.Combined.A", "ViewLayer.Depth.Z"};
    spec.alpha_channel = 3;
    std::vector<float> px(static_cast<std::size_t>(kW) * kH * 5);
    for (std::size_t i = 0; i < static_cast<std::size_t>(kW) * kH; ++i) {
      for (int c = 0; c < 3; ++c) px[i * 5 + c] = rgb[i * 3 + c];
      px[i * 5 + 3] = 0.5f;
      px[i * 5 + 4] = -7.0f;
    }
    write_with_oiio(path, spec, OIIO::TypeDesc::FLOAT, px.data());
    const ibl::LoadedMap m = ibl::load_envmap(path);
    expect_base_values(m.map, kW, kH);
    EXPECT_EQ(m.report.negative_count, 0);  // the depth's -7 is not read
  }
}

TEST(LoadExr, SubsampledColourChannelIsRefusedAsNotAnImage) {
  // Written by OpenEXR itself (OpenImageIO writes no subsampled channels): R sampled every
  // second pixel both ways, G and B full.
  const fs::path dir = output_folder();
  const std::string path = (dir / "sub.exr").string();
  Imf::Header header(kW, kH);
  header.channels().insert("R", Imf::Channel(Imf::FLOAT, 2, 2));
  header.channels().insert("G", Imf::Channel(Imf::FLOAT));
  header.channels().insert("B", Imf::Channel(Imf::FLOAT));
  std::vector<float> full(static_cast<std::size_t>(kW) * kH, 1.0f), half_res(static_cast<std::size_t>(kW / 2) * (kH / 2), 1.0f);
  Imf::FrameBuffer fb;
  fb.insert("R", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(half_res.data()), sizeof(float), sizeof(float) * (kW / 2), 2, 2));
  fb.insert("G", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(full.data()), sizeof(float), sizeof(float) * kW));
  fb.insert("B", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(full.data()), sizeof(float), sizeof(float) * kW));
  {
    Imf::OutputFile out(path.c_str(), header);
    out.setFrameBuffer(fb);
    out.writePixels(kH);
  }
  expect_load_error(path, ibl::ErrorCode::kNotAnImage);
  try {
    ibl::load_envmap(path);
  } catch (const ibl::Error& e) {
    EXPECT_NE(std::string(e.what()).find("channel 'R' is subsampled"), std::string::npos) << e.what();
  }
}
