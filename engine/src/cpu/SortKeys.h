// SPDX-License-Identifier: BSD-3-Clause
// Ascending sort of 64-bit keys for the OpenMP backend: Highway's vectorized
// quicksort (VQSort, run-time dispatch) where the engine has Highway and the
// range is long, std::sort otherwise. The keys the backend sorts are unique
// (an index in their low bits), so both give the same order.
#pragma once

#include <cstddef>
#include <cstdint>

namespace cellproj
{

// Below about this many keys std::sort is as fast (VQSort's set-up
// dominates), so a pixel's few records stay with it; a tile's depth order
// (10^4 to 10^5 keys) goes to VQSort.
constexpr size_t VectorSortFrom = 1024;

void sortKeys(uint64_t* keys, size_t n);

} // namespace cellproj
