// The PNG pre-check (png_precheck.h): the checks libpng 1.6 makes fatal on read (png_error
// or png_chunk_error, as opposed to warnings and benign errors), in the order it reads.
#include "png_precheck.h"

#include <zlib.h>

#include <algorithm>
#include <cstring>
#include <new>
#include <fstream>
#include <limits>
#include <vector>

#include "ibl/error.h"

namespace ibl {

namespace {

using ibl::Error;
using ibl::ErrorCode;

constexpr unsigned char kSignature[8] = {137, 80, 78, 71, 13, 10, 26, 10};
// libpng's default user limits (pnglibconf.h PNG_USER_WIDTH_MAX, PNG_USER_HEIGHT_MAX);
// beyond them png_check_IHDR() fails.
constexpr std::uint32_t kMaxDimension = 1000000;
constexpr std::uint32_t kMaxChunkLength = 0x7fffffffu;  // PNG_UINT_31_MAX
constexpr size_t kBlock = size_t{1} << 16;

std::uint32_t be32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
}

bool is_letter(unsigned char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); }

// The rows libpng reads: one run for a plain image, seven (Adam7 passes, the empty ones
// left out) for an interlaced one. Each row is a filter-type byte and `bytes` of pixels.
struct RowRun {
  std::uint64_t rows;
  std::uint64_t bytes;
};

std::vector<RowRun> row_runs(std::uint32_t width, std::uint32_t height, int bits_per_pixel, bool interlaced) {
  const auto row_bytes = [&](std::uint64_t w) { return (w * static_cast<std::uint64_t>(bits_per_pixel) + 7) / 8; };
  std::vector<RowRun> runs;
  if (!interlaced) {
    runs.push_back({height, row_bytes(width)});
    return runs;
  }
  // Adam7: column start, row start, column step, row step of each pass (PNG spec 8.2).
  static const int kPass[7][4] = {{0, 0, 8, 8}, {4, 0, 8, 8}, {0, 4, 4, 8}, {2, 0, 4, 4},
                                  {0, 2, 2, 4}, {1, 0, 2, 2}, {0, 1, 1, 2}};
  for (const auto& p : kPass) {
    const std::uint64_t w = width > static_cast<std::uint32_t>(p[0]) ? (width - p[0] + p[2] - 1) / p[2] : 0;
    const std::uint64_t h = height > static_cast<std::uint32_t>(p[1]) ? (height - p[1] + p[3] - 1) / p[3] : 0;
    if (w > 0 && h > 0) runs.push_back({h, row_bytes(w)});
  }
  return runs;
}

class PngCheck {
 public:
  PngCheck(const std::string& path, std::int64_t max_pixels)
      : path_(path), max_pixels_(max_pixels) {}
  ~PngCheck() {
    if (zlib_open_) inflateEnd(&z_);
  }
  PngCheck(const PngCheck&) = delete;
  PngCheck& operator=(const PngCheck&) = delete;

  void run(std::ifstream& in) {
    for (;;) {
      unsigned char head[8];
      if (!read_exact(in, head, sizeof head)) {
        refuse(ErrorCode::kTruncated, !have_idat_ ? "the file ends before any image data (IDAT)"
                                      : !complete_ ? "the file ends before the image data is complete"
                                      : !stream_ended_ ? "the file ends before the compressed image data does"
                                                       : "the file ends without an IEND chunk");
      }
      const std::uint32_t length = be32(head);
      if (length > kMaxChunkLength) refuse(ErrorCode::kNotAnImage, "a chunk length is over 2^31 - 1");
      for (int i = 4; i < 8; ++i) {
        if (!is_letter(head[i])) refuse(ErrorCode::kNotAnImage, "a chunk type is not four letters");
      }
      const std::string name(reinterpret_cast<const char*>(head + 4), 4);
      const bool critical = head[4] >= 'A' && head[4] <= 'Z';
      const bool idat = name == "IDAT";
      if (!have_ihdr_ && name != "IHDR") refuse(ErrorCode::kNotAnImage, "the first chunk is " + name + ", not IHDR");
      if (have_idat_ && !stream_ended_ && !idat) {
        // The IDAT run ended with the rows still short (libpng's "Not enough image data"), or
        // with the rows there but not the end of the zlib stream, which libpng then looks for
        // in the chunks that follow and fails on.
        refuse(ErrorCode::kTruncated, !complete_ ? "the image data (IDAT) ends before the image is complete"
                                                 : "the compressed image data does not end in the IDAT chunks");
      }
      if (idat) start_idat();
      if (name == "IHDR" && have_ihdr_) refuse(ErrorCode::kNotAnImage, "a second IHDR chunk");
      // IHDR and PLTE are read whole to check them; every other chunk is streamed for its
      // CRC (and for IDAT, its data inflated).
      std::vector<unsigned char> body;
      if (name == "IHDR" || name == "PLTE") body.reserve(length);
      uLong crc = crc32(0L, head + 4, 4);
      std::uint32_t left = length;
      unsigned char* const block = in_block_.data();
      while (left > 0) {
        const size_t n = left < kBlock ? left : kBlock;
        if (!read_exact(in, block, n)) refuse(ErrorCode::kTruncated, "the " + name + " chunk is cut short by the end of the file");
        crc = crc32(crc, block, static_cast<uInt>(n));
        if (name == "IHDR" || name == "PLTE") body.insert(body.end(), block, block + n);
        if (idat && !stream_ended_) inflate_block(block, n);
        left -= static_cast<std::uint32_t>(n);
      }
      unsigned char stored[4];
      if (!read_exact(in, stored, sizeof stored)) refuse(ErrorCode::kTruncated, "the " + name + " chunk is cut short by the end of the file");
      // A bad CRC on an ancillary chunk is only a warning in libpng; on a critical one, fatal.
      if (critical && be32(stored) != crc) refuse(ErrorCode::kTruncated, name + ": CRC error");
      if (name == "IHDR") {
        if (!check_ihdr(body)) return;  // over the pixel budget: the loader's refusal
      } else if (name == "PLTE") {
        check_plte(body);
      } else if (name == "IEND") {
        if (!have_idat_) refuse(ErrorCode::kNotAnImage, "IEND comes before any image data");
        return;  // libpng reads nothing after IEND
      } else if (critical && !idat) {
        refuse(ErrorCode::kNotAnImage, name + ": an unknown critical chunk");
      }
      // OpenImageIO 2.4 reads an interlaced PNG whole and then calls png_read_end(), which
      // reads every chunk up to IEND under the same rules, fatal errors included; a
      // progressive one it reads row by row and stops at the last. The chunks after the image
      // data are held to those rules either way: a file that breaks them is corrupt, and
      // this does not depend on how a version of OpenImageIO reads.
    }
  }

 private:
  [[noreturn]] void refuse(ErrorCode code, const std::string& why) const {
    throw Error(code, "'" + path_ + "': a damaged PNG file (" + why +
                          "); refused before decoding it, since libpng prints such errors to stderr");
  }

  static bool read_exact(std::ifstream& in, unsigned char* out, size_t n) {
    in.read(reinterpret_cast<char*>(out), static_cast<std::streamsize>(n));
    return static_cast<size_t>(in.gcount()) == n;
  }

  // png_check_IHDR(). Returns false for an image over the pixel budget: the loader then
  // refuses it by its budget before any pixel data is read, so neither is this.
  bool check_ihdr(const std::vector<unsigned char>& b) {
    have_ihdr_ = true;
    if (b.size() != 13) refuse(ErrorCode::kNotAnImage, "IHDR is not 13 bytes long");
    width_ = be32(&b[0]);
    height_ = be32(&b[4]);
    const int depth = b[8];
    colour_ = b[9];
    const int compression = b[10];
    const int filter = b[11];
    const int interlace = b[12];
    if (width_ == 0 || height_ == 0) {
      throw Error(ErrorCode::kBadSize, "'" + path_ + "': image has zero size (" +
                                           std::to_string(width_) + "x" + std::to_string(height_) + ")");
    }
    if (width_ > kMaxDimension || height_ > kMaxDimension) {
      refuse(ErrorCode::kNotAnImage, std::to_string(width_) + "x" + std::to_string(height_) +
                                         " is over libpng's limit of 1000000 on either side");
    }
    int channels = 0;
    bool depth_ok = false;
    switch (colour_) {
      case 0: channels = 1; depth_ok = depth == 1 || depth == 2 || depth == 4 || depth == 8 || depth == 16; break;
      case 2: channels = 3; depth_ok = depth == 8 || depth == 16; break;
      case 3: channels = 1; depth_ok = depth == 1 || depth == 2 || depth == 4 || depth == 8; break;
      case 4: channels = 2; depth_ok = depth == 8 || depth == 16; break;
      case 6: channels = 4; depth_ok = depth == 8 || depth == 16; break;
      default: refuse(ErrorCode::kNotAnImage, "IHDR colour type " + std::to_string(colour_) + " does not exist");
    }
    if (!depth_ok) {
      refuse(ErrorCode::kNotAnImage, "IHDR bit depth " + std::to_string(depth) + " is invalid for colour type " +
                                         std::to_string(colour_));
    }
    if (compression != 0) refuse(ErrorCode::kNotAnImage, "IHDR compression method is not 0");
    if (filter != 0) refuse(ErrorCode::kNotAnImage, "IHDR filter method is not 0");
    if (interlace > 1) refuse(ErrorCode::kNotAnImage, "IHDR interlace method is not 0 or 1");
    if (std::int64_t{width_} * height_ > max_pixels_) return false;
    runs_ = row_runs(width_, height_, channels * depth, interlace == 1);
    return true;
  }

  // png_handle_PLTE(): fatal only for a palette image (elsewhere PLTE is a suggestion).
  void check_plte(const std::vector<unsigned char>& b) {
    if (colour_ == 3 && have_plte_) refuse(ErrorCode::kNotAnImage, "a second PLTE chunk");
    have_plte_ = true;
    if (colour_ == 3 && (b.empty() || b.size() % 3 != 0 || b.size() > 3 * 256)) {
      refuse(ErrorCode::kNotAnImage, "PLTE of " + std::to_string(b.size()) + " bytes is not 1 to 256 colours");
    }
  }

  void start_idat() {
    if (have_idat_) return;
    have_idat_ = true;
    if (colour_ == 3 && !have_plte_) refuse(ErrorCode::kNotAnImage, "a palette image without PLTE before IDAT");
    std::memset(&z_, 0, sizeof z_);
    if (inflateInit(&z_) != Z_OK) throw std::bad_alloc();
    zlib_open_ = true;
    run_ = 0;
    row_ = 0;
    at_ = 0;
    complete_ = runs_.empty();
  }

  // Inflates one block of IDAT data, checking each row's filter byte, until the image's rows
  // are all there and then on to the end of the zlib stream, which libpng reads too (once the
  // rows are complete, extra data only makes it warn).
  void inflate_block(const unsigned char* data, size_t n) {
    unsigned char* const out = out_block_.data();
    z_.next_in = const_cast<Bytef*>(data);
    z_.avail_in = static_cast<uInt>(n);
    while (!stream_ended_ && z_.avail_in > 0) {
      const std::uint64_t want = complete_ ? kBlock : remaining_in_row();
      z_.next_out = out;
      z_.avail_out = static_cast<uInt>(want < kBlock ? want : kBlock);
      const uInt before = z_.avail_in;
      const int r = inflate(&z_, Z_NO_FLUSH);
      const size_t got = static_cast<size_t>(z_.next_out - out);
      consume(out, got);
      if (r == Z_STREAM_END && !complete_) {
        refuse(ErrorCode::kTruncated, "the compressed image data ends before the image is complete");
      }
      if (r != Z_OK && r != Z_STREAM_END && r != Z_BUF_ERROR) {
        refuse(ErrorCode::kTruncated, std::string("IDAT: ") + (z_.msg != nullptr ? z_.msg : "corrupt compressed data"));
      }
      if (r == Z_STREAM_END) {
        stream_ended_ = true;
        break;
      }
      // No output and no input taken: zlib cannot go on with this block (a guard against
      // spinning; with room on both sides zlib always moves or fails).
      if (got == 0 && z_.avail_in == before) break;
    }
  }

  // Bytes left in the current row, its filter byte included.
  std::uint64_t remaining_in_row() const { return runs_[run_].bytes + 1 - at_; }

  void consume(const unsigned char* p, size_t n) {
    while (n > 0 && !complete_) {
      if (at_ == 0 && p[0] > 4) refuse(ErrorCode::kTruncated, "bad adaptive filter value " + std::to_string(p[0]));
      const std::uint64_t take = std::min<std::uint64_t>(n, remaining_in_row());
      at_ += take;
      p += take;
      n -= static_cast<size_t>(take);
      if (at_ == runs_[run_].bytes + 1) {
        at_ = 0;
        if (++row_ == runs_[run_].rows) {
          row_ = 0;
          if (++run_ == runs_.size()) complete_ = true;
        }
      }
    }
  }

  const std::string& path_;
  std::int64_t max_pixels_;
  bool have_ihdr_ = false;
  bool have_plte_ = false;
  bool have_idat_ = false;
  bool complete_ = false;       // every row of the image inflated
  bool stream_ended_ = false;   // and the zlib stream's end
  std::uint32_t width_ = 0;
  std::uint32_t height_ = 0;
  int colour_ = -1;
  std::vector<RowRun> runs_;
  size_t run_ = 0;
  std::uint64_t row_ = 0;
  std::uint64_t at_ = 0;
  // On the heap: a host's worker thread may have a small stack.
  std::vector<unsigned char> in_block_ = std::vector<unsigned char>(kBlock);
  std::vector<unsigned char> out_block_ = std::vector<unsigned char>(kBlock);
  z_stream z_{};
  bool zlib_open_ = false;
};

}  // namespace

void precheck_png(const std::string& path, std::int64_t max_pixels) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return;  // the loader says why it cannot be opened
  unsigned char sig[8];
  in.read(reinterpret_cast<char*>(sig), sizeof sig);
  if (in.gcount() != static_cast<std::streamsize>(sizeof sig) || std::memcmp(sig, kSignature, sizeof sig) != 0) {
    return;  // not a PNG: OpenImageIO's PNG reader turns it down by the same signature test
  }
  PngCheck check(path, max_pixels);
  check.run(in);
}

}  // namespace ibl
