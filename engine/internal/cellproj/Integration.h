// SPDX-License-Identifier: BSD-3-Clause
// Integration of one ray segment through the colour map, and front-to-back
// compositing (paper Algorithms 2 and 4).
//
// Emission-absorption as in VTK's unstructured-grid integrators: extinction
// tau(s) = opacity(s) / unit distance, emission colour(s) * tau(s), so a
// segment's alpha is 1 - exp(-integral of tau) and its colour is premultiplied.
// The exact mode splits the segment where the scalar crosses a control point;
// on each piece colour and tau are linear in distance, and the integral has
// the closed form of Moreland & Angel's partial pre-integration,
//   I = C_front (1 - Psi) + C_back (Psi - zeta),  zeta = exp(-(A + B)),
//   Psi = integral_0^1 exp(-(A u + B u^2)) du,
// with A = tau_front l and B = (tau_back - tau_front) l / 2; Psi is evaluated
// exactly with erfcx (B > 0) or Dawson's function (B < 0).
#pragma once

#include "Config.h"
#include "SpecialFunctions.h"
#include "cellproj/Types.h"

#include <math.h>

namespace cellproj
{

// Premultiplied colour accumulated along a ray.
struct Rgba
{
  float r, g, b, a;
};

// Front-to-back "over": what lies behind is attenuated by what is in front.
CP_INLINE void compositeUnder(Rgba& acc, float r, float g, float b, float a)
{
  const float t = 1.0f - acc.a;
  acc.r += t * r;
  acc.g += t * g;
  acc.b += t * b;
  acc.a += t * a;
}

// Generated series below, one polynomial a line: not reformatted.
// clang-format off
// Psi by its Taylor series: sum over i, j of (-1)^(i+j) A^i B^j /
// (i! j! (i + 2j + 1)). Total degree 8 leaves a remainder below 1e-11 for
// A + |B| < 1/4, degree 4 the same for A + |B| < 1/50; neither needs exp,
// erfc or Dawson, and most records of a finely meshed volume land here.
// Coefficients generated exactly (as fractions) and printed to 17 digits.
CP_INLINE double psiSeries8(double A, double B)
{
  const double p0 = 1 + A * (-0.5 + A * (0.16666666666666666 + A * (-0.041666666666666664 + A * (0.0083333333333333332 + A * (-0.0013888888888888889 + A * (0.00019841269841269841 + A * (-2.4801587301587302e-05 + A * (2.7557319223985893e-06))))))));
  const double p1 = -0.33333333333333331 + A * (0.25 + A * (-0.10000000000000001 + A * (0.027777777777777776 + A * (-0.0059523809523809521 + A * (0.0010416666666666667 + A * (-0.00015432098765432098 + A * (1.9841269841269841e-05)))))));
  const double p2 = 0.10000000000000001 + A * (-0.083333333333333329 + A * (0.035714285714285712 + A * (-0.010416666666666666 + A * (0.0023148148148148147 + A * (-0.00041666666666666669 + A * (6.3131313131313131e-05))))));
  const double p3 = -0.023809523809523808 + A * (0.020833333333333332 + A * (-0.0092592592592592587 + A * (0.0027777777777777779 + A * (-0.00063131313131313137 + A * (0.00011574074074074075)))));
  const double p4 = 0.0046296296296296294 + A * (-0.0041666666666666666 + A * (0.001893939393939394 + A * (-0.00057870370370370367 + A * (0.00013354700854700856))));
  const double p5 = -0.00075757575757575758 + A * (0.00069444444444444447 + A * (-0.00032051282051282051 + A * (9.9206349206349206e-05)));
  const double p6 = 0.00010683760683760684 + A * (-9.9206349206349206e-05 + A * (4.6296296296296294e-05));
  const double p7 = -1.3227513227513228e-05 + A * (1.2400793650793651e-05);
  const double p8 = 1.4589169000933706e-06;
  return p0 + B * (p1 + B * (p2 + B * (p3 + B * (p4 + B * (p5 + B * (p6 + B * (p7 + B * (p8))))))));
}

CP_INLINE double psiSeries4(double A, double B)
{
  const double p0 = 1 + A * (-0.5 + A * (0.16666666666666666 + A * (-0.041666666666666664 + A * (0.0083333333333333332))));
  const double p1 = -0.33333333333333331 + A * (0.25 + A * (-0.10000000000000001 + A * (0.027777777777777776)));
  const double p2 = 0.10000000000000001 + A * (-0.083333333333333329 + A * (0.035714285714285712));
  const double p3 = -0.023809523809523808 + A * (0.020833333333333332);
  const double p4 = 0.0046296296296296294;
  return p0 + B * (p1 + B * (p2 + B * (p3 + B * (p4))));
}

// Degree 16 for A + |B| < 1 (remainder below 3e-15): the optical depths of
// typical cells in opaque data, where Dawson's function would cost most.
CP_INLINE double psiSeries16(double A, double B)
{
  const double p0 = 1 + A * (-0.5 + A * (0.16666666666666666 + A * (-0.041666666666666664 + A * (0.0083333333333333332 + A * (-0.0013888888888888889 + A * (0.00019841269841269841 + A * (-2.4801587301587302e-05 + A * (2.7557319223985893e-06 + A * (-2.7557319223985888e-07 + A * (2.505210838544172e-08 + A * (-2.08767569878681e-09 + A * (1.6059043836821613e-10 + A * (-1.1470745597729725e-11 + A * (7.6471637318198164e-13 + A * (-4.7794773323873853e-14 + A * (2.8114572543455206e-15))))))))))))))));
  const double p1 = -0.33333333333333331 + A * (0.25 + A * (-0.10000000000000001 + A * (0.027777777777777776 + A * (-0.0059523809523809521 + A * (0.0010416666666666667 + A * (-0.00015432098765432098 + A * (1.9841269841269841e-05 + A * (-2.2546897546897547e-06 + A * (2.296443268665491e-07 + A * (-2.1197937864604532e-08 + A * (1.789436313245837e-09 + A * (-1.3917837991912066e-10 + A * (1.0036902398013508e-11 + A * (-6.7474974104292501e-13 + A * (4.2484242954554536e-14)))))))))))))));
  const double p2 = 0.10000000000000001 + A * (-0.083333333333333329 + A * (0.035714285714285712 + A * (-0.010416666666666666 + A * (0.0023148148148148147 + A * (-0.00041666666666666669 + A * (6.3131313131313131e-05 + A * (-8.2671957671957678e-06 + A * (9.5390720390720391e-07 + A * (-9.8418997228521037e-08 + A * (9.1857730746619631e-09 + A * (-7.8287838704505376e-10 + A * (6.1402226434906177e-11 + A * (-4.4608455102282266e-12 + A * (3.0186172625604541e-13))))))))))))));
  const double p3 = -0.023809523809523808 + A * (0.020833333333333332 + A * (-0.0092592592592592587 + A * (0.0027777777777777779 + A * (-0.00063131313131313137 + A * (0.00011574074074074075 + A * (-1.7806267806267805e-05 + A * (2.3620559334845049e-06 + A * (-2.7557319223985888e-07 + A * (2.8705540858318637e-08 + A * (-2.7016979631358718e-09 + A * (2.3196396653186777e-10 + A * (-1.8312944726200086e-11 + A * (1.3382536530684678e-12)))))))))))));
  const double p4 = 0.0046296296296296294 + A * (-0.0041666666666666666 + A * (0.001893939393939394 + A * (-0.00057870370370370367 + A * (0.00013354700854700856 + A * (-2.4801587301587302e-05 + A * (3.8580246913580248e-06 + A * (-5.1669973544973548e-07 + A * (6.0788204170557112e-08 + A * (-6.3790090796263637e-09 + A * (6.0432717596460287e-10 + A * (-5.2191892469670247e-11 + A * (4.1422136880690672e-12))))))))))));
  const double p5 = -0.00075757575757575758 + A * (0.00069444444444444447 + A * (-0.00032051282051282051 + A * (9.9206349206349206e-05 + A * (-2.3148148148148147e-05 + A * (4.3402777777777778e-06 + A * (-6.8082788671023961e-07 + A * (9.1857730746619641e-08 + A * (-1.0877889167362852e-08 + A * (1.1482216343327454e-09 + A * (-1.0935444136502338e-10 + A * (9.4894349944854998e-12)))))))))));
  const double p6 = 0.00010683760683760684 + A * (-9.9206349206349206e-05 + A * (4.6296296296296294e-05 + A * (-1.4467592592592593e-05 + A * (3.4041394335511982e-06 + A * (-6.430041152263375e-07 + A * (1.0152696556205328e-07 + A * (-1.3778659611992945e-08 + A * (1.6403166204753507e-09 + A * (-1.7397297489890083e-10 + A * (1.6640893251199209e-11))))))))));
  const double p7 = -1.3227513227513228e-05 + A * (1.2400793650793651e-05 + A * (-5.8356676003734823e-06 + A * (1.8371546149323928e-06 + A * (-4.3511556669451408e-07 + A * (8.2671957671957673e-08 + A * (-1.3122532963802806e-08 + A * (1.789436313245837e-09 + A * (-2.1395434180113268e-10 + A * (2.278217528437987e-11)))))))));
  const double p8 = 1.4589169000933706e-06 + A * (-1.3778659611992946e-06 + A * (6.5267335004177112e-07 + A * (-2.0667989417989419e-07 + A * (4.9209498614260519e-08 + A * (-9.3945406445406451e-09 + A * (1.4976803926079289e-09 + A * (-2.0503957755941884e-10 + A * (2.4604749307130261e-11))))))));
  const double p9 = -1.4503852223150468e-07 + A * (1.3778659611992944e-07 + A * (-6.5612664819014029e-08 + A * (2.08767569878681e-08 + A * (-4.9922679753597631e-09 + A * (9.5685136194395459e-10 + A * (-1.5309621791103271e-10 + A * (2.1029700262504496e-11)))))));
  const double p10 = 1.3122532963802806e-08 + A * (-1.252605419272086e-08 + A * (5.9907215704317154e-09 + A * (-1.9137027238879092e-09 + A * (4.5928865373309816e-10 + A * (-8.832474110251888e-11 + A * (1.417557573250303e-11))))));
  const double p11 = -1.0892221037148573e-09 + A * (1.043837849393405e-09 + A * (-5.0104216770883441e-10 + A * (1.6059043836821613e-10 + A * (-3.8660661088644629e-11 + A * (7.4559846385243212e-12)))));
  const double p12 = 8.3507027951472397e-11 + A * (-8.0295219184108067e-11 + A * (3.8660661088644629e-11 + A * (-1.2426641064207202e-11 + A * (2.9995340499810485e-12))));
  const double p13 = -5.9477940136376354e-12 + A * (5.7353727988648623e-12 + A * (-2.768800661520968e-12 + A * (8.9216910204564523e-13)));
  const double p14 = 3.9554295164585257e-13 + A * (-3.8235818659099082e-13 + A * (1.8501202576983428e-13));
  const double p15 = -2.4668270102644571e-14 + A * (2.3897386661936926e-14);
  const double p16 = 1.4483264643598138e-15;
  return p0 + B * (p1 + B * (p2 + B * (p3 + B * (p4 + B * (p5 + B * (p6 + B * (p7 + B * (p8 + B * (p9 + B * (p10 + B * (p11 + B * (p12 + B * (p13 + B * (p14 + B * (p15 + B * (p16))))))))))))))));
}

// exp(-x) by its Taylor series: degree 9 for x < 1/4, degree 5 for x < 1/50
// (remainders below 3e-13).
CP_INLINE double expNegSeries9(double x)
{
  return 1 + x * (-1 + x * (0.5 + x * (-0.16666666666666666 + x * (0.041666666666666664 + x * (-0.0083333333333333332 + x * (0.0013888888888888889 + x * (-0.00019841269841269841 + x * (2.4801587301587302e-05 + x * (-2.7557319223985893e-06)))))))));
}

CP_INLINE double expNegSeries5(double x)
{
  return 1 + x * (-1 + x * (0.5 + x * (-0.16666666666666666 + x * (0.041666666666666664 + x * (-0.0083333333333333332)))));
}
// clang-format on

// Mean transmittance over a piece: integral_0^1 exp(-(A u + B u^2)) du,
// A >= 0, A + B >= 0.
CP_INLINE double psi(double A, double B)
{
  const double x = A + fabs(B);
  if (x < 0.02)
    return psiSeries4(A, B);
  if (x < 0.25)
    return psiSeries8(A, B);
  if (x < 1.0)
    return psiSeries16(A, B);
  if (B == 0.0)
  {
    return -expm1(-A) / A;
  }
  const double zeta = exp(-(A + B));
  if (B > 0.0)
  {
    const double sb = sqrt(B);
    const double x0 = A / (2.0 * sb);
    return 0.8862269254527580 / sb * (erfcx(x0) - zeta * erfcx(x0 + sb));
  }
  const double sb = sqrt(-B);
  const double y0 = A / (2.0 * sb);
  return (dawson(y0) - zeta * dawson(y0 - sb)) / sb;
}

// Transfer-function values (r, g, b, tau) on one interval of the colour map.
// Interval k lies between nodes k-1 and k; 0 is below the first node and
// count above the last.
CP_INLINE void colorMapValue(const ColorMapView& cm, int k, double s, float v[4])
{
  const ColorMapNode* n = cm.nodes;
  if (k <= 0 || k >= cm.count)
  {
    const bool on = (k <= 0) ? cm.clampBelow : cm.clampAbove;
    const ColorMapNode& e = n[k <= 0 ? 0 : cm.count - 1];
    v[0] = on ? e.r : 0.0f;
    v[1] = on ? e.g : 0.0f;
    v[2] = on ? e.b : 0.0f;
    v[3] = on ? e.tau : 0.0f;
    return;
  }
  const ColorMapNode& a = n[k - 1];
  const ColorMapNode& b = n[k];
  const double span = b.s - a.s;
  const float w = span > 0 ? static_cast<float>((s - a.s) / span) : 0.0f;
  v[0] = a.r + w * (b.r - a.r);
  v[1] = a.g + w * (b.g - a.g);
  v[2] = a.b + w * (b.b - a.b);
  v[3] = a.tau + w * (b.tau - a.tau);
}

// The interval index's bucket of a scalar s >= nodes[0].s (the last bucket
// takes everything above); the index is built with this same function.
CP_INLINE int colorMapBucket(const ColorMapView& cm, double s)
{
  const double b = (s - cm.nodes[0].s) * cm.perBucket;
  return b < cm.buckets - 1 ? static_cast<int>(b) : cm.buckets - 1;
}

// Number of nodes with scalar <= s: the interval that holds s.
CP_INLINE int colorMapInterval(const ColorMapView& cm, double s)
{
  if (cm.start)
  {
    // NaN and values below the first node: no node is at or below them.
    if (!(s >= cm.nodes[0].s))
      return 0;
    int k = cm.start[colorMapBucket(cm, s)];
    while (k < cm.count && cm.nodes[k].s <= s)
      ++k;
    return k;
  }
  int lo = 0, hi = cm.count;
  while (lo < hi)
  {
    const int mid = (lo + hi) / 2;
    if (cm.nodes[mid].s <= s)
      lo = mid + 1;
    else
      hi = mid;
  }
  return lo;
}

// True when the extinction is zero for every scalar in [smin, smax]. A
// tetrahedron whose scalars lie there adds nothing to any ray (no
// absorption, and its emission is colour times extinction), so skipping it
// leaves every image bit-identical: empty-space skipping that is exact.
CP_INLINE bool transparentBetween(const ColorMapView& cm, double smin, double smax)
{
  if (!cm.visibleBefore || !(smin <= smax))
    return false;
  const int a = colorMapInterval(cm, smin), b = colorMapInterval(cm, smax);
  return cm.visibleBefore[b + 1] == cm.visibleBefore[a];
}

// Composite one piece on which colour and tau are linear in distance.
CP_INLINE void compositePiece(Rgba& acc, const float f[4], const float b[4], double length)
{
  const double A = f[3] * length;
  const double B = (static_cast<double>(b[3]) - f[3]) * length * 0.5;
  const double depth = A + B;
  const double zeta = depth < 0.02 ? expNegSeries5(depth)
    : depth < 0.25                 ? expNegSeries9(depth)
                                   : exp(-depth);
  const double p = psi(A, B);
  const double wf = 1.0 - p, wb = p - zeta;
  compositeUnder(acc, static_cast<float>(f[0] * wf + b[0] * wb),
    static_cast<float>(f[1] * wf + b[1] * wb), static_cast<float>(f[2] * wf + b[2] * wb),
    static_cast<float>(1.0 - zeta));
}

// Colour and tau at the two ends [sa, sb] of a piece lying in interval k:
// one division for both.
CP_INLINE void pieceValues(
  const ColorMapView& cm, int k, double sa, double sb, float f[4], float b[4])
{
  if (k <= 0 || k >= cm.count)
  {
    colorMapValue(cm, k, sa, f);
    for (int i = 0; i < 4; ++i)
      b[i] = f[i];
    return;
  }
  const ColorMapNode& n0 = cm.nodes[k - 1];
  const ColorMapNode& n1 = cm.nodes[k];
  const double span = n1.s - n0.s;
  const double inv = span > 0 ? 1.0 / span : 0.0;
  const float wa = static_cast<float>((sa - n0.s) * inv),
              wb = static_cast<float>((sb - n0.s) * inv);
  const float d[4] = {n1.r - n0.r, n1.g - n0.g, n1.b - n0.b, n1.tau - n0.tau};
  const float o[4] = {n0.r, n0.g, n0.b, n0.tau};
  for (int i = 0; i < 4; ++i)
  {
    f[i] = o[i] + wa * d[i];
    b[i] = o[i] + wb * d[i];
  }
}

// Colour and tau at node k.
CP_INLINE void nodeValues(const ColorMapNode& n, float v[4])
{
  v[0] = n.r, v[1] = n.g, v[2] = n.b, v[3] = n.tau;
}

// Exact integral of a segment whose scalar runs linearly from s0 to s1 over
// the given length, composited into acc. Stops once acc is opaque. The
// OpenMP backend's vector kernel (src/cpu/RecordColors.cxx) mirrors this
// walk, compositePiece and psi in float lanes; TestRecordColors checks that
// the two agree on every instruction set. A piece
// that ends at a node takes the node's values as they are: only the
// segment's own ends are interpolated, so a segment across many nodes of a
// dense map costs no division a piece.
CP_INLINE void integrateExact(
  const ColorMapView& cm, double s0, double s1, double length, float opaque, Rgba& acc)
{
  if (!(length > 0.0) || cm.count == 0)
    return;
  const bool up = s1 >= s0;
  const double ds = s1 - s0;
  const double lengthPerScalar = ds != 0.0 ? length / ds : 0.0;
  // s0 lies in interval k (between nodes k-1 and k); the pieces end where
  // the scalar crosses a node, in ray order.
  int k = colorMapInterval(cm, s0);
  double sa = s0;
  float f[4], b[4];
  colorMapValue(cm, k, s0, f);
  // In registers: acc could alias the nodes, as far as the compiler knows.
  Rgba sum = acc;
  for (;;)
  {
    const int node = up ? k : k - 1;
    const bool last =
      !(node >= 0 && node < cm.count && (up ? cm.nodes[node].s < s1 : cm.nodes[node].s > s1));
    const double sb = last ? s1 : cm.nodes[node].s;
    const bool end = k <= 0 || k >= cm.count; // constant beyond the map's ends
    if (end)
      for (int i = 0; i < 4; ++i)
        b[i] = f[i];
    else if (last)
      colorMapValue(cm, k, sb, b);
    else
      nodeValues(cm.nodes[node], b);
    const double l = ds != 0.0 ? (sb - sa) * lengthPerScalar : length;
    if (l > 0.0)
      compositePiece(sum, f, b, l);
    if (last || sum.a >= opaque)
      break;
    sa = sb;
    k += up ? 1 : -1;
    // The next interval starts at the node just crossed.
    if (k <= 0 || k >= cm.count)
      colorMapValue(cm, k, sa, f);
    else
      nodeValues(cm.nodes[node], f);
  }
  acc = sum;
}

// Colour and tau on interval k of the colour map as an offset and a slope
// in the scalar (colorMapValue's interpolation, set up once).
struct IntervalLine
{
  float o[4], d[4];
  double sa, inv;
};

CP_INLINE IntervalLine intervalLine(const ColorMapView& cm, int k, double s)
{
  IntervalLine f;
  const bool inside = k > 0 && k < cm.count;
  colorMapValue(cm, k, inside ? cm.nodes[k - 1].s : s, f.o);
  for (int c = 0; c < 4; ++c)
    f.d[c] = 0.0f;
  f.sa = f.inv = 0.0;
  if (inside)
  {
    const ColorMapNode &n0 = cm.nodes[k - 1], &n1 = cm.nodes[k];
    const double span = n1.s - n0.s;
    f.sa = n0.s;
    f.inv = span > 0 ? 1.0 / span : 0.0;
    f.d[0] = n1.r - n0.r, f.d[1] = n1.g - n0.g, f.d[2] = n1.b - n0.b, f.d[3] = n1.tau - n0.tau;
  }
  return f;
}

// The interval of s from k, the interval of a scalar on the same side
// (colorMapInterval(cm, s), NaN included: interval 0).
CP_INLINE int stepInterval(const ColorMapView& cm, int k, double s, bool up)
{
  if (up)
    while (k < cm.count && cm.nodes[k].s <= s)
      ++k;
  else
    while (k > 0 && !(cm.nodes[k - 1].s <= s))
      --k;
  return k;
}

// Samples of the paper's Algorithm 2 (below) that all lie in one interval,
// each thin (tau l < 1/4), as most of a fine mesh's are: every sample's
// opacity 1 - exp(-x) is a float series to degree 6 (relative remainder
// below 5e-8, a float's rounding), the eight side by side in SIMD lanes;
// only the compositing is in order. The ray's termination is left to the
// next segment.
CP_INLINE void compositeThinSamples(
  const IntervalLine& f, const float w[8], const float x[8], int samples, Rgba& acc)
{
  float alpha[8], cr[8], cg[8], cb[8], lit[8];
  for (int i = 0; i < 8; ++i)
  {
    const float t = x[i];
    alpha[i] = t *
      (1.0f +
        t *
          (-0.5f +
            t * (0.16666667f + t * (-0.041666668f + t * (0.0083333338f + t * -0.0013888889f)))));
    cr[i] = f.o[0] + w[i] * f.d[0];
    cg[i] = f.o[1] + w[i] * f.d[1];
    cb[i] = f.o[2] + w[i] * f.d[2];
  }
  // The light reaching each sample: the one chain that is in order.
  float through = 1.0f - acc.a;
  for (int i = 0; i < 8; ++i)
  {
    lit[i] = i < samples ? through * alpha[i] : 0.0f;
    through *= i < samples ? 1.0f - alpha[i] : 1.0f;
  }
  float r = 0.0f, g = 0.0f, b = 0.0f;
  for (int i = 0; i < 8; ++i)
  {
    r += lit[i] * cr[i];
    g += lit[i] * cg[i];
    b += lit[i] * cb[i];
  }
  acc = {acc.r + r, acc.g + g, acc.b + b, 1.0f - through};
}

// The paper's Algorithm 2: NumOfSamples pieces of constant colour, each
// taking the colour at its start. The samples' scalars are monotone, so the
// interval of each is a step or none from the last one's. Within an
// interval tau changes by the same amount from sample to sample, so each
// piece's transmittance exp(-tau l) is the last one's times a constant, and
// the light let through is a running product: two exponentials an interval
// instead of one a sample.
CP_INLINE void integrateSampled(
  const ColorMapView& cm, double s0, double s1, double length, int samples, float opaque, Rgba& acc)
{
  if (!(length > 0.0) || cm.count == 0 || samples < 1)
    return;
  const double l = length / samples;
  const double step = (s1 - s0) / samples;
  const bool up = s1 >= s0;
  int k = colorMapInterval(cm, s0);
  IntervalLine f = intervalLine(cm, k, s0);
  if (samples <= 8 && stepInterval(cm, k, s0 + step * (samples - 1), up) == k)
  {
    // The weights within the interval, and tau l, are linear in i.
    // (The ends of the map have no slope: their weights stay 0, NaN
    // scalars included.)
    const bool sloped = f.inv > 0.0;
    const float w0 = sloped ? static_cast<float>((s0 - f.sa) * f.inv) : 0.0f,
                dw = sloped ? static_cast<float>(step * f.inv) : 0.0f, lf = static_cast<float>(l);
    float w[8], x[8];
    for (int i = 0; i < 8; ++i)
    {
      w[i] = w0 + dw * static_cast<float>(i < samples ? i : 0);
      const float xi = (f.o[3] + w[i] * f.d[3]) * lf;
      x[i] = i < samples && xi > 0.0f ? xi : 0.0f;
    }
    if (x[0] < 0.25f && x[samples - 1] < 0.25f)
    {
      compositeThinSamples(f, w, x, samples, acc);
      return;
    }
  }
  int setFor = k;
  double e = 1.0, q = 1.0;
  // What still gets through, and the colour so far.
  double through = 1.0 - acc.a;
  const double stop = 1.0 - opaque;
  float r = acc.r, g = acc.g, b = acc.b;
  for (int i = 0; i < samples && through > stop; ++i)
  {
    const double s = s0 + step * i;
    k = stepInterval(cm, k, s, up);
    const bool fresh = i == 0 || k != setFor;
    if (k != setFor)
    {
      setFor = k;
      f = intervalLine(cm, k, s);
    }
    const float w = f.inv > 0.0 ? static_cast<float>((s - f.sa) * f.inv) : 0.0f;
    if (fresh)
    {
      const double x = (f.o[3] + w * f.d[3]) * l,
                   dx = f.inv > 0.0 ? f.d[3] * f.inv * step * l : 0.0;
      e = x < 0.25 ? expNegSeries9(x) : exp(-x);
      q = fabs(dx) < 0.25 ? expNegSeries9(dx) : exp(-dx);
    }
    else
      e *= q;
    const double alpha = e < 1.0 ? 1.0 - e : 0.0;
    const float part = static_cast<float>(through * alpha);
    r += part * (f.o[0] + w * f.d[0]);
    g += part * (f.o[1] + w * f.d[1]);
    b += part * (f.o[2] + w * f.d[2]);
    through *= 1.0 - alpha;
  }
  acc = {r, g, b, static_cast<float>(1.0 - through)};
}

} // namespace cellproj
