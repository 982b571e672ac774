#include "sphere/sequence.h"

namespace ibl {

namespace {

std::uint32_t reverse_bits(std::uint32_t x) {
  x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  x = ((x >> 4) & 0x0F0F0F0Fu) | ((x & 0x0F0F0F0Fu) << 4);
  x = ((x >> 8) & 0x00FF00FFu) | ((x & 0x00FF00FFu) << 8);
  return (x >> 16) | (x << 16);
}

// Sobol dimension 2: the generator matrix is Pascal's triangle mod 2, whose columns are
// produced by v <- v ^ (v >> 1) starting from the top bit.
std::uint32_t sobol_dim2(std::uint32_t index) {
  std::uint32_t result = 0;
  for (std::uint32_t v = 1u << 31; index != 0; index >>= 1, v ^= v >> 1) {
    if (index & 1u) result ^= v;
  }
  return result;
}

// Burley 2020, listing 3 (after Laine and Karras 2011): a hash that only lets higher bits
// affect lower ones when applied to bit-reversed values, i.e. an Owen scramble.
std::uint32_t laine_karras_permutation(std::uint32_t x, std::uint32_t seed) {
  x += seed;
  x ^= x * 0x6c50b47cu;
  x ^= x * 0xb82f1e52u;
  x ^= x * 0xc7afe638u;
  x ^= x * 0x8d22f6e6u;
  return x;
}

std::uint32_t nested_uniform_scramble(std::uint32_t x, std::uint32_t seed) {
  return reverse_bits(laine_karras_permutation(reverse_bits(x), seed));
}

// A 32-bit integer mixer (the finaliser of MurmurHash3) to derive per-dimension seeds.
std::uint32_t mix(std::uint32_t h) {
  h ^= h >> 16;
  h *= 0x85ebca6bu;
  h ^= h >> 13;
  h *= 0xc2b2ae35u;
  h ^= h >> 16;
  return h;
}

double to_unit(std::uint32_t x) { return x * (1.0 / 4294967296.0); }

}  // namespace

Vec2 sobol_2d(std::uint32_t index, std::uint32_t seed) {
  const std::uint32_t d1 = reverse_bits(index);
  const std::uint32_t d2 = sobol_dim2(index);
  return Vec2(to_unit(nested_uniform_scramble(d1, mix(seed * 2u + 1u))),
              to_unit(nested_uniform_scramble(d2, mix(seed * 2u + 2u))));
}

Vec2 stratified_2d(int index, int nx, int ny, Pcg32& rng) {
  const int ix = index % nx;
  const int iy = (index / nx) % ny;
  return Vec2((ix + rng.next_double()) / nx, (iy + rng.next_double()) / ny);
}

}  // namespace ibl
