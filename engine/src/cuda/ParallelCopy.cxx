// SPDX-License-Identifier: BSD-3-Clause
#include "ParallelCopy.h"

#include <algorithm>
#include <cstdint>
#include <cstring>

namespace cellproj
{

void parallelCopy(void* dst, const void* src, size_t bytes)
{
  // Slices of at least 1 MiB: below that a thread's start costs more than
  // its share of the copy.
  constexpr size_t Slice = size_t(1) << 20;
  const int64_t slices = static_cast<int64_t>((bytes + Slice - 1) / Slice);
  auto* d = static_cast<unsigned char*>(dst);
  const auto* s = static_cast<const unsigned char*>(src);
#pragma omp parallel for schedule(static) if (slices > 1)
  for (int64_t i = 0; i < slices; ++i)
  {
    const size_t at = static_cast<size_t>(i) * Slice;
    std::memcpy(d + at, s + at, std::min(Slice, bytes - at));
  }
}

} // namespace cellproj
