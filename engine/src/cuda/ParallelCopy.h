// SPDX-License-Identifier: BSD-3-Clause
// memcpy on all of the host's cores: what fills the CUDA backend's pinned
// upload buffers (one core's memcpy would be slower than the bus it feeds).
#pragma once

#include <cstddef>

namespace cellproj
{

void parallelCopy(void* dst, const void* src, size_t bytes);

} // namespace cellproj
