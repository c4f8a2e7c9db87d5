// SPDX-License-Identifier: BSD-3-Clause
// The blend modes (RenderOptions::blend): what one record adds to its
// pixel's accumulator, and the pixel's colour from the accumulator once all
// its records are in. Written once for every backend.
//
// The accumulator is the pixel's Rgba. Composite and Isosurface keep the
// premultiplied colour there. The others keep their state, which
// resolvePixel turns into a colour:
// - MaximumIntensity, MinimumIntensity: r the extreme scalar, a 1 once a
//   record came;
// - AverageIntensity: r the integral of opacity x s' over the length in the
//   average range, g that length;
// - Additive: r the integral per unit distance, a 1 once a record came.
#pragma once

#include "Integration.h"
#include "Shading.h"

namespace cellproj
{

// Device-copyable per-frame numbers of the blend mode (makeBlendParams).
struct BlendParams
{
  int mode = 0; // BlendMode
  int exact = 1, samples = 8;
  // Early ray termination at this alpha; above 1 (never) for the modes
  // that need every record.
  float opaque = 0.999f;
  double unitDistance = 1.0;
  double scalarLo = 0.0, scalarScale = 1.0; // s' = (s - scalarLo) scalarScale
  double averageLo = -1e300, averageHi = 1e300;
  int numIso = 0;
  double iso[MaxIsoValues] = {}; // ascending
  ShadeParams shade;             // composite and isosurface only
};

// Whether the mode composites colours front to back (composite,
// isosurface). Only these may stop a ray once it is opaque, and skip the
// tetrahedra whose scalars all have zero opacity; the others read every
// record's scalar.
CP_INLINE bool blendComposites(int mode)
{
  return mode == static_cast<int>(BlendMode::Composite) ||
    mode == static_cast<int>(BlendMode::Isosurface);
}

// x limited to [0, 1] (NaN: 0).
CP_INLINE double clamp01(double x)
{
  return fmin(1.0, fmax(0.0, x));
}

// Opacity from extinction: tau x unit distance, in [0, 1].
CP_INLINE double opacityOf(const BlendParams& bp, double tau)
{
  return clamp01(tau * bp.unitDistance);
}

// Colour and opacity at scalar s.
CP_INLINE void colorAndOpacity(const BlendParams& bp, const ColorMapView& cm, double s, float v[4])
{
  colorMapValue(cm, colorMapInterval(cm, s), s, v);
  v[3] = static_cast<float>(opacityOf(bp, v[3]));
}

// Integral over u in [0, 1] of opacity(s(u)) s'(s(u)), s linear from sa to
// sb inside colour-map interval k: the product of two linear functions.
CP_INLINE double weightedPiece(
  const BlendParams& bp, const ColorMapView& cm, int k, double sa, double sb)
{
  float f[4], b[4];
  pieceValues(cm, k, sa, sb, f, b);
  const double oa = opacityOf(bp, f[3]), ob = opacityOf(bp, b[3]);
  const double na = (sa - bp.scalarLo) * bp.scalarScale, nb = (sb - bp.scalarLo) * bp.scalarScale;
  return oa * na + 0.5 * (oa * (nb - na) + na * (ob - oa)) + (ob - oa) * (nb - na) / 3.0;
}

// Integral along a segment of length `length` (scalar linear from s0 to
// s1) of opacity x s' over its part with scalar in [lo, hi]; `inside` gets
// that part's length. Split where the scalar crosses a colour-map node,
// where the opacity has its kinks.
CP_INLINE double weightedIntegral(const BlendParams& bp, const ColorMapView& cm, double s0,
  double s1, double length, double lo, double hi, double& inside)
{
  inside = 0.0;
  double a = s0 < s1 ? s0 : s1, b = s0 < s1 ? s1 : s0;
  if (!(b >= lo && a <= hi) || cm.count == 0)
    return 0.0;
  if (a == b)
  {
    inside = length;
    float v[4];
    colorAndOpacity(bp, cm, a, v);
    return v[3] * (a - bp.scalarLo) * bp.scalarScale * length;
  }
  a = a > lo ? a : lo;
  b = b < hi ? b : hi;
  const double perScalar = length / fabs(s1 - s0);
  inside = (b - a) * perScalar;
  // Ascending pieces from a to b; the integral does not depend on the
  // direction the ray takes through them.
  double sum = 0.0;
  int k = colorMapInterval(cm, a);
  double sa = a;
  while (sa < b)
  {
    const double sb = (k < cm.count && cm.nodes[k].s < b) ? cm.nodes[k].s : b;
    if (sb > sa)
      sum += weightedPiece(bp, cm, k, sa, sb) * (sb - sa) * perScalar;
    sa = sb;
    ++k;
  }
  return sum;
}

// What the shading of a record needs: its pixel centre, its tetrahedron
// (or piece) id and its segment (from relative depth dIn, of the given depth
// length).
struct RecordShading
{
  const Frame* f;
  const NormalSource* normals;
  double px, py;
  uint32_t id;
  double dIn, length;
};

// The shading terms at u in [0, 1] along the record's segment.
CP_INLINE ShadeTerms termsAt(const BlendParams& bp, const RecordShading& rs, double u)
{
  const Frame& f = *rs.f;
  const ShadeRay ray = shadeRay(f, rs.px, rs.py);
  const double depth = f.dm.ref + rs.dIn + u * rs.length;
  double p[3];
  for (int i = 0; i < 3; ++i)
    p[i] = ray.o[i] + depth * ray.d[i];
  float n[3];
  recordNormal(*rs.normals, f, rs.id, p, n);
  return shadeTerms(bp.shade, ray, n, p);
}

// Composites each isovalue the scalar crosses from s0 to s1, in ray order.
// A crossing belongs to the segment it ends (s0 < v <= s1 upwards, s1 <= v
// < s0 downwards), so a value at a face shared by two segments counts once.
// Shaded (rs set) with the normal at the crossing.
CP_INLINE void compositeIsoCrossings(const BlendParams& bp, const ColorMapView& cm, double s0,
  double s1, const RecordShading* rs, Rgba& acc)
{
  if (s1 == s0) // constant (cell scalars): no crossing
    return;
  const bool up = s1 > s0;
  for (int k = 0; k < bp.numIso && acc.a < bp.opaque; ++k)
  {
    const double v = bp.iso[up ? k : bp.numIso - 1 - k]; // ascending upwards
    if (up ? (v > s0 && v <= s1) : (v >= s1 && v < s0))
    {
      float c[4];
      colorAndOpacity(bp, cm, v, c);
      Rgba p = {c[0] * c[3], c[1] * c[3], c[2] * c[3], c[3]};
      if (rs)
        p = shadeContribution(termsAt(bp, *rs, (v - s0) / (s1 - s0)), p);
      compositeUnder(acc, p.r, p.g, p.b, p.a);
    }
  }
}

// A segment's own composite (from a clear accumulator: compositing is
// associative, so it then goes under acc as one piece), shaded.
CP_INLINE void compositeShaded(const BlendParams& bp, const ColorMapView& cm, double s0, double s1,
  double length, const ShadeTerms& shade, Rgba& acc)
{
  Rgba own = {0.0f, 0.0f, 0.0f, 0.0f};
  if (bp.exact)
    integrateExact(cm, s0, s1, length, 2.0f, own);
  else
    integrateSampled(cm, s0, s1, length, bp.samples, 2.0f, own);
  const Rgba c = shadeContribution(shade, own);
  compositeUnder(acc, c.r, c.g, c.b, c.a);
}

// One record: a segment of the given length whose scalar runs linearly from
// s0 to s1, in the pixel's depth order; rs: what its shading needs (nullptr:
// unshaded). A composited segment is lit at its midpoint.
CP_INLINE void accumulateRecord(const BlendParams& bp, const ColorMapView& cm, double s0, double s1,
  double length, const RecordShading* rs, Rgba& acc)
{
  switch (static_cast<BlendMode>(bp.mode))
  {
    case BlendMode::Composite:
      if (rs)
        compositeShaded(bp, cm, s0, s1, length, termsAt(bp, *rs, 0.5), acc);
      else if (bp.exact)
        integrateExact(cm, s0, s1, length, bp.opaque, acc);
      else
        integrateSampled(cm, s0, s1, length, bp.samples, bp.opaque, acc);
      return;
    case BlendMode::MaximumIntensity:
    case BlendMode::MinimumIntensity:
    {
      const bool max = bp.mode == static_cast<int>(BlendMode::MaximumIntensity);
      const float e = static_cast<float>(max ? fmax(s0, s1) : fmin(s0, s1));
      if (e != e) // NaN scalars (the mesh adapter drops them): no value
        return;
      if (acc.a == 0.0f || (max ? e > acc.r : e < acc.r))
        acc.r = e;
      acc.a = 1.0f;
      return;
    }
    case BlendMode::AverageIntensity:
    {
      double inside;
      acc.r += static_cast<float>(
        weightedIntegral(bp, cm, s0, s1, length, bp.averageLo, bp.averageHi, inside));
      acc.g += static_cast<float>(inside);
      return;
    }
    case BlendMode::Additive:
    {
      double inside;
      acc.r += static_cast<float>(
        weightedIntegral(bp, cm, s0, s1, length, -1e300, 1e300, inside) / bp.unitDistance);
      acc.a = 1.0f;
      return;
    }
    case BlendMode::Isosurface:
      compositeIsoCrossings(bp, cm, s0, s1, rs, acc);
      return;
  }
}

// The pixel's premultiplied colour from its accumulator.
CP_INLINE Rgba resolvePixel(const BlendParams& bp, const ColorMapView& cm, const Rgba& acc)
{
  const Rgba none = {0.0f, 0.0f, 0.0f, 0.0f};
  switch (static_cast<BlendMode>(bp.mode))
  {
    case BlendMode::MaximumIntensity:
    case BlendMode::MinimumIntensity:
    {
      if (acc.a == 0.0f)
        return none;
      float v[4];
      colorAndOpacity(bp, cm, acc.r, v);
      return Rgba{v[0] * v[3], v[1] * v[3], v[2] * v[3], v[3]};
    }
    case BlendMode::AverageIntensity:
    case BlendMode::Additive:
    {
      const bool average = bp.mode == static_cast<int>(BlendMode::AverageIntensity);
      if (average ? !(acc.g > 0.0f) : acc.a == 0.0f)
        return none;
      const float x = average ? acc.r / acc.g : acc.r;
      const float g = static_cast<float>(clamp01(x));
      return Rgba{g, g, g, 1.0f};
    }
    default:
      return acc;
  }
}

} // namespace cellproj
