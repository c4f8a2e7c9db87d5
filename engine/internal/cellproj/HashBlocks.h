// SPDX-License-Identifier: BSD-3-Clause
// Hash blocks and their progressive order (paper sections 4.1 and 4.2).
//
// With side S (S*S blocks), pixel (x, y) belongs to block (x mod S, y mod S):
// every block is a regular subsampling of the whole image. Blocks are
// rendered so that resolution doubles alternately in x and y: after 1, 2, 4,
// 8, 16 blocks of a 4x4 window the rendered pixels form the 1x1, 2x1, 2x2,
// 4x2 and 4x4 subsamplings; each other pixel shows its nearest rendered
// neighbour below and to the left (the lattice point of its cell).
#pragma once

#include "Config.h"

#include <vector>

namespace cellproj
{

struct BlockOffset
{
  int x, y;
};

// The S*S block offsets in progressive order.
inline std::vector<BlockOffset> hashBlockOrder(int side)
{
  std::vector<BlockOffset> order = {{0, 0}};
  int sx = side, sy = side;
  bool refineX = true;
  while (sx > 1 || sy > 1)
  {
    const size_t n = order.size();
    if (refineX && sx > 1)
    {
      sx /= 2;
      for (size_t i = 0; i < n; ++i)
        order.push_back({order[i].x + sx, order[i].y});
    }
    else if (sy > 1)
    {
      sy /= 2;
      for (size_t i = 0; i < n; ++i)
        order.push_back({order[i].x, order[i].y + sy});
    }
    refineX = !refineX;
  }
  return order;
}

// Side of the block window for a number of blocks (1, 4, 16, 64).
inline int hashBlockSide(int blocks)
{
  int s = 1;
  while (s * s < blocks)
    s *= 2;
  return s;
}

// For each window position, the rendered block whose pixel it shows after
// the first `rendered` blocks: the one below-left of it with the largest
// x + y (its lattice cell's corner when `rendered` is a power of two).
inline std::vector<int> hashBlockRepresentatives(
  const std::vector<BlockOffset>& order, int side, int rendered)
{
  std::vector<int> rep(side * side, 0);
  for (int y = 0; y < side; ++y)
    for (int x = 0; x < side; ++x)
    {
      int best = 0, bestSum = -1;
      for (int k = 0; k < rendered && k < static_cast<int>(order.size()); ++k)
        if (order[k].x <= x && order[k].y <= y && order[k].x + order[k].y > bestSum)
        {
          best = k;
          bestSum = order[k].x + order[k].y;
        }
      rep[y * side + x] = best;
    }
  return rep;
}

// Fills the pixels of blocks not yet rendered from their representatives.
// rgba: 4 floats a pixel, row-major.
inline void fillFromRenderedBlocks(float* rgba, int width, int height, int side, int rendered)
{
  const auto order = hashBlockOrder(side);
  if (rendered >= side * side)
    return;
  const auto rep = hashBlockRepresentatives(order, side, rendered);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
    {
      const BlockOffset& b = order[rep[(y % side) * side + (x % side)]];
      const int sx = x - x % side + b.x, sy = y - y % side + b.y;
      if (sx == x && sy == y)
        continue;
      // At the right and top edges the representative may lie outside the
      // image; the window's corner (block 0, always rendered) stands in.
      const bool in = sx < width && sy < height;
      const int cx = in ? sx : x - x % side, cy = in ? sy : y - y % side;
      const float* src = rgba + 4 * (static_cast<size_t>(cy) * width + cx);
      float* dst = rgba + 4 * (static_cast<size_t>(y) * width + x);
      for (int k = 0; k < 4; ++k)
        dst[k] = src[k];
    }
}

} // namespace cellproj
