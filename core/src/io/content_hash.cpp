#include "ibl/content_hash.h"

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <vector>

#include "ibl/error.h"
#include "ibl/input_file.h"

namespace ibl {

namespace {

constexpr std::uint64_t kFnvOffset = 0xcbf29ce484222325ULL;
constexpr std::uint64_t kFnvPrime = 0x100000001b3ULL;

std::uint64_t fnv1a(std::uint64_t h, const unsigned char* p, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= kFnvPrime;
  }
  return h;
}

std::string hex(std::uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace

std::string file_content_hash(const std::string& path) {
  // Only a regular file: /dev/zero or a FIFO would be hashed for ever or block.
  InputFile in(path, -1, "file to hash");
  std::uint64_t h = kFnvOffset;
  std::vector<unsigned char> buf(1 << 16);
  for (;;) {
    const std::size_t n = in.read(buf.data(), buf.size());
    if (n == 0) break;
    h = fnv1a(h, buf.data(), n);
  }
  return hex(h);
}

std::string map_content_hash(const EnvMap& map) {
  std::uint64_t h = kFnvOffset;
  const int header[3] = {map.width(), map.height(), static_cast<int>(map.convention())};
  h = fnv1a(h, reinterpret_cast<const unsigned char*>(header), sizeof header);
  h = fnv1a(h, reinterpret_cast<const unsigned char*>(map.data()), 3 * map.texel_count() * sizeof(float));
  return hex(h);
}

}  // namespace ibl
