// SPDX-License-Identifier: BSD-3-Clause
// tetPixels and tetRecords, compiled by Highway for each instruction set it
// knows and chosen at run time. tetPixels finds the rows' crossings side by
// side with rowSpan's operations and then tests the columns they leave
// undecided as coverRow does, or, for faces of a column or two, tests a few
// rows' columns side by side with edgeValue's operations; a column is inside
// where triangleContains says so, and a row's run goes from its first column
// inside to its last, as coverRow's (runInSpan). tetRecords takes
// evaluateRecord's steps, in its order and in double: the planes' depths,
// the entry and exit depth, 1 / q at both ends, the relative depth, the
// length and the scalars. Comparisons pick as the scalar's ternaries do, and
// the one rounding to float is the cast's.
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

// clampedCeil and clampedFloor, lane by lane (NaN to lo).
HWY_INLINE VD ceilIn(VD l, VD lo, VD hi)
{
  return hn::IfThenElse(hn::Ge(l, lo), hn::IfThenElse(hn::Ge(l, hi), hi, hn::Ceil(l)), lo);
}
HWY_INLINE VD floorIn(VD l, VD lo, VD hi)
{
  return hn::IfThenElse(hn::Ge(l, lo), hn::IfThenElse(hn::Ge(l, hi), hi, hn::Floor(l)), lo);
}

// A face's runs (coverRow), a vector of rows at a time: each lane takes
// rowSpan's steps for its row, in rowSpan's order and in double, so each row
// gets rowSpan's columns; then, per row, coverRow's exact test of the
// columns rowSpan leaves undecided (runInSpan) (most rows have none: their run is
// rowSpan's core). A face's rows are few and short (a fine mesh's hold two
// or three pixels of seven or eight columns), so finding the crossings of
// several rows at once costs less than testing every column.
template <class Push>
HWY_INLINE void faceRuns(
  DD d, const TriangleTest& tri, const FaceBox& box, const Region& r, Push& push)
{
  constexpr size_t M = HWY_MAX_BYTES / sizeof(double);
  const int N = static_cast<int>(hn::Lanes(d));
  const RowTest rt = makeRowTest(tri);
  const double eps = 1.1102230246251565e-16;
  const int L = box.lx0, R = box.lx0 + box.nx - 1;
  const VD rowOffset = hn::Mul(hn::Iota(d, 0.0), hn::Set(d, static_cast<double>(r.side)));
  const VD inv = hn::Set(d, r.side == 1 ? 1.0 : 1.0 / r.side), off = hn::Set(d, 0.5 + r.bx);
  const VD vL = hn::Set(d, L), vL1 = hn::Set(d, L - 1), vR = hn::Set(d, R), vR1 = hn::Set(d, R + 1);
  HWY_ALIGN double lo[M], hi[M], coreLo[M], coreHi[M];
  for (int ly = box.ly0; ly < box.ly0 + box.ny; ly += N)
  {
    const VD py = hn::Add(hn::Set(d, r.y(ly) + 0.5), rowOffset);
    // Lanes whose rowSpan has returned: with none (excluded) or with every
    // column to test (all); live: neither yet.
    MD live = hn::Not(hn::FirstN(d, 0)), excluded = hn::FirstN(d, 0), all = excluded;
    VD candLo = hn::Set(d, -1e300), candHi = hn::Set(d, 1e300);
    VD cLo = candLo, cHi = candHi;
    for (int i = 0; i < 3; ++i)
    {
      const EdgeTest& e = tri.e[i];
      const VD c =
        hn::Mul(hn::Set(d, e.sign), hn::Mul(hn::Set(d, e.dx), hn::Sub(py, hn::Set(d, e.oy))));
      if (rt.invK[i] == 0.0)
      {
        const MD in = e.owns ? hn::Ge(c, hn::Zero(d)) : hn::Gt(c, hn::Zero(d));
        excluded = hn::Or(excluded, hn::AndNot(in, live));
        live = hn::And(live, in);
        continue;
      }
      const VD q = hn::Mul(c, hn::Set(d, rt.invK[i]));
      const MD usable = hn::Lt(hn::Abs(q), hn::Set(d, 1e200));
      all = hn::Or(all, hn::AndNot(usable, live));
      live = hn::And(live, usable);
      const VD x = hn::Add(hn::Set(d, e.ox), q);
      const VD tol = hn::Mul(hn::Set(d, 32.0 * eps),
        hn::Add(hn::Add(hn::Add(hn::Abs(q), hn::Set(d, fabs(e.ox))), hn::Abs(x)), hn::Set(d, 8.0)));
      const VD up = hn::Add(x, tol), down = hn::Sub(x, tol);
      if (rt.invK[i] > 0.0)
      {
        candHi = hn::IfThenElse(hn::Lt(up, candHi), up, candHi);
        cHi = hn::IfThenElse(hn::Lt(down, cHi), down, cHi);
      }
      else
      {
        candLo = hn::IfThenElse(hn::Gt(down, candLo), down, candLo);
        cLo = hn::IfThenElse(hn::Gt(up, cLo), up, cLo);
      }
    }
    const VD l = ceilIn(hn::Mul(hn::Sub(candLo, off), inv), vL, vR1);
    const VD h = floorIn(hn::Mul(hn::Sub(candHi, off), inv), vL1, vR);
    hn::Store(l, d, lo);
    hn::Store(h, d, hi);
    hn::Store(ceilIn(hn::Mul(hn::Sub(cLo, off), inv), l, vR1), d, coreLo);
    hn::Store(floorIn(hn::Mul(hn::Sub(cHi, off), inv), vL1, h), d, coreHi);
    const uint64_t skip = maskBits(d, excluded), every = maskBits(d, all);
    const int rows = std::min(N, box.ly0 + box.ny - ly);
    for (int j = 0; j < rows; ++j)
    {
      if ((skip >> j) & 1)
        continue;
      RowSpan s = {L, R, 1, 0};
      if (!((every >> j) & 1))
        s = {static_cast<int>(lo[j]), static_cast<int>(hi[j]), static_cast<int>(coreLo[j]),
          static_cast<int>(coreHi[j])};
      const RowRun run = runInSpan(tri, s, r, r.y(ly + j) + 0.5);
      if (run.n)
        push(run.lx0, ly + j, static_cast<int>(run.n));
    }
  }
}

void CoverTet(
  const TetSetup& t, int width, int height, const Region& r, const TileMask& tile, TetPixels& out)
{
  const DD d;
  const int N = static_cast<int>(hn::Lanes(d));
  out.clear();
  // Lattice columns [lx, lx + count) of row ly.
  auto push = [&](int lx, int ly, int count) {
    out.pushRunUnlessDone(tile, r.x(lx), r.y(ly), count, r.side);
  };
  auto face = [&](const ProjectedVertex& a, const ProjectedVertex& b, const ProjectedVertex& c,
                const FaceBox& box) {
    const TriangleTest tri = makeTriangleTest(a, b, c);
    const int nx = box.nx, rowsPerVector = N / nx;
    if (rowsPerVector < 2)
    {
      faceRuns(d, tri, box, r, push);
      return;
    }
    // Narrow faces: several rows a vector, every column tested, lane i at
    // column i % nx of row i / nx.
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
      const uint64_t m = maskBits(
        d, hn::And(hn::FirstN(d, static_cast<size_t>(rows * nx)), insideTriangle(d, tri, px, py)));
      for (int j = 0; m && j < rows; ++j)
      {
        const uint64_t bits = (m >> (j * nx)) & rowMask;
        if (!bits)
          continue;
        const int first = static_cast<int>(hwy::Num0BitsBelowLS1Bit_Nonzero64(bits));
        const int last = 63 - static_cast<int>(hwy::Num0BitsAboveMS1Bit_Nonzero64(bits));
        push(box.lx0 + first, ly + j, last - first + 1);
      }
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
