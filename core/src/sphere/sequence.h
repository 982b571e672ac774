// Low-discrepancy and stratified 2D point sets in [0, 1)^2.
#pragma once

#include <cstdint>

#include "sphere/rng.h"
#include "ibl/types.h"

namespace ibl {

// Point `index` of the first two dimensions of the Sobol sequence (a (0,2)-sequence in base
// 2: dimension 1 is the van der Corput radical inverse, dimension 2 uses the Pascal-matrix
// generator), Owen-scrambled with a seed by the hash-based nested uniform scramble of
// Burley 2020 ("Practical Hash-based Owen Scrambling", JCGT 9(4)). Every power-of-two
// prefix stays stratified in every elementary interval; different seeds are independent
// randomisations, so estimates are unbiased.
Vec2 sobol_2d(std::uint32_t index, std::uint32_t seed);

// Jittered stratification: cell `index` of an nx x ny grid (row-major), one uniform point in it.
Vec2 stratified_2d(int index, int nx, int ny, Pcg32& rng);

}  // namespace ibl
