// SPDX-License-Identifier: BSD-3-Clause
// An independent, brute-force, long-double reference for the engine's tests.
// It shares no code with the engine: rays are built from the inverse of the
// full projection, tetrahedra are intersected through barycentric
// coordinates along the ray, and the emission-absorption integral is solved
// numerically (RK4 on the transport ODE, many steps per piece).
#pragma once

#include "cellproj/Types.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace reference
{
using R = long double;
using Vec3 = std::array<R, 3>;
using Mat4 = std::array<R, 16>;

inline Mat4 multiply(const double a[16], const double b[16])
{
  Mat4 m{};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      for (int k = 0; k < 4; ++k)
        m[4 * r + c] += static_cast<R>(a[4 * r + k]) * b[4 * k + c];
  return m;
}

// Gauss-Jordan inverse with partial pivoting.
inline Mat4 inverse(Mat4 a)
{
  Mat4 inv{};
  for (int i = 0; i < 4; ++i)
    inv[5 * i] = 1;
  for (int c = 0; c < 4; ++c)
  {
    int p = c;
    for (int r = c + 1; r < 4; ++r)
      if (std::fabs(a[4 * r + c]) > std::fabs(a[4 * p + c]))
        p = r;
    for (int k = 0; k < 4; ++k)
    {
      std::swap(a[4 * c + k], a[4 * p + k]);
      std::swap(inv[4 * c + k], inv[4 * p + k]);
    }
    const R d = a[5 * c];
    for (int k = 0; k < 4; ++k)
    {
      a[4 * c + k] /= d;
      inv[4 * c + k] /= d;
    }
    for (int r = 0; r < 4; ++r)
      if (r != c)
      {
        const R f = a[4 * r + c];
        for (int k = 0; k < 4; ++k)
        {
          a[4 * r + k] -= f * a[4 * c + k];
          inv[4 * r + k] -= f * inv[4 * c + k];
        }
      }
  }
  return inv;
}

inline Vec3 apply(const Mat4& m, R x, R y, R z)
{
  R o[4];
  for (int r = 0; r < 4; ++r)
    o[r] = m[4 * r] * x + m[4 * r + 1] * y + m[4 * r + 2] * z + m[4 * r + 3];
  return {o[0] / o[3], o[1] / o[3], o[2] / o[3]};
}

// Transfer function at s: linear between nodes, clamped or zero outside.
inline void transfer(const cellproj::ColorMap& cm, R s, R v[4])
{
  const auto& n = cm.nodes;
  auto set = [&](const cellproj::ColorMapNode& a, bool on) {
    v[0] = on ? a.r : 0;
    v[1] = on ? a.g : 0;
    v[2] = on ? a.b : 0;
    v[3] = on ? a.tau : 0;
  };
  if (s < n.front().s)
    return set(n.front(), cm.clampBelow);
  if (s > n.back().s)
    return set(n.back(), cm.clampAbove);
  for (size_t k = 1; k < n.size(); ++k)
    if (s <= n[k].s)
    {
      const R w = n[k].s > n[k - 1].s ? (s - n[k - 1].s) / (n[k].s - n[k - 1].s) : 0;
      v[0] = n[k - 1].r + w * (n[k].r - n[k - 1].r);
      v[1] = n[k - 1].g + w * (n[k].g - n[k - 1].g);
      v[2] = n[k - 1].b + w * (n[k].b - n[k - 1].b);
      v[3] = n[k - 1].tau + w * (n[k].tau - n[k - 1].tau);
      return;
    }
  set(n.back(), true);
}

struct Accum
{
  R c[3] = {0, 0, 0};
  R T = 1; // transmittance
};

// Front-to-back transport over a segment of the given length whose scalar
// goes linearly from s0 to s1: dC/dt = T c tau, dT/dt = -tau T. The segment
// is split at the transfer function's nodes (where the integrand has kinks)
// and each piece is integrated with RK4 in `steps` steps. shade(u, c)
// changes the colour c at u in [0, 1] along the segment (the lighting).
template <class Shade>
void integrateShaded(
  const cellproj::ColorMap& cm, R s0, R s1, R length, Accum& a, int steps, Shade shade)
{
  if (!(length > 0))
    return;
  std::vector<R> cuts = {0, 1};
  for (const auto& n : cm.nodes)
  {
    const R u = (s1 != s0) ? (n.s - s0) / (s1 - s0) : -1;
    if (u > 0 && u < 1)
      cuts.push_back(u);
  }
  std::sort(cuts.begin(), cuts.end());
  for (size_t p = 0; p + 1 < cuts.size(); ++p)
  {
    const R ua = cuts[p], ub = cuts[p + 1];
    // Evaluate just inside the piece so node discontinuities (clamping off)
    // are taken from the right side.
    const R eps = (ub - ua) * 1e-12L;
    auto f = [&](R u, const R y[4], R dy[4]) {
      R v[4];
      const R uu = std::min(ub - eps, std::max(ua + eps, u));
      transfer(cm, s0 + (s1 - s0) * uu, v);
      shade(u, v);
      const R T = y[3];
      for (int i = 0; i < 3; ++i)
        dy[i] = T * v[i] * v[3] * length;
      dy[3] = -v[3] * T * length;
    };
    const R h = (ub - ua) / steps;
    R y[4] = {a.c[0], a.c[1], a.c[2], a.T};
    for (int k = 0; k < steps; ++k)
    {
      const R u = ua + k * h;
      R k1[4], k2[4], k3[4], k4[4], t[4];
      f(u, y, k1);
      for (int i = 0; i < 4; ++i)
        t[i] = y[i] + 0.5L * h * k1[i];
      f(u + 0.5L * h, t, k2);
      for (int i = 0; i < 4; ++i)
        t[i] = y[i] + 0.5L * h * k2[i];
      f(u + 0.5L * h, t, k3);
      for (int i = 0; i < 4; ++i)
        t[i] = y[i] + h * k3[i];
      f(u + h, t, k4);
      for (int i = 0; i < 4; ++i)
        y[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    }
    for (int i = 0; i < 3; ++i)
      a.c[i] = y[i];
    a.T = y[3];
  }
}

inline void integrate(const cellproj::ColorMap& cm, R s0, R s1, R length, Accum& a, int steps = 400)
{
  integrateShaded(cm, s0, s1, length, a, steps, [](R, R*) {});
}

// Where the ray o + t d is inside tetrahedron (a, b, c, e): barycentric
// coordinates are affine in t; the ray is inside while all are >= 0.
inline bool intersect(
  const Vec3 p[4], const Vec3& o, const Vec3& d, R& t0, R& t1, R lam0[4], R lam1[4])
{
  // Solve [b-a c-a e-a] x = q - a for the last three coordinates.
  R m[3][3];
  for (int i = 0; i < 3; ++i)
    for (int r = 0; r < 3; ++r)
      m[r][i] = p[i + 1][r] - p[0][r];
  const R det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
    m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
    m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
  if (det == 0)
    return false;
  auto solve = [&](const R rhs[3], R x[3]) {
    for (int col = 0; col < 3; ++col)
    {
      R mm[3][3];
      for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k)
          mm[r][k] = (k == col) ? rhs[r] : m[r][k];
      x[col] = (mm[0][0] * (mm[1][1] * mm[2][2] - mm[1][2] * mm[2][1]) -
                 mm[0][1] * (mm[1][0] * mm[2][2] - mm[1][2] * mm[2][0]) +
                 mm[0][2] * (mm[1][0] * mm[2][1] - mm[1][1] * mm[2][0])) /
        det;
    }
  };
  const R q0[3] = {o[0] - p[0][0], o[1] - p[0][1], o[2] - p[0][2]};
  const R q1[3] = {d[0], d[1], d[2]};
  R x0[3], x1[3];
  solve(q0, x0);
  solve(q1, x1);
  lam0[0] = 1 - x0[0] - x0[1] - x0[2];
  lam1[0] = -x1[0] - x1[1] - x1[2];
  for (int i = 0; i < 3; ++i)
  {
    lam0[i + 1] = x0[i];
    lam1[i + 1] = x1[i];
  }
  t0 = -INFINITY;
  t1 = INFINITY;
  for (int i = 0; i < 4; ++i)
  {
    if (lam1[i] == 0)
    {
      if (lam0[i] < 0)
        return false;
      continue;
    }
    const R t = -lam0[i] / lam1[i];
    if (lam1[i] > 0)
      t0 = std::max(t0, t);
    else
      t1 = std::min(t1, t);
  }
  return t1 > t0;
}

// Vertex id's position in mesh coordinates (origin + the stored offset).
inline Vec3 position(const cellproj::Mesh& mesh, int id)
{
  const auto& v = mesh.vertices[id];
  return {mesh.origin[0] + static_cast<R>(v.x), mesh.origin[1] + static_cast<R>(v.y),
    mesh.origin[2] + static_cast<R>(v.z)};
}

// Where a pixel's ray crosses a tetrahedron: distances along the ray and
// the scalar at both ends.
struct Hit
{
  R t0, t1, s0, s1;
  int64_t tet;
  Vec3 p0, p1; // entry and exit, mesh coordinates
};

// Calls pixel(i, j, hits) for every pixel, with the ray's hits sorted by
// their entry distance.
template <class PixelFn>
void forEachRay(const cellproj::Mesh& mesh, const cellproj::View& view, PixelFn pixel)
{
  const Mat4 clipFromData = multiply(view.eyeToClip, view.dataToEye);
  const Mat4 dataFromClip = inverse(clipFromData);
  Mat4 eye{};
  for (int i = 0; i < 16; ++i)
    eye[i] = view.dataToEye[i];
  const Mat4 dataFromEye = inverse(eye);
  const bool persp = view.projection == cellproj::Projection::Perspective;
  // Eye position in data space, and the view axis there (-z of eye space).
  const Vec3 eyeOrigin = apply(dataFromEye, 0, 0, 0);
  const Vec3 eyeAhead = apply(dataFromEye, 0, 0, -1);
  const Vec3 axis = {
    eyeAhead[0] - eyeOrigin[0], eyeAhead[1] - eyeOrigin[1], eyeAhead[2] - eyeOrigin[2]};
  auto depthOf = [&](const Vec3& q) {
    return (q[0] - eyeOrigin[0]) * axis[0] + (q[1] - eyeOrigin[1]) * axis[1] +
      (q[2] - eyeOrigin[2]) * axis[2];
  };
  // Candidate tetrahedra per 16x16-pixel bin, from each tetrahedron's screen
  // bounding box (only to save time; every candidate is intersected exactly).
  // Those reaching behind the eye have no bounded projection: all bins.
  const int B = 16, bx = (view.width + B - 1) / B, by = (view.height + B - 1) / B;
  std::vector<std::vector<int64_t>> bins(static_cast<size_t>(bx) * by);
  for (int64_t t = 0; t < mesh.numTetrahedra; ++t)
  {
    R lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    bool everywhere = false;
    for (int k = 0; k < 4; ++k)
    {
      const int id = mesh.tetrahedra[t].v[k];
      if (id < 0 || id >= mesh.numVertices)
        continue;
      const Vec3 q = position(mesh, id);
      R c[4];
      for (int r = 0; r < 4; ++r)
        c[r] = clipFromData[4 * r] * q[0] + clipFromData[4 * r + 1] * q[1] +
          clipFromData[4 * r + 2] * q[2] + clipFromData[4 * r + 3];
      if (!(c[3] > 1e-6L))
      {
        everywhere = true;
        break;
      }
      const R px = (c[0] / c[3] + 1) / 2 * view.width, py = (c[1] / c[3] + 1) / 2 * view.height;
      lo[0] = std::min(lo[0], px), hi[0] = std::max(hi[0], px);
      lo[1] = std::min(lo[1], py), hi[1] = std::max(hi[1], py);
    }
    auto cell = [B](R x, int n) {
      return static_cast<int>(std::max<R>(0, std::min<R>(n - 1, std::floor(x / B))));
    };
    const int x0 = everywhere ? 0 : cell(lo[0] - 1, bx),
              x1 = everywhere ? bx - 1 : cell(hi[0] + 1, bx);
    const int y0 = everywhere ? 0 : cell(lo[1] - 1, by),
              y1 = everywhere ? by - 1 : cell(hi[1] + 1, by);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x)
        bins[static_cast<size_t>(y) * bx + x].push_back(t);
  }
  std::vector<Hit> hits;
  for (int j = 0; j < view.height; ++j)
    for (int i = 0; i < view.width; ++i)
    {
      const R nx = 2 * (i + 0.5L) / view.width - 1, ny = 2 * (j + 0.5L) / view.height - 1;
      const Vec3 a = apply(dataFromClip, nx, ny, -0.5L);
      const Vec3 b = apply(dataFromClip, nx, ny, 0.5L);
      Vec3 d = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
      const R dl = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      for (auto& x : d)
        x /= dl;
      const Vec3 o = persp ? eyeOrigin : a;
      // Ray parameter = distance; depth along the ray grows by dot(d, axis).
      const R depthRate = d[0] * axis[0] + d[1] * axis[1] + d[2] * axis[2];
      const R depthAtO = depthOf(o);
      R tNear = (view.nearDepth - depthAtO) / depthRate;
      R tFar = INFINITY;
      if (view.maxDepth)
        tFar = (view.maxDepth[static_cast<size_t>(j) * view.width + i] - depthAtO) / depthRate;
      // Clipping planes, taken to data space (a plane is a row vector: n_data
      // = n_eye dataToEye) and cut along the ray's distance parameter.
      for (int k = 0; k < view.numClipPlanes; ++k)
      {
        R n[4] = {0, 0, 0, 0};
        for (int c = 0; c < 4; ++c)
          for (int r = 0; r < 3; ++r)
            n[c] += static_cast<R>(view.clipPlanes[k][r]) * eye[4 * r + c];
        n[3] += view.clipPlanes[k][3];
        const R a = n[0] * o[0] + n[1] * o[1] + n[2] * o[2] + n[3];
        const R b = n[0] * d[0] + n[1] * d[1] + n[2] * d[2];
        if (b > 0)
          tNear = std::max(tNear, -a / b);
        else if (b < 0)
          tFar = std::min(tFar, -a / b);
        else if (a < 0)
          tFar = -INFINITY;
      }
      hits.clear();
      for (const int64_t t : bins[static_cast<size_t>(j / B) * bx + i / B])
      {
        Vec3 p[4];
        R s[4];
        bool ok = true;
        for (int k = 0; k < 4; ++k)
        {
          const int id = mesh.tetrahedra[t].v[k];
          if (id < 0 || id >= mesh.numVertices)
            ok = false;
          else
          {
            p[k] = position(mesh, id);
            s[k] = mesh.cellScalars ? mesh.cellScalars[t] : mesh.vertices[id].s;
          }
        }
        R t0, t1, l0[4], l1[4];
        if (!ok || !intersect(p, o, d, t0, t1, l0, l1))
          continue;
        const R a0 = std::max(t0, tNear), a1 = std::min(t1, tFar);
        if (!(a1 > a0))
          continue;
        R s0 = 0, s1 = 0;
        for (int k = 0; k < 4; ++k)
        {
          s0 += (l0[k] + l1[k] * a0) * s[k];
          s1 += (l0[k] + l1[k] * a1) * s[k];
        }
        const Vec3 p0 = {o[0] + a0 * d[0], o[1] + a0 * d[1], o[2] + a0 * d[2]};
        const Vec3 p1 = {o[0] + a1 * d[0], o[1] + a1 * d[1], o[2] + a1 * d[2]};
        hits.push_back({a0, a1, s0, s1, t, p0, p1});
      }
      std::sort(hits.begin(), hits.end(), [](const Hit& x, const Hit& y) { return x.t0 < y.t0; });
      pixel(i, j, hits);
    }
}

inline cellproj::Image blankImage(const cellproj::View& view)
{
  cellproj::Image img;
  img.width = view.width;
  img.height = view.height;
  img.rgba.assign(4 * static_cast<size_t>(view.width) * view.height, 0.0f);
  return img;
}

// Renders the mesh pixel by pixel; premultiplied RGBA like the engine.
inline cellproj::Image render(const cellproj::Mesh& mesh, const cellproj::ColorMap& cm,
  const cellproj::View& view, int steps = 400)
{
  cellproj::Image img = blankImage(view);
  forEachRay(mesh, view, [&](int i, int j, const std::vector<Hit>& hits) {
    Accum acc;
    for (const Hit& h : hits)
      integrate(cm, h.s0, h.s1, h.t1 - h.t0, acc, steps);
    float* out = &img.rgba[4 * (static_cast<size_t>(j) * view.width + i)];
    for (int k = 0; k < 3; ++k)
      out[k] = static_cast<float>(acc.c[k]);
    out[3] = static_cast<float>(1 - acc.T);
  });
  return img;
}

// The blend modes other than composite, by brute force: each hit sampled at
// `steps` midpoints (the extremes also at its ends), the isovalues found
// as sign changes between consecutive samples of the whole ray. What the
// samples mean follows cellproj::BlendMode's definitions.
inline cellproj::Image renderBlend(const cellproj::Mesh& mesh, const cellproj::ColorMap& cm,
  const cellproj::View& view, const cellproj::RenderOptions& o, int steps = 2000)
{
  using cellproj::BlendMode;
  cellproj::Image img = blankImage(view);
  const R unit = cm.unitDistance;
  auto opacity = [&](R s, R v[4]) {
    transfer(cm, s, v);
    v[3] = std::min<R>(1, std::max<R>(0, v[3] * unit));
  };
  auto norm = [&](R s) { return (s - o.scalarRange[0]) / (o.scalarRange[1] - o.scalarRange[0]); };
  std::vector<R> iso(o.isoValues.begin(), o.isoValues.end());
  forEachRay(mesh, view, [&](int i, int j, const std::vector<Hit>& hits) {
    float* out = &img.rgba[4 * (static_cast<size_t>(j) * view.width + i)];
    if (hits.empty())
      return;
    R c[4] = {0, 0, 0, 0};
    if (o.blend == BlendMode::MaximumIntensity || o.blend == BlendMode::MinimumIntensity)
    {
      const bool max = o.blend == BlendMode::MaximumIntensity;
      R e = max ? -INFINITY : INFINITY;
      for (const Hit& h : hits)
        for (int k = 0; k <= steps; ++k)
        {
          const R s = h.s0 + (h.s1 - h.s0) * k / steps;
          e = max ? std::max(e, s) : std::min(e, s);
        }
      R v[4];
      opacity(e, v);
      for (int k = 0; k < 3; ++k)
        c[k] = v[k] * v[3];
      c[3] = v[3];
    }
    else if (o.blend == BlendMode::AverageIntensity || o.blend == BlendMode::Additive)
    {
      const bool average = o.blend == BlendMode::AverageIntensity;
      R sum = 0, length = 0;
      for (const Hit& h : hits)
      {
        const R dl = (h.t1 - h.t0) / steps;
        for (int k = 0; k < steps; ++k)
        {
          const R s = h.s0 + (h.s1 - h.s0) * (k + 0.5L) / steps;
          if (average && !(s >= o.averageRange[0] && s <= o.averageRange[1]))
            continue;
          R v[4];
          opacity(s, v);
          sum += v[3] * norm(s) * dl;
          length += dl;
        }
      }
      if (average && !(length > 0))
        return;
      const R g = std::min<R>(1, std::max<R>(0, average ? sum / length : sum / unit));
      c[0] = c[1] = c[2] = g;
      c[3] = 1;
    }
    else if (o.blend == BlendMode::Isosurface)
    {
      // The ray's samples in order; a crossing lies between two of them.
      std::vector<R> samples;
      for (const Hit& h : hits)
        for (int k = 0; k <= steps; ++k)
          samples.push_back(h.s0 + (h.s1 - h.s0) * k / steps);
      std::vector<R> order = iso;
      for (size_t k = 1; k < samples.size(); ++k)
      {
        const R a = samples[k - 1], b = samples[k];
        std::sort(order.begin(), order.end(), [&](R x, R y) { return b > a ? x < y : x > y; });
        for (R v : order)
          if ((a - v) * (b - v) < 0)
          {
            R t[4];
            opacity(v, t);
            const R w = 1 - c[3];
            for (int q = 0; q < 3; ++q)
              c[q] += w * t[q] * t[3];
            c[3] += w * t[3];
          }
      }
    }
    for (int k = 0; k < 4; ++k)
      out[k] = static_cast<float>(c[k]);
  });
  return img;
}

// The barycentric coordinates of q in tetrahedron p (Cramer's rule on
// [p1 - p0, p2 - p0, p3 - p0] x = q - p0).
inline void barycentric(const Vec3 p[4], const Vec3& q, R lam[4])
{
  R m[3][3];
  for (int i = 0; i < 3; ++i)
    for (int r = 0; r < 3; ++r)
      m[r][i] = p[i + 1][r] - p[0][r];
  auto det3 = [](const R a[3][3]) {
    return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
      a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
      a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
  };
  const R det = det3(m);
  R sum = 0;
  for (int col = 0; col < 3; ++col)
  {
    R mm[3][3];
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k)
        mm[r][k] = k == col ? q[r] - p[0][r] : m[r][k];
    lam[col + 1] = det3(mm) / det;
    sum += lam[col + 1];
  }
  lam[0] = 1 - sum;
}

// cellproj::Shading's model, evaluated at every point of a ray (positional
// lights exactly, not at a segment's midpoint) in long double.
class Shader
{
public:
  Shader(const cellproj::Mesh& mesh, const cellproj::View& view, const cellproj::Shading& shading)
    : Mesh(mesh)
    , Sh(shading)
  {
    for (int i = 0; i < 16; ++i)
      Eye[i] = view.dataToEye[i];
    // Normals are covectors: they go to eye space by the inverse transpose.
    const Mat4 inv = inverse(Eye);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c)
        NormalToEye[3 * r + c] = inv[4 * c + r];
    if (shading.gradient == cellproj::Gradient::Smooth)
    {
      // Each vertex's gradient: its tetrahedra's, weighted by their volumes.
      VertexGradient.assign(static_cast<size_t>(mesh.numVertices), Vec3{0, 0, 0});
      std::vector<R> weight(static_cast<size_t>(mesh.numVertices), 0);
      for (int64_t t = 0; t < mesh.numTetrahedra; ++t)
      {
        R volume;
        const Vec3 g = gradient(t, volume);
        for (int k = 0; k < 4; ++k)
        {
          const int v = mesh.tetrahedra[t].v[k];
          for (int i = 0; i < 3; ++i)
            VertexGradient[v][i] += g[i] * volume;
          weight[v] += volume;
        }
      }
      for (size_t v = 0; v < weight.size(); ++v)
        for (int i = 0; i < 3; ++i)
          VertexGradient[v][i] = weight[v] > 0 ? VertexGradient[v][i] / weight[v] : 0;
    }
  }

  Vec3 toEye(const Vec3& p) const { return apply(Eye, p[0], p[1], p[2]); }

  // Minus a mesh-coordinate gradient in eye space, unit (zero for zero).
  Vec3 eyeNormal(const R g[3]) const
  {
    Vec3 n;
    R len = 0;
    for (int r = 0; r < 3; ++r)
    {
      n[r] = -(
        NormalToEye[3 * r] * g[0] + NormalToEye[3 * r + 1] * g[1] + NormalToEye[3 * r + 2] * g[2]);
      len += n[r] * n[r];
    }
    len = std::sqrt(len);
    for (auto& x : n)
      x = len > 0 ? x / len : 0;
    return n;
  }

  // Minus the scalar's gradient in tetrahedron t (Cell), in eye space, unit
  // (zero where the scalar is constant).
  Vec3 normal(int64_t t) const
  {
    R volume;
    const Vec3 g = gradient(t, volume);
    const R gg[3] = {g[0], g[1], g[2]};
    return eyeNormal(gg);
  }

  bool smooth() const { return !VertexGradient.empty(); }

  // The scalar's gradient in tetrahedron t (mesh coordinates) and its volume.
  Vec3 gradient(int64_t t, R& volume) const
  {
    Vec3 n = {0, 0, 0};
    volume = 0;
    if (Mesh.cellScalars)
      return n;
    const auto& tet = Mesh.tetrahedra[t];
    // Gaussian elimination on [p_i - p_0] g = s_i - s_0.
    R m[3][4];
    const Vec3 p0 = position(Mesh, tet.v[0]);
    for (int r = 0; r < 3; ++r)
    {
      const Vec3 p = position(Mesh, tet.v[r + 1]);
      for (int c = 0; c < 3; ++c)
        m[r][c] = p[c] - p0[c];
      m[r][3] = static_cast<R>(Mesh.vertices[tet.v[r + 1]].s) - Mesh.vertices[tet.v[0]].s;
    }
    volume = std::fabs(m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
               m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
               m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])) /
      6;
    for (int c = 0; c < 3; ++c)
    {
      int piv = c;
      for (int r = c + 1; r < 3; ++r)
        if (std::fabs(m[r][c]) > std::fabs(m[piv][c]))
          piv = r;
      for (int k = 0; k < 4; ++k)
        std::swap(m[c][k], m[piv][k]);
      if (m[c][c] == 0)
        return n;
      for (int r = 0; r < 3; ++r)
        if (r != c)
        {
          const R f = m[r][c] / m[c][c];
          for (int k = 0; k < 4; ++k)
            m[r][k] -= f * m[c][k];
        }
    }
    return {m[0][3] / m[0][0], m[1][3] / m[1][1], m[2][3] / m[2][2]};
  }

  // The terms at eye point p, normal n, v towards the eye: c becomes
  // c A + S.
  void terms(const Vec3& n, const Vec3& v, const Vec3& p, R A[3], R S[3]) const
  {
    for (int i = 0; i < 3; ++i)
      A[i] = Sh.ambient, S[i] = 0;
    if (n[0] != 0 || n[1] != 0 || n[2] != 0)
      for (const cellproj::Light& L : Sh.lights)
      {
        Vec3 l;
        R att = 1;
        if (L.positional)
        {
          R d2 = 0;
          for (int i = 0; i < 3; ++i)
            l[i] = L.position[i] - p[i], d2 += l[i] * l[i];
          const R d = std::sqrt(d2);
          for (auto& x : l)
            x /= d;
          att = 1 / (L.attenuation[0] + L.attenuation[1] * d + L.attenuation[2] * d2);
          if (L.coneAngle < 90)
          {
            const R al = std::sqrt(L.direction[0] * L.direction[0] +
              L.direction[1] * L.direction[1] + L.direction[2] * L.direction[2]);
            const R cd =
              -(l[0] * L.direction[0] + l[1] * L.direction[1] + l[2] * L.direction[2]) / al;
            att = cd >= std::cos(L.coneAngle * 3.14159265358979323846264L / 180)
              ? att * std::pow(cd, static_cast<R>(L.exponent))
              : 0;
          }
        }
        else
        {
          const R al = std::sqrt(L.direction[0] * L.direction[0] + L.direction[1] * L.direction[1] +
            L.direction[2] * L.direction[2]);
          for (int i = 0; i < 3; ++i)
            l[i] = L.direction[i] / al;
        }
        Vec3 h = {l[0] + v[0], l[1] + v[1], l[2] + v[2]};
        const R hl = std::sqrt(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
        R nl = n[0] * l[0] + n[1] * l[1] + n[2] * l[2];
        R nh = (n[0] * h[0] + n[1] * h[1] + n[2] * h[2]) / hl;
        if (Sh.twoSided)
          nl = std::fabs(nl), nh = std::fabs(nh);
        for (int i = 0; i < 3; ++i)
        {
          if (nl > 0)
            A[i] += Sh.diffuse * L.diffuse[i] * att * nl;
          if (nh > 0)
            S[i] +=
              Sh.specular * L.specular[i] * att * std::pow(nh, static_cast<R>(Sh.specularPower));
        }
      }
  }
  void shade(const Vec3& n, const Vec3& v, const Vec3& p, R c[3]) const
  {
    R A[3], S[3];
    terms(n, v, p, A, S);
    for (int i = 0; i < 3; ++i)
      c[i] = c[i] * A[i] + S[i];
  }
  // Whether the terms change along a ray (positional lights).
  bool varies() const
  {
    for (const cellproj::Light& L : Sh.lights)
      if (L.positional)
        return true;
    return false;
  }

  // What a hit needs: its normal, the direction towards the eye and its
  // eye-space ends.
  struct HitFrame
  {
    Vec3 n, v, e0, e1;
    int64_t tet;
    R lam0[4], lam1[4]; // Smooth: barycentric coordinates of the ends
  };
  HitFrame frame(const Hit& h) const
  {
    HitFrame f;
    f.n = normal(h.tet);
    f.tet = h.tet;
    if (smooth())
    {
      Vec3 p[4];
      for (int k = 0; k < 4; ++k)
        p[k] = position(Mesh, Mesh.tetrahedra[h.tet].v[k]);
      barycentric(p, h.p0, f.lam0);
      barycentric(p, h.p1, f.lam1);
    }
    f.e0 = toEye(h.p0);
    f.e1 = toEye(h.p1);
    R len = 0;
    for (int i = 0; i < 3; ++i)
      f.v[i] = f.e0[i] - f.e1[i], len += f.v[i] * f.v[i];
    len = std::sqrt(len);
    for (auto& x : f.v)
      x = len > 0 ? x / len : 0;
    return f;
  }
  // The normal at u along the hit.
  Vec3 normalAt(const HitFrame& f, R u) const
  {
    if (!smooth())
      return f.n;
    // The barycentric coordinates are linear along the hit.
    R g[3] = {0, 0, 0};
    for (int k = 0; k < 4; ++k)
    {
      const R lam = f.lam0[k] + u * (f.lam1[k] - f.lam0[k]);
      for (int i = 0; i < 3; ++i)
        g[i] += lam * VertexGradient[Mesh.tetrahedra[f.tet].v[k]][i];
    }
    return eyeNormal(g);
  }
  static Vec3 at(const HitFrame& f, R u)
  {
    return {f.e0[0] + u * (f.e1[0] - f.e0[0]), f.e0[1] + u * (f.e1[1] - f.e0[1]),
      f.e0[2] + u * (f.e1[2] - f.e0[2])};
  }

private:
  const cellproj::Mesh& Mesh;
  const cellproj::Shading& Sh;
  Mat4 Eye{};
  R NormalToEye[9];
  std::vector<Vec3> VertexGradient; // Smooth only
};

// Composite and isosurface with o.shading: the shaded colour at every
// point of the integral (composite), at each crossing (isosurface, found as
// a sign change between `steps` samples of a hit).
inline cellproj::Image renderShaded(const cellproj::Mesh& mesh, const cellproj::ColorMap& cm,
  const cellproj::View& view, const cellproj::RenderOptions& o, int steps = 100)
{
  cellproj::Image img = blankImage(view);
  const Shader shader(mesh, view, o.shading);
  const bool varies = shader.varies() || shader.smooth();
  std::vector<R> iso(o.isoValues.begin(), o.isoValues.end());
  forEachRay(mesh, view, [&](int i, int j, const std::vector<Hit>& hits) {
    float* out = &img.rgba[4 * (static_cast<size_t>(j) * view.width + i)];
    R c[4] = {0, 0, 0, 0};
    if (o.blend == cellproj::BlendMode::Isosurface)
    {
      for (const Hit& h : hits)
      {
        if (h.s1 == h.s0 || !(h.t1 > h.t0))
          continue;
        const Shader::HitFrame f = shader.frame(h);
        std::vector<R> order = iso;
        std::sort(
          order.begin(), order.end(), [&](R x, R y) { return h.s1 > h.s0 ? x < y : x > y; });
        for (R v : order)
        {
          const R u = (v - h.s0) / (h.s1 - h.s0);
          if (!(u > 0 && u <= 1))
            continue;
          R t[4];
          transfer(cm, v, t);
          t[3] = std::min<R>(1, std::max<R>(0, t[3] * cm.unitDistance));
          shader.shade(shader.normalAt(f, u), f.v, Shader::at(f, u), t);
          const R w = 1 - c[3];
          for (int q = 0; q < 3; ++q)
            c[q] += w * t[q] * t[3];
          c[3] += w * t[3];
        }
      }
    }
    else
    {
      Accum acc;
      for (const Hit& h : hits)
      {
        const Shader::HitFrame f = shader.frame(h);
        // Directional lights and cell gradients: the terms are the same at
        // every point of the hit, so they are found once (for speed).
        R A[3], S[3];
        shader.terms(f.n, f.v, Shader::at(f, 0.5L), A, S);
        integrateShaded(cm, h.s0, h.s1, h.t1 - h.t0, acc, steps, [&](R u, R v[4]) {
          if (varies)
            shader.shade(shader.normalAt(f, u), f.v, Shader::at(f, u), v);
          else
            for (int q = 0; q < 3; ++q)
              v[q] = v[q] * A[q] + S[q];
        });
      }
      for (int k = 0; k < 3; ++k)
        c[k] = acc.c[k];
      c[3] = 1 - acc.T;
    }
    for (int k = 0; k < 4; ++k)
      out[k] = static_cast<float>(c[k]);
  });
  return img;
}

} // namespace reference
