// SPDX-License-Identifier: BSD-3-Clause
// Which pixels each pass renders, so that one pass's records fit the memory
// budget (host only).
//
// Passes are lattice-row bands of hash blocks. Side 1 (the caller's choice
// whenever all blocks are wanted at once) with everything fitting is one
// pass over the whole image. Otherwise each wanted block (in progressive
// order) is cut into bands from a per-row
// estimate of the records; a band whose exact count still exceeds the
// budget is halved when it is met (see splitRegion). Without hash blocks
// (side 1) the bands are plain screen strips: a strip only touches the
// tetrahedra over it, whereas every hash block sees the whole mesh.
#pragma once

#include "Items.cuh"

#include "cellproj/HashBlocks.h"

#include <algorithm>
#include <cstdint>
#include <deque>
#include <vector>

namespace cellproj
{
namespace gpu
{

inline Region fullImageRegion(int width, int height)
{
  return Region{0, 0, 1, 0, height, width};
}

// Lattice positions of offset b with side s in n pixels.
inline int latticeCount(int n, int b, int s)
{
  return n > b ? (n - b + s - 1) / s : 0;
}

// rowRecords: records per image row (estimate); capacity: records a pass may
// hold; blocks: how many hash blocks to render, 1..side*side. Every block
// gets at least one pass, in order, so a caller can tell when one is done.
// firstRow (side 1): the strips start there, the rows above it being a pass
// the caller has already.
inline std::deque<Region> planPasses(int width, int height, int side, int blocks, uint64_t total,
  const std::vector<unsigned long long>& rowRecords, uint64_t capacity, int firstRow = 0)
{
  std::deque<Region> passes;
  if (side == 1 && total <= capacity && firstRow == 0)
  {
    passes.push_back(fullImageRegion(width, height));
    return passes;
  }
  // Leave room for the estimate's error (records are binned at a
  // tetrahedron's middle row).
  const double target = 0.75 * static_cast<double>(capacity);
  const std::vector<BlockOffset> order = hashBlockOrder(side);
  for (int k = 0; k < blocks && k < static_cast<int>(order.size()); ++k)
  {
    const int bx = order[k].x, by = order[k].y;
    const int lw = latticeCount(width, bx, side), lh = latticeCount(height, by, side);
    if (lw == 0 || lh == 0)
    {
      passes.push_back(Region{bx, by, side, 0, 0, 0}); // a block past the image: no pixels
      continue;
    }
    int start = side == 1 ? std::min(firstRow, lh) : 0;
    double acc = 0.0;
    for (int ly = start; ly < lh; ++ly)
    {
      const int y = by + ly * side;
      const double est =
        static_cast<double>(y < static_cast<int>(rowRecords.size()) ? rowRecords[y] : 0) / side;
      if (ly > start && acc + est > target)
      {
        passes.push_back(Region{bx, by, side, start, ly, lw});
        start = ly;
        acc = 0.0;
      }
      acc += est;
    }
    passes.push_back(Region{bx, by, side, start, lh, lw});
  }
  return passes;
}

inline bool sameRegion(const Region& a, const Region& b)
{
  return a.bx == b.bx && a.by == b.by && a.side == b.side && a.ly0 == b.ly0 && a.ly1 == b.ly1 &&
    a.lw == b.lw && a.lx0 == b.lx0 && a.lx1 == b.lx1;
}

// Halves a band that did not fit; false when it is a single lattice row.
inline bool splitRegion(const Region& r, Region& a, Region& b)
{
  if (r.ly1 - r.ly0 < 2)
    return false;
  const int mid = r.ly0 + (r.ly1 - r.ly0) / 2;
  a = r;
  b = r;
  a.ly1 = mid;
  b.ly0 = mid;
  return true;
}

// Bits needed to write 0..x (x >= 1: 2^bits > x).
inline int bitWidth(uint64_t x)
{
  int b = 0;
  while (b < 64 && (x >> b) != 0)
    ++b;
  return b;
}

} // namespace gpu
} // namespace cellproj
