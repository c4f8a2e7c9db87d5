// SPDX-License-Identifier: BSD-3-Clause
// One tetrahedron's pixels and intersection records, a SIMD vector of pixels
// at a time: coverPixels (Coverage.h) with the edge tests of a row's columns
// side by side, then evaluateRecord (Geometry.h) on the pixels found. Both
// in double, with the scalar functions' operations in their order (the file
// is compiled without FMA contraction), so the pixels are the scalar set, in
// its order, and each record is bit for bit the scalar one: the OpenMP
// backend's images stay those of the Serial backend, and the GPU's coverage
// stays the CPU's. The scalar functions are what this mirrors;
// TestTetRecords checks every instruction set against them.
#pragma once

#include "cellproj/Coverage.h"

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
    {
      const size_t m = 2 * x.size() + 4 * padded;
      x.resize(m), y.resize(m), pixel.resize(m);
      dIn.resize(m), length.resize(m), sIn.resize(m), sOut.resize(m);
    }
    x[n] = px, y[n] = py, pixel[n] = p;
    ++n;
  }
  size_t bytes() const { return x.size() * (2 * sizeof(double) + 5 * sizeof(float)); }
  // Pixel (x, y) of the tile, unless the tile marks it done.
  void pushUnlessDone(const TileMask& tile, int x, int y)
  {
    const uint32_t p = tile.index(x, y);
    if (!tile.done[p])
      push(x + 0.5, y + 0.5, p);
  }
  Segment segment(size_t i) const { return Segment{dIn[i], length[i], sIn[i], sOut[i]}; }
};

// Faces whose box is at most MaxColumns lattice columns wide have every
// column of a row tested, a vector of columns at a time; wider ones go
// through coverRow, which tests only the columns beside the edges' crossings.
// Tetrahedra whose box holds fewer than MinBoxPixels pixels of the region
// take the scalar functions: for a pixel or two the vectors' set-up and the
// calls cost more than they save.
struct VectorCoverage
{
  static constexpr int MaxColumns = 16;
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
