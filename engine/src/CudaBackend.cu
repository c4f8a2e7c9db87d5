// SPDX-License-Identifier: BSD-3-Clause
// The CUDA backend: FramePipeline (engine/src/cuda) on the device executor.
// The mesh stays resident between frames; a failed frame frees the device
// memory and reports why, so the caller can fall back to the CPU.
#include "CudaBackend.h"

#include "cuda/DeviceExec.cuh"
#include "cuda/FramePipeline.cuh"

#include "cellproj/ImageBytes.h"

#include <chrono>
#include <memory>
#include <new>
#include <string>

namespace cellproj
{
namespace
{

class CudaBackend final : public Backend
{
public:
  CudaBackend()
    : Pipeline(Exec)
  {
    Exec.probe();
  }
  ~CudaBackend() override
  {
    cudaSetDevice(Exec.device());
    Pipeline.release();
  }

  const char* name() const override { return "CUDA"; }

  bool render(const Mesh& mesh, const ColorMap& colorMap, const View& view,
    const RenderOptions& options, Image& image, RenderStats& stats, std::string& error) override
  {
    const auto t0 = std::chrono::steady_clock::now();
    stats = RenderStats();
    bool ok = false;
    if (answerTrivialFrame(mesh, colorMap, view, options, image, error, ok))
      return ok;
    // Tetrahedra past 2^31 stream (MeshResidency); their vertex indices
    // are 32-bit.
    if (mesh.numVertices >= (int64_t(1) << 31))
    {
      error = "CUDA backend: more than 2^31 vertices";
      return false;
    }
    try
    {
      // RenderOptions::device (-1: 0). Moving frees everything on the old
      // device, the resident mesh included (it is uploaded again).
      const int device = options.device < 0 ? 0 : options.device;
      const int count = cudaDeviceCount();
      if (device >= count)
        return fail(error,
          "no CUDA device " + std::to_string(device) + " (" + std::to_string(count) + " visible)");
      Exec.makeCurrent();
      if (device != Exec.device())
      {
        Pipeline.release();
        Exec.moveTo(device);
        Exec.probe();
      }
      Pipeline.render(mesh, colorMap, view, options, image, stats);
    }
    catch (const std::bad_alloc&)
    {
      return fail(error, "host out of memory");
    }
    catch (const std::exception& e)
    {
      return fail(error, e.what());
    }
    catch (...)
    {
      return fail(error, "unknown error");
    }
    stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return true;
  }

  bool readFloatImage(std::vector<float>& rgba) override
  {
    try
    {
      Exec.makeCurrent();
      return Pipeline.readFloatImage(rgba);
    }
    catch (const std::exception&)
    {
      return false;
    }
  }

private:
  bool fail(std::string& error, const std::string& what)
  {
    error = "CUDA backend: " + what;
    Exec.recover();
    Pipeline.release();
    return false;
  }

  gpu::DeviceExec Exec;
  gpu::FramePipeline<gpu::DeviceExec> Pipeline;
};

} // namespace

bool cudaDeviceAvailable(std::string* why)
{
  int count = 0;
  const cudaError_t e = cudaGetDeviceCount(&count);
  if (e != cudaSuccess)
  {
    (void)cudaGetLastError();
    if (why)
      *why =
        std::string("no CUDA device: ") + cudaGetErrorName(e) + " (" + cudaGetErrorString(e) + ")";
    return false;
  }
  if (count == 0)
  {
    if (why)
      *why = "no CUDA device: the runtime found none";
    return false;
  }
  return true;
}

int cudaDeviceCount()
{
  int count = 0;
  if (cudaGetDeviceCount(&count) != cudaSuccess)
  {
    (void)cudaGetLastError();
    return 0;
  }
  return count;
}

std::unique_ptr<Backend> makeCudaBackend(std::string& why)
{
  if (!cudaDeviceAvailable(&why))
    return nullptr;
  try
  {
    return std::make_unique<CudaBackend>();
  }
  catch (const std::exception& e)
  {
    why = std::string("CUDA backend unavailable: ") + e.what();
    return nullptr;
  }
}

} // namespace cellproj
