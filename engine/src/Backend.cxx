// SPDX-License-Identifier: BSD-3-Clause
#include "cellproj/Backend.h"

#include "CpuBackend.h"
#include "CudaBackend.h"

namespace cellproj
{

const char* backendName(BackendKind kind)
{
  switch (kind)
  {
    case BackendKind::Auto:
      return "Auto";
    case BackendKind::Serial:
      return "Serial";
    case BackendKind::OpenMP:
      return "OpenMP";
    case BackendKind::Cuda:
      return "CUDA";
  }
  return "?";
}

std::unique_ptr<Backend> createBackend(BackendKind kind, std::string& why)
{
  switch (kind)
  {
    case BackendKind::Serial:
      return makeCpuBackend(false);
    case BackendKind::OpenMP:
#ifdef _OPENMP
      return makeCpuBackend(true);
#else
      why = "this build has no OpenMP; using the serial backend";
      return makeCpuBackend(false);
#endif
    case BackendKind::Cuda:
      return makeCudaBackend(why);
    case BackendKind::Auto:
      if (cudaDeviceAvailable(nullptr))
        if (auto b = makeCudaBackend(why))
          return b;
      return createBackend(BackendKind::OpenMP, why);
  }
  why = "unknown backend";
  return nullptr;
}

} // namespace cellproj
