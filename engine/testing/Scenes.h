// SPDX-License-Identifier: BSD-3-Clause
// Small meshes, transfer functions and cameras for the engine's tests.
#pragma once

#include "cellproj/MeshCheck.h"
#include "cellproj/Types.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace scenes
{

struct OwnedMesh
{
  std::vector<cellproj::Vertex> vertices;
  std::vector<cellproj::Tetrahedron> tetrahedra;
  std::vector<float> cellScalars;
  cellproj::Placement placement; // where the float positions are measured from
  cellproj::Mesh view() const
  {
    cellproj::Mesh m = cellproj::meshView(vertices, tetrahedra, cellScalars);
    for (int k = 0; k < 3; ++k)
      m.origin[k] = placement.origin[k];
    for (int k = 0; k < 6; ++k)
      m.bounds[k] = placement.bounds[k];
    return m;
  }
};

// n^3 cubes of side h from `origin`, each split into the six Kuhn tetrahedra
// around its main diagonal (conforming across cubes). Vertices are jittered
// by up to `jitter` * h; scalar = f(x, y, z).
template <class F>
OwnedMesh grid(int n, double h, const double origin[3], double jitter, F f, unsigned seed = 1)
{
  OwnedMesh m;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int p = n + 1;
  for (int k = 0; k < p; ++k)
    for (int j = 0; j < p; ++j)
      for (int i = 0; i < p; ++i)
      {
        const bool inner = i > 0 && j > 0 && k > 0 && i < n && j < n && k < n;
        const double x = origin[0] + h * (i + (inner ? jitter * u(rng) : 0));
        const double y = origin[1] + h * (j + (inner ? jitter * u(rng) : 0));
        const double z = origin[2] + h * (k + (inner ? jitter * u(rng) : 0));
        m.vertices.push_back({static_cast<float>(x), static_cast<float>(y), static_cast<float>(z),
          static_cast<float>(f(x, y, z))});
      }
  auto id = [p](int i, int j, int k) { return (k * p + j) * p + i; };
  // The six paths from corner 0 to corner 7 through the cube's edges.
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        for (const auto& pm : perms)
        {
          int c[3] = {0, 0, 0};
          cellproj::Tetrahedron t;
          t.v[0] = id(i, j, k);
          for (int s = 0; s < 3; ++s)
          {
            c[pm[s]] = 1;
            t.v[s + 1] = id(i + c[0], j + c[1], k + c[2]);
          }
          m.tetrahedra.push_back(t);
        }
  return m;
}

// The tests' usual mesh: n^3 jittered cubes over [-1, 1]^3 with a smooth
// scalar field.
inline OwnedMesh smoothGrid(int n, double jitter, unsigned seed = 1)
{
  const double origin[3] = {-1.0, -1.0, -1.0};
  return grid(
    n, 2.0 / n, origin, jitter,
    [](double x, double y, double z) { return 0.5 + 0.4 * x + 0.3 * y * y - 0.2 * z; }, seed);
}

// The largest and the mean difference of two images' floats; a NaN, or
// images of different sizes, count as a difference of 1e30.
struct Diff
{
  double max = 0, mean = 0;
};

inline Diff compare(const cellproj::Image& a, const cellproj::Image& b)
{
  Diff d;
  if (a.rgba.size() != b.rgba.size())
  {
    d.max = d.mean = 1e30;
    return d;
  }
  for (size_t i = 0; i < a.rgba.size(); ++i)
  {
    const double e = std::fabs(static_cast<double>(a.rgba[i]) - b.rgba[i]);
    d.max = std::isnan(e) ? 1e30 : std::max(d.max, e);
    d.mean += e;
  }
  d.mean /= std::max<size_t>(1, a.rgba.size());
  return d;
}

// Sum of an image's alpha: how much of it a scene covers.
inline double alphaSum(const cellproj::Image& a)
{
  double s = 0;
  for (size_t i = 3; i < a.rgba.size(); i += 4)
    s += a.rgba[i];
  return s;
}

// Uniformly random cell scalars in [lo, hi], one per tetrahedron.
inline void addRandomCellScalars(OwnedMesh& m, unsigned seed, float lo, float hi)
{
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(lo, hi);
  m.cellScalars.clear();
  for (size_t i = 0; i < m.tetrahedra.size(); ++i)
    m.cellScalars.push_back(u(rng));
}

inline cellproj::ColorMap rampColorMap(double s0, double s1, float tauMax)
{
  cellproj::ColorMap cm;
  cm.nodes = {{s0, 0.1f, 0.2f, 0.9f, 0.0f}, {0.5 * (s0 + s1), 0.9f, 0.9f, 0.2f, 0.6f * tauMax},
    {0.7 * s1 + 0.3 * s0, 1.0f, 0.3f, 0.1f, 0.2f * tauMax}, {s1, 0.8f, 0.1f, 0.1f, tauMax}};
  return cm;
}

// Matplotlib's Viridis at t in [0, 1] (mattz's polynomial fit, clamped to
// [0, 1]): the colours of a dense preset map for tests and benchmarks.
inline void viridis(double t, double rgb[3])
{
  static const double c[7][3] = {{0.2777273272234177, 0.005407344544966578, 0.3340998053353061},
    {0.1050930431085774, 1.404613529898575, 1.384590162594685},
    {-0.3308618287255563, 0.214847559468213, 0.09509516302823659},
    {-4.634230498983486, -5.799100973351585, -19.33244095627987},
    {6.228269936347081, 14.17993336680509, 56.69055260068105},
    {4.776384997670288, -13.74514537774601, -65.35303263337234},
    {-5.435455855934631, 4.645852612178535, 26.3124352495832}};
  for (int k = 0; k < 3; ++k)
  {
    double v = c[6][k];
    for (int d = 5; d >= 0; --d)
      v = c[d][k] + t * v;
    rgb[k] = v < 0.0 ? 0.0 : v > 1.0 ? 1.0 : v;
  }
}

// A dense colour map of `nodes` nodes, as a user's preset map is: mattz's
// polynomial fit of matplotlib's Viridis over the benchmark wavelet's range
// [37, 277], the opacity a ramp from 0 to 0.1.
inline cellproj::ColorMap denseColorMap(int nodes)
{
  cellproj::ColorMap cm;
  for (int i = 0; i < nodes; ++i)
  {
    const double t = nodes > 1 ? static_cast<double>(i) / (nodes - 1) : 0.0;
    double rgb[3];
    viridis(t, rgb);
    cm.nodes.push_back({37.0 + 240.0 * t, static_cast<float>(rgb[0]), static_cast<float>(rgb[1]),
      static_cast<float>(rgb[2]), static_cast<float>(0.1 * t)});
  }
  return cm;
}

inline cellproj::ColorMap constantColorMap(float r, float g, float b, float tau)
{
  cellproj::ColorMap cm;
  cm.nodes = {{0.0, r, g, b, tau}};
  return cm;
}

// A VTK-like camera: view matrix from eye/target/up, OpenGL projection.
inline void lookAt(
  cellproj::View& v, const double eye[3], const double target[3], const double up[3])
{
  double f[3] = {target[0] - eye[0], target[1] - eye[1], target[2] - eye[2]};
  double fl = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
  for (double& x : f)
    x /= fl;
  double s[3] = {
    f[1] * up[2] - f[2] * up[1], f[2] * up[0] - f[0] * up[2], f[0] * up[1] - f[1] * up[0]};
  double sl = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
  for (double& x : s)
    x /= sl;
  const double u[3] = {
    s[1] * f[2] - s[2] * f[1], s[2] * f[0] - s[0] * f[2], s[0] * f[1] - s[1] * f[0]};
  const double m[16] = {s[0], s[1], s[2], -(s[0] * eye[0] + s[1] * eye[1] + s[2] * eye[2]), u[0],
    u[1], u[2], -(u[0] * eye[0] + u[1] * eye[1] + u[2] * eye[2]), -f[0], -f[1], -f[2],
    (f[0] * eye[0] + f[1] * eye[1] + f[2] * eye[2]), 0, 0, 0, 1};
  for (int i = 0; i < 16; ++i)
    v.dataToEye[i] = m[i];
}

inline void perspective(cellproj::View& v, double fovyDeg, double n, double f)
{
  const double aspect = static_cast<double>(v.width) / v.height;
  const double t = 1.0 / std::tan(fovyDeg * M_PI / 360.0);
  const double m[16] = {
    t / aspect, 0, 0, 0, 0, t, 0, 0, 0, 0, -(f + n) / (f - n), -2 * f * n / (f - n), 0, 0, -1, 0};
  for (int i = 0; i < 16; ++i)
    v.eyeToClip[i] = m[i];
  v.projection = cellproj::Projection::Perspective;
  v.nearDepth = n;
}

// Parallel projection showing [-halfHeight*aspect, +] x [-halfHeight, +].
inline void parallel(cellproj::View& v, double halfHeight, double n, double f)
{
  const double aspect = static_cast<double>(v.width) / v.height;
  const double m[16] = {1 / (halfHeight * aspect), 0, 0, 0, 0, 1 / halfHeight, 0, 0, 0, 0,
    -2 / (f - n), -(f + n) / (f - n), 0, 0, 0, 1};
  for (int i = 0; i < 16; ++i)
    v.eyeToClip[i] = m[i];
  v.projection = cellproj::Projection::Parallel;
  v.nearDepth = n;
}

inline cellproj::View makeView(int w, int h, const double eye[3], const double target[3],
  bool persp, double fovOrHalfHeight, double n = 0.1, double f = 100.0)
{
  cellproj::View v;
  v.width = w;
  v.height = h;
  const double up[3] = {0, 1, 0};
  lookAt(v, eye, target, up);
  if (persp)
    perspective(v, fovOrHalfHeight, n, f);
  else
    parallel(v, fovOrHalfHeight, n, f);
  return v;
}

} // namespace scenes
