// The PNG encoder (io/png_file.h) against an independent decoder, OpenImageIO's (libpng): every
// byte comes back, on pictures that make each of the five row filters win somewhere.
#include "io/png_file.h"

#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "ibl/image_io.h"

namespace fs = std::filesystem;

namespace {

fs::path output_folder() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::path(IBL_TEST_OUTPUT_DIR) / "png_file" / info->name();
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Noise (None wins), horizontal ramps (Sub), vertical ramps (Up), smooth 2D gradients
// (Average, Paeth), in bands; odd sizes so no row is a multiple of anything.
std::vector<std::uint8_t> picture(int w, int h) {
  std::mt19937 rng(7);
  std::vector<std::uint8_t> px(3 * static_cast<std::size_t>(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) {
        int v = 0;
        switch ((y / 7) % 4) {
          case 0: v = static_cast<int>(rng() & 255u); break;
          case 1: v = 3 * x + c; break;
          case 2: v = 5 * y + 40 * c; break;
          default: v = x * y / 3 + 17 * c; break;
        }
        px[(static_cast<std::size_t>(y) * w + x) * 3 + c] = static_cast<std::uint8_t>(v);
      }
  return px;
}

std::vector<std::uint8_t> decode(const std::string& path, int* w, int* h) {
  auto in = OIIO::ImageInput::open(path);
  EXPECT_TRUE(in) << OIIO::geterror();
  if (!in) return {};
  const OIIO::ImageSpec& spec = in->spec();
  *w = spec.width;
  *h = spec.height;
  EXPECT_EQ(spec.nchannels, 3);
  EXPECT_EQ(spec.format, OIIO::TypeDesc::UINT8);
  std::vector<std::uint8_t> px(static_cast<std::size_t>(spec.width) * spec.height * spec.nchannels);
  EXPECT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, px.data())) << in->geterror();
  EXPECT_EQ(spec.get_string_attribute("oiio:ColorSpace"), "sRGB");  // from the sRGB chunk
  return px;
}

TEST(PngFile, EveryByteComesBackThroughLibpng) {
  const fs::path dir = output_folder();
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{1, 1}, {2, 1}, {37, 29}, {320, 180}}) {
    const std::vector<std::uint8_t> px = picture(w, h);
    const std::string path = (dir / ("p" + std::to_string(w) + "x" + std::to_string(h) + ".png")).string();
    ibl::save_png(path, w, h, px);
    int rw = 0, rh = 0;
    const std::vector<std::uint8_t> back = decode(path, &rw, &rh);
    ASSERT_EQ(rw, w);
    ASSERT_EQ(rh, h);
    ASSERT_EQ(back, px) << w << "x" << h;
  }
}

TEST(PngFile, LongStreamsAreSplitIntoIdatChunksThatDecodeAsOne) {
  // Noise does not compress: 800 x 600 x 3 bytes make a stream over the 1 MiB piece.
  const int w = 800, h = 600;
  std::mt19937 rng(3);
  std::vector<std::uint8_t> px(3 * static_cast<std::size_t>(w) * h);
  for (auto& b : px) b = static_cast<std::uint8_t>(rng() & 255u);
  const std::vector<std::uint8_t> bytes = ibl::encode_png(w, h, px.data());
  int idat = 0;
  for (std::size_t i = 0; i + 4 <= bytes.size(); ++i) idat += bytes[i] == 'I' && bytes[i + 1] == 'D' && bytes[i + 2] == 'A' && bytes[i + 3] == 'T';
  EXPECT_GE(idat, 2);
  const fs::path dir = output_folder();
  const std::string path = (dir / "noise.png").string();
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  int rw = 0, rh = 0;
  EXPECT_EQ(decode(path, &rw, &rh), px);
}

TEST(PngFile, FilteringCompressesRampsFarBelowTheirRawSize) {
  // A smooth gradient: Sub/Up/Paeth leave near-constant bytes, which deflate shrinks; with
  // only filter None it would stay a large fraction of the raw 172800 bytes.
  const int w = 320, h = 180;
  std::vector<std::uint8_t> px(3 * static_cast<std::size_t>(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c) px[(static_cast<std::size_t>(y) * w + x) * 3 + c] = static_cast<std::uint8_t>(x * 7 / 9 + y * 5 / 7 + c);
  const std::vector<std::uint8_t> bytes = ibl::encode_png(w, h, px.data());
  EXPECT_LT(bytes.size(), px.size() / 40) << bytes.size();
}

}  // namespace
