// SPDX-License-Identifier: BSD-3-Clause
// Builds without CUDA (-DCELLPROJ_ENABLE_CUDA=OFF).
#include "CudaBackend.h"

namespace cellproj
{

std::unique_ptr<Backend> makeCudaBackend(std::string& why)
{
  why = "this build has no CUDA backend (CELLPROJ_ENABLE_CUDA=OFF)";
  return nullptr;
}

bool cudaDeviceAvailable(std::string* why)
{
  if (why)
    *why = "this build has no CUDA backend (CELLPROJ_ENABLE_CUDA=OFF)";
  return false;
}

int cudaDeviceCount()
{
  return 0;
}

} // namespace cellproj
