// The CUDA backend's per-item work: one call per vertex, tetrahedron, record
// or pixel. Plain CP_HD code over raw pointers, so the same functors run in
// the kernels (DeviceExec.cuh) and, one item at a time, on the host
// (engine/tests/HostExec.h), which lets the pipeline be checked on machines
// without a GPU. The geometry and integration are the shared engine
// functions; nothing here re-derives them.
#pragma once

#include "cellproj/Integration.h"
#include "cellproj/Coverage.h"
#include "cellproj/NearClip.h"

#include <stdint.h>
#include <string.h>

namespace cellproj
{
namespace gpu
{
// The coverage lattice and test, shared with the CPU backend.
using cellproj::coverPixels;
using cellproj::FaceBox;
using cellproj::faceBox;
using cellproj::latticeCeil;
using cellproj::latticeFloor;
using cellproj::max3;
using cellproj::min3;
using cellproj::PixelBox;
using cellproj::pixelBox;
using cellproj::Region;

// What a launch adds up over its items: two sums and a maximum (reduced per
// block on the device, then one atomic per block and field).
struct Tally
{
  unsigned long long a = 0, b = 0;
  unsigned int max = 0;
};

CP_INLINE void atomicAddU64(unsigned long long* p, unsigned long long v)
{
#if defined(__CUDA_ARCH__)
  atomicAdd(p, v);
#else
  *p += v;
#endif
}

// The bits of a depth clamped at 0, which order like the depths as unsigned
// integers: the CPU's sort key (ties then go by tetrahedron id).
CP_INLINE uint32_t depthBits(float d)
{
  d = d > 0.0f ? d : 0.0f;
  uint32_t u;
  memcpy(&u, &d, 4);
  return u;
}

// A record's clipped segment and an image pixel: 16 bytes, aligned, so each
// moves as one vector access.
struct alignas(16) Seg4
{
  float dIn, length, sIn, sOut;
};
struct alignas(16) Pixel4
{
  float r, g, b, a;
};

// The mesh as the kernels see it: resident arrays and this frame's
// projection. A projected vertex with x = NaN is not in front of the near
// plane (only clipping may use it).
struct MeshView
{
  const Vertex* vertices;
  const Tetrahedron* tetrahedra;
  const float* cellScalars; // nullptr: point scalars
  int64_t numVertices, numTetrahedra;
  const ProjectedVertex* projected;
  const ProjectedVertex* pieces; // near-clipped pieces, 4 vertices each
  const float* pieceScalar;
  uint32_t numPieces;
};

// The four projected vertices of tetrahedron (or clipped piece) id; false
// when it has a bad index or a vertex the near plane cut off. Mirrors
// CpuBackend::gather.
CP_INLINE bool gatherTet(const MeshView& m, uint32_t id, ProjectedVertex v[4], float& cell)
{
  if (id >= m.numTetrahedra)
  {
    const uint32_t k = id - static_cast<uint32_t>(m.numTetrahedra);
    for (int i = 0; i < 4; ++i)
      v[i] = m.pieces[4 * k + i];
    cell = m.pieceScalar[k];
    return true;
  }
  const Tetrahedron t = m.tetrahedra[id];
  for (int i = 0; i < 4; ++i)
  {
    if (t.v[i] < 0 || t.v[i] >= m.numVertices)
      return false;
    v[i] = m.projected[t.v[i]];
    if (isnan(v[i].x))
      return false;
  }
  cell = m.cellScalars ? m.cellScalars[id] : 0.0f;
  return true;
}

// ---------------------------------------------------------------------------
// Vertex projection. Tally a: vertices not in front (perspective); max: the
// largest in-front eye depth (as depthBits).

struct ProjectItem
{
  Frame f;
  const Vertex* vertices;
  ProjectedVertex* out;
  CP_HD void operator()(uint32_t i, Tally& tally) const
  {
    const Vertex v = vertices[i];
    double e[3];
    toEye(f, v, e);
    ProjectedVertex p;
    const bool ok = projectEye(f, e, v.s, p);
    if (ok && (!f.perspective || -e[2] > f.nearDepth))
    {
      const unsigned int bits = depthBits(static_cast<float>(-e[2]));
      tally.max = bits > tally.max ? bits : tally.max;
    }
    else
    {
      p.x = NAN;
      tally.a += 1;
    }
    out[i] = p;
  }
};

// ---------------------------------------------------------------------------
// Near-plane clipping (perspective, camera inside or next to the mesh).

// Eye coordinates and scalars of tetrahedron t's vertices, as the CPU clips.
CP_INLINE void eyeTet(const Frame& f, const MeshView& m, uint32_t t, double eye[4][3], float s[4])
{
  const Tetrahedron tet = m.tetrahedra[t];
  for (int i = 0; i < 4; ++i)
  {
    const Vertex v = m.vertices[tet.v[i]];
    toEye(f, v, eye[i]);
    s[i] = m.cellScalars ? m.cellScalars[t] : v.s;
  }
}

// flags[t] = 1 for tetrahedra that have a vertex cut off by the near plane
// and one in front of it (the rest yield no piece).
struct ClipFlagItem
{
  Frame f;
  MeshView m;
  uint32_t* flags;
  CP_HD void operator()(uint32_t t, Tally&) const
  {
    const Tetrahedron tet = m.tetrahedra[t];
    bool cut = false, front = false;
    for (int i = 0; i < 4; ++i)
    {
      if (tet.v[i] < 0 || tet.v[i] >= m.numVertices)
      {
        flags[t] = 0;
        return;
      }
      cut = cut || isnan(m.projected[tet.v[i]].x);
    }
    if (cut)
    {
      double eye[4][3];
      float s[4];
      eyeTet(f, m, t, eye, s);
      for (int i = 0; i < 4; ++i)
        front = front || -eye[i][2] > f.nearDepth;
    }
    flags[t] = (cut && front) ? 1u : 0u;
  }
};

// After an exclusive scan of the flags: the flagged ids, in order.
struct CompactItem
{
  const uint32_t* offsets; // n + 1 entries
  uint32_t* out;
  CP_HD void operator()(uint32_t t, Tally&) const
  {
    if (offsets[t + 1] != offsets[t])
      out[offsets[t]] = t;
  }
};

// Pieces per candidate (write = false), then the pieces themselves at the
// scanned offsets; ids numTetrahedra + k follow the CPU's order.
struct ClipPiecesItem
{
  Frame f;
  MeshView m;
  const uint32_t* candidates;
  uint32_t* counts;        // write = false: output
  const uint32_t* offsets; // write = true: input
  ProjectedVertex* pieces;
  float* pieceScalar;
  int write;
  CP_HD void operator()(uint32_t c, Tally&) const
  {
    const uint32_t t = candidates[c];
    double eye[4][3];
    float s[4];
    eyeTet(f, m, t, eye, s);
    ProjectedVertex out[3][4];
    const int n = clipTetrahedronNear(f, eye, s, out);
    if (!write)
    {
      counts[c] = static_cast<uint32_t>(n);
      return;
    }
    const uint32_t o = offsets[c];
    for (int k = 0; k < n; ++k)
    {
      for (int i = 0; i < 4; ++i)
        pieces[4 * (o + k) + i] = out[k][i];
      pieceScalar[o + k] = m.cellScalars ? m.cellScalars[t] : 0.0f;
    }
  }
};

// ---------------------------------------------------------------------------
// Record extraction.

struct CountPixel
{
  CP_HD void operator()(int, int, uint32_t) const {}
};

// counts[id] = records of tetrahedron id in the region. Tally a: records;
// b: degenerate tetrahedra with pixels (planning pass only). rowRecords, when
// set, gets each tetrahedron's records at its middle row: the estimate the
// passes are cut from.
struct CountItem
{
  Frame f;
  MeshView m;
  Region r;
  int constant;
  int countDegenerate;
  uint32_t* counts;
  unsigned long long* rowRecords;
  CP_HD void operator()(uint32_t id, Tally& tally) const
  {
    uint32_t n = 0;
    ProjectedVertex v[4];
    float cell;
    if (gatherTet(m, id, v, cell))
    {
      const PixelBox box = pixelBox(v, f.width, f.height);
      const int ry0 = r.by + r.ly0 * r.side, ry1 = r.by + (r.ly1 - 1) * r.side;
      if (!box.empty() && box.y1 >= ry0 && box.y0 <= ry1)
      {
        TetSetup t;
        if (setupTetrahedron(v, f.perspective, constant, cell, t) == SetupOk)
        {
          CountPixel none;
          n = coverPixels(t, f.width, f.height, r, none);
        }
        else if (countDegenerate)
          tally.b += 1;
      }
      if (rowRecords && n)
        atomicAddU64(&rowRecords[(box.y0 + box.y1) / 2], n);
    }
    counts[id] = n;
    tally.a += n;
  }
};

// How a record's entry depth becomes the low bits of its sort key: its
// depthBits minus those of the nearest possible depth, in `bits` bits. The all-ones value marks records clipped away (they sort last in
// their pixel and end its walk).
struct DepthKey
{
  uint32_t base;
  int bits;
  CP_HD uint64_t mask() const { return (uint64_t(1) << bits) - 1; }
  CP_HD uint64_t of(float depth) const
  {
    const uint32_t u = depthBits(depth);
    uint64_t d = u > base ? u - base : 0;
    const uint64_t top = mask() - 1;
    return d < top ? d : top;
  }
};

// One record of tetrahedron t at pixel (x, y), written to `slot`: key
// (pixel in pass, entry depth), value (the slot itself: the stable sort then
// keeps tetrahedron order among equal keys) and the clipped segment.
CP_INLINE void emitRecord(const TetSetup& t, int perspective, int width, double nearDepth,
  const float* maxDepth, const DepthKey& dk, int x, int y, uint32_t pixel, uint32_t slot,
  uint64_t* keys, uint32_t* values, Seg4* segments)
{
  Segment s = evaluateRecord(t, perspective, x + 0.5, y + 0.5);
  const double farDepth = maxDepth ? static_cast<double>(maxDepth[static_cast<size_t>(y) * width + x])
                                   : static_cast<double>(INFINITY);
  uint64_t key = static_cast<uint64_t>(pixel) << dk.bits;
  if (clipSegment(s, nearDepth, farDepth) > 0.0)
  {
    key |= dk.of(s.dIn);
    segments[slot] = Seg4{s.dIn, s.length, s.sIn, s.sOut};
  }
  else
    key |= dk.mask();
  keys[slot] = key;
  values[slot] = slot;
}

// Never reached when count and emit agree (they do by construction): keeps
// the slots a tetrahedron was given but did not fill harmless, sorting after
// every real record.
CP_INLINE void padRecord(uint32_t slot, uint64_t* keys, uint32_t* values)
{
  keys[slot] = ~uint64_t(0);
  values[slot] = slot;
}

struct EmitPixel
{
  const TetSetup* t;
  int perspective, width;
  double nearDepth;
  const float* maxDepth;
  DepthKey dk;
  uint32_t next, end;
  uint64_t* keys;
  uint32_t* values;
  Seg4* segments;
  CP_HD void operator()(int x, int y, uint32_t pixel)
  {
    if (next >= end)
      return;
    emitRecord(*t, perspective, width, nearDepth, maxDepth, dk, x, y, pixel, next, keys, values, segments);
    ++next;
  }
};

// Writes tetrahedron id's records at its scanned offset (emitRecord).
struct EmitItem
{
  Frame f;
  MeshView m;
  Region r;
  int constant;
  const uint32_t* offsets;
  const float* maxDepth;
  DepthKey dk;
  uint64_t* keys;
  uint32_t* values;
  Seg4* segments;
  CP_HD void operator()(uint32_t id, Tally&) const
  {
    const uint32_t begin = offsets[id], end = offsets[id + 1];
    if (begin == end)
      return;
    ProjectedVertex v[4];
    float cell;
    TetSetup t;
    EmitPixel e = {&t, f.perspective, f.width, f.nearDepth, maxDepth, dk, begin, end, keys, values,
      segments};
    if (gatherTet(m, id, v, cell) && setupTetrahedron(v, f.perspective, constant, cell, t) == SetupOk)
      coverPixels(t, f.width, f.height, r, e);
    for (; e.next < end; ++e.next)
      padRecord(e.next, keys, values);
  }
};

// ---------------------------------------------------------------------------
// Per-pixel segments of the sorted keys: [first[p], last[p]) (both zeroed
// before, so pixels without records stay empty).
struct BoundaryItem
{
  const uint64_t* keys;
  uint32_t n;
  int shift;
  uint32_t pixels;
  uint32_t* first;
  uint32_t* last;
  CP_HD void operator()(uint32_t i, Tally&) const
  {
    const uint64_t p = keys[i] >> shift;
    if (p >= pixels)
      return;
    if (i == 0 || (keys[i - 1] >> shift) != p)
      first[p] = i;
    if (i + 1 == n || (keys[i + 1] >> shift) != p)
      last[p] = i + 1;
  }
};

// One pixel: its records in depth order, front to back, with early
// termination. Tally a: records composited.
struct CompositeItem
{
  Frame f;
  Region r;
  ColorMapView cm;
  int exact, samples;
  float opaque;
  uint64_t depthMask;
  const uint64_t* keys;
  const uint32_t* values;
  const Seg4* segments;
  const uint32_t* first;
  const uint32_t* last;
  Pixel4* image;
  CP_HD void operator()(uint32_t p, Tally& tally) const
  {
    const int x = r.bx + static_cast<int>(p % static_cast<uint32_t>(r.lw)) * r.side;
    const int y = r.by + (r.ly0 + static_cast<int>(p / static_cast<uint32_t>(r.lw))) * r.side;
    Rgba acc = {0.0f, 0.0f, 0.0f, 0.0f};
    const uint32_t b = first[p], e = last[p];
    if (e > b)
    {
      const double scale = rayScale(f, x + 0.5, y + 0.5);
      // The next record's loads go out before this one is integrated, so
      // the key -> value -> segment chain overlaps the arithmetic.
      Seg4 s = {0.0f, 0.0f, 0.0f, 0.0f};
      bool have = (keys[b] & depthMask) != depthMask;
      if (have)
        s = segments[values[b]];
      for (uint32_t k = b; have; ++k)
      {
        Seg4 next = {0.0f, 0.0f, 0.0f, 0.0f};
        const bool more = k + 1 < e && (keys[k + 1] & depthMask) != depthMask;
        if (more)
          next = segments[values[k + 1]];
        const double len = s.length * scale;
        if (exact)
          integrateExact(cm, s.sIn, s.sOut, len, opaque, acc);
        else
          integrateSampled(cm, s.sIn, s.sOut, len, samples, opaque, acc);
        tally.a += 1;
        if (acc.a >= opaque)
          break;
        s = next;
        have = more;
      }
    }
    image[static_cast<size_t>(y) * f.width + x] = Pixel4{acc.r, acc.g, acc.b, acc.a};
  }
};

} // namespace gpu
} // namespace cellproj
