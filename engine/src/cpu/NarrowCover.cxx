// SPDX-License-Identifier: BSD-3-Clause
// narrowCover, compiled by Highway for each instruction set it knows and
// chosen at run time. Lane j holds tetrahedron j of a group: for each
// coverage face, its edges as makeEdgeTest prepares them (the endpoints'
// canonical order by selects, the differences in double), then for each of
// the box's four pixel slots the bounds test and the three edgeContains of
// coverNarrowBox. Comparisons pick as the scalar's ternaries do; the
// coordinates are floats widened exactly. The build compiles this file
// without FMA contraction, as TetRecords.cxx.
#include "cpu/NarrowCover.h"

#if CELLPROJ_HAVE_HWY
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "cpu/NarrowCover.cxx"
#include "hwy/foreach_target.h" // IWYU pragma: keep

#include "hwy/highway.h"

HWY_BEFORE_NAMESPACE();
namespace cellproj
{
namespace HWY_NAMESPACE
{
namespace hn = hwy::HWY_NAMESPACE;
using DD = hn::ScalableTag<double>;
using VD = hn::Vec<DD>;
using MD = hn::Mask<DD>;

// An edge a -> b of each lane's face: makeEdgeTest's fields.
struct LaneEdge
{
  VD ox, oy, dx, dy, sign;
  MD owns;
};

HWY_INLINE LaneEdge laneEdge(DD d, VD ax, VD ay, VD bx, VD by)
{
  const MD swap = hn::Or(hn::Lt(bx, ax), hn::And(hn::Eq(bx, ax), hn::Lt(by, ay)));
  LaneEdge e;
  e.ox = hn::IfThenElse(swap, bx, ax);
  e.oy = hn::IfThenElse(swap, by, ay);
  e.dx = hn::Sub(hn::IfThenElse(swap, ax, bx), e.ox);
  e.dy = hn::Sub(hn::IfThenElse(swap, ay, by), e.oy);
  e.sign = hn::IfThenElse(swap, hn::Set(d, -1.0), hn::Set(d, 1.0));
  e.owns = hn::Or(hn::Lt(by, ay), hn::And(hn::Eq(by, ay), hn::Lt(bx, ax)));
  return e;
}

// edgeContains at the lanes' (px, py).
HWY_INLINE MD laneContains(DD d, const LaneEdge& e, VD px, VD py)
{
  const VD v =
    hn::Mul(e.sign, hn::Sub(hn::Mul(e.dx, hn::Sub(py, e.oy)), hn::Mul(e.dy, hn::Sub(px, e.ox))));
  const VD zero = hn::Zero(d);
  return hn::Or(hn::Gt(v, zero), hn::And(hn::Eq(v, zero), e.owns));
}

HWY_INLINE VD min3(VD a, VD b, VD c)
{
  return hn::Min(hn::Min(a, b), c);
}
HWY_INLINE VD max3(VD a, VD b, VD c)
{
  return hn::Max(hn::Max(a, b), c);
}

void NarrowCover(const Region& r, NarrowBatch& b)
{
  const DD d;
  const int N = static_cast<int>(hn::Lanes(d));
  constexpr int MaxLanes = HWY_MAX_BYTES / sizeof(double);
  HWY_ALIGN double vx[4][MaxLanes], vy[4][MaxLanes], px[4][MaxLanes], py[4][MaxLanes];
  HWY_ALIGN double cover[4][MaxLanes], slot[4][MaxLanes];
  for (int g = 0; g < b.n; g += N)
  {
    const int lanes = b.n - g < N ? b.n - g : N;
    for (int j = 0; j < N; ++j)
    {
      // Lanes past the batch repeat its last tetrahedron, with no slots.
      const int i = g + (j < lanes ? j : lanes - 1);
      const TetSetup& t = *b.tet[i];
      const NarrowLattice& l = b.box[i];
      for (int k = 0; k < 4; ++k)
      {
        vx[k][j] = t.v[k].x;
        vy[k][j] = t.v[k].y;
        cover[k][j] = (t.cover >> k) & 1u ? 1.0 : 0.0;
        const int sx = k % 2, sy = k / 2;
        px[k][j] = r.x(l.lx0 + sx) + 0.5;
        py[k][j] = r.y(l.ly0 + sy) + 0.5;
        slot[k][j] = j < lanes && sx < l.nx && sy < l.ny ? 1.0 : 0.0;
      }
    }
    VD hits[4];
    MD live[4];
    VD X[4], Y[4];
    // Slots past the last any lane has are not tested (a far view's boxes
    // are mostly one pixel).
    int slots = 0;
    for (int k = 0; k < 4; ++k)
    {
      hits[k] = hn::Zero(d);
      live[k] = hn::Ne(hn::Load(d, slot[k]), hn::Zero(d));
      X[k] = hn::Load(d, px[k]);
      Y[k] = hn::Load(d, py[k]);
      slots = hn::AllFalse(d, live[k]) ? slots : k + 1;
    }
    const VD one = hn::Set(d, 1.0);
    for (int face = 0; face < 4; ++face)
    {
      const MD covers = hn::Ne(hn::Load(d, cover[face]), hn::Zero(d));
      if (hn::AllFalse(d, covers))
        continue;
      int fv[3];
      faceVertices(face, fv);
      const VD ax = hn::Load(d, vx[fv[0]]), ay = hn::Load(d, vy[fv[0]]);
      const VD bx = hn::Load(d, vx[fv[1]]), by = hn::Load(d, vy[fv[1]]);
      const VD cx = hn::Load(d, vx[fv[2]]), cy = hn::Load(d, vy[fv[2]]);
      const VD loX = min3(ax, bx, cx), hiX = max3(ax, bx, cx);
      const VD loY = min3(ay, by, cy), hiY = max3(ay, by, cy);
      const LaneEdge e0 = laneEdge(d, ax, ay, bx, by);
      const LaneEdge e1 = laneEdge(d, bx, by, cx, cy);
      const LaneEdge e2 = laneEdge(d, cx, cy, ax, ay);
      for (int k = 0; k < slots; ++k)
      {
        MD in = hn::And(covers, live[k]);
        in = hn::And(in, hn::And(hn::Ge(X[k], loX), hn::Le(X[k], hiX)));
        in = hn::And(in, hn::And(hn::Ge(Y[k], loY), hn::Le(Y[k], hiY)));
        if (hn::AllFalse(d, in)) // no lane's centre in the face's bounds
          continue;
        in = hn::And(in, laneContains(d, e0, X[k], Y[k]));
        in = hn::And(in, laneContains(d, e1, X[k], Y[k]));
        in = hn::And(in, laneContains(d, e2, X[k], Y[k]));
        hits[k] = hn::Add(hits[k], hn::IfThenElseZero(in, one));
      }
    }
    for (int k = 0; k < 4; ++k)
    {
      HWY_ALIGN double h[MaxLanes];
      hn::Store(hits[k], d, h);
      for (int j = 0; j < lanes; ++j)
        b.hits[g + j][k] = static_cast<uint8_t>(h[j]);
    }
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
HWY_EXPORT(NarrowCover);
#endif

void narrowCover(const Region& r, NarrowBatch& b)
{
#if CELLPROJ_HAVE_HWY
  HWY_DYNAMIC_DISPATCH(NarrowCover)(r, b);
#else
  for (int i = 0; i < b.n; ++i)
  {
    uint8_t* h = b.hits[i];
    h[0] = h[1] = h[2] = h[3] = 0;
    const NarrowLattice& l = b.box[i];
    auto count = [&](int, int, uint32_t p) {
      // p is the pixel's index in r: its slot from the lattice's corner.
      const int lx = static_cast<int>(p % static_cast<uint32_t>(r.lw));
      const int ly = static_cast<int>(p / static_cast<uint32_t>(r.lw)) + r.ly0;
      ++h[(ly - l.ly0) * 2 + (lx - l.lx0)];
    };
    coverNarrowBox(*b.tet[i], l, r, count);
  }
#endif
}

} // namespace cellproj
#endif
