// SPDX-License-Identifier: BSD-3-Clause
// The per-lane and per-item parts of the GPU's warp-at-a-time record count
// and emit (WarpRaster.cuh): plain CP_HD code, so the tests can walk the
// same work on the host (HostExec.h) and check it against the CPU backend.
#pragma once

#include "Items.cuh"

namespace cellproj
{
namespace gpu
{

// A lane's tetrahedron as the warp reads it.
struct LaneTet
{
  TetSetup t;
  uint32_t id;           // its tetrahedron (or piece)
  FaceBox box[3];        // a tetrahedron has at most three coverage faces
  uint32_t faceStart[3]; // work items (rows) before face k
  uint8_t face[3];
  uint8_t faces;
};

struct RasterShared
{
  LaneTet tet[32];
  uint32_t start[32];  // exclusive prefix of the lanes' work
  uint32_t cursor[32]; // count: hits so far; emit: next slot
  uint32_t end[32];    // emit: the slot after the last
  // The lanes with work, and a step's lanes whose rows have pixels, in
  // lane order (WarpRaster.cuh: rankRanges, rangeOf).
  uint32_t workLanes[32], runLanes[32];
};

// Sets up tetrahedron id and lists its work in region r; returns the number
// of work items (rows of its coverage faces). pbox: its pixel bounds; degenerate: set up
// failed on a tetrahedron with pixels in the region.
CP_INLINE uint32_t prepareLane(const Frame& f, const MeshView& m, const Region& r, int constant,
  uint32_t id, LaneTet& lt, PixelBox& pbox, bool& degenerate)
{
  ProjectedVertex v[4];
  float cell;
  lt.id = id;
  if (!gatherTet(m, id, v, cell))
    return 0;
  pbox = pixelBox(v, f.width, f.height);
  if (!boxMeetsRows(pbox, r))
    return 0;
  if (setupTetrahedron(v, f.dm, constant, cell, lt.t) != SetupOk)
  {
    degenerate = true;
    return 0;
  }
  uint32_t work = 0;
  int k = 0;
  for (int face = 0; face < 4; ++face)
  {
    if (!(lt.t.cover & (1u << face)))
      continue;
    int fv[3];
    faceVertices(face, fv);
    FaceBox b;
    if (k < 3 && faceBox(lt.t.v[fv[0]], lt.t.v[fv[1]], lt.t.v[fv[2]], f.width, f.height, r, b))
    {
      lt.box[k] = b;
      lt.face[k] = static_cast<uint8_t>(face);
      lt.faceStart[k] = work;
      work += static_cast<uint32_t>(b.ny);
      ++k;
    }
  }
  lt.faces = static_cast<uint8_t>(k);
  return work;
}

// The last of 32 ascending starts at or before v (start[0] = 0 <= v).
CP_INLINE int lastStartingBy(const uint32_t* start, uint32_t v)
{
  int lo = 0, hi = 32;
  while (lo < hi)
  {
    const int mid = (lo + hi) / 2;
    if (start[mid] <= v)
      lo = mid + 1;
    else
      hi = mid;
  }
  return lo - 1;
}

// Work item `item` of the warp, which lane `owner`'s tetrahedron owns: the
// lattice row, and the run of that row the face covers (coverRow, as
// coverPixels finds it).
CP_INLINE RowRun ownedRow(
  const RasterShared& sh, const Region& r, uint32_t item, int owner, int& ly)
{
  const LaneTet& lt = sh.tet[owner];
  const uint32_t local = item - sh.start[owner];
  int k = 0;
  while (k + 1 < lt.faces && local >= lt.faceStart[k + 1])
    ++k;
  const FaceBox& b = lt.box[k];
  ly = b.ly0 + static_cast<int>(local - lt.faceStart[k]);
  int fv[3];
  faceVertices(lt.face[k], fv);
  return coverRow(makeFaceRows(lt.t.v[fv[0]], lt.t.v[fv[1]], lt.t.v[fv[2]], b), r, ly);
}

// The same, with the owner found in the lanes' work starts: the last lane
// whose work starts at or before the item (lanes without work share the
// next lane's start and are passed over). The host's walk (HostExec.h);
// the kernels find the owner with warp votes instead (rangeOf).
CP_INLINE RowRun locateRow(
  const RasterShared& sh, const Region& r, uint32_t item, int& owner, int& ly)
{
  owner = lastStartingBy(sh.start, item);
  return ownedRow(sh, r, item, owner, ly);
}

} // namespace gpu
} // namespace cellproj
