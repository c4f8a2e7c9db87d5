// SPDX-License-Identifier: BSD-3-Clause
// Random colour maps and ray segments for the integration tests (the
// scalar path's and the vector kernel's), and Algorithm 2 by its definition.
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

// 2 to 8 nodes, or `nodes` (more than the vector kernel holds in registers).
cellproj::ColorMap randomColorMap(std::mt19937& rng, bool clamp, int nodes = 0)
{
  std::uniform_real_distribution<double> u(0.0, 1.0);
  cellproj::ColorMap cm;
  const int n = nodes > 0 ? nodes : 2 + static_cast<int>(u(rng) * 7);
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
// Algorithm 2 as the paper states it, in long double: sample i takes the
// transfer function at s0 + (s1 - s0) i / n, alpha = 1 - exp(-tau l / n),
// composited front to back.
void sampledByDefinition(const cellproj::ColorMap& cm, double s0, double s1, double len, int n,
  long double c[3], long double& through)
{
  for (int i = 0; i < n; ++i)
  {
    const long double s = s0 + (static_cast<long double>(s1) - s0) * i / n;
    long double v[4] = {0, 0, 0, 0};
    const auto& nd = cm.nodes;
    size_t k = 0;
    while (k < nd.size() && nd[k].s <= s)
      ++k;
    if (k == 0 || k == nd.size())
    {
      const auto& e = nd[k == 0 ? 0 : nd.size() - 1];
      const bool on = k == 0 ? cm.clampBelow : cm.clampAbove;
      if (on)
        v[0] = e.r, v[1] = e.g, v[2] = e.b, v[3] = e.tau;
    }
    else
    {
      const auto &a = nd[k - 1], &b = nd[k];
      const long double w = (s - a.s) / (b.s - a.s);
      v[0] = a.r + w * (b.r - a.r), v[1] = a.g + w * (b.g - a.g);
      v[2] = a.b + w * (b.b - a.b), v[3] = a.tau + w * (b.tau - a.tau);
    }
    const long double alpha = 1 - std::exp(-v[3] * static_cast<long double>(len) / n);
    for (int ch = 0; ch < 3; ++ch)
      c[ch] += through * alpha * v[ch];
    through *= 1 - alpha;
  }
}
} // namespace
