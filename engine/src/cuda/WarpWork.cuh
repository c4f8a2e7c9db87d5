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

// A lane's tetrahedron as the warp reads it: what its faces' rows and its
// records need of its set-up (TetSetup), the planes widened to double once
// (evaluateRecordOn), in at most 224 bytes, so that a block's four warps
// still leave room for seven blocks a multiprocessor.
struct LaneTet
{
  double plane[4][3];
  float x[4], y[4]; // the projected vertices
  float oz, zmin, zmax;
  float grad[4];
  float cellScalar;
  uint32_t id;    // its tetrahedron (or piece)
  FaceBox box[3]; // a tetrahedron has at most three coverage faces
  uint8_t kind[4];
  uint8_t face[3];
  uint8_t faces;
  uint8_t constant;
};
static_assert(sizeof(LaneTet) <= 224, "seven blocks of the warp kernels must fit a multiprocessor");

// Vertex i of a lane's tetrahedron, as the coverage functions take it (they
// read x and y alone).
CP_INLINE ProjectedVertex laneVertex(const LaneTet& lt, int i)
{
  return ProjectedVertex{lt.x[i], lt.y[i], 0.0f, 0.0f};
}

// The segment of a lane's tetrahedron at pixel centre (px, py):
// evaluateRecord's, bit for bit.
CP_INLINE Segment laneRecord(const LaneTet& lt, const DepthMap& dm, double px, double py)
{
  const RecordSetup s = {
    lt.x[0], lt.y[0], lt.oz, lt.zmin, lt.zmax, lt.kind, lt.grad, lt.constant != 0, lt.cellScalar};
  return evaluateRecordOn(s, lt.plane, dm, px, py);
}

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
  TetSetup t;
  if (setupTetrahedron(v, f.dm, constant, cell, t) != SetupOk)
  {
    degenerate = true;
    return 0;
  }
  for (int i = 0; i < 4; ++i)
  {
    lt.x[i] = t.v[i].x;
    lt.y[i] = t.v[i].y;
    lt.grad[i] = t.grad[i];
    lt.kind[i] = t.kind[i];
    for (int c = 0; c < 3; ++c)
      lt.plane[i][c] = t.plane[i][c];
  }
  lt.oz = t.v[0].z;
  lt.zmin = t.zmin;
  lt.zmax = t.zmax;
  lt.constant = t.constant;
  lt.cellScalar = t.cellScalar;
  uint32_t work = 0;
  int k = 0;
  for (int face = 0; face < 4; ++face)
  {
    if (!(t.cover & (1u << face)))
      continue;
    int fv[3];
    faceVertices(face, fv);
    FaceBox b;
    if (k < 3 && faceBox(t.v[fv[0]], t.v[fv[1]], t.v[fv[2]], f.width, f.height, r, b))
    {
      lt.box[k] = b;
      lt.face[k] = static_cast<uint8_t>(face);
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
  // The item's face: the rows of the faces before it come first.
  uint32_t local = item - sh.start[owner];
  int k = 0;
  while (k + 1 < lt.faces && local >= static_cast<uint32_t>(lt.box[k].ny))
    local -= static_cast<uint32_t>(lt.box[k++].ny);
  const FaceBox& b = lt.box[k];
  ly = b.ly0 + static_cast<int>(local);
  int fv[3];
  faceVertices(lt.face[k], fv);
  return coverRow(
    makeFaceRows(laneVertex(lt, fv[0]), laneVertex(lt, fv[1]), laneVertex(lt, fv[2]), b), r, ly);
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
