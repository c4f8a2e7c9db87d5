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
#include "Types.h"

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

// Mean transmittance over a piece: integral_0^1 exp(-(A u + B u^2)) du,
// A >= 0, A + B >= 0.
CP_INLINE double psi(double A, double B)
{
  const double x = A + fabs(B);
  if (x < 0.02)
    return psiSeries4(A, B);
  if (x < 0.25)
    return psiSeries8(A, B);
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

// Number of nodes with scalar <= s: the interval that holds s.
CP_INLINE int colorMapInterval(const ColorMapView& cm, double s)
{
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
CP_INLINE void pieceValues(const ColorMapView& cm, int k, double sa, double sb, float f[4], float b[4])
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
  const float wa = static_cast<float>((sa - n0.s) * inv), wb = static_cast<float>((sb - n0.s) * inv);
  const float d[4] = {n1.r - n0.r, n1.g - n0.g, n1.b - n0.b, n1.tau - n0.tau};
  const float o[4] = {n0.r, n0.g, n0.b, n0.tau};
  for (int i = 0; i < 4; ++i)
  {
    f[i] = o[i] + wa * d[i];
    b[i] = o[i] + wb * d[i];
  }
}

// Exact integral of a segment whose scalar runs linearly from s0 to s1 over
// the given length, composited into acc. Stops once acc is opaque.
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
  for (;;)
  {
    double sb = s1;
    bool last = true;
    if (up && k < cm.count && cm.nodes[k].s < s1)
    {
      sb = cm.nodes[k].s;
      last = false;
    }
    else if (!up && k > 0 && cm.nodes[k - 1].s > s1)
    {
      sb = cm.nodes[k - 1].s;
      last = false;
    }
    float f[4], b[4];
    pieceValues(cm, k, sa, sb, f, b);
    const double l = ds != 0.0 ? (sb - sa) * lengthPerScalar : length;
    if (l > 0.0)
      compositePiece(acc, f, b, l);
    if (last || acc.a >= opaque)
      return;
    sa = sb;
    k += up ? 1 : -1;
  }
}

// The paper's Algorithm 2: NumOfSamples pieces of constant colour, each
// taking the colour at its start.
CP_INLINE void integrateSampled(const ColorMapView& cm, double s0, double s1, double length,
  int samples, float opaque, Rgba& acc)
{
  if (!(length > 0.0) || cm.count == 0)
    return;
  const double l = length / samples;
  for (int i = 0; i < samples && acc.a < opaque; ++i)
  {
    const double s = s0 + (s1 - s0) * (static_cast<double>(i) / samples);
    float v[4];
    colorMapValue(cm, colorMapInterval(cm, s), s, v);
    const float alpha = static_cast<float>(-expm1(-v[3] * l));
    compositeUnder(acc, v[0] * alpha, v[1] * alpha, v[2] * alpha, alpha);
  }
}

} // namespace cellproj
