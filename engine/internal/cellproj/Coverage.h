// SPDX-License-Identifier: BSD-3-Clause
// Which pixels a tetrahedron covers, within a lattice of pixels (a hash
// block's share of a tile or pass): shared by the CPU and GPU backends.
#pragma once

#include "Geometry.h"

#include <stdint.h>

namespace cellproj
{

// The pixels of one pass (GPU) or tile (CPU): the lattice of hash block
// (bx, by) with side S (pixel (bx + lx S, by + ly S)), lattice rows
// [ly0, ly1) and columns [lx0, lx1) of the lw the image has. S = 1 is the
// plain image. Pixel-in-pass index: lx + (ly - ly0) lw.
struct Region
{
  int bx, by, side;
  int ly0, ly1;
  int lw; // lattice columns of the image
  int lx0 = 0, lx1 = 1 << 30;
  CP_HD uint32_t pixels() const
  {
    return static_cast<uint32_t>(lw) * static_cast<uint32_t>(ly1 - ly0);
  }
  // Image column and row of lattice column lx and row ly, and the pixel's
  // index in the pass.
  CP_HD int x(int lx) const { return bx + lx * side; }
  CP_HD int y(int ly) const { return by + ly * side; }
  CP_HD uint32_t index(int lx, int ly) const
  {
    return static_cast<uint32_t>(ly - ly0) * static_cast<uint32_t>(lw) + static_cast<uint32_t>(lx);
  }
};

// Smallest l >= 0 with b + l s >= v, and largest l with b + l s <= v.
// (Side 1, the plain image, skips the integer division: it is slow, and a
// face's box takes four.)
CP_INLINE int latticeCeil(int v, int b, int s)
{
  return v <= b ? 0 : s == 1 ? v - b : (v - b + s - 1) / s;
}
CP_INLINE int latticeFloor(int v, int b, int s)
{
  return v < b ? -1 : s == 1 ? v - b : (v - b) / s;
}

CP_INLINE float min3(float a, float b, float c)
{
  return a < b ? (a < c ? a : c) : (b < c ? b : c);
}
CP_INLINE float max3(float a, float b, float c)
{
  return a > b ? (a > c ? a : c) : (b > c ? b : c);
}

// Pixel bounds of a tetrahedron; empty when x1 < x0 or y1 < y0.
struct PixelBox
{
  int x0, x1, y0, y1;
  CP_HD bool empty() const { return x1 < x0 || y1 < y0; }
};

CP_INLINE PixelBox pixelBox(const ProjectedVertex v[4], int width, int height)
{
  float xl = v[0].x, xh = v[0].x, yl = v[0].y, yh = v[0].y;
  for (int i = 1; i < 4; ++i)
  {
    xl = v[i].x < xl ? v[i].x : xl;
    xh = v[i].x > xh ? v[i].x : xh;
    yl = v[i].y < yl ? v[i].y : yl;
    yh = v[i].y > yh ? v[i].y : yh;
  }
  PixelBox b;
  pixelSpan(xl, xh, width, b.x0, b.x1);
  pixelSpan(yl, yh, height, b.y0, b.y1);
  return b;
}

// Whether a pixel box reaches the image rows a region's lattice rows span.
CP_INLINE bool boxMeetsRows(const PixelBox& b, const Region& r)
{
  return !b.empty() && b.y1 >= r.y(r.ly0) && b.y0 <= r.y(r.ly1 - 1);
}

// The lattice pixels of region r that can hold face (a, b, c): its pixel
// span (pixelSpan, as the CPU) cut to the region. False when none.
struct FaceBox
{
  int lx0, ly0, nx, ny;
};

CP_INLINE bool faceBox(const ProjectedVertex& a, const ProjectedVertex& b, const ProjectedVertex& c,
  int width, int height, const Region& r, FaceBox& box)
{
  int x0, x1, y0, y1;
  pixelSpan(min3(a.x, b.x, c.x), max3(a.x, b.x, c.x), width, x0, x1);
  pixelSpan(min3(a.y, b.y, c.y), max3(a.y, b.y, c.y), height, y0, y1);
  int ly0 = latticeCeil(y0, r.by, r.side), ly1 = latticeFloor(y1, r.by, r.side);
  ly0 = ly0 > r.ly0 ? ly0 : r.ly0;
  ly1 = ly1 < r.ly1 - 1 ? ly1 : r.ly1 - 1;
  int lx0 = latticeCeil(x0, r.bx, r.side), lx1 = latticeFloor(x1, r.bx, r.side);
  lx0 = lx0 > r.lx0 ? lx0 : r.lx0;
  lx1 = lx1 < r.lw - 1 ? lx1 : r.lw - 1;
  lx1 = lx1 < r.lx1 - 1 ? lx1 : r.lx1 - 1;
  box.lx0 = lx0;
  box.ly0 = ly0;
  box.nx = lx1 - lx0 + 1;
  box.ny = ly1 - ly0 + 1;
  return box.nx > 0 && box.ny > 0;
}

// A face's edges prepared for whole rows: which pixels of a row lie inside
// an edge follows from where the edge crosses the row. A pixel is inside
// when k (px - ox) < c, k = sign dy, c = sign dx (py - oy) (edgeValue > 0),
// so the crossing is ox + c / k. How far the rounded edge function's zero
// can lie from the computed crossing is bounded by tol (a few ulps of the
// terms; large only for edges that are nearly horizontal), so pixels
// farther than tol from every crossing are decided without evaluating the
// edges, and those between get the exact test (triangleContains): the set
// is the one testing every pixel gives, which keeps shared edges crack-free.
// The OpenMP backend takes rowSpan's steps for a vector of rows at once
// (faceRuns, src/cpu/TetRecords.cxx): a change here is one there too
// (TestTetRecords checks that they agree).
struct RowTest
{
  double invK[3]; // 1 / k, or 0 where k = 0 (edge parallel to the rows)
};

CP_INLINE RowTest makeRowTest(const TriangleTest& tri)
{
  RowTest r;
  for (int i = 0; i < 3; ++i)
  {
    const double k = tri.e[i].sign * tri.e[i].dy;
    r.invK[i] = k != 0.0 ? 1.0 / k : 0.0;
  }
  return r;
}

// The lattice columns of one row that may be inside ([lo, hi]) and those
// certainly inside ([coreLo, coreHi], empty when coreLo > coreHi); false
// when none can be.
struct RowSpan
{
  int lo, hi, coreLo, coreHi;
};

CP_INLINE bool rowSpan(
  const TriangleTest& tri, const RowTest& rt, double py, int bx, int side, int L, int R, RowSpan& s)
{
  const double eps = 1.1102230246251565e-16;
  double candLo = -1e300, candHi = 1e300, coreLo = -1e300, coreHi = 1e300;
  for (int i = 0; i < 3; ++i)
  {
    const EdgeTest& e = tri.e[i];
    const double c = e.sign * (e.dx * (py - e.oy));
    if (rt.invK[i] == 0.0)
    {
      // Parallel to the row: edgeValue is c exactly, for every pixel.
      if (!(c > 0.0 || (c == 0.0 && e.owns)))
        return false;
      continue;
    }
    const double q = c * rt.invK[i];
    if (!(fabs(q) < 1e200)) // no usable crossing (or NaN input): test every pixel
    {
      s.lo = L;
      s.hi = R;
      s.coreLo = 1;
      s.coreHi = 0;
      return L <= R;
    }
    const double x = e.ox + q;
    // The 8 also covers rounding in the column conversion below (bx < 8).
    const double tol = 32.0 * eps * (fabs(q) + fabs(e.ox) + fabs(x) + 8.0);
    if (rt.invK[i] > 0.0)
    {
      candHi = x + tol < candHi ? x + tol : candHi;
      coreHi = x - tol < coreHi ? x - tol : coreHi;
    }
    else
    {
      candLo = x - tol > candLo ? x - tol : candLo;
      coreLo = x + tol > coreLo ? x + tol : coreLo;
    }
  }
  // Pixel centre px = bx + l side + 0.5.
  const double inv = side == 1 ? 1.0 : 1.0 / side, off = 0.5 + bx;
  s.lo = clampedCeil((candLo - off) * inv, L, R + 1);
  s.hi = clampedFloor((candHi - off) * inv, L - 1, R);
  s.coreLo = clampedCeil((coreLo - off) * inv, s.lo, R + 1);
  s.coreHi = clampedFloor((coreHi - off) * inv, L - 1, s.hi);
  return s.lo <= s.hi;
}

// The pixels of one lattice row that a face covers: a run of columns
// [lx0, lx0 + n), since each edge function is monotonic along a row (so is
// its rounding), which makes each edge's side of the row one interval.
// Found from rowSpan's core and the exact test of the columns beside it.
struct RowRun
{
  int lx0;
  uint32_t n;
};

// A coverage face prepared for its rows (coverRow): the exact test, the
// row test where the face is more than a few columns wide (worth it there),
// and the face box's columns [L, R]. The CPU's coverPixels and the GPU's
// warp walk both set faces up here.
struct FaceRows
{
  TriangleTest tri;
  RowTest rt;
  bool spans;
  int L, R;
};

CP_INLINE FaceRows makeFaceRows(
  const ProjectedVertex& a, const ProjectedVertex& b, const ProjectedVertex& c, const FaceBox& box)
{
  FaceRows f;
  f.tri = makeTriangleTest(a, b, c);
  f.spans = box.nx > 6;
  f.rt = f.spans ? makeRowTest(f.tri) : RowTest();
  f.L = box.lx0;
  f.R = box.lx0 + box.nx - 1;
  return f;
}

CP_INLINE bool rowColumnInside(
  const TriangleTest& tri, const RowSpan& s, const Region& r, int lx, double py)
{
  return (lx >= s.coreLo && lx <= s.coreHi) || triangleContains(tri, r.x(lx) + 0.5, py);
}

// The run of span s (of the row at pixel centre py) that lies in tri: from
// its first column inside to its last, the core taken as inside untested.
CP_INLINE RowRun runInSpan(const TriangleTest& tri, const RowSpan& s, const Region& r, double py)
{
  RowRun run = {0, 0u};
  int a = s.lo;
  while (a <= s.hi && !rowColumnInside(tri, s, r, a, py))
    ++a;
  if (a > s.hi)
    return run;
  int b = s.hi;
  while (b > a && !rowColumnInside(tri, s, r, b, py))
    --b;
  run.lx0 = a;
  run.n = static_cast<uint32_t>(b - a + 1);
  return run;
}

CP_INLINE RowRun coverRow(const FaceRows& f, const Region& r, int ly)
{
  const double py = r.y(ly) + 0.5;
  RowSpan s = {f.L, f.R, 1, 0};
  if (f.spans && !rowSpan(f.tri, f.rt, py, r.bx, r.side, f.L, f.R, s))
    return RowRun{0, 0u};
  return runInSpan(f.tri, s, r, py);
}

// Calls g(a, b, c, box) for each coverage face (a, b, c) of t with lattice
// pixels of region r in its box.
template <class G>
CP_INLINE void forEachCoverFace(const TetSetup& t, int width, int height, const Region& r, G& g)
{
  for (int face = 0; face < 4; ++face)
  {
    if (!(t.cover & (1u << face)))
      continue;
    int fv[3];
    faceVertices(face, fv);
    FaceBox box;
    if (faceBox(t.v[fv[0]], t.v[fv[1]], t.v[fv[2]], width, height, r, box))
      g(t.v[fv[0]], t.v[fv[1]], t.v[fv[2]], box);
  }
}

// Calls f(x, y, pixelInPass) for every pixel of region r in box whose centre
// lies in face (a, b, c), row by row (coverRow); returns how many.
template <class F>
CP_INLINE uint32_t coverFace(const ProjectedVertex& a, const ProjectedVertex& b,
  const ProjectedVertex& c, const FaceBox& box, const Region& r, F& f)
{
  uint32_t n = 0;
  const FaceRows rows = makeFaceRows(a, b, c, box);
  for (int ly = box.ly0; ly < box.ly0 + box.ny; ++ly)
  {
    const RowRun run = coverRow(rows, r, ly);
    for (int lx = run.lx0; lx < run.lx0 + static_cast<int>(run.n); ++lx)
      f(r.x(lx), r.y(ly), r.index(lx, ly));
    n += run.n;
  }
  return n;
}

// Calls f(x, y, pixelInPass) for every pixel of the region whose centre lies
// in a coverage face; returns how many. The CPU backend, the GPU's count and
// emit functors and its warp kernels all go through coverRow, so they agree.
template <class F>
CP_INLINE uint32_t coverPixels(const TetSetup& t, int width, int height, const Region& r, F& f)
{
  uint32_t n = 0;
  auto face = [&](const ProjectedVertex& a, const ProjectedVertex& b, const ProjectedVertex& c,
                const FaceBox& box) { n += coverFace(a, b, c, box, r, f); };
  forEachCoverFace(t, width, height, r, face);
  return n;
}

// Whether coverNarrowBox may stand in for coverPixels: a pixel box at most
// two columns wide and two rows high (a far view's tetrahedra).
CP_INLINE bool narrowBox(const PixelBox& b)
{
  return !b.empty() && b.x1 - b.x0 <= 1 && b.y1 - b.y0 <= 1;
}

// A narrow box's lattice pixels in a region: columns [lx0, lx0 + nx) and
// rows [ly0, ly0 + ny), nx and ny at most 2 (none when either is 0).
struct NarrowLattice
{
  int lx0, ly0, nx, ny;
};

// The lattice pixels of region r in pixel box b, cut as faceBox cuts a
// face's.
CP_INLINE NarrowLattice narrowLattice(const PixelBox& b, const Region& r)
{
  int ly0 = latticeCeil(b.y0, r.by, r.side), ly1 = latticeFloor(b.y1, r.by, r.side);
  ly0 = ly0 > r.ly0 ? ly0 : r.ly0;
  ly1 = ly1 < r.ly1 - 1 ? ly1 : r.ly1 - 1;
  int lx0 = latticeCeil(b.x0, r.bx, r.side), lx1 = latticeFloor(b.x1, r.bx, r.side);
  lx0 = lx0 > r.lx0 ? lx0 : r.lx0;
  lx1 = lx1 < r.lw - 1 ? lx1 : r.lw - 1;
  lx1 = lx1 < r.lx1 - 1 ? lx1 : r.lx1 - 1;
  const bool any = lx0 <= lx1 && ly0 <= ly1;
  return NarrowLattice{lx0, ly0, any ? lx1 - lx0 + 1 : 0, any ? ly1 - ly0 + 1 : 0};
}

// coverPixels for a tetrahedron whose pixel box (pixelBox) is narrowBox,
// given its lattice pixels in r (narrowLattice): each is tested against
// each coverage face, so that no face finds its own box or walks its rows.
// The same pixels: one lies in a face's box (faceBox) exactly when its
// centre lies within the face's float bounds (ceil(lo - 0.5) <= x is
// lo <= x + 0.5, both exact in double), a face box is within the
// tetrahedron's, and a row of at most two columns has no column between the
// two that coverRow tests. f is called pixel by pixel (rows, then columns),
// each pixel's faces in coverPixels' order; NarrowCover.cxx does the same a
// vector of tetrahedra at a time.
template <class F>
CP_INLINE uint32_t coverNarrowBox(const TetSetup& t, const NarrowLattice& b, const Region& r, F& f)
{
  if (!b.nx || !b.ny)
    return 0;
  float lo[4][2], hi[4][2];
  int faces[4], nf = 0;
  for (int face = 0; face < 4; ++face)
  {
    if (!(t.cover & (1u << face)))
      continue;
    int fv[3];
    faceVertices(face, fv);
    const ProjectedVertex &p = t.v[fv[0]], &q = t.v[fv[1]], &s = t.v[fv[2]];
    lo[nf][0] = min3(p.x, q.x, s.x);
    hi[nf][0] = max3(p.x, q.x, s.x);
    lo[nf][1] = min3(p.y, q.y, s.y);
    hi[nf][1] = max3(p.y, q.y, s.y);
    faces[nf++] = face;
  }
  uint32_t n = 0;
  for (int ly = b.ly0; ly < b.ly0 + b.ny; ++ly)
    for (int lx = b.lx0; lx < b.lx0 + b.nx; ++lx)
    {
      const double px = r.x(lx) + 0.5, py = r.y(ly) + 0.5;
      for (int k = 0; k < nf; ++k)
      {
        if (!(px >= lo[k][0] && px <= hi[k][0] && py >= lo[k][1] && py <= hi[k][1]))
          continue;
        int fv[3];
        faceVertices(faces[k], fv);
        if (insideTriangle(t.v[fv[0]], t.v[fv[1]], t.v[fv[2]], px, py))
        {
          f(r.x(lx), r.y(ly), r.index(lx, ly));
          ++n;
        }
      }
    }
  return n;
}

} // namespace cellproj
