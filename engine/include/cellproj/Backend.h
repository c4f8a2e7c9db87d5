// SPDX-License-Identifier: BSD-3-Clause
// One interface for every backend; the VTK mapper only talks to this.
#pragma once

#include "Types.h"

#include <memory>
#include <string>
#include <vector>

namespace cellproj
{

enum class BackendKind
{
  Auto,
  Serial,
  OpenMP,
  Cuda
};

class Backend
{
public:
  virtual ~Backend() = default;
  virtual const char* name() const = 0;
  // Renders into image (resized to view.width x view.height). Returns false
  // with a message in error when the frame could not be made (the caller may
  // fall back to another backend); never throws.
  virtual bool render(const Mesh& mesh, const ColorMap& colorMap, const View& view,
    const RenderOptions& options, Image& image, RenderStats& stats, std::string& error) = 0;
  // The float image of the last frame, for a render() that left
  // Image::rgba empty (RenderOptions::bytes on the GPU); false when no such
  // frame is held.
  virtual bool readFloatImage(std::vector<float>& rgba)
  {
    (void)rgba;
    return false;
  }
};

// nullptr (with why) when the kind is not available in this build/machine.
std::unique_ptr<Backend> createBackend(BackendKind kind, std::string& why);

// True when this build has CUDA and a device is present.
bool cudaDeviceAvailable(std::string* why = nullptr);

// Visible CUDA devices (0 without CUDA or a device).
int cudaDeviceCount();

const char* backendName(BackendKind kind);

} // namespace cellproj
