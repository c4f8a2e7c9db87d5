// SPDX-License-Identifier: BSD-3-Clause
// The pixels of tetrahedra whose pixel boxes are narrow (narrowBox: at most
// 2 x 2 pixels, most tetrahedra of a far view or of a mesh with more cells
// than pixels), a SIMD vector of tetrahedra at a time: coverNarrowBox
// (Coverage.h) with each lane a tetrahedron, in double, with the scalar
// edge tests' operations in their order (the file is compiled without FMA
// contraction), so the pixels are the scalar set and come back in its
// order, and their records bit for bit evaluateRecord's. coverNarrowBox,
// setupPlanes and evaluateRecord are what this mirrors; TestGeometry checks
// every instruction set against them.
#pragma once

#include "cellproj/Coverage.h"

#include <cstdint>

namespace cellproj
{

// Tetrahedra whose boxes are narrow, not yet set up (of their TetSetup only
// v, constant and cellScalar are read), with their boxes' lattice pixels in
// the region (narrowLattice). narrowCover sets each one up (setupCoverage;
// degenerate where that fails) and fills hits: how many of its coverage
// faces hold each box pixel's centre, pixel (lx0 + i % 2, ly0 + i / 2) at
// hits[i] (0 where the box has no such pixel); and for each pixel with hits
// its record, evaluateRecord's after setupPlanes.
struct NarrowBatch
{
  static constexpr int capacity = 64;
  // Fewer are set up one at a time, as the scalar code does: in a near view
  // the few narrow tetrahedra come one by one between wide ones (each of
  // which empties the batch), and a vector of mostly idle lanes costs more.
  static constexpr int minVector = 4;
  int n = 0;
  const TetSetup* tet[capacity];
  NarrowLattice box[capacity];
  uint32_t item[capacity]; // the caller's index of each
  bool degenerate[capacity];
  uint8_t hits[capacity][4];
  Segment seg[capacity][4];
  bool full() const { return n == capacity; }
  void add(const TetSetup& t, const NarrowLattice& b, uint32_t i)
  {
    tet[n] = &t;
    box[n] = b;
    item[n] = i;
    ++n;
  }
};

// Fills b.hits and b.seg for the batch's tetrahedra, on the widest vectors
// this CPU has (coverNarrowBox's counts and evaluateRecord for short batches
// and where Highway is not built in). r is the region the boxes were cut to.
void narrowCover(const Region& r, const DepthMap& dm, NarrowBatch& b);

} // namespace cellproj
