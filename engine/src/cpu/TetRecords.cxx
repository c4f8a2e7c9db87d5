// SPDX-License-Identifier: BSD-3-Clause
// tetPixels and tetRecords, compiled by Highway for each instruction set it
// knows and chosen at run time. tetPixels tests a row's columns side by side
// with edgeValue's operations; a column is inside where triangleContains
// says so, and a row's run goes from its first column inside to its last,
// as coverRow's. tetRecords takes evaluateRecord's steps, in its order and
// in double: the planes' depths, the entry and exit depth, 1 / q at both
// ends, the relative depth, the length and the scalars. Comparisons pick as
// the scalar's ternaries do, and the one rounding to float is the cast's.
// The build compiles this file without FMA contraction (a fused multiply-add
// rounds once where the scalar code rounds twice, and an edge's sign could
// change).
#include "cpu/TetRecords.h"

#if CELLPROJ_HAVE_HWY
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "cpu/TetRecords.cxx"
#include "hwy/foreach_target.h" // IWYU pragma: keep

#include "hwy/highway.h"

#include <string.h>

#include <algorithm>

HWY_BEFORE_NAMESPACE();
namespace cellproj
{
namespace HWY_NAMESPACE
{
namespace hn = hwy::HWY_NAMESPACE;
using DD = hn::ScalableTag<double>;
using DF = hn::Rebind<float, DD>;
using VD = hn::Vec<DD>;

using MD = hn::Mask<DD>;

// Whether the lanes' pixel centres (px, py) are inside edge e: edgeContains.
// ey is e.dx (py - e.oy).
HWY_INLINE MD insideEdge(DD d, const EdgeTest& e, VD ey, VD px)
{
  const VD v = hn::Mul(
    hn::Set(d, e.sign), hn::Sub(ey, hn::Mul(hn::Set(d, e.dy), hn::Sub(px, hn::Set(d, e.ox)))));
  return e.owns ? hn::Ge(v, hn::Zero(d)) : hn::Gt(v, hn::Zero(d));
}

HWY_INLINE MD insideTriangle(DD d, const TriangleTest& tri, VD px, VD py)
{
  MD in = hn::Not(hn::FirstN(d, 0));
  for (int k = 0; k < 3; ++k)
  {
    const EdgeTest& e = tri.e[k];
    in =
      hn::And(in, insideEdge(d, e, hn::Mul(hn::Set(d, e.dx), hn::Sub(py, hn::Set(d, e.oy))), px));
  }
  return in;
}

HWY_INLINE uint64_t maskBits(DD d, MD m)
{
  uint8_t bits[8] = {};
  hn::StoreMaskBits(d, m, bits);
  uint64_t b;
  memcpy(&b, bits, sizeof b);
  return b;
}

void CoverTet(
  const TetSetup& t, int width, int height, const Region& r, const TileMask& tile, TetPixels& out)
{
  const DD d;
  const int N = static_cast<int>(hn::Lanes(d));
  out.clear();
  auto push = [&](int lx, int ly) { out.pushUnlessDone(tile, r.x(lx), r.y(ly)); };
  auto pushImage = [&](int x, int y, uint32_t) { out.pushUnlessDone(tile, x, y); };
  // Lane i's column offset, in pixels.
  const VD lanes = hn::Mul(hn::Iota(d, 0.0), hn::Set(d, static_cast<double>(r.side)));
  auto face = [&](const ProjectedVertex& a, const ProjectedVertex& b, const ProjectedVertex& c,
                const FaceBox& box) {
    if (box.nx > VectorCoverage::MaxColumns)
    {
      coverFace(a, b, c, box, r, pushImage);
      return;
    }
    const TriangleTest tri = makeTriangleTest(a, b, c);
    const int nx = box.nx, rowsPerVector = N / nx;
    if (rowsPerVector >= 2)
    {
      // Narrow faces (most of a fine mesh's): several rows a vector, lane
      // i at column i % nx of row i / nx.
      HWY_ALIGN double col[HWY_MAX_BYTES / sizeof(double)], row[HWY_MAX_BYTES / sizeof(double)];
      for (int i = 0, cx = 0, cy = 0; i < N; ++i)
      {
        col[i] = cx, row[i] = cy;
        if (++cx == nx)
          cx = 0, ++cy;
      }
      const VD side = hn::Set(d, static_cast<double>(r.side));
      const VD px = hn::Add(hn::Set(d, r.x(box.lx0) + 0.5), hn::Mul(hn::Load(d, col), side));
      const VD rowOffset = hn::Mul(hn::Load(d, row), side);
      const uint64_t rowMask = (uint64_t(1) << nx) - 1;
      for (int ly = box.ly0; ly < box.ly0 + box.ny; ly += rowsPerVector)
      {
        const int rows = std::min(rowsPerVector, box.ly0 + box.ny - ly);
        const VD py = hn::Add(hn::Set(d, r.y(ly) + 0.5), rowOffset);
        const uint64_t m = maskBits(d,
          hn::And(hn::FirstN(d, static_cast<size_t>(rows * nx)), insideTriangle(d, tri, px, py)));
        for (int j = 0; m && j < rows; ++j)
        {
          const uint64_t bits = (m >> (j * nx)) & rowMask;
          if (!bits)
            continue;
          const int first = static_cast<int>(hwy::Num0BitsBelowLS1Bit_Nonzero64(bits));
          const int last = 63 - static_cast<int>(hwy::Num0BitsAboveMS1Bit_Nonzero64(bits));
          for (int k = first; k <= last; ++k)
            push(box.lx0 + k, ly + j);
        }
      }
      return;
    }
    for (int ly = box.ly0; ly < box.ly0 + box.ny; ++ly)
    {
      const VD py = hn::Set(d, r.y(ly) + 0.5);
      int first = -1, last = -1;
      for (int c0 = 0; c0 < nx; c0 += N)
      {
        const VD px = hn::Add(hn::Set(d, r.x(box.lx0 + c0) + 0.5), lanes);
        const uint64_t m = maskBits(
          d, hn::And(hn::FirstN(d, static_cast<size_t>(nx - c0)), insideTriangle(d, tri, px, py)));
        if (!m)
          continue;
        if (first < 0)
          first = c0 + static_cast<int>(hwy::Num0BitsBelowLS1Bit_Nonzero64(m));
        last = c0 + 63 - static_cast<int>(hwy::Num0BitsAboveMS1Bit_Nonzero64(m));
      }
      for (int k = first; first >= 0 && k <= last; ++k)
        push(box.lx0 + k, ly);
    }
  };
  forEachCoverFace(t, width, height, r, face);
}

void TetRecords(const TetSetup& t, const DepthMap& dm, TetPixels& px)
{
  const DD d;
  const DF df;
  const size_t N = hn::Lanes(d);
  const VD ox = hn::Set(d, t.v[0].x), oy = hn::Set(d, t.v[0].y);
  const VD zmin = hn::Set(d, t.zmin), zmax = hn::Set(d, t.zmax);
  const VD oz = hn::Set(d, t.v[0].z), one = hn::Set(d, 1.0), c = hn::Set(d, dm.c);
  const double rcs = dm.perspective ? dm.ref * dm.c : dm.c;
  const VD rc = hn::Set(d, rcs), negRc = hn::Set(d, -rcs);
  VD plane[4][3];
  for (int f = 0; f < 4; ++f)
    for (int k = 0; k < 3; ++k)
      plane[f][k] = hn::Set(d, t.plane[f][k]);
  const VD g0 = hn::Set(d, t.grad[0]), g1 = hn::Set(d, t.grad[1]);
  const VD g2 = hn::Set(d, t.grad[2]), g3 = hn::Set(d, t.grad[3]);
  const auto cell = hn::Set(df, t.cellScalar);
  for (size_t i = 0; i < px.n; i += N)
  {
    const VD X = hn::Sub(hn::LoadU(d, &px.x[i]), ox);
    const VD Y = hn::Sub(hn::LoadU(d, &px.y[i]), oy);
    VD zin = zmax, zout = zmin;
    for (int f = 0; f < 4; ++f)
    {
      if (!t.kind[f])
        continue;
      const VD z = hn::Add(hn::Add(hn::Mul(plane[f][0], X), hn::Mul(plane[f][1], Y)), plane[f][2]);
      if (t.kind[f] == 1)
        zin = hn::IfThenElse(hn::Lt(z, zin), z, zin);
      else
        zout = hn::IfThenElse(hn::Gt(z, zout), z, zout);
    }
    zin = hn::IfThenElse(hn::Lt(zin, zmin), zmin, zin);
    zout = hn::IfThenElse(hn::Gt(zout, zmax), zmax, zout);
    zout = hn::IfThenElse(hn::Gt(zout, zin), zin, zout);
    VD rin = one, rout = one;
    if (dm.perspective)
    {
      rin = hn::Div(one, hn::Add(one, hn::Mul(c, hn::Add(oz, zin))));
      rout = hn::Div(one, hn::Add(one, hn::Mul(c, hn::Add(oz, zout))));
    }
    hn::StoreU(hn::DemoteTo(df, hn::Mul(hn::Mul(negRc, hn::Add(oz, zin)), rin)), df, &px.dIn[i]);
    hn::StoreU(hn::DemoteTo(df, hn::Mul(hn::Mul(hn::Mul(rc, hn::Sub(zin, zout)), rin), rout)), df,
      &px.length[i]);
    if (t.constant)
    {
      hn::StoreU(cell, df, &px.sIn[i]);
      hn::StoreU(cell, df, &px.sOut[i]);
      continue;
    }
    const VD base = hn::Add(hn::Add(hn::Mul(g0, X), hn::Mul(g1, Y)), g3);
    hn::StoreU(hn::DemoteTo(df, hn::Mul(hn::Add(base, hn::Mul(g2, zin)), rin)), df, &px.sIn[i]);
    hn::StoreU(hn::DemoteTo(df, hn::Mul(hn::Add(base, hn::Mul(g2, zout)), rout)), df, &px.sOut[i]);
  }
}

} // namespace HWY_NAMESPACE
} // namespace cellproj
HWY_AFTER_NAMESPACE();
#endif

#if !CELLPROJ_HAVE_HWY || HWY_ONCE
namespace cellproj
{

#if CELLPROJ_HAVE_HWY
HWY_EXPORT(CoverTet);
HWY_EXPORT(TetRecords);
#endif

void tetPixels(const TetSetup& t, int width, int height, const Region& r, const TileMask& tile,
  TetPixels& pixels)
{
#if CELLPROJ_HAVE_HWY
  HWY_DYNAMIC_DISPATCH(CoverTet)(t, width, height, r, tile, pixels);
#else
  pixels.clear();
  auto push = [&](int x, int y, uint32_t) { pixels.pushUnlessDone(tile, x, y); };
  coverPixels(t, width, height, r, push);
#endif
}

void tetRecords(const TetSetup& t, const DepthMap& dm, TetPixels& pixels)
{
#if CELLPROJ_HAVE_HWY
  HWY_DYNAMIC_DISPATCH(TetRecords)(t, dm, pixels);
#else
  for (size_t i = 0; i < pixels.n; ++i)
  {
    const Segment s = evaluateRecord(t, dm, pixels.x[i], pixels.y[i]);
    pixels.dIn[i] = s.dIn, pixels.length[i] = s.length;
    pixels.sIn[i] = s.sIn, pixels.sOut[i] = s.sOut;
  }
#endif
}

} // namespace cellproj
#endif
