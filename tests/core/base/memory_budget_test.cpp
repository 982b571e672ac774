#include "ibl/memory_budget.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "ibl/limits.h"

namespace ibl {
namespace {

TEST(MemoryBudget, PixelsFromBytes) {
  EXPECT_EQ(memory_pixel_budget(-1), kDefaultMaxPixels);  // unknown: the fixed default
  // 20 bytes a pixel: 2.5 GiB holds a 16k map, 10 GiB a 32k map.
  EXPECT_EQ(memory_pixel_budget(std::int64_t{20} << 27), std::int64_t{1} << 27);
  EXPECT_EQ(memory_pixel_budget(std::int64_t{20} << 29), std::int64_t{1} << 29);
  EXPECT_EQ(memory_pixel_budget((std::int64_t{20} << 27) - 1), (std::int64_t{1} << 27) - 1);
  // Clamped: never below a 1448 x 724 map, never above 2^32.
  EXPECT_EQ(memory_pixel_budget(0), std::int64_t{1} << 20);
  EXPECT_EQ(memory_pixel_budget(std::int64_t{1} << 62), std::int64_t{1} << 32);
}

TEST(MemoryBudget, AvailableIsWithinTheMachinesMemory) {
  // Read MemTotal here, independently of the library's parser.
  std::ifstream f("/proc/meminfo");
  ASSERT_TRUE(f.good()) << "the tests run on Linux";
  std::string key, unit;
  long long total_kib = -1, value = 0;
  while (f >> key >> value >> unit) {
    if (key == "MemTotal:") total_kib = value;
  }
  ASSERT_GT(total_kib, 0);
  const std::int64_t available = available_memory_bytes();
  EXPECT_GT(available, 0);
  EXPECT_LE(available, std::int64_t{total_kib} * 1024);
}

TEST(MemoryBudget, GibText) {
  EXPECT_EQ(gib_text(1.5 * 1073741824.0), "1.5 GiB");
  EXPECT_EQ(gib_text(0), "0.0 GiB");
}

}  // namespace
}  // namespace ibl
