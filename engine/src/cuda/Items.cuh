// SPDX-License-Identifier: BSD-3-Clause
// The CUDA backend's per-item work: one call per vertex, tetrahedron, record
// or pixel. Plain CP_HD code over raw pointers, so the same functors run in
// the kernels (DeviceExec.cuh) and, one item at a time, on the host
// (HostExec.h), which lets the pipeline be checked on machines
// without a GPU. The geometry and integration are the shared engine
// functions; nothing here re-derives them.
#pragma once

#include "Tuning.cuh"
#include "cellproj/Blend.h"
#include "cellproj/Coverage.h"
#include "cellproj/ImageBytes.h"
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

// What a launch adds up over its items: two sums (reduced per block on the
// device, then one atomic per block and field).
struct Tally
{
  unsigned long long a = 0, b = 0;
};

CP_INLINE void atomicAddU64(unsigned long long* p, unsigned long long v)
{
#if defined(__CUDA_ARCH__)
  atomicAdd(p, v);
#else
  *p += v;
#endif
}

CP_INLINE void atomicMaxU32(uint32_t* p, uint32_t v)
{
#if defined(__CUDA_ARCH__)
  atomicMax(p, v);
#else
  *p = *p > v ? *p : v;
#endif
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

// The display's bytes of a pixel, converted as the CPU converts them;
// packed r | g << 8 | b << 16 | a << 24, i.e. in memory order r, g, b, a on
// the little-endian hosts and devices this runs on.
struct BytesItem
{
  const Pixel4* image;
  uint32_t* out;
  CP_HD void operator()(uint32_t p, Tally&) const
  {
    const Pixel4 c = image[p];
    out[p] = uint32_t(unitToByte(c.r)) | uint32_t(unitToByte(c.g)) << 8 |
      uint32_t(unitToByte(c.b)) << 16 | uint32_t(unitToByte(c.a)) << 24;
  }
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
  const uint32_t* pieceParent; // each piece's tetrahedron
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
// Vertex projection. Tally a: vertices not in front (perspective).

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
    if (!ok || (f.perspective && !(-e[2] > f.nearDepth)))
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
  uint32_t* pieceParent;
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
      pieceParent[o + k] = t;
    }
  }
};

// ---------------------------------------------------------------------------
// Shading: each tetrahedron's (or piece's parent's) eye-space normal, 3
// floats an id. Mirrors CpuBackend::computeNormals.
struct NormalItem
{
  Frame f;
  MeshView m;
  float* normals;
  CP_HD void operator()(uint32_t id, Tally&) const
  {
    const uint32_t nt = static_cast<uint32_t>(m.numTetrahedra);
    const uint32_t t = id < nt ? id : m.pieceParent[id - nt];
    float* n = normals + 3 * static_cast<size_t>(id);
    n[0] = n[1] = n[2] = 0.0f;
    if (!m.cellScalars) // cell scalars are constant in a tetrahedron: no gradient
      meshTetNormal(f, m.vertices, m.numVertices, m.tetrahedra[t], n);
  }
};

// ---------------------------------------------------------------------------
// The order tetrahedra are extracted in: by the mean depth of their
// vertices. Records keep that order through the stable sort by pixel, so a
// pixel's records reach the composite nearly front to back, and it only has
// to repair the few that are out of place (CompositeItem) instead of the
// whole frame sorting on depth too (25 more key bits, three more radix
// passes over every record). Only the tetrahedra with records are ordered
// (LiveFlagItem, CompactItem): at a billion tetrahedra most cover no pixel
// centre, and every later step then costs what the records cost.
struct DepthOrderItem
{
  Frame f;
  MeshView m;
  const uint32_t* live; // the k-th tetrahedron (or piece) to order
  uint32_t* keys;
  uint32_t* ids; // may be live itself
  CP_HD void operator()(uint32_t k, Tally&) const
  {
    const uint32_t id = live[k];
    ProjectedVertex v[4];
    float cell;
    uint32_t key = ~0u; // unusable: last
    if (gatherTet(m, id, v, cell))
    {
      float d = 0.0f;
      for (int i = 0; i < 4; ++i)
        d += static_cast<float>(relativeDepth(f.dm, v[i].z));
      key = orderedBits(0.25f * d);
    }
    keys[k] = key;
    ids[k] = id;
  }
};

// The power distance from the eye to the circumsphere of tetrahedron id (a
// clipped piece: its tetrahedron's), in eye space: |c|^2 - r^2 in a
// perspective view, the depth of c in a parallel one (the eye far off).
// Two tetrahedra that share a face have their circumspheres' radical plane
// on it, so where the face is locally Delaunay the one on the eye's side
// has the smaller key: the cells a ray crosses one after another come in
// order, which the mean depth does not promise. Cospherical cells (a cube
// of a grid split into tetrahedra) tie. False for a bad index; a flat
// tetrahedron (no usable sphere) takes its centroid's.
CP_INLINE bool powerKey(const Frame& f, const MeshView& m, uint32_t id, float& key)
{
  if (id >= m.numTetrahedra)
    id = m.pieceParent[id - static_cast<uint32_t>(m.numTetrahedra)];
  const Tetrahedron t = m.tetrahedra[id];
  double q[4][3];
  for (int i = 0; i < 4; ++i)
  {
    if (t.v[i] < 0 || t.v[i] >= m.numVertices)
      return false;
    toEye(f, m.vertices[t.v[i]], q[i]);
  }
  double a[3], b[3], c[3];
  for (int k = 0; k < 3; ++k)
    a[k] = q[1][k] - q[0][k], b[k] = q[2][k] - q[0][k], c[k] = q[3][k] - q[0][k];
  auto cross = [](const double* x, const double* y, double* out) {
    out[0] = x[1] * y[2] - x[2] * y[1];
    out[1] = x[2] * y[0] - x[0] * y[2];
    out[2] = x[0] * y[1] - x[1] * y[0];
  };
  auto dot = [](const double* x, const double* y) {
    return x[0] * y[0] + x[1] * y[1] + x[2] * y[2];
  };
  double bc[3], ca[3], ab[3];
  cross(b, c, bc);
  cross(c, a, ca);
  cross(a, b, ab);
  const double det = dot(a, bc), la = dot(a, a), lb = dot(b, b), lc = dot(c, c);
  const bool sphere = det * det > 1e-18 * la * lb * lc;
  double u[3]; // the circumcentre less q[0]
  if (sphere)
    for (int k = 0; k < 3; ++k)
      u[k] = (la * bc[k] + lb * ca[k] + lc * ab[k]) / (2.0 * det);
  else
    for (int k = 0; k < 3; ++k)
      u[k] = 0.25 * (a[k] + b[k] + c[k]); // the centroid, a sphere of radius 0
  const double r2 = sphere ? dot(u, u) : 0.0;
  double power;
  if (f.perspective)
  {
    const double o[3] = {q[0][0] + u[0], q[0][1] + u[1], q[0][2] + u[2]};
    power = dot(o, o) - r2;
  }
  else
    power = -(q[0][2] + u[2]);
  key = static_cast<float>(power);
  return true;
}

// Keys, in place, of the tetrahedra ids[0, n) already in mean-depth order:
// their powerKey, so that a stable sort on them leaves ties in that order.
struct PowerOrderItem
{
  Frame f;
  MeshView m;
  const uint32_t* ids;
  uint32_t* keys;
  CP_HD void operator()(uint32_t k, Tally&) const
  {
    float p;
    keys[k] = keys[k] != ~0u && powerKey(f, m, ids[k], p) ? orderedBits(p) : ~0u;
  }
};

// The image rows that the pixel boxes of the tetrahedra order[0, n) span,
// as two maxima so that zeroed memory starts them: rows[0] the greatest
// height - 1 - first row, rows[1] the greatest last row. A pass whose rows
// miss a streamed chunk's has none of its records (StreamedMesh.cuh).
struct RowSpanItem
{
  MeshView m;
  const uint32_t* order;
  int width, height;
  uint32_t* rows;
  CP_HD void operator()(uint32_t k, Tally&) const
  {
    ProjectedVertex v[4];
    float cell;
    if (!gatherTet(m, order[k], v, cell))
      return;
    const PixelBox b = pixelBox(v, width, height);
    if (b.empty())
      return;
    atomicMaxU32(&rows[0], static_cast<uint32_t>(height - 1 - b.y0));
    atomicMaxU32(&rows[1], static_cast<uint32_t>(b.y1));
  }
};

// flags[i] = 1 where counts[i] > 0: the tetrahedra CompactItem keeps.
struct LiveFlagItem
{
  const uint32_t* counts;
  uint32_t* flags;
  CP_HD void operator()(uint32_t i, Tally&) const { flags[i] = counts[i] ? 1u : 0u; }
};

// out[k] = in[index[k]].
struct GatherItem
{
  const uint32_t* in;
  const uint32_t* index;
  uint32_t* out;
  CP_HD void operator()(uint32_t k, Tally&) const { out[k] = in[index[k]]; }
};

// The tetrahedron (or clipped piece) at extraction position i.
CP_INLINE uint32_t tetAt(const uint32_t* order, uint32_t i)
{
  return order ? order[i] : i;
}

// ---------------------------------------------------------------------------
// Record extraction. Tetrahedra are visited in `order` (nullptr: by id);
// counts and offsets are indexed by position in it.

struct CountPixel
{
  CP_HD void operator()(int, int, uint32_t) const {}
};

// counts[i] = records of the i-th tetrahedron in the region. Tally a:
// records; b: degenerate tetrahedra with pixels (planning pass only).
// rowRecords, when set, gets each tetrahedron's records at its middle row:
// the estimate the passes are cut from.
struct CountItem
{
  Frame f;
  MeshView m;
  Region r;
  int constant;
  int countDegenerate;
  const uint32_t* order;
  uint32_t* counts;
  unsigned long long* rowRecords;
  CP_HD void operator()(uint32_t i, Tally& tally) const
  {
    uint32_t n = 0;
    ProjectedVertex v[4];
    float cell;
    if (gatherTet(m, tetAt(order, i), v, cell))
    {
      const PixelBox box = pixelBox(v, f.width, f.height);
      if (boxMeetsRows(box, r))
      {
        TetSetup t;
        if (setupTetrahedron(v, f.dm, constant, cell, t) == SetupOk)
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
    counts[i] = n;
    tally.a += n;
  }
};

// The key of a record clipped away (and of padding): after every pixel.
constexpr uint32_t NoPixel = ~0u;

// One record of tetrahedron `id` at pixel (x, y), its segment s (evaluateRecord
// at the pixel's centre), written to `slot`: key (pixel in pass), value (the
// slot itself, which the composite breaks depth ties with), the clipped
// segment and, when shading (recordTets set), the tetrahedron's id.
CP_INLINE void emitRecord(Segment s, uint32_t id, const Frame& f, const float* maxDepth, int x,
  int y, uint32_t pixel, uint32_t slot, uint32_t* keys, uint32_t* values, Seg4* segments,
  uint32_t* recordTets)
{
  double nearDepth = f.nearDepth;
  double farDepth = maxDepth ? static_cast<double>(maxDepth[static_cast<size_t>(y) * f.width + x])
                             : static_cast<double>(INFINITY);
  clipRayToPlanes(f, x + 0.5, y + 0.5, nearDepth, farDepth);
  uint32_t key = NoPixel;
  if (clipSegmentToView(s, f.dm, nearDepth, farDepth) > 0.0)
  {
    key = pixel;
    segments[slot] = Seg4{s.dIn, s.length, s.sIn, s.sOut};
    if (recordTets)
      recordTets[slot] = id;
  }
  keys[slot] = key;
  values[slot] = slot;
}

// Never reached when count and emit agree (they do by construction): keeps
// the slots a tetrahedron was given but did not fill harmless, sorting after
// every real record.
CP_INLINE void padRecord(uint32_t slot, uint32_t* keys, uint32_t* values)
{
  keys[slot] = NoPixel;
  values[slot] = slot;
}

struct EmitPixel
{
  const TetSetup* t;
  uint32_t id;
  const Frame* f;
  const float* maxDepth;
  uint32_t next, end;
  uint32_t* keys;
  uint32_t* values;
  Seg4* segments;
  uint32_t* recordTets;
  CP_HD void operator()(int x, int y, uint32_t pixel)
  {
    if (next >= end)
      return;
    emitRecord(evaluateRecord(*t, f->dm, x + 0.5, y + 0.5), id, *f, maxDepth, x, y, pixel, next,
      keys, values, segments, recordTets);
    ++next;
  }
};

// Writes the i-th tetrahedron's records at its scanned offset after base
// (emitRecord).
struct EmitItem
{
  Frame f;
  MeshView m;
  Region r;
  int constant;
  const uint32_t* order;
  const uint32_t* offsets;
  uint32_t base; // the slot of offset 0 (a streamed chunk's first record)
  const float* maxDepth;
  uint32_t* keys;
  uint32_t* values;
  Seg4* segments;
  uint32_t* recordTets; // nullptr: not shading
  CP_HD void operator()(uint32_t i, Tally&) const
  {
    const uint32_t begin = base + offsets[i], end = base + offsets[i + 1];
    if (begin == end)
      return;
    ProjectedVertex v[4];
    float cell;
    TetSetup t;
    const uint32_t id = tetAt(order, i);
    EmitPixel e = {&t, id, &f, maxDepth, begin, end, keys, values, segments, recordTets};
    if (gatherTet(m, id, v, cell) && setupTetrahedron(v, f.dm, constant, cell, t) == SetupOk)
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
  const uint32_t* keys;
  uint32_t n;
  uint32_t pixels;
  uint32_t* first;
  uint32_t* last;
  CP_HD void operator()(uint32_t i, Tally&) const
  {
    const uint32_t p = keys[i];
    if (p >= pixels)
      return;
    if (i == 0 || keys[i - 1] != p)
      first[p] = i;
    if (i + 1 == n || keys[i + 1] != p)
      last[p] = i + 1;
  }
};

// A record on its way through the composite's window: its entry depth and
// slot (the segment is gathered again when it leaves, which keeps the
// window in few registers).
struct Pending
{
  float dIn;
  uint32_t slot;
};

// Front to back; equal entry depths by slot (only segments of no length
// can tie, so this only fixes the order, not the colour).
CP_INLINE bool before(const Pending& a, const Pending& b)
{
  return a.dIn < b.dIn || (a.dIn == b.dIn && a.slot < b.slot);
}

// Sorts keys[b, e) with values alongside, on (key, value): insertion sort,
// which is linear on the nearly sorted ranges it gets, with heapsort
// taking over when the moves say the range is far from sorted.
CP_INLINE bool pairBefore(const uint32_t* k, const uint32_t* v, uint32_t i, uint32_t j)
{
  return k[i] < k[j] || (k[i] == k[j] && v[i] < v[j]);
}
CP_INLINE void siftDown(uint32_t* k, uint32_t* v, uint32_t root, uint32_t n)
{
  for (;;)
  {
    uint32_t c = 2 * root + 1;
    if (c >= n)
      return;
    if (c + 1 < n && pairBefore(k, v, c, c + 1))
      ++c;
    if (!pairBefore(k, v, root, c))
      return;
    const uint32_t tk = k[root], tv = v[root];
    k[root] = k[c];
    v[root] = v[c];
    k[c] = tk;
    v[c] = tv;
    root = c;
  }
}
CP_INLINE void sortRange(uint32_t* k, uint32_t* v, uint32_t n)
{
  uint64_t moves = 0;
  const uint64_t limit = 8 * uint64_t(n) + 64;
  uint32_t j = 1;
  for (; j < n && moves <= limit; ++j)
  {
    const uint32_t key = k[j], val = v[j];
    uint32_t i = j;
    while (i > 0 && (k[i - 1] > key || (k[i - 1] == key && v[i - 1] > val)))
    {
      k[i] = k[i - 1];
      v[i] = v[i - 1];
      --i;
      ++moves;
    }
    k[i] = key;
    v[i] = val;
  }
  if (j >= n)
    return;
  for (uint32_t r = n / 2; r-- > 0;)
    siftDown(k, v, r, n);
  for (uint32_t m = n; m-- > 1;)
  {
    const uint32_t tk = k[0], tv = v[0];
    k[0] = k[m];
    v[0] = v[m];
    k[m] = tk;
    v[m] = tv;
    siftDown(k, v, 0, m);
  }
}

// Records the composite holds back to put in order (Tuning.cuh).
constexpr int WindowSize = CompositePolicy::WindowSize;

// What the composite kernel is compiled for. Nearly every frame composites
// unshaded records, exactly or sampled: those kernels call the integration
// alone. The other blend modes read the isovalues too, and shading takes the
// frame's and the normals' addresses, which puts the whole item in each
// thread's stack (2.3 kB on sm_90, with spills): only the Shaded kernel
// carries that.
enum class CompositeKind
{
  Exact,
  Sampled,
  Unshaded,
  Shaded
};

inline CompositeKind compositeKind(const BlendParams& bp)
{
  if (bp.shade.on)
    return CompositeKind::Shaded;
  if (bp.mode != static_cast<int>(BlendMode::Composite))
    return CompositeKind::Unshaded;
  return bp.exact ? CompositeKind::Exact : CompositeKind::Sampled;
}

// One pixel: its records front to back, with early termination. They come
// in extraction order (DepthOrderItem), nearly sorted: a window of the
// WindowSize nearest pending records releases the nearest each time it is
// full, which is the exact order unless a record arrives behind one already
// released; then the pixel sorts its range in place (depth keys over its
// pixel keys, which nothing reads after this) and starts again. Tally a:
// records composited; b: pixels that had to sort. Kind: compositeKind of bp.
template <CompositeKind Kind>
struct CompositeItem
{
  Frame f;
  Region r;
  ColorMapView cm;
  BlendParams bp;
  uint32_t* keys;
  uint32_t* values;
  const Seg4* segments;
  const uint32_t* recordTets; // shading: each slot's tetrahedron
  NormalSource normals;       // shading
  const uint32_t* first;
  const uint32_t* last;
  Pixel4* image;

  // The pixel centre's ray.
  struct Ray
  {
    double scale, px, py;
  };

  CP_HD bool integrate(uint32_t slot, const Ray& ray, Rgba& acc, Tally& tally) const
  {
    const Seg4 s = segments[slot];
    const double length = s.length * ray.scale;
    if constexpr (Kind == CompositeKind::Exact)
      integrateExact(cm, s.sIn, s.sOut, length, bp.opaque, acc);
    else if constexpr (Kind == CompositeKind::Sampled)
      integrateSampled(cm, s.sIn, s.sOut, length, bp.samples, bp.opaque, acc);
    else if constexpr (Kind == CompositeKind::Unshaded)
      accumulateRecord(bp, cm, s.sIn, s.sOut, length, nullptr, acc);
    else
    {
      const RecordShading rs = {
        &f, &normals, ray.px, ray.py, recordTets ? recordTets[slot] : 0u, s.dIn, s.length};
      accumulateRecord(bp, cm, s.sIn, s.sOut, length, bp.shade.on ? &rs : nullptr, acc);
    }
    tally.a += 1;
    return acc.a >= bp.opaque;
  }

  // The window walk; false when the records were too far out of order.
  CP_HD bool walkWindow(uint32_t b, uint32_t e, const Ray& ray, Rgba& acc, Tally& tally) const
  {
    Pending w[WindowSize];
    int held = 0;
    Pending released = {0.0f, 0u};
    bool any = false;
    // The next record's loads go out before this one is placed and
    // integrated, so the value -> depth chain overlaps the arithmetic.
    Pending next;
    next.slot = values[b];
    next.dIn = segments[next.slot].dIn;
    for (uint32_t k = b; k < e; ++k)
    {
      const Pending p = next;
      if (k + 1 < e)
      {
        next.slot = values[k + 1];
        next.dIn = segments[next.slot].dIn;
      }
      if (any && before(p, released))
        return false;
      // Insert p (w[0, held) stays sorted).
      int at = 0;
#pragma unroll
      for (int i = 0; i < WindowSize; ++i)
        at += (i < held && !before(p, w[i])) ? 1 : 0;
#pragma unroll
      for (int i = WindowSize - 1; i > 0; --i)
        if (i > at && i <= held)
          w[i] = w[i - 1];
#pragma unroll
      for (int i = 0; i < WindowSize; ++i)
        if (i == at)
          w[i] = p;
      if (++held < WindowSize)
        continue;
      released = w[0];
      any = true;
#pragma unroll
      for (int i = 0; i + 1 < WindowSize; ++i)
        w[i] = w[i + 1];
      --held;
      if (integrate(released.slot, ray, acc, tally))
        return true;
    }
#pragma unroll
    for (int i = 0; i < WindowSize; ++i)
      if (i < held && integrate(w[i].slot, ray, acc, tally))
        return true;
    return true;
  }

  // Item i's lattice column and row: a warp takes a TileW x (32 / TileW)
  // tile rather than 32 pixels of a row, so its lanes have more alike record
  // counts and share more tetrahedra; false for the padding past the pass's
  // edges.
  static constexpr uint32_t TileW =
    CompositePolicy::TileWidth > 0 ? CompositePolicy::TileWidth : 32;
  static constexpr uint32_t TileH = 32 / TileW;
  static_assert(TileW * TileH == 32, "a tile is one warp of pixels");
  CP_HD static uint32_t items(const Region& r)
  {
    if (CompositePolicy::TileWidth <= 0)
      return r.pixels();
    const uint32_t rows = static_cast<uint32_t>(r.ly1 - r.ly0), cols = static_cast<uint32_t>(r.lw);
    return (cols + TileW - 1) / TileW * TileW * ((rows + TileH - 1) / TileH * TileH);
  }
  CP_HD bool latticeOf(uint32_t i, int& lx, int& ly) const
  {
    const uint32_t rows = static_cast<uint32_t>(r.ly1 - r.ly0), cols = static_cast<uint32_t>(r.lw);
    uint32_t cx, cy;
    if (CompositePolicy::TileWidth > 0)
    {
      const uint32_t tilesX = (cols + TileW - 1) / TileW, tile = i / 32, lane = i % 32;
      cx = tile % tilesX * TileW + lane % TileW;
      cy = tile / tilesX * TileH + lane / TileW;
    }
    else
    {
      cx = i % cols;
      cy = i / cols;
    }
    lx = static_cast<int>(cx);
    ly = r.ly0 + static_cast<int>(cy);
    return cx < cols && cy < rows;
  }

  CP_HD void operator()(uint32_t item, Tally& tally) const
  {
    int lx, ly;
    if (!latticeOf(item, lx, ly))
      return;
    const int x = r.x(lx), y = r.y(ly);
    const uint32_t p = r.index(lx, ly);
    Rgba acc = {0.0f, 0.0f, 0.0f, 0.0f};
    const uint32_t b = first[p], e = last[p];
    if (e > b)
    {
      const Ray ray = {rayScale(f, x + 0.5, y + 0.5), x + 0.5, y + 0.5};
      Tally walked;
      if (walkWindow(b, e, ray, acc, walked))
        tally.a += walked.a;
      else
      {
        tally.b += 1;
        acc = Rgba{0.0f, 0.0f, 0.0f, 0.0f};
        for (uint32_t k = b; k < e; ++k)
          keys[k] = orderedBits(segments[values[k]].dIn);
        sortRange(keys + b, values + b, e - b);
        for (uint32_t k = b; k < e; ++k)
          if (integrate(values[k], ray, acc, tally))
            break;
      }
    }
    const bool plain = Kind == CompositeKind::Exact || Kind == CompositeKind::Sampled;
    const Rgba c = plain ? acc : resolvePixel(bp, cm, acc);
    image[static_cast<size_t>(y) * f.width + x] = Pixel4{c.r, c.g, c.b, c.a};
  }
};

} // namespace gpu
} // namespace cellproj
