#pragma once

#include "cellproj/Backend.h"

namespace cellproj
{
// parallel: OpenMP on RenderOptions::numThreads threads; else one thread.
std::unique_ptr<Backend> makeCpuBackend(bool parallel);
}
