// SPDX-License-Identifier: BSD-3-Clause
#include "cpu/SortKeys.h"

#include <algorithm>

#if CELLPROJ_HAVE_HWY
#include "hwy/contrib/sort/vqsort.h"
#endif

namespace cellproj
{

void sortKeys(uint64_t* keys, size_t n)
{
#if CELLPROJ_HAVE_HWY
  if (n >= VectorSortFrom)
  {
    // One per thread: Highway 1.0 keeps its buffers in the Sorter (later
    // releases keep the class, as a call of VQSort).
    thread_local const hwy::Sorter sorter;
    sorter(keys, n, hwy::SortAscending());
    return;
  }
#endif
  std::sort(keys, keys + n);
}

} // namespace cellproj
