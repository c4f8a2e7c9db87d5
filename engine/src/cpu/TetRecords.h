// SPDX-License-Identifier: BSD-3-Clause
// One tetrahedron's pixels and intersection records, a SIMD vector at a
// time: coverPixels (Coverage.h) with the crossings of a face's rows (or the
// edge tests of its columns) side by side, then evaluateRecord (Geometry.h)
// on the pixels found. Both in double, with the scalar functions' operations
// in their order (the file is compiled without FMA contraction), so the
// pixels are the scalar set, in its order, and each record is bit for bit
// the scalar one: the OpenMP backend's images stay those of the Serial
// backend, and the GPU's coverage stays the CPU's. The scalar functions are
// what this mirrors; TestTetRecords checks every instruction set against
// them.
#pragma once

#include "cellproj/Coverage.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace cellproj
{

// The tile that the pixels are found in: its first column and row, its
// width, and which of its pixels are done (opaque, or not in the block).
struct TileMask
{
  const uint8_t* done;
  int x0, y0, width;
  // Image pixel (x, y)'s index in the tile.
  uint32_t index(int x, int y) const { return static_cast<uint32_t>((y - y0) * width + (x - x0)); }
};

// The pixel centres of one tetrahedron's records in, their segments out
// (structure of arrays; the kernel reads and writes whole vectors, so
// every array is padded past n to a whole number of the widest ones).
struct TetPixels
{
  static constexpr size_t padded = 16; // lanes of the widest vector of floats
  std::vector<double> x, y;            // pixel centres
  std::vector<uint32_t> pixel;         // the caller's index of each
  std::vector<float> dIn, length, sIn, sOut;
  size_t n = 0;
  void clear() { n = 0; }
  void push(double px, double py, uint32_t p)
  {
    if (n + padded > x.size())
      grow(n);
    x[n] = px, y[n] = py, pixel[n] = p;
    ++n;
  }
  // Room for `need` pixels and the padding.
  void grow(size_t need)
  {
    const size_t m = std::max(2 * x.size(), need) + 4 * padded;
    x.resize(m), y.resize(m), pixel.resize(m);
    dIn.resize(m), length.resize(m), sIn.resize(m), sOut.resize(m);
  }
  size_t bytes() const { return x.size() * (2 * sizeof(double) + 5 * sizeof(float)); }
  // Pixel (x, y) of the tile, unless the tile marks it done.
  void pushUnlessDone(const TileMask& tile, int x, int y) { pushRunUnlessDone(tile, x, y, 1, 1); }
  // Pixels (x + k step, y), k < count, of the tile, less those it marks
  // done: each is written and kept where it is not done, with no branch to
  // mispredict where some are.
  void pushRunUnlessDone(const TileMask& tile, int x, int y, int count, int step)
  {
    if (n + count + padded > this->x.size())
      grow(n + count);
    uint32_t p = tile.index(x, y);
    double px = x + 0.5;
    const double py = y + 0.5;
    for (int k = 0; k < count; ++k, px += step, p += static_cast<uint32_t>(step))
    {
      this->x[n] = px, this->y[n] = py, pixel[n] = p;
      n += !tile.done[p];
    }
  }
  Segment segment(size_t i) const { return Segment{dIn[i], length[i], sIn[i], sOut[i]}; }
};

// Faces find their rows' runs from the edges' crossings a vector of rows at
// a time, as coverRow does one row at a time; those at most half a vector
// wide have every column of several rows tested at once instead.
// Tetrahedra whose box holds fewer than MinBoxPixels pixels of the region
// take the scalar functions: for a pixel or two the vectors' set-up and the
// calls cost more than they save.
struct VectorCoverage
{
  static constexpr int MinBoxPixels = 6;
};

// Sets `pixels` to the pixels of region r that coverPixels gives for t,
// in its order, less those the tile marks done: their centres and their
// index in the tile.
void tetPixels(const TetSetup& t, int width, int height, const Region& r, const TileMask& tile,
  TetPixels& pixels);

// Fills the segments of tetrahedron t (setupPlanes done) at the n centres,
// on the widest vectors this CPU has (the scalar evaluateRecord where
// Highway is not built in). The lanes past n are evaluated at whatever the
// padding holds and mean nothing.
void tetRecords(const TetSetup& t, const DepthMap& dm, TetPixels& pixels);

} // namespace cellproj
