// PCG32 random number generator (O'Neill 2014, "PCG: A Family of Simple Fast Space-Efficient
// Statistically Good Algorithms for Random Number Generation", the XSH-RR 64/32 variant).
#pragma once

#include <cstdint>

namespace ibl {

class Pcg32 {
 public:
  explicit Pcg32(std::uint64_t seed = 0x853c49e6748fea9bULL,
                 std::uint64_t stream = 0xda3e39cb94b95bdbULL);

  std::uint32_t next_u32();
  // Uniform in [0, 1): 24 random bits for float, 53 (two draws) for double, never 1.0.
  float next_float();
  double next_double();
  // Uniform integer in [0, bound) without modulo bias (Lemire-style rejection).
  std::uint32_t next_below(std::uint32_t bound);

 private:
  std::uint64_t state_ = 0;
  std::uint64_t inc_ = 0;
};

}  // namespace ibl
