// SPDX-License-Identifier: BSD-3-Clause
#include "cellproj/MeshCheck.h"

#include <algorithm>
#include <cmath>
#include <limits>
#ifdef _OPENMP
#include <omp.h>
#endif

namespace cellproj
{
namespace
{
enum : uint8_t
{
  Keep = 0,
  KeepInverted = 1,
  NonFinite = 2,
  Degenerate = 3,
  NonFinitePosition = 4
};

bool finitePosition(const Vertex& v)
{
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

uint8_t classify(const std::vector<Vertex>& v, const Tetrahedron& t, const float* cellScalar)
{
  for (int k = 0; k < 4; ++k)
    if (!finitePosition(v[t.v[k]]))
      return NonFinitePosition;
  if (cellScalar ? !std::isfinite(*cellScalar)
                 : !(std::isfinite(v[t.v[0]].s) && std::isfinite(v[t.v[1]].s) &&
                     std::isfinite(v[t.v[2]].s) && std::isfinite(v[t.v[3]].s)))
    return NonFinite;
  const Vertex& a = v[t.v[0]];
  double e[3][3];
  for (int i = 0; i < 3; ++i)
  {
    const Vertex& b = v[t.v[i + 1]];
    e[i][0] = static_cast<double>(b.x) - a.x;
    e[i][1] = static_cast<double>(b.y) - a.y;
    e[i][2] = static_cast<double>(b.z) - a.z;
  }
  const double v6 = e[0][0] * (e[1][1] * e[2][2] - e[1][2] * e[2][1]) -
    e[0][1] * (e[1][0] * e[2][2] - e[1][2] * e[2][0]) +
    e[0][2] * (e[1][0] * e[2][1] - e[1][1] * e[2][0]);
  double longest = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j)
    {
      const double dx = v[t.v[i]].x - v[t.v[j]].x, dy = v[t.v[i]].y - v[t.v[j]].y,
                   dz = v[t.v[i]].z - v[t.v[j]].z;
      longest = std::max(longest, dx * dx + dy * dy + dz * dz);
    }
  const double l = std::sqrt(longest);
  if (!(std::fabs(v6) > 1e-12 * l * l * l))
    return Degenerate;
  return v6 < 0 ? KeepInverted : Keep;
}
} // namespace

Placement placeVertices(const double* xyz, int64_t n, Vertex* out)
{
  Placement p;
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (int64_t i = 0; i < n; ++i)
  {
    const double* q = xyz + 3 * i;
    if (!(std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2])))
      continue;
    for (int k = 0; k < 3; ++k)
      lo[k] = std::min(lo[k], q[k]), hi[k] = std::max(hi[k], q[k]);
  }
  if (!(lo[0] <= hi[0]))
    for (int k = 0; k < 3; ++k)
      lo[k] = hi[k] = 0.0;
  for (int k = 0; k < 3; ++k)
    p.origin[k] = 0.5 * lo[k] + 0.5 * hi[k];
  for (int64_t i = 0; i < n; ++i)
  {
    const double* q = xyz + 3 * i;
    out[i].x = static_cast<float>(q[0] - p.origin[0]);
    out[i].y = static_cast<float>(q[1] - p.origin[1]);
    out[i].z = static_cast<float>(q[2] - p.origin[2]);
  }
  // The floats' own bounds, rounded outwards by a float step.
  for (int k = 0; k < 3; ++k)
  {
    p.bounds[2 * k] = std::nextafter(static_cast<float>(lo[k] - p.origin[k]), -INFINITY);
    p.bounds[2 * k + 1] = std::nextafter(static_cast<float>(hi[k] - p.origin[k]), INFINITY);
  }
  return p;
}

MeshCheck keepUsableTetrahedra(const std::vector<Vertex>& vertices,
  std::vector<Tetrahedron>& tetrahedra, std::vector<float>& cellScalars, int threads)
{
  MeshCheck c;
  const int64_t n = static_cast<int64_t>(tetrahedra.size());
  const bool cells = !cellScalars.empty();
  std::vector<uint8_t> kind(static_cast<size_t>(n));
#ifdef _OPENMP
  const int nt = threads > 0 ? threads : omp_get_max_threads();
#else
  (void)threads;
#endif
#pragma omp parallel for num_threads(nt) schedule(static)
  for (int64_t i = 0; i < n; ++i)
    kind[i] = classify(vertices, tetrahedra[i], cells ? &cellScalars[i] : nullptr);

  double lo = std::numeric_limits<double>::max(), hi = -std::numeric_limits<double>::max();
  int64_t out = 0;
  for (int64_t i = 0; i < n; ++i)
  {
    if (kind[i] == NonFinitePosition)
    {
      ++c.nonFinitePositions;
      continue;
    }
    if (kind[i] == NonFinite)
    {
      ++c.nonFinite;
      continue;
    }
    if (kind[i] == Degenerate)
    {
      ++c.degenerate;
      continue;
    }
    c.inverted += kind[i] == KeepInverted;
    const Tetrahedron& t = tetrahedra[i];
    if (cells)
    {
      lo = std::min(lo, static_cast<double>(cellScalars[i]));
      hi = std::max(hi, static_cast<double>(cellScalars[i]));
      cellScalars[out] = cellScalars[i];
    }
    else
      for (int k = 0; k < 4; ++k)
      {
        lo = std::min(lo, static_cast<double>(vertices[t.v[k]].s));
        hi = std::max(hi, static_cast<double>(vertices[t.v[k]].s));
      }
    tetrahedra[out++] = t;
  }
  tetrahedra.resize(static_cast<size_t>(out));
  if (cells)
    cellScalars.resize(static_cast<size_t>(out));
  c.range[0] = lo;
  c.range[1] = hi;
  return c;
}

}
