#include "png_file.h"

#include <zlib.h>

#include <algorithm>
#include <cstdlib>
#include <new>
#include <string>

#include "ibl/atomic_file.h"
#include "ibl/error.h"

namespace ibl {

namespace {

void put32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<std::uint8_t>(v >> s));
}

// A chunk: length, type, data, and the CRC-32 of type and data (spec section 5.3).
void chunk(std::vector<std::uint8_t>& out, const char type[4], const std::uint8_t* data, std::size_t n) {
  put32(out, static_cast<std::uint32_t>(n));
  const std::size_t start = out.size();
  out.insert(out.end(), type, type + 4);
  if (n > 0) out.insert(out.end(), data, data + n);
  uLong crc = crc32(0L, Z_NULL, 0);
  crc = crc32_z(crc, out.data() + start, out.size() - start);
  put32(out, static_cast<std::uint32_t>(crc));
}

// The Paeth predictor (spec section 9.4).
int paeth(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return a;
  return pb <= pc ? b : c;
}

}  // namespace

std::vector<std::uint8_t> encode_png(int width, int height, const std::uint8_t* rgb) {
  const std::size_t stride = 3 * static_cast<std::size_t>(width);
  // The filtered rows, each led by its filter type byte.
  std::vector<std::uint8_t> filtered((stride + 1) * static_cast<std::size_t>(height));
  std::vector<std::uint8_t> trial[5];
  for (auto& t : trial) t.resize(stride);
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* row = rgb + stride * static_cast<std::size_t>(y);
    const std::uint8_t* up = y > 0 ? row - stride : nullptr;
    long best_sum = -1;
    int best = 0;
    for (int f = 0; f < 5; ++f) {
      long sum = 0;
      for (std::size_t i = 0; i < stride; ++i) {
        const int a = i >= 3 ? row[i - 3] : 0;                 // left
        const int b = up ? up[i] : 0;                          // above
        const int c = (up && i >= 3) ? up[i - 3] : 0;          // above left
        int pred = 0;
        if (f == 1) pred = a;
        if (f == 2) pred = b;
        if (f == 3) pred = (a + b) / 2;
        if (f == 4) pred = paeth(a, b, c);
        const auto v = static_cast<std::uint8_t>(row[i] - pred);
        trial[f][i] = v;
        sum += v < 128 ? v : 256 - v;  // the byte read as signed
      }
      if (best_sum < 0 || sum < best_sum) {
        best_sum = sum;
        best = f;
      }
    }
    std::uint8_t* o = &filtered[(stride + 1) * static_cast<std::size_t>(y)];
    o[0] = static_cast<std::uint8_t>(best);
    std::copy(trial[best].begin(), trial[best].end(), o + 1);
  }
  uLongf zsize = compressBound(static_cast<uLong>(filtered.size()));
  std::vector<std::uint8_t> z(zsize);
  const int zr = compress2(z.data(), &zsize, filtered.data(), static_cast<uLong>(filtered.size()), 6);
  if (zr == Z_MEM_ERROR) throw std::bad_alloc();
  if (zr != Z_OK) throw Error(ErrorCode::kInternal, "zlib could not compress the picture (error " + std::to_string(zr) + ")");
  z.resize(zsize);

  std::vector<std::uint8_t> out = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<std::uint8_t> ihdr;
  put32(ihdr, static_cast<std::uint32_t>(width));
  put32(ihdr, static_cast<std::uint32_t>(height));
  // 8 bits a sample, colour type 2 (RGB), deflate, adaptive filtering, no interlace.
  for (int b : {8, 2, 0, 0, 0}) ihdr.push_back(static_cast<std::uint8_t>(b));
  chunk(out, "IHDR", ihdr.data(), ihdr.size());
  // sRGB, rendering intent 0 (perceptual): the bytes are sRGB-encoded (spec 11.3.3.5).
  const std::uint8_t intent = 0;
  chunk(out, "sRGB", &intent, 1);
  // IDAT in pieces: a chunk's length is at most 2^31 - 1 (spec 5.3), which a large noisy
  // picture's stream passes; decoders join consecutive IDAT chunks (spec 5.6).
  constexpr std::size_t kPiece = std::size_t{1} << 20;
  for (std::size_t at = 0; at < z.size(); at += kPiece) {
    chunk(out, "IDAT", z.data() + at, std::min(kPiece, z.size() - at));
  }
  chunk(out, "IEND", nullptr, 0);
  return out;
}

void write_png_file(AtomicFile& file, int width, int height, const std::uint8_t* rgb) {
  std::vector<std::uint8_t> bytes;
  try {
    bytes = encode_png(width, height, rgb);
  } catch (const std::bad_alloc&) {
    file.fail("not enough memory to encode the picture");
  } catch (const Error& e) {
    file.fail(e.what());
  }
  file.write(bytes.data(), bytes.size());
  file.close_temporary();
}

}  // namespace ibl
