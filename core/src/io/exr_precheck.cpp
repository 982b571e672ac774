#include "exr_precheck.h"

#include <cstdint>
#include <fstream>

#include "ibl/error.h"

namespace ibl {

namespace {

[[noreturn]] void refuse(const std::string& path, const std::string& why) {
  throw Error(ErrorCode::kNotAnImage, "'" + path + "': not a readable image (a damaged OpenEXR header: " + why + ")");
}

// A null-terminated string of at most 255 bytes (the format allows 31, or 255 with the
// long-names flag); an empty one ends a header. Returns false at the end of the file.
bool read_name(std::ifstream& in, std::string& out) {
  out.clear();
  for (int i = 0; i < 256; ++i) {
    const int c = in.get();
    if (c == std::char_traits<char>::eof()) return false;
    if (c == 0) return true;
    out.push_back(static_cast<char>(c));
  }
  out.push_back('?');  // too long: the caller refuses it
  return true;
}

// A little-endian int32, as OpenEXR stores every integer.
std::int32_t le32(const unsigned char* b) {
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(b[0]) | static_cast<std::uint32_t>(b[1]) << 8 |
                                   static_cast<std::uint32_t>(b[2]) << 16 | static_cast<std::uint32_t>(b[3]) << 24);
}

}  // namespace

void precheck_exr_header(const std::string& path, std::int64_t max_pixels) {
  std::ifstream in(path, std::ios::binary);
  in.seekg(0, std::ios::end);
  const std::int64_t file_size = static_cast<std::int64_t>(in.tellg());
  in.seekg(4);  // past the magic number: the version field, then the header
  unsigned char version[4] = {};
  if (!in.read(reinterpret_cast<char*>(version), 4)) refuse(path, "the header ends early");
  const bool multipart = (version[1] & 0x10) != 0;  // bit 12 of the version field
  // One header, or (multi-part) headers until an empty one.
  for (int part = 0; part < 1 << 16; ++part) {
    int attributes = 0;
    for (;;) {
      std::string name, type;
      if (!read_name(in, name)) refuse(path, "the header ends early");
      if (name.empty()) break;  // the end of this header
      if (name.size() > 255) refuse(path, "an attribute name longer than 255 bytes");
      if (!read_name(in, type) || type.empty() || type.size() > 255) {
        refuse(path, "attribute '" + name + "' has no valid type");
      }
      unsigned char b[4];
      if (!in.read(reinterpret_cast<char*>(b), 4)) refuse(path, "attribute '" + name + "' has no size");
      std::int32_t size = le32(b);
      const std::int64_t left = file_size - static_cast<std::int64_t>(in.tellg());
      if (size < 0 || size > left) {
        refuse(path, "attribute '" + name + "' declares " + std::to_string(size) + " bytes, but " +
                         std::to_string(left) + " are left in the file");
      }
      if (name == "dataWindow" && type == "box2i" && size == 16) {
        // OpenEXR sizes its line buffers from the data window when it opens the file (a
        // 893-byte file declaring 117440528 x 1 reserved 1.4 GB before any pixel was read),
        // so the pixel budget is applied here, before OpenEXR sees the header.
        unsigned char box[16];
        if (!in.read(reinterpret_cast<char*>(box), 16)) refuse(path, "the header ends early");
        std::int64_t v[4];
        for (int k = 0; k < 4; ++k) v[k] = le32(box + 4 * k);
        const std::int64_t w = v[2] - v[0] + 1, h = v[3] - v[1] + 1;  // both < 2^33: no overflow
        if (w > 0 && h > 0 && w * h > max_pixels) {
          throw Error(ErrorCode::kTooLarge, "'" + path + "': its header declares " + std::to_string(w) + "x" +
                                                std::to_string(h) + ", over the pixel budget of " +
                                                std::to_string(max_pixels) + " pixels");
        }
        size = 0;  // read already
      }
      in.seekg(size, std::ios::cur);
      ++attributes;
    }
    if (!multipart) return;
    if (attributes == 0) return;  // the empty header that ends a multi-part file's headers
  }
  refuse(path, "too many parts");
}

}  // namespace ibl
