// SPDX-License-Identifier: BSD-3-Clause
// recordColors: integrateExact (Integration.h) on a vector of records at
// once, in float, compiled by Highway for each instruction set it knows and
// chosen at run time. Each lane walks its own record's pieces, node by
// node, through the colour map's intervals (gathered from IntervalTable),
// a run of intervals without extinction in one step (it adds nothing);
// the loop runs until every lane's record has ended. Per piece the closed
// form is compositePiece's, with psi - 1 and 1 - exp(-depth) by their
// series (no cancellation in float); a lane whose piece is optically thick
// (A + |B| >= 1, rare in a fine mesh) takes the scalar psi in double. The
// scalar functions this mirrors are integrateExact, compositePiece and psi;
// TestRecordColors checks every target against them.
#include "cpu/RecordColors.h"

#include <math.h>

namespace cellproj
{
// psi(A, B) - 1 and 1 - exp(-(A + B)) of one thick piece, in double.
void thickPiece(double A, double B, float& psiLessOne, float& alpha);
} // namespace cellproj

#if CELLPROJ_HAVE_HWY
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "cpu/RecordColors.cxx"
#include "hwy/foreach_target.h" // IWYU pragma: keep

#include "hwy/contrib/math/math-inl.h"
#include "hwy/highway.h"

HWY_BEFORE_NAMESPACE();
namespace cellproj
{
namespace HWY_NAMESPACE
{
namespace hn = hwy::HWY_NAMESPACE;
using DF = hn::ScalableTag<float>;
using DI = hn::RebindToSigned<DF>;
using VF = hn::Vec<DF>;
using VI = hn::Vec<DI>;
using MF = hn::Mask<DF>;

// The coefficient of A^i B^j in psi's Taylor series (see psiSeries8):
// (-1)^(i+j) / (i! j! (i + 2j + 1)).
constexpr double psiTerm(int i, int j)
{
  double f = i + 2 * j + 1;
  for (int k = 2; k <= i; ++k)
    f *= k;
  for (int k = 2; k <= j; ++k)
    f *= k;
  return ((i + j) & 1 ? -1.0 : 1.0) / f;
}

// The coefficients as float, worked out by the compiler; c[j][i] multiplies
// A^i B^j. And those of 1 - exp(-x): e[n] = (-1)^(n+1) / n!.
struct SeriesTables
{
  static constexpr int N = 11;
  float c[N + 1][N + 1];
  float e[9];
  constexpr SeriesTables()
    : c()
    , e()
  {
    for (int j = 0; j <= N; ++j)
      for (int i = 0; i + j <= N; ++i)
        c[j][i] = static_cast<float>(psiTerm(i, j));
    double f = 1.0;
    for (int n = 1; n <= 8; ++n)
    {
      f *= n;
      e[n] = static_cast<float>((n & 1 ? 1.0 : -1.0) / f);
    }
  }
};
constexpr SeriesTables kSeries{};

// psi(A, B) - 1 to total degree N: the series without its constant term.
// In float, degree 6 is within 2e-8 for A + |B| < 1/4, degree 11 within
// 6e-9 for A + |B| < 1.
template <int N>
HWY_INLINE VF psiLessOne(DF d, VF A, VF B)
{
  static_assert(N <= SeriesTables::N, "the table holds degree 11");
  VF r = hn::Zero(d);
  // Unrolled, so that every coefficient is a constant.
  HWY_UNROLL(12)
  for (int j = N; j >= 0; --j)
  {
    VF p = hn::Set(d, kSeries.c[j][N - j]);
    HWY_UNROLL(12)
    for (int i = N - 1; i >= 0; --i) // a fixed count, so that it unrolls too
      if (i < N - j && i >= (j == 0 ? 1 : 0))
        p = hn::MulAdd(p, A, hn::Set(d, kSeries.c[j][i]));
    if (j == 0)
      p = hn::Mul(p, A);
    r = j == N ? p : hn::MulAdd(r, B, p);
  }
  return r;
}

// 1 - exp(-x) by its series to degree 8 (good in float for |x| < 1/4).
HWY_INLINE VF opacitySeries(DF d, VF x)
{
  VF s = hn::Set(d, kSeries.e[8]);
  HWY_UNROLL(8)
  for (int n = 7; n >= 1; --n)
    s = hn::MulAdd(s, x, hn::Set(d, kSeries.e[n]));
  return hn::Mul(s, x);
}

// 1 - exp(-x): its series where |x| < 1/4, where 1 - exp in float would
// lose the small alphas of thin pieces.
HWY_INLINE VF opacity(DF d, VF x)
{
  const VF s = opacitySeries(d, x);
  const MF small = hn::Lt(hn::Abs(x), hn::Set(d, 0.25f));
  if (hn::AllTrue(d, small))
    return s;
  return hn::IfThenElse(small, s, hn::Sub(hn::Set(d, 1.0f), hn::Exp(d, hn::Neg(x))));
}

// psi - 1 and the alpha of the pieces in the lanes of `use`.
HWY_INLINE void pieceTerms(DF d, VF A, VF B, MF use, VF& q, VF& alpha)
{
  alpha = opacity(d, hn::Add(A, B));
  const VF x = hn::Add(A, hn::Abs(B));
  // Each lane's degree follows from its own piece alone, so a record's
  // colour does not depend on the records beside it (the image stays the
  // same for every tile size and hash-block layout).
  const MF thin = hn::Lt(x, hn::Set(d, 0.25f));
  q = psiLessOne<6>(d, A, B);
  if (hn::AllTrue(d, hn::Or(thin, hn::Not(use))))
    return;
  q = hn::IfThenElse(thin, q, psiLessOne<11>(d, A, B));
  const MF thick = hn::AndNot(hn::Lt(x, hn::Set(d, 1.0f)), use);
  if (hn::AllFalse(d, thick))
    return;
  constexpr size_t M = HWY_MAX_BYTES / sizeof(float);
  HWY_ALIGN float a[M], b[M], qs[M], as[M], xs[M];
  hn::Store(A, d, a);
  hn::Store(B, d, b);
  hn::Store(q, d, qs);
  hn::Store(alpha, d, as);
  hn::Store(hn::IfThenElseZero(thick, hn::Set(d, 1.0f)), d, xs);
  for (size_t j = 0; j < hn::Lanes(d); ++j)
    if (xs[j] != 0.0f)
      thickPiece(a[j], b[j], qs[j], as[j]);
  q = hn::Load(d, qs);
  alpha = hn::Load(d, as);
}

// One of the table's arrays as the lanes read it: from two registers
// (a permutation each, then a blend) where it has at most twice the lanes'
// entries, as the colour maps of most scenes do; else gathered (slow on
// some CPUs). The arrays are padded for the loads (IntervalTable::padded).
struct Column
{
  VF lo, hi;
  const float* p;
};

HWY_INLINE Column column(DF d, const float* p, bool inRegisters)
{
  Column c;
  c.p = p;
  c.lo = inRegisters ? hn::LoadU(d, p) : hn::Zero(d);
  c.hi = inRegisters ? hn::LoadU(d, p + hn::Lanes(d)) : hn::Zero(d);
  return c;
}

HWY_INLINE VF lookup(DF d, const Column& c, VI index, bool inRegisters)
{
  if (!inRegisters)
    return hn::GatherIndex(d, c.p, index);
  const DI di;
  const VI lanes = hn::Set(di, static_cast<int32_t>(hn::Lanes(d)) - 1);
  const auto i = hn::IndicesFromVec(d, hn::And(index, lanes));
  return hn::IfThenElse(hn::RebindMask(d, hn::Gt(index, lanes)), hn::TableLookupLanes(c.hi, i),
    hn::TableLookupLanes(c.lo, i));
}

// colorMapInterval: the number of nodes at or below s (NaN: 0), by a
// binary search of fixed length in every lane.
HWY_INLINE VI intervalOf(const Column& nodeS, bool inRegisters, int count, DF d, VF s)
{
  const DI di;
  VI lo = hn::Zero(di), hi = hn::Set(di, count);
  const VI last = hn::Set(di, count - 1), one = hn::Set(di, 1);
  for (int n = count; n > 0; n >>= 1)
  {
    const VI mid = hn::ShiftRight<1>(hn::Add(lo, hi));
    const VF at = lookup(d, nodeS, hn::Min(mid, last), inRegisters);
    const MF go = hn::RebindMask(d, hn::Lt(lo, hi));
    const auto below = hn::RebindMask(di, hn::And(go, hn::Le(at, s)));
    const auto above = hn::RebindMask(di, hn::AndNot(hn::Le(at, s), go));
    lo = hn::IfThenElse(below, hn::Add(mid, one), lo);
    hi = hn::IfThenElse(above, mid, hi);
  }
  return lo;
}

#if HWY_TARGET != HWY_SCALAR
// The pairs of floats at 2 i and 2 i + 1 in each lane, as one 64-bit gather
// per half of the lanes, split into first and second.
HWY_INLINE void gatherPairs(DF d, const float* p, VI i, VF& first, VF& second)
{
  const hn::Half<DI> dh;
  const hn::RepartitionToWide<DI> dw;
  const auto* base = reinterpret_cast<const int64_t*>(p);
  const VF lo = hn::BitCast(d, hn::GatherIndex(dw, base, hn::PromoteTo(dw, hn::LowerHalf(dh, i))));
  const VF hi = hn::BitCast(d, hn::GatherIndex(dw, base, hn::PromoteTo(dw, hn::UpperHalf(dh, i))));
  first = hn::ConcatEven(d, hi, lo);
  second = hn::ConcatOdd(d, hi, lo);
}
#endif

// The table as the lanes read it: the interval's line o + (s - s0) d at
// interval k, and the nodes' scalars.
struct Lines
{
  bool regs;
  int count;
  Column nodeS, start, offset[4], slope[4], exitUp, exitDown;
  const float *pairs, *exitPairs, *nodeValues;
  const float* buckets;
  float bucketFrom, bucketScale, bucketLast;
  int downAt;
  // Whether the table's arrays fit two registers (the lanes permute, not
  // gather).
  static bool inRegisters(DF d, const IntervalTable& t)
  {
    return static_cast<size_t>(t.count) + 1 <= 2 * hn::Lanes(d);
  }
  Lines(DF d, const IntervalTable& t)
    : regs(inRegisters(d, t))
    , count(t.count)
  {
    nodeS = column(d, t.nodeS.data(), regs);
    start = column(d, t.s0.data(), regs);
    pairs = t.pairs.data();
    exitPairs = t.exitPairs.data();
    nodeValues = t.nodeValues.data();
    buckets = reinterpret_cast<const float*>(t.buckets.data());
    bucketFrom = t.bucketFrom;
    bucketScale = t.bucketScale;
    bucketLast = static_cast<float>(t.buckets.size() / 2) - 1.0f;
    downAt = static_cast<int>(t.downAt);
    exitUp = column(d, t.exits.data(), regs);
    exitDown = column(d, t.exits.data() + t.downAt, regs);
    for (int c = 0; c < 4; ++c)
    {
      offset[c] = column(d, t.o[c].data(), regs);
      slope[c] = column(d, t.d[c].data(), regs);
    }
  }
  // Interval k (in [0, count]): where it starts, its offsets and slopes.
  HWY_INLINE void at(DF d, VI k, VF& s0, VF o[4], VF dv[4]) const
  {
    s0 = lookup(d, start, k, regs);
#if HWY_TARGET != HWY_SCALAR
    if (!regs)
    {
      // Each channel's (o, d) as one 64-bit element (IntervalTable::pairs).
      const DI di;
      const VI k4 = hn::ShiftLeft<2>(k);
      for (int c = 0; c < 4; ++c)
        gatherPairs(d, pairs, hn::Add(k4, hn::Set(di, c)), o[c], dv[c]);
      return;
    }
#endif
    for (int c = 0; c < 4; ++c)
    {
      o[c] = lookup(d, offset[c], k, regs);
      dv[c] = lookup(d, slope[c], k, regs);
    }
  }
#if HWY_TARGET != HWY_SCALAR
  // Colour and tau at s in interval k (in [0, count]).
  HWY_INLINE void valuesAt(DF d, VI k, VF s, VF v[4]) const
  {
    VF s0, o[4], slope[4];
    at(d, k, s0, o, slope);
    for (int c = 0; c < 4; ++c)
      v[c] = hn::MulAdd(hn::Sub(s, s0), slope[c], o[c]);
  }
  // Colour and tau at node (clamped to the map's nodes).
  HWY_INLINE void valuesOfNode(DF d, VI node, VF v[4]) const
  {
    const DI di;
    const VI i = hn::ShiftLeft<1>(nodeIn(node));
    gatherPairs(d, nodeValues, i, v[0], v[1]);
    gatherPairs(d, nodeValues, hn::Add(i, hn::Set(di, 1)), v[2], v[3]);
  }
#endif
  HWY_INLINE VI interval(DF d, VF s) const
  {
    if (regs || count == 0)
      return intervalOf(nodeS, regs, count, d, s);
    // The nodes below s's bucket, and its node if s reaches it
    // (IntervalTable::buckets); where a lane's bucket holds more nodes,
    // walked up past those at or below s.
    const DI di;
    const VI one = hn::Set(di, 1), top = hn::Set(di, count);
    // NaN: no node is at or below it, so 0, where it stays.
    const auto number = hn::RebindMask(di, hn::Eq(s, s));
#if HWY_TARGET != HWY_SCALAR
    VF below, first;
    gatherPairs(d, buckets, bucketOf(d, s), below, first);
    const VI lower = hn::BitCast(di, below);
    const VI shared = hn::And(lower, hn::Set(di, IntervalTable::SharedBucket));
    VI k = hn::IfThenElseZero(number,
      hn::Add(
        hn::Xor(lower, shared), hn::IfThenElseZero(hn::RebindMask(di, hn::Ge(s, first)), one)));
    if (hn::AllTrue(di, hn::Eq(shared, hn::Zero(di))))
      return k;
#else
    VI k = hn::IfThenElseZero(number, roughInterval(d, s));
#endif
    for (;;)
    {
      const auto rise = hn::And(hn::Lt(k, top), hn::RebindMask(di, hn::Le(scalarOf(d, k), s)));
      if (hn::AllFalse(di, rise))
        return k;
      k = hn::Add(k, hn::IfThenElseZero(rise, one));
    }
  }
  // s's bucket (IntervalTable::bucketOf, the same float operations).
  HWY_INLINE VI bucketOf(DF d, VF s) const
  {
    const VF b = hn::Mul(hn::Sub(s, hn::Set(d, bucketFrom)), hn::Set(d, bucketScale));
    return hn::ConvertTo(
      DI(), hn::Min(hn::IfThenElseZero(hn::Ge(b, hn::Zero(d)), b), hn::Set(d, bucketLast)));
  }
  // The nodes below s's bucket (IntervalTable::roughInterval); the table
  // has buckets.
  HWY_INLINE VI roughInterval(DF d, VF s) const
  {
    const DI di;
    const VI at = hn::ShiftLeft<1>(bucketOf(d, s));
    const VI lower = hn::GatherIndex(di, reinterpret_cast<const int32_t*>(buckets), at);
    return hn::AndNot(hn::Set(di, IntervalTable::SharedBucket), lower);
  }
  // The node a ray in interval k meets next (up: node k, else k - 1), and
  // its scalar (that of the nearest node where there is none).
  template <class MI>
  HWY_INLINE VF nodeAhead(DF d, VI k, MI up, VI& node) const
  {
    const DI di;
    node = hn::IfThenElse(up, k, hn::Sub(k, hn::Set(di, 1)));
    return scalarOf(d, node);
  }
  // Whether a scalar s of the ray in interval k has gone up past the node
  // ahead (its scalar, from nodeAhead: at or below s) or down past it
  // (above s), into the next interval.
  template <class MI>
  HWY_INLINE void crossed(VI k, MI up, VF ahead, VF s, MI& rise, MI& fall) const
  {
    const DI di;
    const auto le = hn::RebindMask(di, hn::Le(ahead, s));
    rise = hn::And(up, hn::And(hn::Lt(k, hn::Set(di, count)), le));
    fall = hn::AndNot(up, hn::AndNot(le, hn::Gt(k, hn::Zero(di))));
  }
  // The same past a run of intervals without extinction (IntervalTable::
  // exitUp); the ray's interval after that node is node + 1 up, else node.
  template <class MI>
  HWY_INLINE VF exitAhead(DF d, VI k, MI up, VI& node) const
  {
    const DI di;
#if HWY_TARGET != HWY_SCALAR
    if (!regs)
    {
      VF f, s;
      gatherPairs(d, exitPairs, hn::IfThenElse(up, k, hn::Add(k, hn::Set(di, downAt))), f, s);
      node = hn::ConvertTo(di, f);
      return s;
    }
#endif
    const VF f = regs
      ? hn::IfThenElse(
          hn::RebindMask(d, up), lookup(d, exitUp, k, regs), lookup(d, exitDown, k, regs))
      : hn::GatherIndex(d, exitUp.p, hn::IfThenElse(up, k, hn::Add(k, hn::Set(di, downAt))));
    node = hn::ConvertTo(di, f);
    return scalarOf(d, node);
  }
  // The scalar of node (that of the nearest node where there is none).
  HWY_INLINE VF scalarOf(DF d, VI node) const
  {
    return lookup(d, nodeS, nodeIn(node), regs);
  }
  // node clamped to the map's nodes.
  HWY_INLINE VI nodeIn(VI node) const
  {
    const DI di;
    return hn::Min(hn::Max(node, hn::Zero(di)), hn::Set(di, count - 1));
  }
};

// Composites a piece's own colour and alpha under acc in the lanes of use.
HWY_INLINE void compositeLanes(DF d, MF use, const VF rgb[3], VF alpha, VF acc[4])
{
  const VF through = hn::Sub(hn::Set(d, 1.0f), acc[3]);
  for (int c = 0; c < 3; ++c)
    acc[c] = hn::IfThenElse(use, hn::MulAdd(through, rgb[c], acc[c]), acc[c]);
  acc[3] = hn::IfThenElse(use, hn::MulAdd(through, alpha, acc[3]), acc[3]);
}

// n is a multiple of the lanes (recordColors pads the batch). Runs: cross
// each run of intervals without extinction as one piece (its pieces add
// exactly nothing, as integrateExact's do, so the colour is the same).
// Carry (where the table is gathered, not held in registers): a piece's
// ends are the values at the segment's ends, worked out once, or at the
// node crossed, and each piece starts from where the last one ended, as in
// integrateExact; per piece one node is read (two 64-bit gathers) instead
// of the interval's line (four, and its start).
template <bool Runs, bool Carry>
void ExactColors(const IntervalTable& t, size_t n, const float* sIn, const float* sOut,
  const float* length, float* const* out)
{
  const DF d;
  const DI di;
  const size_t N = hn::Lanes(d);
  const VF zero = hn::Zero(d);
  const VI count = hn::Set(di, t.count), iZero = hn::Zero(di), iOne = hn::Set(di, 1);
  // The table's arrays, read once (the stores to out could alias them).
  const Lines lines(d, t);
  // The constant values beyond the map's ends (intervals 0 and count).
  VF below[4], above[4];
  for (int c = 0; c < 4; ++c)
    below[c] = hn::Set(d, t.o[c][0]), above[c] = hn::Set(d, t.o[c][t.count]);
  for (size_t i = 0; i < n; i += N)
  {
    const VF s0 = hn::LoadU(d, sIn + i), s1 = hn::LoadU(d, sOut + i),
             len = hn::LoadU(d, length + i);
    const MF up = hn::Ge(s1, s0);
    const auto upI = hn::RebindMask(di, up);
    const VF ds = hn::Sub(s1, s0);
    // Not(Eq): true for NaN, as the scalar path's ds != 0 (Highway's Ne is
    // ordered on some targets).
    const MF moving = hn::Not(hn::Eq(ds, zero));
    const VF perScalar = hn::IfThenElseZero(moving, hn::Div(len, ds));
    const VI step = hn::IfThenElse(upI, iOne, hn::Neg(iOne));
    VI k = lines.interval(d, s0);
    VF sa = s0;
    VF acc[4] = {zero, zero, zero, zero};
    // Carry: the values where the piece starts, and at the segment's end.
    VF f[4], atEnd[4];
#if HWY_TARGET != HWY_SCALAR
    if (Carry)
    {
      lines.valuesAt(d, k, s0, f);
      lines.valuesAt(d, lines.interval(d, s1), s1, atEnd);
    }
#endif
    MF active = hn::Gt(len, zero);
    while (!hn::AllFalse(d, active))
    {
      // The interval's line; k stays in [0, count] in active lanes.
      const VI kk = hn::Min(hn::Max(k, iZero), count);
      VF at, o[4], slope[4];
      if (!Carry)
        lines.at(d, kk, at, o, slope);
      // The node the ray meets next, if it is before the segment's end.
      VI node;
      const VF next = Runs ? lines.exitAhead(d, kk, upI, node) : lines.nodeAhead(d, k, upI, node);
      const auto inMap =
        hn::RebindMask(d, hn::And(hn::Gt(node, hn::Neg(iOne)), hn::Lt(node, count)));
      const MF crosses =
        hn::And(inMap, hn::Or(hn::And(up, hn::Lt(next, s1)), hn::AndNot(up, hn::Gt(next, s1))));
      const VF sb = hn::IfThenElse(crosses, next, s1);
      const VF l = hn::IfThenElse(moving, hn::Mul(hn::Sub(sb, sa), perScalar), len);
      const MF use = hn::And(active, hn::Gt(l, zero));
      const MF crossing = hn::And(active, crosses);
      VF b[4], atNode[4];
      bool anyCross = false;
#if HWY_TARGET != HWY_SCALAR
      if (Carry)
      {
        anyCross = !hn::AllFalse(d, crossing);
        if (anyCross)
          lines.valuesOfNode(d, node, atNode);
        // Beyond an end the map is constant: the piece ends as it began.
        const MF end = hn::RebindMask(d, hn::Or(hn::Eq(kk, iZero), hn::Eq(kk, count)));
        for (int c = 0; c < 4; ++c)
          b[c] = anyCross ? hn::IfThenElse(crosses, hn::IfThenElse(end, f[c], atNode[c]), atEnd[c])
                          : atEnd[c];
      }
#endif
      if (!hn::AllFalse(d, use))
      {
        if (!Carry)
          for (int c = 0; c < 4; ++c)
          {
            f[c] = hn::MulAdd(hn::Sub(sa, at), slope[c], o[c]);
            b[c] = hn::MulAdd(hn::Sub(sb, at), slope[c], o[c]);
          }
        const VF A = hn::Mul(f[3], l);
        const VF B = hn::Mul(hn::Mul(hn::Sub(b[3], f[3]), l), hn::Set(d, 0.5f));
        VF q, alpha;
        pieceTerms(d, A, B, use, q, alpha);
        // Weights of the front and back colours: 1 - psi and psi - zeta.
        const VF wf = hn::Neg(q), wb = hn::Add(q, alpha);
        VF rgb[3];
        for (int c = 0; c < 3; ++c)
          rgb[c] = hn::MulAdd(f[c], wf, hn::Mul(b[c], wb));
        compositeLanes(d, use, rgb, alpha, acc);
      }
      active = crossing;
      sa = sb;
      k = Runs ? hn::IfThenElse(upI, hn::Add(node, iOne), node) : hn::Add(k, step);
      if (Carry && anyCross)
      {
        // The next piece starts at the node crossed, or beyond an end.
        const MF low = hn::RebindMask(d, hn::Lt(k, iOne)),
                 high = hn::RebindMask(d, hn::Gt(k, hn::Sub(count, iOne)));
        for (int c = 0; c < 4; ++c)
          f[c] = hn::IfThenElse(low, below[c], hn::IfThenElse(high, above[c], atNode[c]));
      }
    }
    for (int c = 0; c < 4; ++c)
      hn::StoreU(acc[c], d, out[c] + i);
  }
}

void RecordColors(const IntervalTable& t, size_t n, const float* sIn, const float* sOut,
  const float* length, float* const* out)
{
  // Carry where the lanes gather.
  const bool carry = HWY_TARGET != HWY_SCALAR && !Lines::inRegisters(DF(), t);
  if (t.runs)
    carry ? ExactColors<true, true>(t, n, sIn, sOut, length, out)
          : ExactColors<true, false>(t, n, sIn, sOut, length, out);
  else
    carry ? ExactColors<false, true>(t, n, sIn, sOut, length, out)
          : ExactColors<false, false>(t, n, sIn, sOut, length, out);
}

// integrateSampled for the records whose samples all lie in one interval
// of the map, in closed form; the others' indices (below `real`, the
// records that are not padding) go to rest, in order, for SampledColors.
// In one interval tau l is linear in the sample, x0 + j dx, so each
// sample's transmittance is the last one's times exp(-dx) (integrateSampled's
// running product), and since the colour is linear in j as well, the
// colour needs only two sums of what the samples keep: L = 1 - T, and J,
// the sum of j times it. Five operations a sample, against about twenty in
// SampledColors. Which form a record takes follows from the record alone
// (the colour must not depend on the records beside it).
size_t SampledClosed(const IntervalTable& t, int samples, size_t n, size_t real, const float* sIn,
  const float* sOut, const float* length, float* const* out, uint32_t* rest)
{
  const DF d;
  const DI di;
  const hn::RebindToUnsigned<DF> du;
  const size_t N = hn::Lanes(d);
  const VF zero = hn::Zero(d), one = hn::Set(d, 1.0f),
           perSample = hn::Set(d, 1.0f / static_cast<float>(samples)),
           lastSample = hn::Set(d, static_cast<float>(samples - 1)),
           limit = hn::Set(d, ClosedSamples::MaxDepth);
  const auto records = hn::Set(du, static_cast<uint32_t>(real));
  const Lines lines(d, t);
  size_t m = 0;
  for (size_t i = 0; i < n; i += N)
  {
    const VF s0 = hn::LoadU(d, sIn + i), s1 = hn::LoadU(d, sOut + i),
             len = hn::LoadU(d, length + i);
    const VF l = hn::Mul(len, perSample), step = hn::Mul(hn::Sub(s1, s0), perSample);
    const VI k = lines.interval(d, s0);
    // The last sample is in k unless it reaches the node k meets next.
    const VF last = hn::MulAdd(step, lastSample, s0);
    const auto upI = hn::RebindMask(di, hn::Ge(s1, s0));
    VI node;
    const VF ahead = lines.nodeAhead(d, k, upI, node);
    auto rise = upI, fall = upI;
    lines.crossed(k, upI, ahead, last, rise, fall);
    const MF inOne = hn::RebindMask(d, hn::Not(hn::Or(rise, fall)));
    VF at, o[4], slope[4];
    lines.at(d, k, at, o, slope);
    const VF w0 = hn::Sub(s0, at);
    const VF x0 = hn::ZeroIfNegative(hn::Mul(hn::MulAdd(w0, slope[3], o[3]), l));
    const VF dx = hn::Mul(hn::Mul(step, slope[3]), l);
    const VF xLast = hn::MulAdd(dx, lastSample, x0);
    // Every sample's x in [0, MaxDepth): x is linear in the sample.
    const MF closed = hn::And(hn::And(inOne, hn::Gt(len, zero)),
      hn::And(hn::And(hn::IsFinite(s0), hn::IsFinite(step)),
        hn::And(hn::Lt(x0, limit), hn::And(hn::Lt(xLast, limit), hn::Ge(xLast, zero)))));
    if (!hn::AllFalse(d, closed))
    {
      // In the small quantities, so that thin samples keep their
      // precision: the opacity A_j after j samples (T_j = 1 - A_j), each
      // sample's alpha (the next one's is 1 - (1 - alpha)(1 - beta)), and
      // J = the sum of j (T_j - T_j+1) = (N - 1) A_N - (A_1 + .. + A_N-1).
      VF alpha = opacity(d, x0);
      const VF beta = opacity(d, dx);
      VF A = zero, sum = zero;
      for (int j = 0; j < samples; ++j)
      {
        A = hn::MulAdd(alpha, hn::Sub(one, A), A);
        if (j + 1 < samples)
          sum = hn::Add(sum, A);
        alpha = hn::MulAdd(beta, hn::Sub(one, alpha), alpha);
      }
      const VF J = hn::MulSub(lastSample, A, sum);
      const VF L = A;
      for (int c = 0; c < 3; ++c)
        hn::StoreU(
          hn::MulAdd(hn::MulAdd(w0, slope[c], o[c]), L, hn::Mul(hn::Mul(step, slope[c]), J)), d,
          out[c] + i);
      hn::StoreU(L, d, out[3] + i);
    }
    const auto ids = hn::Iota(du, static_cast<uint32_t>(i));
    const auto others = hn::AndNot(hn::RebindMask(du, closed), hn::Lt(ids, records));
    m += hn::CompressBlendedStore(ids, others, du, rest + m);
  }
  return m;
}

// integrateSampled (the paper's Algorithm 2) on a vector of records: each
// of the samples takes the colour at its start, alpha 1 - exp(-tau l).
// The samples' scalars are monotone, so each lane's interval is stepped
// from the last sample's (stepInterval) where the table is in registers,
// or looked up where it is gathered; the intervals' lines are read again
// only when a lane has moved: most samples of a fine mesh share their
// record's interval. NaN scalars take interval 0, as there.
void SampledColors(const IntervalTable& t, int samples, size_t n, const float* sIn,
  const float* sOut, const float* length, float* const* out)
{
  const DF d;
  const DI di;
  const size_t N = hn::Lanes(d);
  const VF zero = hn::Zero(d), perSample = hn::Set(d, 1.0f / static_cast<float>(samples));
  const VI iZero = hn::Zero(di), iOne = hn::Set(di, 1), count = hn::Set(di, t.count);
  const Lines lines(d, t);
  for (size_t i = 0; i < n; i += N)
  {
    const VF s0 = hn::LoadU(d, sIn + i), s1 = hn::LoadU(d, sOut + i),
             len = hn::LoadU(d, length + i);
    const MF use = hn::Gt(len, zero);
    const auto up = hn::RebindMask(di, hn::Ge(s1, s0));
    const VF l = hn::Mul(len, perSample), step = hn::Mul(hn::Sub(s1, s0), perSample);
    // The common vector: every lane a record with finite scalars, where the
    // samples need no NaN guard and no mask.
    const bool plain =
      hn::AllTrue(d, use) && hn::AllTrue(d, hn::And(hn::IsFinite(s0), hn::IsFinite(step)));
    // k from the interval of the sample before (stepInterval); ahead is the
    // scalar of the node k meets next (read again only when k moves).
    VI node;
    auto stepTo = [&](VI k, VF s, VF& ahead) {
      for (;;) // up: past the nodes at or below s; down: back below those above it
      {
        auto rise = up, fall = up;
        lines.crossed(k, up, ahead, s, rise, fall);
        if (hn::AllFalse(di, hn::Or(rise, fall)))
          return k;
        k = hn::Add(k, hn::IfThenElse(rise, iOne, hn::IfThenElseZero(fall, hn::Neg(iOne))));
        ahead = lines.nodeAhead(d, k, up, node);
      }
    };
    // Where the table is gathered, each sample's interval is one lookup
    // (IntervalTable::buckets) that does not wait on the sample before, so
    // the lookups overlap; a step waits on a gather for each node crossed.
    // The same interval either way: the samples are monotone.
    auto intervalAt = [&](VI k, VF s, VF& ahead) {
      return lines.regs ? stepTo(k, s, ahead) : lines.interval(d, s);
    };
    auto sampleAt = [&](int j) { return hn::MulAdd(step, hn::Set(d, static_cast<float>(j)), s0); };
    VF acc[4] = {zero, zero, zero, zero};
    VI k = lines.interval(d, sampleAt(0));
    VI lineOf = k;
    VF at, o[4], slope[4];
    lines.at(d, k, at, o, slope);
    // Every lane's samples in one interval (the last one's is the first's):
    // no stepping from sample to sample.
    VF ahead = lines.nodeAhead(d, k, up, node), lastAhead = ahead;
    const bool oneInterval =
      hn::AllTrue(di, hn::Eq(intervalAt(k, sampleAt(samples - 1), lastAhead), k));
    for (int j = 0; j < samples; ++j)
    {
      const VF s = sampleAt(j);
      if (!oneInterval)
      {
        k = intervalAt(k, s, ahead);
        if (!hn::AllTrue(di, hn::Eq(k, lineOf)))
        {
          lines.at(d, k, at, o, slope);
          lineOf = k;
        }
      }
      VF w = hn::Sub(s, at);
      if (!plain)
        w = hn::IfThenElseZero(hn::Eq(w, w), w); // NaN: the interval's offset alone
      VF v[4];
      for (int c = 0; c < 4; ++c)
        v[c] = hn::MulAdd(w, slope[c], o[c]);
      const VF alpha = opacity(d, hn::ZeroIfNegative(hn::Mul(v[3], l)));
      // Under acc: what is left times alpha, then the colour; the same
      // arithmetic in either kind of vector, masked where not plain.
      const VF weight = hn::Mul(hn::Sub(hn::Set(d, 1.0f), acc[3]), alpha);
      for (int c = 0; c < 3; ++c)
      {
        const VF a = hn::MulAdd(weight, v[c], acc[c]);
        acc[c] = plain ? a : hn::IfThenElse(use, a, acc[c]);
      }
      const VF a = hn::Add(acc[3], weight);
      acc[3] = plain ? a : hn::IfThenElse(use, a, acc[3]);
    }
    for (int c = 0; c < 4; ++c)
      hn::StoreU(acc[c], d, out[c] + i);
  }
}

// orderByCrossings' classes: each of the m records ids[j] (j where ids is
// null) gets IntervalTable::roughSpan, at most classes - 1. Scalar per
// record this was a tenth of a dense map's kernel time; only the order
// depends on it, never a colour.
void CrossingClasses(const IntervalTable& t, size_t m, const uint32_t* ids, const float* sIn,
  const float* sOut, int classes, uint8_t* group)
{
  const DF d;
  const DI di;
  const hn::Rebind<uint8_t, DI> d8;
  const size_t N = hn::Lanes(d);
  const VI top = hn::Set(di, classes - 1);
  const Lines lines(d, t);
  size_t j = 0;
  for (; !t.buckets.empty() && j + N <= m; j += N)
  {
    VF a, b;
    if (ids)
    {
      const VI i = hn::BitCast(di, hn::LoadU(hn::RebindToUnsigned<DI>(), ids + j));
      a = hn::GatherIndex(d, sIn, i);
      b = hn::GatherIndex(d, sOut, i);
    }
    else
    {
      a = hn::LoadU(d, sIn + j);
      b = hn::LoadU(d, sOut + j);
    }
    const VI span =
      hn::Min(hn::Abs(hn::Sub(lines.roughInterval(d, b), lines.roughInterval(d, a))), top);
    hn::StoreU(hn::DemoteTo(d8, span), d8, group + j);
  }
  for (; j < m; ++j)
  {
    const uint32_t i = ids ? ids[j] : static_cast<uint32_t>(j);
    group[j] = static_cast<uint8_t>(std::min(t.roughSpan(sIn[i], sOut[i]), classes - 1));
  }
}

} // namespace HWY_NAMESPACE
} // namespace cellproj
HWY_AFTER_NAMESPACE();
#endif // CELLPROJ_HAVE_HWY

#if !CELLPROJ_HAVE_HWY || HWY_ONCE
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>

namespace cellproj
{

void thickPiece(double A, double B, float& psiLessOne, float& alpha)
{
  psiLessOne = static_cast<float>(psi(A, B) - 1.0);
  alpha = static_cast<float>(-expm1(-(A + B)));
}

void IntervalTable::build(const ColorMapView& cm)
{
  view = cm;
  count = cm.count;
  const size_t size = std::max<size_t>(count + 1, padded);
  nodeS.assign(size, 0.0f);
  for (int j = 0; j < count; ++j)
    nodeS[j] = static_cast<float>(cm.nodes[j].s);
  s0.assign(size, 0.0f);
  for (int c = 0; c < 4; ++c)
    o[c].assign(size, 0.0f), d[c].assign(size, 0.0f);
  for (int k = 0; k <= count && count > 0; ++k)
  {
    float v[4];
    const bool inside = k > 0 && k < count;
    colorMapValue(cm, k, inside ? cm.nodes[k - 1].s : 0.0, v);
    for (int c = 0; c < 4; ++c)
      o[c][k] = v[c];
    if (!inside)
      continue;
    const ColorMapNode &n0 = cm.nodes[k - 1], &n1 = cm.nodes[k];
    const double span = n1.s - n0.s;
    s0[k] = static_cast<float>(n0.s);
    if (!(span > 0))
      continue;
    d[0][k] = static_cast<float>((n1.r - n0.r) / span);
    d[1][k] = static_cast<float>((n1.g - n0.g) / span);
    d[2][k] = static_cast<float>((n1.b - n0.b) / span);
    d[3][k] = static_cast<float>((n1.tau - n0.tau) / span);
  }
  pairs.assign(8 * size, 0.0f);
  for (size_t k = 0; k < size; ++k)
    for (int c = 0; c < 4; ++c)
      pairs[8 * k + 2 * c] = o[c][k], pairs[8 * k + 2 * c + 1] = d[c][k];
  nodeValues.assign(4 * size, 0.0f);
  for (int j = 0; j < count; ++j)
    cellproj::nodeValues(cm.nodes[j], &nodeValues[4 * j]);
  downAt = size;
  exits.assign(2 * size, 0.0f);
  runs = false;
  // Interval k has no extinction: none at node k - 1 and no slope, and
  // none at node k either where the two nodes share a scalar (a jump: the
  // slope is 0 there whatever node k holds). So every node inside or at
  // the end of a run has none, and a piece that ends at one (kernels that
  // carry the nodes' values) is as clear as the run.
  auto clearAt = [&](int k) {
    return o[3][k] == 0.0f && d[3][k] == 0.0f && (k == 0 || k >= count || cm.nodes[k].tau == 0.0f);
  };
  for (int k = 0; k <= count && count > 0;)
  {
    const bool clear = clearAt(k);
    int end = k; // the run [k, end]
    while (clear && end < count && clearAt(end + 1))
      ++end;
    runs = runs || end > k;
    for (int j = k; j <= end; ++j)
    {
      exits[j] = static_cast<float>(clear ? end : j);
      exits[downAt + j] = static_cast<float>(clear ? k - 1 : j - 1);
    }
    k = end + 1;
  }
  exitPairs.assign(2 * exits.size(), 0.0f);
  for (size_t j = 0; j < exits.size() && count > 0; ++j)
  {
    const int node = std::min(std::max(static_cast<int>(exits[j]), 0), count - 1);
    exitPairs[2 * j] = exits[j], exitPairs[2 * j + 1] = nodeS[node];
  }
  buckets.clear();
  if (count == 0)
    return;
  const int n = std::min(std::max(64, 8 * count), 1 << 16);
  const float lo = nodeS[0], hi = nodeS[count - 1];
  bucketFrom = lo;
  bucketScale = hi > lo ? static_cast<float>(n) / (hi - lo) : 0.0f;
  buckets.assign(2 * n, 0);
  std::vector<int> inBucket(n, 0);
  for (int j = 0; j < count; ++j)
    ++inBucket[bucketOf(nodeS[j])];
  const float inf = std::numeric_limits<float>::infinity();
  for (int b = 0, below = 0; b < n; below += inBucket[b++])
  {
    buckets[2 * b] = below | (inBucket[b] > 1 ? SharedBucket : 0);
    std::memcpy(&buckets[2 * b + 1], inBucket[b] > 0 ? &nodeS[below] : &inf, sizeof(float));
  }
}

#if CELLPROJ_HAVE_HWY
HWY_EXPORT(RecordColors);
HWY_EXPORT(SampledColors);
HWY_EXPORT(SampledClosed);
HWY_EXPORT(CrossingClasses);
#endif

namespace
{

// n records padded with empty ones to a whole number of the widest vectors
// (16 floats), as the kernels take them.
size_t wholeVectors(size_t n)
{
  return (n + 15) / 16 * 16;
}

#if CELLPROJ_HAVE_HWY
void evaluate(const IntervalTable& table, int samples, size_t n, const float* sIn,
  const float* sOut, const float* length, float* const* out)
{
  if (samples > 0)
    HWY_DYNAMIC_DISPATCH(SampledColors)(table, samples, n, sIn, sOut, length, out);
  else
    HWY_DYNAMIC_DISPATCH(RecordColors)(table, n, sIn, sOut, length, out);
}

// The record ids[j] (j itself where ids is null).
uint32_t idAt(const uint32_t* ids, size_t j)
{
  return ids ? ids[j] : static_cast<uint32_t>(j);
}

// Whether the batch's m records `ids` span enough intervals for grouping
// to pay (GroupByCrossings), from a sample spread over them.
bool worthGrouping(
  const IntervalTable& table, const RecordBatch& batch, const uint32_t* ids, size_t m)
{
  constexpr size_t M = GroupByCrossings::Sample;
  if (!table.grouped() || m < GroupByCrossings::MinRecords)
    return false;
  int spans = 0;
  for (size_t k = 0; k < M; ++k)
  {
    const uint32_t i = idAt(ids, k * m / M);
    spans += table.roughSpan(batch.sIn[i], batch.sOut[i]);
  }
  return spans >= GroupByCrossings::MinMeanSpan * M;
}

// batch.order: the m records `ids`, ordered by how many intervals each
// spans (a counting sort in GroupByCrossings::Classes classes).
void orderByCrossings(const IntervalTable& table, RecordBatch& batch, const uint32_t* ids, size_t m)
{
  constexpr int C = GroupByCrossings::Classes;
  batch.group.resize(m);
  HWY_DYNAMIC_DISPATCH(CrossingClasses)
  (table, m, ids, batch.sIn.data(), batch.sOut.data(), C, batch.group.data());
  // Counted in four histograms: most records fall in a few classes, and one
  // counter taking them all waits on its own last store.
  uint32_t counts[4][C] = {};
  size_t j = 0;
  for (; j + 4 <= m; j += 4)
    for (int h = 0; h < 4; ++h)
      ++counts[h][batch.group[j + h]];
  for (; j < m; ++j)
    ++counts[0][batch.group[j]];
  uint32_t next[C];
  for (int c = 0, at = 0; c < C; ++c)
  {
    next[c] = at;
    at += counts[0][c] + counts[1][c] + counts[2][c] + counts[3][c];
  }
  batch.order.resize(m);
  for (j = 0; j < m; ++j)
    batch.order[next[batch.group[j]]++] = idAt(ids, j);
}

// evaluate on the m records `order`, in that order (through
// batch.grouped, padded with empty records), the colours put back in place.
void evaluateInOrder(
  const IntervalTable& table, int samples, const uint32_t* order, size_t m, RecordBatch& batch)
{
  const size_t padded = wholeVectors(m);
  std::vector<float>* g = batch.grouped;
  for (int c = 0; c < 7; ++c)
    g[c].resize(padded);
  for (int c = 0; c < 3; ++c)
    std::fill(g[c].begin() + m, g[c].end(), 0.0f);
  for (size_t j = 0; j < m; ++j)
  {
    const uint32_t i = order[j];
    g[0][j] = batch.sIn[i];
    g[1][j] = batch.sOut[i];
    g[2][j] = batch.length[i];
  }
  float* out[4] = {g[3].data(), g[4].data(), g[5].data(), g[6].data()};
  evaluate(table, samples, padded, g[0].data(), g[1].data(), g[2].data(), out);
  for (size_t j = 0; j < m; ++j)
  {
    const uint32_t i = order[j];
    for (int c = 0; c < 4; ++c)
      batch.out[c][i] = out[c][j];
  }
}
#endif
} // namespace

void recordColors(const IntervalTable& table, RecordBatch& batch, int samples)
{
  const size_t n = batch.size(), padded = wholeVectors(n);
  for (size_t i = n; i < padded; ++i)
    batch.push(0.0f, 0.0f, 0.0f);
  for (int c = 0; c < 4; ++c)
    batch.out[c].resize(padded);
  if (table.count > 0)
  {
#if CELLPROJ_HAVE_HWY
    float* out[4] = {
      batch.out[0].data(), batch.out[1].data(), batch.out[2].data(), batch.out[3].data()};
    // The records left to evaluate: all, or (sampled) those that do not
    // take the closed form.
    const uint32_t* ids = nullptr;
    size_t m = n;
    if (samples > 0)
    {
      batch.rest.resize(padded);
      m = HWY_DYNAMIC_DISPATCH(SampledClosed)(table, samples, padded, n, batch.sIn.data(),
        batch.sOut.data(), batch.length.data(), out, batch.rest.data());
      ids = batch.rest.data();
    }
    if (worthGrouping(table, batch, ids, m))
    {
      orderByCrossings(table, batch, ids, m);
      evaluateInOrder(table, samples, batch.order.data(), m, batch);
    }
    else if (ids)
      evaluateInOrder(table, samples, ids, m, batch);
    else
      evaluate(
        table, samples, padded, batch.sIn.data(), batch.sOut.data(), batch.length.data(), out);
#else
    for (size_t i = 0; i < n; ++i)
    {
      Rgba c = {0.0f, 0.0f, 0.0f, 0.0f};
      if (samples > 0)
        integrateSampled(
          table.view, batch.sIn[i], batch.sOut[i], batch.length[i], samples, 2.0f, c);
      else
        integrateExact(table.view, batch.sIn[i], batch.sOut[i], batch.length[i], 2.0f, c);
      batch.out[0][i] = c.r, batch.out[1][i] = c.g, batch.out[2][i] = c.b, batch.out[3][i] = c.a;
    }
#endif
  }
  else
    for (int c = 0; c < 4; ++c)
      std::fill(batch.out[c].begin(), batch.out[c].end(), 0.0f);
  batch.sIn.resize(n), batch.sOut.resize(n), batch.length.resize(n);
}

std::vector<std::string> recordColorTargets()
{
#if CELLPROJ_HAVE_HWY
  std::vector<std::string> names;
  for (int64_t t : hwy::SupportedAndGeneratedTargets())
    names.emplace_back(hwy::TargetName(t));
  return names;
#else
  return {"scalar (built without Highway)"};
#endif
}

bool useRecordColorTarget(const std::string& name)
{
#if CELLPROJ_HAVE_HWY
  hwy::SetSupportedTargetsForTest(0);
  if (name.empty())
    return true;
  for (int64_t t : hwy::SupportedAndGeneratedTargets())
    if (name == hwy::TargetName(t))
    {
      hwy::SetSupportedTargetsForTest(t);
      return true;
    }
  return false;
#else
  return name.empty() || name == recordColorTargets()[0];
#endif
}

} // namespace cellproj
#endif
