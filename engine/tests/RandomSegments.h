// SPDX-License-Identifier: BSD-3-Clause
// Random colour maps and ray segments for the integration tests (the
// scalar path's and the vector kernel's).
#pragma once

#include "cellproj/Types.h"

#include <cmath>
#include <random>

namespace
{
cellproj::ColorMapView viewOf(const cellproj::ColorMap& cm)
{
  return {cm.nodes.data(), static_cast<int>(cm.nodes.size()), cm.clampBelow, cm.clampAbove};
}

cellproj::ColorMap randomColorMap(std::mt19937& rng, bool clamp)
{
  std::uniform_real_distribution<double> u(0.0, 1.0);
  cellproj::ColorMap cm;
  const int n = 2 + static_cast<int>(u(rng) * 7);
  double s = -1.0;
  for (int i = 0; i < n; ++i)
  {
    s += 0.05 + u(rng) * 0.6;
    cm.nodes.push_back({s, static_cast<float>(u(rng)), static_cast<float>(u(rng)),
      static_cast<float>(u(rng)), static_cast<float>(u(rng) < 0.2 ? 0.0 : 6.0 * u(rng))});
  }
  cm.clampBelow = cm.clampAbove = clamp;
  return cm;
}

// A segment's scalars around the map's range (every 7th of constant
// scalar; with nanEnds every 50th ending on NaN) and its length.
struct Segment
{
  double s0, s1, length;
};

Segment randomSegment(std::mt19937& rng, const cellproj::ColorMap& cm, int trial, bool nanEnds)
{
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double lo = cm.nodes.front().s - 0.3, hi = cm.nodes.back().s + 0.3;
  Segment g;
  g.s0 = lo + (hi - lo) * u(rng);
  g.s1 = trial % 7 == 0          ? g.s0
    : nanEnds && trial % 50 == 1 ? std::nan("")
                                 : lo + (hi - lo) * u(rng);
  g.length = 0.001 + 2.5 * u(rng) * u(rng);
  return g;
}
} // namespace
