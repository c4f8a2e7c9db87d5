// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "cellproj/Backend.h"

namespace cellproj
{
// parallel: OpenMP on RenderOptions::numThreads threads; else one thread.
std::unique_ptr<Backend> makeCpuBackend(bool parallel);
}
