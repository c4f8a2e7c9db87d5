// SPDX-License-Identifier: BSD-3-Clause
// The order FramePipeline emits a mesh's tetrahedra in, one frame to the
// next: by the power distance from the eye to their circumspheres
// (PowerOrderItem) or by mean vertex depth. Neither is the better for every
// mesh. The power distance puts the cells a ray crosses in order wherever
// their shared faces are locally Delaunay (a Delaunay mesh everywhere; a
// grid's cubes split into tetrahedra tie, the mean depth deciding inside a
// cube): the bundled brain re-sorted 178k pixels a frame at 1024^2 in mean
// depth order and none in this one. A jittered grid's faces are often not
// locally Delaunay, and there the mean depth re-sorts about half as many.
// So the frames measure it: a mesh starts in power order; a frame that
// re-sorted more than OrderPolicy::TryOtherAbove pixels has the next one
// try the other order once; after that the order that re-sorted fewer in
// its latest frame is kept, unless it re-sorts more than
// OrderPolicy::Hysteresis times the other's latest, which tries the other
// again (the view moved).
#pragma once

#include "Tuning.cuh"

#include <cstdint>

namespace cellproj
{
namespace gpu
{

template <class Key>
class OrderChoice
{
public:
  // Whether the next frame of mesh `key` is emitted in power order.
  bool power(const Key& key)
  {
    if (!OrderPolicy::PowerDistance)
      return false;
    if (!(key == Mesh))
    {
      Mesh = key;
      Power = true;
      Latest[0] = Latest[1] = -1;
    }
    return Power;
  }
  // The frame's re-sorted pixels, in the order power() gave it.
  void measured(uint64_t resorted)
  {
    if (!OrderPolicy::PowerDistance)
      return;
    const int self = Power ? 1 : 0;
    Latest[self] = static_cast<int64_t>(resorted);
    const int64_t other = Latest[1 - self];
    const bool tryOther = other < 0
      ? resorted > OrderPolicy::TryOtherAbove
      : static_cast<double>(resorted) > OrderPolicy::Hysteresis * static_cast<double>(other) +
          static_cast<double>(OrderPolicy::TryOtherAbove);
    if (tryOther)
      Power = !Power;
  }

private:
  Key Mesh;
  bool Power = true;
  int64_t Latest[2] = {-1, -1}; // re-sorted pixels, the mean-depth and power orders' latest frames
};

} // namespace gpu
} // namespace cellproj
