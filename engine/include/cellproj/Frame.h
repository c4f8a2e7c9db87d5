// Host-side preparation of the per-frame numbers from a View.
#pragma once

#include "Geometry.h"

#include <vector>

namespace cellproj
{
Frame makeFrame(const View& view);

// What indexedColorMapView builds; must outlive the views made from it.
struct ColorMapIndex
{
  std::vector<uint16_t> start;
  std::vector<uint32_t> visibleBefore;
};

// The colour map's view with its interval index and visible intervals (see
// ColorMapView), built in `index`.
ColorMapView indexedColorMapView(const ColorMap& colorMap, ColorMapIndex& index);
}
