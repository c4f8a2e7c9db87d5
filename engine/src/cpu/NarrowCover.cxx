// SPDX-License-Identifier: BSD-3-Clause
// narrowCover, compiled by Highway for each instruction set it knows and
// chosen at run time. Lane j holds tetrahedron j of a group: its set-up as
// setupCoverage and setupPlanes compute it, and for each coverage face its
// edges as makeEdgeTest prepares them (the endpoints' canonical order by
// selects, the differences in double), then for each of the box's four
// pixel slots the bounds test and the three edgeContains of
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

// edgeValue at the lanes' (px, py).
HWY_INLINE VD laneEdgeValue(const LaneEdge& e, VD px, VD py)
{
  return hn::Mul(
    e.sign, hn::Sub(hn::Mul(e.dx, hn::Sub(py, e.oy)), hn::Mul(e.dy, hn::Sub(px, e.ox))));
}

// edgeContains at the lanes' (px, py).
HWY_INLINE MD laneContains(DD d, const LaneEdge& e, VD px, VD py)
{
  const VD v = laneEdgeValue(e, px, py);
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

// Lane j's tetrahedron's set-up, as evaluateRecordOn reads it.
struct LaneSetup
{
  VD ox, oy, oz, zmin, zmax, g[4], cell;
  VD plane[4][3]; // setupPlanes' floats, widened
  MD entry[4], exit[4];
  MD constant;
};

constexpr int MaxLanes = HWY_MAX_BYTES / sizeof(double);

// relativeVertices for the lanes' tetrahedra.
HWY_INLINE void laneRelative(DD d, const double (&vx)[4][MaxLanes], const double (&vy)[4][MaxLanes],
  const double (&vz)[4][MaxLanes], VD (&P)[4][3])
{
  const VD x0 = hn::Load(d, vx[0]), y0 = hn::Load(d, vy[0]), z0 = hn::Load(d, vz[0]);
  for (int i = 0; i < 4; ++i)
  {
    P[i][0] = hn::Sub(hn::Load(d, vx[i]), x0);
    P[i][1] = hn::Sub(hn::Load(d, vy[i]), y0);
    P[i][2] = hn::Sub(hn::Load(d, vz[i]), z0);
  }
}

// setupCoverage for the lanes' tetrahedra (vertices (vx, vy, vz), scalars
// vs): the w range and the scalar's gradient, rounded to float as TetSetup
// keeps them, each face's cover bit, and the lanes that are not degenerate.
HWY_INLINE MD laneCoverage(DD d, const DepthMap& dm, const double (&vx)[4][MaxLanes],
  const double (&vy)[4][MaxLanes], const double (&vz)[4][MaxLanes], const double (&vs)[4][MaxLanes],
  const VD (&P)[4][3], LaneSetup& ls, MD (&cover)[4])
{
  const hn::Rebind<float, DD> df;
  auto toFloat = [&](VD v) { return hn::PromoteTo(d, hn::DemoteTo(df, v)); };
  const VD zero = hn::Zero(d);
  VD st[4];
  VD zmin = zero, zmax = zero;
  for (int i = 0; i < 4; ++i)
  {
    const VD ratio = dm.perspective
      ? hn::Add(hn::Set(d, 1.0), hn::Mul(hn::Set(d, dm.c), hn::Load(d, vz[i])))
      : hn::Set(d, 1.0);
    st[i] = hn::Mul(hn::Load(d, vs[i]), ratio);
    zmin = hn::IfThenElse(hn::Lt(P[i][2], zmin), P[i][2], zmin);
    zmax = hn::IfThenElse(hn::Gt(P[i][2], zmax), P[i][2], zmax);
  }
  ls.zmin = toFloat(zmin);
  ls.zmax = toFloat(zmax);
  const VD* a = P[1];
  const VD* b = P[2];
  const VD* c = P[3];
  const VD bc[3] = {hn::Sub(hn::Mul(b[1], c[2]), hn::Mul(b[2], c[1])),
    hn::Sub(hn::Mul(b[2], c[0]), hn::Mul(b[0], c[2])),
    hn::Sub(hn::Mul(b[0], c[1]), hn::Mul(b[1], c[0]))};
  const VD det = hn::Add(hn::Add(hn::Mul(a[0], bc[0]), hn::Mul(a[1], bc[1])), hn::Mul(a[2], bc[2]));
  auto length2 = [&](const VD* v) {
    return hn::Add(hn::Add(hn::Mul(v[0], v[0]), hn::Mul(v[1], v[1])), hn::Mul(v[2], v[2]));
  };
  const VD bound = hn::Mul(hn::Mul(hn::Mul(hn::Set(d, 1e-14), length2(a)), length2(b)), length2(c));
  const VD sum = hn::Add(hn::Add(hn::Add(st[0], st[1]), st[2]), st[3]);
  // Finite: x - x is 0 (NaN for infinities and NaN).
  const MD ok = hn::And(hn::Gt(hn::Mul(det, det), bound), hn::Eq(hn::Sub(sum, sum), zero));
  const VD invDet = hn::Div(hn::Set(d, 1.0), det);
  const VD r1 = hn::Sub(st[1], st[0]), r2 = hn::Sub(st[2], st[0]), r3 = hn::Sub(st[3], st[0]);
  const VD ca[3] = {hn::Sub(hn::Mul(c[1], a[2]), hn::Mul(c[2], a[1])),
    hn::Sub(hn::Mul(c[2], a[0]), hn::Mul(c[0], a[2])),
    hn::Sub(hn::Mul(c[0], a[1]), hn::Mul(c[1], a[0]))};
  const VD ab[3] = {hn::Sub(hn::Mul(a[1], b[2]), hn::Mul(a[2], b[1])),
    hn::Sub(hn::Mul(a[2], b[0]), hn::Mul(a[0], b[2])),
    hn::Sub(hn::Mul(a[0], b[1]), hn::Mul(a[1], b[0]))};
  for (int i = 0; i < 3; ++i)
    ls.g[i] = toFloat(hn::Mul(
      hn::Add(hn::Add(hn::Mul(r1, bc[i]), hn::Mul(r2, ca[i])), hn::Mul(r3, ab[i])), invDet));
  ls.g[3] = toFloat(st[0]);
  // triangleArea2 of each face: edgeValue of its first edge at its third
  // vertex.
  for (int f = 0; f < 4; ++f)
  {
    int fv[3];
    faceVertices(f, fv);
    const VD ax = hn::Load(d, vx[fv[0]]), ay = hn::Load(d, vy[fv[0]]);
    const VD cx = hn::Load(d, vx[fv[2]]), cy = hn::Load(d, vy[fv[2]]);
    const LaneEdge e = laneEdge(d, ax, ay, hn::Load(d, vx[fv[1]]), hn::Load(d, vy[fv[1]]));
    cover[f] = hn::And(ok, hn::Gt(laneEdgeValue(e, cx, cy), zero));
  }
  return ok;
}

// setupPlanes for the lanes' tetrahedra (relative vertices P): each face's
// normal, its plane (rounded to float, as TetSetup keeps it) and whether the
// ray enters or leaves through it.
HWY_INLINE void lanePlanes(DD d, const VD (&P)[4][3], LaneSetup& ls)
{
  const hn::Rebind<float, DD> df;
  const VD zero = hn::Zero(d);
  for (int f = 0; f < 4; ++f)
  {
    int fv[3];
    faceVertices(f, fv);
    const VD* p0 = P[fv[0]];
    const VD* p1 = P[fv[1]];
    const VD* p2 = P[fv[2]];
    const VD u[3] = {hn::Sub(p1[0], p0[0]), hn::Sub(p1[1], p0[1]), hn::Sub(p1[2], p0[2])};
    const VD w[3] = {hn::Sub(p2[0], p0[0]), hn::Sub(p2[1], p0[1]), hn::Sub(p2[2], p0[2])};
    const VD n0 = hn::Sub(hn::Mul(u[1], w[2]), hn::Mul(u[2], w[1]));
    const VD n1 = hn::Sub(hn::Mul(u[2], w[0]), hn::Mul(u[0], w[2]));
    const VD n2 = hn::Sub(hn::Mul(u[0], w[1]), hn::Mul(u[1], w[0]));
    const VD nl2 = hn::Add(hn::Add(hn::Mul(n0, n0), hn::Mul(n1, n1)), hn::Mul(n2, n2));
    const MD seen = hn::Gt(hn::Mul(n2, n2), hn::Mul(hn::Set(d, 1e-18), nl2));
    const VD invN = hn::Div(hn::Set(d, -1.0), n2);
    const VD pa = hn::Mul(n0, invN), pb = hn::Mul(n1, invN);
    const VD pc = hn::Sub(hn::Sub(p0[2], hn::Mul(pa, p0[0])), hn::Mul(pb, p0[1]));
    const VD plane[3] = {pa, pb, pc};
    for (int k = 0; k < 3; ++k)
      ls.plane[f][k] = hn::IfThenElse(seen, hn::PromoteTo(d, hn::DemoteTo(df, plane[k])), zero);
    const VD at = hn::Add(hn::Add(hn::Mul(pa, P[f][0]), hn::Mul(pb, P[f][1])), pc);
    const MD in = hn::Lt(P[f][2], at);
    ls.entry[f] = hn::And(seen, in);
    ls.exit[f] = hn::AndNot(in, seen);
  }
}

// evaluateRecordOn at the lanes' (px, py): segment fields into out[4] (dIn,
// length, sIn, sOut), each rounded to float once.
HWY_INLINE void laneRecord(DD d, const LaneSetup& t, const DepthMap& dm, VD px, VD py, VD (&out)[4])
{
  const VD X = hn::Sub(px, t.ox), Y = hn::Sub(py, t.oy);
  VD zin = t.zmax, zout = t.zmin;
  for (int f = 0; f < 4; ++f)
  {
    const VD z =
      hn::Add(hn::Add(hn::Mul(t.plane[f][0], X), hn::Mul(t.plane[f][1], Y)), t.plane[f][2]);
    zin = hn::IfThenElse(hn::And(t.entry[f], hn::Lt(z, zin)), z, zin);
    zout = hn::IfThenElse(hn::And(t.exit[f], hn::Gt(z, zout)), z, zout);
  }
  zin = hn::IfThenElse(hn::Lt(zin, t.zmin), t.zmin, zin);
  zout = hn::IfThenElse(hn::Gt(zout, t.zmax), t.zmax, zout);
  zout = hn::IfThenElse(hn::Gt(zout, zin), zin, zout);
  const VD one = hn::Set(d, 1.0);
  VD rin = one, rout = one;
  if (dm.perspective)
  {
    const VD c = hn::Set(d, dm.c);
    rin = hn::Div(one, hn::Add(one, hn::Mul(c, hn::Add(t.oz, zin))));
    rout = hn::Div(one, hn::Add(one, hn::Mul(c, hn::Add(t.oz, zout))));
  }
  const double rcs = dm.perspective ? dm.ref * dm.c : dm.c;
  out[0] = hn::Mul(hn::Mul(hn::Set(d, -rcs), hn::Add(t.oz, zin)), rin);
  out[1] = hn::Mul(hn::Mul(hn::Mul(hn::Set(d, rcs), hn::Sub(zin, zout)), rin), rout);
  const VD base = hn::Add(hn::Add(hn::Mul(t.g[0], X), hn::Mul(t.g[1], Y)), t.g[3]);
  out[2] = hn::IfThenElse(t.constant, t.cell, hn::Mul(hn::Add(base, hn::Mul(t.g[2], zin)), rin));
  out[3] = hn::IfThenElse(t.constant, t.cell, hn::Mul(hn::Add(base, hn::Mul(t.g[2], zout)), rout));
}

void NarrowCover(const Region& r, const DepthMap& dm, NarrowBatch& b)
{
  const DD d;
  const int N = static_cast<int>(hn::Lanes(d));
  HWY_ALIGN double vx[4][MaxLanes], vy[4][MaxLanes], vz[4][MaxLanes], vs[4][MaxLanes];
  HWY_ALIGN double px[4][MaxLanes], py[4][MaxLanes], slot[4][MaxLanes];
  HWY_ALIGN double cell[MaxLanes], constant[MaxLanes];
  for (int g = 0; g < b.n; g += N)
  {
    const int lanes = b.n - g < N ? b.n - g : N;
    for (int j = 0; j < N; ++j)
    {
      // Lanes past the batch repeat its last tetrahedron, with no slots.
      const int i = g + (j < lanes ? j : lanes - 1);
      const TetSetup& t = *b.tet[i];
      const NarrowLattice& l = b.box[i];
      cell[j] = t.cellScalar;
      constant[j] = t.constant ? 1.0 : 0.0;
      for (int k = 0; k < 4; ++k)
      {
        vx[k][j] = t.v[k].x;
        vy[k][j] = t.v[k].y;
        vz[k][j] = t.v[k].z;
        vs[k][j] = t.v[k].s;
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
    VD P[4][3];
    laneRelative(d, vx, vy, vz, P);
    LaneSetup ls;
    MD cover[4];
    const MD ok = laneCoverage(d, dm, vx, vy, vz, vs, P, ls, cover);
    {
      HWY_ALIGN double okBits[MaxLanes];
      hn::Store(hn::IfThenElseZero(ok, hn::Set(d, 1.0)), d, okBits);
      for (int j = 0; j < lanes; ++j)
        b.degenerate[g + j] = okBits[j] == 0.0;
    }
    const VD one = hn::Set(d, 1.0);
    for (int face = 0; face < 4; ++face)
    {
      const MD covers = cover[face];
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
    bool any = false;
    for (int k = 0; k < slots; ++k)
    {
      HWY_ALIGN double h[MaxLanes];
      hn::Store(hits[k], d, h);
      for (int j = 0; j < lanes; ++j)
        any |= (b.hits[g + j][k] = static_cast<uint8_t>(h[j])) != 0;
    }
    for (int k = slots; k < 4; ++k)
      for (int j = 0; j < lanes; ++j)
        b.hits[g + j][k] = 0;
    if (!any)
      continue; // most of a far view's tetrahedra have no record
    lanePlanes(d, P, ls);
    ls.ox = hn::Load(d, vx[0]);
    ls.oy = hn::Load(d, vy[0]);
    ls.oz = hn::Load(d, vz[0]);
    ls.cell = hn::Load(d, cell);
    ls.constant = hn::Ne(hn::Load(d, constant), hn::Zero(d));
    const hn::Rebind<float, DD> df;
    for (int k = 0; k < slots; ++k)
    {
      if (hn::AllFalse(d, hn::Gt(hits[k], hn::Zero(d))))
        continue;
      VD seg[4];
      laneRecord(d, ls, dm, X[k], Y[k], seg);
      HWY_ALIGN float field[4][MaxLanes];
      for (int c = 0; c < 4; ++c)
        hn::Store(hn::DemoteTo(df, seg[c]), df, field[c]);
      for (int j = 0; j < lanes; ++j)
        b.seg[g + j][k] = Segment{field[0][j], field[1][j], field[2][j], field[3][j]};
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

namespace
{
// coverNarrowBox, setupPlanes and evaluateRecord one tetrahedron at a time:
// what the vector kernel mirrors.
void narrowCoverScalar(const Region& r, const DepthMap& dm, NarrowBatch& b)
{
  for (int i = 0; i < b.n; ++i)
  {
    uint8_t* h = b.hits[i];
    h[0] = h[1] = h[2] = h[3] = 0;
    const NarrowLattice& l = b.box[i];
    const TetSetup& in = *b.tet[i];
    TetSetup t;
    b.degenerate[i] = setupCoverage(in.v, dm, in.constant, in.cellScalar, t) != SetupOk;
    if (b.degenerate[i])
      continue;
    auto count = [&](int, int, uint32_t p) {
      // p is the pixel's index in r: its slot from the lattice's corner.
      const int lx = static_cast<int>(p % static_cast<uint32_t>(r.lw));
      const int ly = static_cast<int>(p / static_cast<uint32_t>(r.lw)) + r.ly0;
      ++h[(ly - l.ly0) * 2 + (lx - l.lx0)];
    };
    coverNarrowBox(t, l, r, count);
    setupPlanes(t);
    for (int k = 0; k < 4; ++k)
      if (h[k])
        b.seg[i][k] = evaluateRecord(t, dm, r.x(l.lx0 + k % 2) + 0.5, r.y(l.ly0 + k / 2) + 0.5);
  }
}
} // namespace

void narrowCover(const Region& r, const DepthMap& dm, NarrowBatch& b)
{
#if CELLPROJ_HAVE_HWY
  if (b.n >= NarrowBatch::minVector)
  {
    HWY_DYNAMIC_DISPATCH(NarrowCover)(r, dm, b);
    return;
  }
#endif
  narrowCoverScalar(r, dm, b);
}

} // namespace cellproj
#endif
