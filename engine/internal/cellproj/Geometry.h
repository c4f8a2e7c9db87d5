// SPDX-License-Identifier: BSD-3-Clause
// Per-vertex projection, per-tetrahedron set-up and per-record evaluation
// (paper section 3.2: screen-space projection, intersection records and
// intersection effects), shared by every backend.
//
// Everything after projection happens in "u-space" (x, y, w): screen pixels
// plus w, an affine function of zeta = 1/depth (perspective) or -depth
// (parallel). The projection maps planes to planes, so a tetrahedron stays a
// tetrahedron, the ray through a pixel is the vertical line at (x, y), and a
// scalar that is linear in the mesh, divided by depth (perspective), is
// linear in u-space. A record therefore costs four plane evaluations and one
// gradient.
//
// w is 0 at a reference depth in the mesh and measured in pixels there
// (DepthMap), so a tetrahedron's shape in u-space, and with it every
// tolerance below, is the same whatever the scene's scale, its distance
// from the eye or the zoom; and depths are kept relative to the reference,
// so floats resolve the mesh's own depths even when it is far away.
#pragma once

#include "Config.h"
#include "cellproj/Types.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

namespace cellproj
{

// How w maps to eye depth. ref is the eye depth at w = 0 (in the mesh, in
// front of the eye); c makes one unit of w one pixel's worth of depth
// there. Parallel: depth = ref - c w. Perspective: q = ref / depth = 1 + c w
// (w is affine in 1 / depth).
struct DepthMap
{
  int perspective;
  double ref, c;
};

CP_INLINE double wOfDepth(const DepthMap& m, double depth)
{
  return m.perspective ? (m.ref - depth) / (depth * m.c) : (m.ref - depth) / m.c;
}

// q = ref / depth at w (perspective; 1 for parallel): scalars are stored
// multiplied by it, which makes them linear in u-space.
CP_INLINE double depthRatio(const DepthMap& m, double w)
{
  return m.perspective ? 1.0 + m.c * w : 1.0;
}

// depth - ref at w, without the cancellation of subtracting two depths.
CP_INLINE double relativeDepth(const DepthMap& m, double w)
{
  return m.perspective ? -m.ref * m.c * w / (1.0 + m.c * w) : -m.c * w;
}

// View quantities every backend needs, as plain numbers (copyable to a GPU).
struct Frame
{
  double e[12]; // dataToEye, top three rows (the mesh origin folded in)
  double p[16]; // eyeToClip
  int width, height;
  int perspective;
  double nearDepth;
  DepthMap dm;
  // Eye-space ray direction per unit depth at pixel centre (px, py):
  // d0 + px * dx + py * dy (perspective); d0 alone (parallel).
  double d0[3], dx[3], dy[3];
  // The ray's eye-space point at depth 0: o0 + px ox + py oy (parallel);
  // the eye, zero, for perspective.
  double o0[3], ox[3], oy[3];
  // The clipping planes along the ray through pixel centre (px, py): plane
  // k's value at eye depth z is (c[0] + px c[1] + py c[2]) + z (c[3] + px
  // c[4] + py c[5]), c = clip[k]; the ray is kept where every one is >= 0.
  int numClipPlanes;
  double clip[MaxClipPlanes][6];
};

// A projected vertex: screen position, w, scalar.
struct ProjectedVertex
{
  float x, y, z, s;
};

// Eye-space depth (-z_eye) of a mesh point.
CP_INLINE double eyeDepth(const Frame& f, const double q[3])
{
  return -(f.e[8] * q[0] + f.e[9] * q[1] + f.e[10] * q[2] + f.e[11]);
}

// Project an eye-space point. Returns false when it is not strictly in front
// of the eye (perspective); then only clipping can use it.
CP_INLINE bool projectEye(const Frame& f, const double ep[3], double s, ProjectedVertex& out)
{
  const double* p = f.p;
  const double cx = p[0] * ep[0] + p[1] * ep[1] + p[2] * ep[2] + p[3];
  const double cy = p[4] * ep[0] + p[5] * ep[1] + p[6] * ep[2] + p[7];
  const double cw = p[12] * ep[0] + p[13] * ep[1] + p[14] * ep[2] + p[15];
  const double depth = -ep[2];
  out.s = static_cast<float>(s);
  if (f.perspective && !(cw > 0.0 && depth > 0.0))
  {
    out.x = out.y = out.z = 0.0f;
    return false;
  }
  out.x = static_cast<float>((cx / cw + 1.0) * 0.5 * f.width);
  out.y = static_cast<float>((cy / cw + 1.0) * 0.5 * f.height);
  out.z = static_cast<float>(wOfDepth(f.dm, depth));
  return true;
}

CP_INLINE void toEye(const Frame& f, const Vertex& v, double ep[3])
{
  for (int r = 0; r < 3; ++r)
    ep[r] = f.e[4 * r] * v.x + f.e[4 * r + 1] * v.y + f.e[4 * r + 2] * v.z + f.e[4 * r + 3];
}

// The ray through pixel centre (px, py): eye-space point o + depth d.
CP_INLINE void eyeRay(const Frame& f, double px, double py, double o[3], double d[3])
{
  for (int i = 0; i < 3; ++i)
  {
    o[i] = f.o0[i] + px * f.ox[i] + py * f.oy[i];
    d[i] = f.d0[i] + px * f.dx[i] + py * f.dy[i];
  }
}

// Length of the ray per unit depth at a pixel centre.
CP_INLINE double rayScale(const Frame& f, double px, double py)
{
  if (!f.perspective)
    return sqrt(f.d0[0] * f.d0[0] + f.d0[1] * f.d0[1] + f.d0[2] * f.d0[2]);
  double d[3];
  for (int i = 0; i < 3; ++i)
    d[i] = f.d0[i] + px * f.dx[i] + py * f.dy[i];
  return sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
}

// ---------------------------------------------------------------------------
// Coverage. A pixel belongs to a tetrahedron when its centre lies in the
// projection of one of the faces whose 2D area is positive (in the fixed
// vertex order below): those faces tile the silhouette exactly once. Edge
// functions are evaluated with the edge's endpoints in a canonical order, so
// two tetrahedra sharing an edge get bit-identical values, and ties go by the
// top-left rule; a ray through a shared vertex, edge or face is counted once.

// Face f is opposite vertex f; the order is outward for positive volume.
CP_INLINE void faceVertices(int f, int v[3])
{
  const int t[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
  v[0] = t[f][0];
  v[1] = t[f][1];
  v[2] = t[f][2];
}

// An edge prepared for point tests: its endpoints in canonical order (so two
// tetrahedra sharing the edge get bit-identical values), which side is inside
// for the directed edge a->b, and whether points exactly on it belong to it.
struct EdgeTest
{
  double ox, oy, dx, dy, sign;
  bool owns;
};

// Top-left rule for a counter-clockwise triangle in y-up pixels: points on
// an edge belong to it when the edge runs downwards, or leftwards and flat.
CP_INLINE bool edgeOwnsBoundary(float ax, float ay, float bx, float by)
{
  return (by < ay) || (by == ay && bx < ax);
}

CP_INLINE EdgeTest makeEdgeTest(float ax, float ay, float bx, float by)
{
  const bool swap = (bx < ax) || (bx == ax && by < ay);
  EdgeTest e;
  e.ox = swap ? bx : ax;
  e.oy = swap ? by : ay;
  e.dx = (swap ? static_cast<double>(ax) : bx) - e.ox;
  e.dy = (swap ? static_cast<double>(ay) : by) - e.oy;
  e.sign = swap ? -1.0 : 1.0;
  e.owns = edgeOwnsBoundary(ax, ay, bx, by);
  return e;
}

// Signed edge function at (px, py): positive on the left of a->b.
CP_INLINE double edgeValue(const EdgeTest& e, double px, double py)
{
  return e.sign * (e.dx * (py - e.oy) - e.dy * (px - e.ox));
}

CP_INLINE bool edgeContains(const EdgeTest& e, double px, double py)
{
  const double v = edgeValue(e, px, py);
  return v > 0.0 || (v == 0.0 && e.owns);
}

CP_INLINE double edgeFunction(float ax, float ay, float bx, float by, double px, double py)
{
  return edgeValue(makeEdgeTest(ax, ay, bx, by), px, py);
}

CP_INLINE bool insideEdge(float ax, float ay, float bx, float by, double px, double py)
{
  return edgeContains(makeEdgeTest(ax, ay, bx, by), px, py);
}

// Twice the signed area of triangle (a, b, c), consistent with insideEdge.
CP_INLINE double triangleArea2(
  const ProjectedVertex& a, const ProjectedVertex& b, const ProjectedVertex& c)
{
  return edgeFunction(a.x, a.y, b.x, b.y, c.x, c.y);
}

// The three edges of a counter-clockwise triangle, prepared once.
struct TriangleTest
{
  EdgeTest e[3];
};

CP_INLINE TriangleTest makeTriangleTest(
  const ProjectedVertex& a, const ProjectedVertex& b, const ProjectedVertex& c)
{
  TriangleTest t;
  t.e[0] = makeEdgeTest(a.x, a.y, b.x, b.y);
  t.e[1] = makeEdgeTest(b.x, b.y, c.x, c.y);
  t.e[2] = makeEdgeTest(c.x, c.y, a.x, a.y);
  return t;
}

CP_INLINE bool triangleContains(const TriangleTest& t, double px, double py)
{
  return edgeContains(t.e[0], px, py) && edgeContains(t.e[1], px, py) &&
    edgeContains(t.e[2], px, py);
}

CP_INLINE bool insideTriangle(const ProjectedVertex& a, const ProjectedVertex& b,
  const ProjectedVertex& c, double px, double py)
{
  return triangleContains(makeTriangleTest(a, b, c), px, py);
}

// A float's bits as an unsigned integer that orders like the float (negative
// values too; NaN aside): sort keys of depths on the CPU and the GPU.
CP_INLINE uint32_t orderedBits(float v)
{
  uint32_t u;
  memcpy(&u, &v, 4);
  return (u & 0x80000000u) ? ~u : (u | 0x80000000u);
}

// Floor and ceiling of l clamped to [lo, hi] (NaN to lo), without the
// library calls that x86-64's baseline instruction set needs for them.
CP_INLINE int clampedFloor(double l, int lo, int hi)
{
  if (!(l >= lo))
    return lo;
  if (l >= hi)
    return hi;
  const int i = static_cast<int>(l);
  return i > l ? i - 1 : i;
}
CP_INLINE int clampedCeil(double l, int lo, int hi)
{
  if (!(l >= lo))
    return lo;
  if (l >= hi)
    return hi;
  const int i = static_cast<int>(l);
  return i < l ? i + 1 : i;
}

// Pixels whose centres can lie in [lo, hi]: ceil(lo - 0.5) .. floor(hi - 0.5).
CP_INLINE void pixelSpan(float lo, float hi, int n, int& first, int& last)
{
  first = clampedCeil(static_cast<double>(lo) - 0.5, 0, n);
  last = clampedFloor(static_cast<double>(hi) - 0.5, -1, n - 1); // NaN: -1, nothing
}

// ---------------------------------------------------------------------------
// Per-tetrahedron set-up: what a record needs, computed once (in double,
// stored relative to vertex 0 so small tetrahedra keep their precision).
// The OpenMP backend's vector kernels repeat this math operation for
// operation: src/cpu/TetRecords.cxx (evaluateRecord) and src/cpu/NarrowCover.cxx
// (setupCoverage, setupPlanes, evaluateRecord); a change here is one there
// too (TestTetRecords and TestGeometry check that they agree bit for bit).
struct TetSetup
{
  ProjectedVertex v[4];
  float plane[4][3]; // w - oz = a (x - ox) + b (y - oy) + c
  float grad[4];     // s~ = g0 (x - ox) + g1 (y - oy) + g2 (w - oz) + g3
  float zmin, zmax;  // w range of the vertices, relative to oz
  uint8_t kind[4];   // 0: face seen edge-on; 1: entry (w <= plane); 2: exit
  uint8_t cover;     // bit f: face f is a coverage face
  uint8_t constant;  // cell scalars
  float cellScalar;
};

enum SetupResult
{
  SetupOk = 0,
  SetupDegenerate = 1 // zero volume (or a sliver below float precision)
};

// Vertex i relative to vertex 0, in double (as every set-up step uses it).
CP_INLINE void relativeVertices(const ProjectedVertex in[4], double P[4][3])
{
  for (int i = 0; i < 4; ++i)
  {
    P[i][0] = in[i].x - static_cast<double>(in[0].x);
    P[i][1] = in[i].y - static_cast<double>(in[0].y);
    P[i][2] = static_cast<double>(in[i].z) - in[0].z;
  }
}

// The first part of the set-up: what coverage needs (which faces cover) and
// the scalar's gradient, or SetupDegenerate. The face planes follow in
// setupPlanes, which a backend may leave until the tetrahedron has a record.
// s~ is the scalar times depthRatio (perspective) or the scalar (parallel):
// linear in u-space. cellScalar is used when constant is set.
CP_INLINE int setupCoverage(
  const ProjectedVertex in[4], const DepthMap& dm, int constant, float cellScalar, TetSetup& t)
{
  for (int i = 0; i < 4; ++i)
    t.v[i] = in[i];
  t.constant = static_cast<uint8_t>(constant);
  t.cellScalar = cellScalar;
  double P[4][3], st[4];
  relativeVertices(in, P);
  double zmin = 0.0, zmax = 0.0;
  for (int i = 0; i < 4; ++i)
  {
    st[i] = static_cast<double>(in[i].s) * depthRatio(dm, in[i].z);
    zmin = P[i][2] < zmin ? P[i][2] : zmin;
    zmax = P[i][2] > zmax ? P[i][2] : zmax;
  }
  t.zmin = static_cast<float>(zmin);
  t.zmax = static_cast<float>(zmax);

  // Scalar gradient in u-space: M g = (s~_i - s~_0), rows M_i = P_i (paper
  // Algorithm 3, solved once per tetrahedron instead of once per sample).
  const double* a = P[1];
  const double* b = P[2];
  const double* c = P[3];
  const double bc[3] = {
    b[1] * c[2] - b[2] * c[1], b[2] * c[0] - b[0] * c[2], b[0] * c[1] - b[1] * c[0]};
  const double det = a[0] * bc[0] + a[1] * bc[1] + a[2] * bc[2];
  // |det| > 1e-7 |a| |b| |c|, squared: no square roots (slow on GPUs in FP64).
  const double la2 = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
  const double lb2 = b[0] * b[0] + b[1] * b[1] + b[2] * b[2];
  const double lc2 = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
  if (!(det * det > 1e-14 * la2 * lb2 * lc2) || !isfinite(st[0] + st[1] + st[2] + st[3]))
    return SetupDegenerate;
  const double invDet = 1.0 / det;
  const double r1 = st[1] - st[0], r2 = st[2] - st[0], r3 = st[3] - st[0];
  const double ca[3] = {
    c[1] * a[2] - c[2] * a[1], c[2] * a[0] - c[0] * a[2], c[0] * a[1] - c[1] * a[0]};
  const double ab[3] = {
    a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  // g = (r1 (b x c) + r2 (c x a) + r3 (a x b)) / det  (Cramer)
  for (int i = 0; i < 3; ++i)
    t.grad[i] = static_cast<float>((r1 * bc[i] + r2 * ca[i] + r3 * ab[i]) * invDet);
  t.grad[3] = static_cast<float>(st[0]);

  t.cover = 0;
  for (int f = 0; f < 4; ++f)
  {
    int fv[3];
    faceVertices(f, fv);
    if (triangleArea2(in[fv[0]], in[fv[1]], in[fv[2]]) > 0.0)
      t.cover = static_cast<uint8_t>(t.cover | (1u << f));
  }
  return SetupOk;
}

// The rest of the set-up, after setupCoverage: each face's plane in u-space
// and whether the ray enters or leaves through it (what evaluateRecord reads).
CP_INLINE void setupPlanes(TetSetup& t)
{
  double P[4][3];
  relativeVertices(t.v, P);
  for (int f = 0; f < 4; ++f)
  {
    int fv[3];
    faceVertices(f, fv);
    const double* p0 = P[fv[0]];
    const double* p1 = P[fv[1]];
    const double* p2 = P[fv[2]];
    const double u[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
    const double w[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
    const double n[3] = {
      u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
    // |n_z| > 1e-9 |n|, squared.
    const double nl2 = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
    if (!(n[2] * n[2] > 1e-18 * nl2))
    {
      t.kind[f] = 0;
      t.plane[f][0] = t.plane[f][1] = t.plane[f][2] = 0.0f;
      continue;
    }
    const double invN = -1.0 / n[2];
    const double pa = n[0] * invN, pb = n[1] * invN;
    const double pc = p0[2] - pa * p0[0] - pb * p0[1];
    t.plane[f][0] = static_cast<float>(pa);
    t.plane[f][1] = static_cast<float>(pb);
    t.plane[f][2] = static_cast<float>(pc);
    // The tetrahedron lies on the side of the opposite vertex f.
    const double at = pa * P[f][0] + pb * P[f][1] + pc;
    t.kind[f] = static_cast<uint8_t>(P[f][2] < at ? 1 : 2);
  }
}

// The whole set-up: setupCoverage, then setupPlanes.
CP_INLINE int setupTetrahedron(
  const ProjectedVertex in[4], const DepthMap& dm, int constant, float cellScalar, TetSetup& t)
{
  const int r = setupCoverage(in, dm, constant, cellScalar, t);
  if (r == SetupOk)
    setupPlanes(t);
  return r;
}

// The intersection effect's geometry: where the pixel's ray enters the
// tetrahedron (eye depth less DepthMap::ref), how far it travels inside (in
// depth units; kept apart from dIn so small tetrahedra far away keep their
// precision), and the scalar at entry and exit.
struct Segment
{
  float dIn, length, sIn, sOut;
};

// evaluateRecord on the set-up's values as a caller holds them: the planes
// as TetSetup keeps them (float) or widened once (double, the GPU's warp
// emit: converting them at every record drew a tenth of its stall samples).
// The same values either way, so the same segment bit for bit.
struct RecordSetup
{
  double ox, oy, oz, zmin, zmax;
  const uint8_t* kind;
  const float* grad;
  bool constant;
  float cellScalar;
};

template <class Real>
CP_INLINE Segment evaluateRecordOn(
  const RecordSetup& t, const Real (&plane)[4][3], const DepthMap& dm, double px, double py)
{
  const double X = px - t.ox, Y = py - t.oy;
  double zin = t.zmax, zout = t.zmin;
  for (int f = 0; f < 4; ++f)
  {
    if (!t.kind[f])
      continue;
    const double z = plane[f][0] * X + plane[f][1] * Y + plane[f][2];
    if (t.kind[f] == 1)
      zin = z < zin ? z : zin;
    else
      zout = z > zout ? z : zout;
  }
  zin = zin < t.zmin ? t.zmin : zin;
  zout = zout > t.zmax ? t.zmax : zout;
  zout = zout > zin ? zin : zout;
  const double oz = t.oz;
  Segment s;
  // 1 / q at entry and exit (depth / ref); 1 for parallel projections.
  double rin = 1.0, rout = 1.0;
  if (dm.perspective)
  {
    rin = 1.0 / depthRatio(dm, oz + zin);
    rout = 1.0 / depthRatio(dm, oz + zout);
  }
  // relativeDepth, and the depth difference from the w difference, free of
  // cancellation: ref (1 / qout - 1 / qin) = ref c (win - wout) / (qin qout).
  const double rc = dm.perspective ? dm.ref * dm.c : dm.c;
  s.dIn = static_cast<float>(-rc * (oz + zin) * rin);
  s.length = static_cast<float>(rc * (zin - zout) * rin * rout);
  if (t.constant)
  {
    s.sIn = s.sOut = t.cellScalar;
  }
  else
  {
    const double base = t.grad[0] * X + t.grad[1] * Y + t.grad[3];
    s.sIn = static_cast<float>((base + t.grad[2] * zin) * rin);
    s.sOut = static_cast<float>((base + t.grad[2] * zout) * rout);
  }
  return s;
}

CP_INLINE Segment evaluateRecord(const TetSetup& t, const DepthMap& dm, double px, double py)
{
  const RecordSetup r = {
    t.v[0].x, t.v[0].y, t.v[0].z, t.zmin, t.zmax, t.kind, t.grad, t.constant != 0, t.cellScalar};
  return evaluateRecordOn(r, t.plane, dm, px, py);
}

// Relative depth (as Segment::dIn) of a tetrahedron's nearest vertex, from
// its projected vertices, before it is set up: no record of it starts
// closer. The w range is rounded as setupTetrahedron stores it (zmax).
CP_INLINE double nearestRelativeDepth(const ProjectedVertex v[4], const DepthMap& dm)
{
  double zmax = 0.0;
  for (int i = 0; i < 4; ++i)
  {
    const double dz = static_cast<double>(v[i].z) - v[0].z;
    zmax = dz > zmax ? dz : zmax;
  }
  return relativeDepth(dm, static_cast<double>(v[0].z) + static_cast<float>(zmax));
}

// Clip a segment to relative depths [nearDepth, farDepth] (as Segment::dIn);
// the scalar is linear in depth along the ray. Returns the remaining length
// (0 if none is left).
CP_INLINE double clipSegment(Segment& s, double nearDepth, double farDepth)
{
  const double d0 = s.dIn, len = s.length;
  if (d0 >= nearDepth && d0 + len <= farDepth)
    return len;
  const double a = d0 > nearDepth ? d0 : nearDepth;
  const double b = d0 + len < farDepth ? d0 + len : farDepth;
  if (!(b > a) || !(len > 0.0))
    return 0.0;
  const double k = (static_cast<double>(s.sOut) - s.sIn) / len;
  const double sa = s.sIn + k * (a - d0);
  const double sb = s.sIn + k * (b - d0);
  s.sIn = static_cast<float>(sa);
  s.sOut = static_cast<float>(sb);
  s.dIn = static_cast<float>(a);
  s.length = static_cast<float>(b - a);
  return b - a;
}

// Narrows the eye depths [nearDepth, farDepth] of the ray through pixel
// centre (px, py) to the part the clipping planes keep: along a ray a plane's
// value is linear in depth, so each plane bounds the depth from one side and
// all of them leave one interval (empty: farDepth below nearDepth). Every
// segment of the pixel is cut to the same interval, so the cut has no cracks.
CP_INLINE void clipRayToPlanes(
  const Frame& f, double px, double py, double& nearDepth, double& farDepth)
{
  for (int k = 0; k < f.numClipPlanes; ++k)
  {
    const double* c = f.clip[k];
    const double a = c[0] + px * c[1] + py * c[2];
    const double b = c[3] + px * c[4] + py * c[5];
    if (b > 0.0)
      nearDepth = fmax(nearDepth, -a / b);
    else if (b < 0.0)
      farDepth = fmin(farDepth, -a / b);
    else if (a < 0.0)
      farDepth = -INFINITY; // parallel to the plane, on its removed side
  }
}

// Clip to the view's eye depths: rays start at nearDepth and stop at
// farDepth (opaque geometry; infinity where there is none).
CP_INLINE double clipSegmentToView(
  Segment& s, const DepthMap& dm, double nearDepth, double farDepth)
{
  return clipSegment(s, nearDepth - dm.ref, farDepth - dm.ref);
}

} // namespace cellproj
