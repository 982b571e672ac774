#include "ibl/memory_budget.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>

#include "ibl/limits.h"

namespace ibl {
namespace {

// A number from a one-line file ("max" or unreadable: -1).
std::int64_t read_number(const char* path) {
  std::ifstream f(path);
  std::string text;
  if (!(f >> text) || text == "max") return -1;
  try {
    std::size_t used = 0;
    const long long v = std::stoll(text, &used);
    return used == text.size() && v >= 0 ? static_cast<std::int64_t>(v) : -1;
  } catch (...) {
    return -1;
  }
}

std::int64_t mem_available() {
  std::ifstream f("/proc/meminfo");
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind("MemAvailable:", 0) != 0) continue;
    std::istringstream in(line.substr(13));
    long long kib = -1;
    if (in >> kib && kib >= 0) return static_cast<std::int64_t>(kib) * 1024;
  }
  return -1;
}

// Room under the cgroup's limit: v2 at the unified root of this process's namespace, else v1.
std::int64_t cgroup_room() {
  const std::int64_t v2_max = read_number("/sys/fs/cgroup/memory.max");
  if (v2_max >= 0) {
    const std::int64_t used = read_number("/sys/fs/cgroup/memory.current");
    return std::max<std::int64_t>(0, v2_max - std::max<std::int64_t>(0, used));
  }
  const std::int64_t v1_max = read_number("/sys/fs/cgroup/memory/memory.limit_in_bytes");
  // v1 reports "no limit" as a huge number (PAGE_COUNTER_MAX pages).
  if (v1_max >= 0 && v1_max < (std::int64_t{1} << 60)) {
    const std::int64_t used = read_number("/sys/fs/cgroup/memory/memory.usage_in_bytes");
    return std::max<std::int64_t>(0, v1_max - std::max<std::int64_t>(0, used));
  }
  return -1;
}

}  // namespace

std::int64_t available_memory_bytes() {
  const std::int64_t a = mem_available();
  const std::int64_t c = cgroup_room();
  if (a < 0) return c;
  if (c < 0) return a;
  return std::min(a, c);
}

std::int64_t memory_pixel_budget(std::int64_t available_bytes) {
  if (available_bytes < 0) return kDefaultMaxPixels;
  const double pixels = std::floor(static_cast<double>(available_bytes) / kPrefilterBytesPerTexel);
  return static_cast<std::int64_t>(std::clamp(pixels, 1048576.0, 4294967296.0));
}

std::string gib_text(double bytes) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.1f GiB", bytes / 1073741824.0);
  return buf;
}

}  // namespace ibl
