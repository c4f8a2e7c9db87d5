// Host-side preparation of the per-frame numbers from a View.
#pragma once

#include "Geometry.h"

namespace cellproj
{
Frame makeFrame(const View& view);
}
