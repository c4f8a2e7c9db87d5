// SPDX-License-Identifier: BSD-3-Clause
// The display's 8-bit RGBA from the engine's float image: one rounding rule
// for every backend, so a GPU frame converted on the device matches a CPU
// frame converted on the host byte for byte.
#pragma once

#include "Config.h"
#include "cellproj/Types.h"

#include <stdint.h>

#include <string>

namespace cellproj
{
// Rounds to the nearest of 0..255; NaN and negatives give 0.
CP_INLINE uint8_t unitToByte(float v)
{
  const float x = v * 255.0f + 0.5f;
  return !(x > 0.0f) ? uint8_t(0) : (x >= 255.0f ? uint8_t(255) : static_cast<uint8_t>(x));
}

// image.rgba8 from image.rgba (on the host, in parallel where OpenMP is on).
void fillImageBytes(Image& image);

// A transparent width x height image (a frame with nothing to draw), with
// its bytes when asked for them.
void blankImage(Image& image, int width, int height, bool bytes);

// Bytes of a frame's image: 16 a pixel for the floats, 4 more for the bytes.
uint64_t imageBytes(int width, int height, bool bytes);

// The host's physical memory (0 where it cannot be told).
uint64_t physicalMemoryBytes();

// The frames every backend answers before its pipeline: an empty view or an
// image larger than half the host's memory fails with a message saying
// what it needs, a frame with no tetrahedra or no colour map is blank. True
// when the frame is answered, with render()'s result in ok.
bool answerTrivialFrame(const Mesh& mesh, const ColorMap& colorMap, const View& view,
  const RenderOptions& options, Image& image, std::string& error, bool& ok);
} // namespace cellproj
