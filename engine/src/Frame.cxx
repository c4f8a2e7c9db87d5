// SPDX-License-Identifier: BSD-3-Clause
#include "cellproj/Frame.h"
#include "cellproj/ImageBytes.h"
#include "cellproj/Integration.h"

#include <algorithm>
#include <cmath>
#include <string>

#if defined(__unix__) || defined(__APPLE__)
#include <unistd.h>
#endif

namespace cellproj
{
namespace
{
// Inverse of a row-major 4x4 matrix by cofactors; false if singular.
bool invert4(const double m[16], double inv[16])
{
  double c[16];
  c[0] = m[5] * m[10] * m[15] - m[5] * m[11] * m[14] - m[9] * m[6] * m[15] + m[9] * m[7] * m[14] +
    m[13] * m[6] * m[11] - m[13] * m[7] * m[10];
  c[4] = -m[4] * m[10] * m[15] + m[4] * m[11] * m[14] + m[8] * m[6] * m[15] - m[8] * m[7] * m[14] -
    m[12] * m[6] * m[11] + m[12] * m[7] * m[10];
  c[8] = m[4] * m[9] * m[15] - m[4] * m[11] * m[13] - m[8] * m[5] * m[15] + m[8] * m[7] * m[13] +
    m[12] * m[5] * m[11] - m[12] * m[7] * m[9];
  c[12] = -m[4] * m[9] * m[14] + m[4] * m[10] * m[13] + m[8] * m[5] * m[14] - m[8] * m[6] * m[13] -
    m[12] * m[5] * m[10] + m[12] * m[6] * m[9];
  c[1] = -m[1] * m[10] * m[15] + m[1] * m[11] * m[14] + m[9] * m[2] * m[15] - m[9] * m[3] * m[14] -
    m[13] * m[2] * m[11] + m[13] * m[3] * m[10];
  c[5] = m[0] * m[10] * m[15] - m[0] * m[11] * m[14] - m[8] * m[2] * m[15] + m[8] * m[3] * m[14] +
    m[12] * m[2] * m[11] - m[12] * m[3] * m[10];
  c[9] = -m[0] * m[9] * m[15] + m[0] * m[11] * m[13] + m[8] * m[1] * m[15] - m[8] * m[3] * m[13] -
    m[12] * m[1] * m[11] + m[12] * m[3] * m[9];
  c[13] = m[0] * m[9] * m[14] - m[0] * m[10] * m[13] - m[8] * m[1] * m[14] + m[8] * m[2] * m[13] +
    m[12] * m[1] * m[10] - m[12] * m[2] * m[9];
  c[2] = m[1] * m[6] * m[15] - m[1] * m[7] * m[14] - m[5] * m[2] * m[15] + m[5] * m[3] * m[14] +
    m[13] * m[2] * m[7] - m[13] * m[3] * m[6];
  c[6] = -m[0] * m[6] * m[15] + m[0] * m[7] * m[14] + m[4] * m[2] * m[15] - m[4] * m[3] * m[14] -
    m[12] * m[2] * m[7] + m[12] * m[3] * m[6];
  c[10] = m[0] * m[5] * m[15] - m[0] * m[7] * m[13] - m[4] * m[1] * m[15] + m[4] * m[3] * m[13] +
    m[12] * m[1] * m[7] - m[12] * m[3] * m[5];
  c[14] = -m[0] * m[5] * m[14] + m[0] * m[6] * m[13] + m[4] * m[1] * m[14] - m[4] * m[2] * m[13] -
    m[12] * m[1] * m[6] + m[12] * m[2] * m[5];
  c[3] = -m[1] * m[6] * m[11] + m[1] * m[7] * m[10] + m[5] * m[2] * m[11] - m[5] * m[3] * m[10] -
    m[9] * m[2] * m[7] + m[9] * m[3] * m[6];
  c[7] = m[0] * m[6] * m[11] - m[0] * m[7] * m[10] - m[4] * m[2] * m[11] + m[4] * m[3] * m[10] +
    m[8] * m[2] * m[7] - m[8] * m[3] * m[6];
  c[11] = -m[0] * m[5] * m[11] + m[0] * m[7] * m[9] + m[4] * m[1] * m[11] - m[4] * m[3] * m[9] -
    m[8] * m[1] * m[7] + m[8] * m[3] * m[5];
  c[15] = m[0] * m[5] * m[10] - m[0] * m[6] * m[9] - m[4] * m[1] * m[10] + m[4] * m[2] * m[9] +
    m[8] * m[1] * m[6] - m[8] * m[2] * m[5];
  const double det = m[0] * c[0] + m[1] * c[4] + m[2] * c[8] + m[3] * c[12];
  if (det == 0.0)
    return false;
  for (int i = 0; i < 16; ++i)
    inv[i] = c[i] / det;
  return true;
}

// Eye-space point on the ray through pixel (px, py) at clip-space z = zc.
void unproject(const double inv[16], const View& v, double px, double py, double zc, double e[3])
{
  const double n[4] = {2.0 * px / v.width - 1.0, 2.0 * py / v.height - 1.0, zc, 1.0};
  double r[4];
  for (int i = 0; i < 4; ++i)
    r[i] =
      inv[4 * i] * n[0] + inv[4 * i + 1] * n[1] + inv[4 * i + 2] * n[2] + inv[4 * i + 3] * n[3];
  for (int i = 0; i < 3; ++i)
    e[i] = r[i] / r[3];
}

// Eye-space point at depth 0 on the ray through (px, py) of a parallel view,
// whose rays are point(z) = that + z * d0.
void rayOrigin(
  const double inv[16], const View& v, const double d0[3], double px, double py, double a[3])
{
  double e[3];
  unproject(inv, v, px, py, 0.0, e);
  const double depth = -e[2];
  for (int i = 0; i < 3; ++i)
    a[i] = e[i] - depth * d0[i];
}

// Direction of the ray through (px, py), scaled to unit depth.
void rayDirection(const double inv[16], const View& v, double px, double py, double d[3])
{
  double a[3], b[3];
  unproject(inv, v, px, py, -0.5, a);
  unproject(inv, v, px, py, 0.5, b);
  const double dz = -(b[2] - a[2]);
  for (int i = 0; i < 3; ++i)
    d[i] = (b[i] - a[i]) / dz;
}
// Frame::clip from the view's eye-space planes: along the ray through
// (px, py), point(z) = A + z B with A = 0, B = d0 + px dx + py dy
// (perspective) or A = origin(px, py), B = d0 (parallel); a plane (n, w)
// there is n.A + w + z n.B, linear in px and py.
void setClipPlanes(const View& view, Frame& f)
{
  f.numClipPlanes = std::max(0, std::min(view.numClipPlanes, MaxClipPlanes));
  double a00[3], a10[3], a01[3];
  for (int i = 0; i < 3; ++i)
  {
    a00[i] = f.o0[i];
    a10[i] = f.o0[i] + f.ox[i];
    a01[i] = f.o0[i] + f.oy[i];
  }
  auto dot = [](const double* n, const double* v) {
    return n[0] * v[0] + n[1] * v[1] + n[2] * v[2];
  };
  for (int k = 0; k < f.numClipPlanes; ++k)
  {
    const double* n = view.clipPlanes[k];
    double* c = f.clip[k];
    c[0] = dot(n, a00) + n[3];
    c[1] = dot(n, a10) - dot(n, a00);
    c[2] = dot(n, a01) - dot(n, a00);
    c[3] = dot(n, f.d0);
    c[4] = dot(n, f.dx);
    c[5] = dot(n, f.dy);
  }
}
} // namespace

// The depth map of a frame (see DepthMap): ref at the middle of the mesh's
// eye depths (perspective: at least the near depth and a quarter of the
// mesh's depth extent, so that a camera inside the mesh keeps the nearby
// tetrahedra's w moderate). c is the inverse of the projection's pixels per
// unit length (parallel) or per unit of x / depth (perspective): a unit of w
// is then one pixel's length at depth ref.
DepthMap makeDepthMap(const Frame& f, const MeshBounds& b)
{
  double dmin = INFINITY, dmax = -INFINITY;
  for (int k = 0; k < 8; ++k)
  {
    const double q[3] = {
      (k & 1) ? b.hi[0] : b.lo[0], (k & 2) ? b.hi[1] : b.lo[1], (k & 4) ? b.hi[2] : b.lo[2]};
    const double d = eyeDepth(f, q);
    dmin = std::min(dmin, d);
    dmax = std::max(dmax, d);
  }
  DepthMap m;
  m.perspective = f.perspective;
  double ref = 0.5 * (dmin + dmax);
  if (!std::isfinite(ref))
    ref = f.perspective ? std::max(1.0, f.nearDepth) : 0.0;
  // Pixels per unit length in x and y (their geometric mean: pixels need
  // not be square).
  const double sx = 0.5 * f.width * std::fabs(f.p[0]), sy = 0.5 * f.height * std::fabs(f.p[5]);
  double pixels = std::sqrt(sx * sy);
  if (!(pixels > 0.0) || !std::isfinite(pixels))
    pixels = 1.0;
  if (f.perspective)
  {
    const double extent = std::isfinite(dmax - dmin) ? dmax - dmin : 0.0;
    ref = std::max(ref, std::max(f.nearDepth, 0.25 * extent));
    if (!(ref > 0.0))
      ref = 1.0;
  }
  m.c = 1.0 / pixels;
  m.ref = ref;
  return m;
}

MeshBounds meshBounds(const Mesh& mesh)
{
  MeshBounds b;
  if (mesh.bounds[0] <= mesh.bounds[1])
  {
    for (int i = 0; i < 3; ++i)
      b.lo[i] = mesh.bounds[2 * i], b.hi[i] = mesh.bounds[2 * i + 1];
    return b;
  }
  for (int i = 0; i < 3; ++i)
    b.lo[i] = INFINITY, b.hi[i] = -INFINITY;
  for (int64_t k = 0; k < mesh.numVertices; ++k)
  {
    const float p[3] = {mesh.vertices[k].x, mesh.vertices[k].y, mesh.vertices[k].z};
    if (!(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])))
      continue;
    for (int i = 0; i < 3; ++i)
      b.lo[i] = std::min<double>(b.lo[i], p[i]), b.hi[i] = std::max<double>(b.hi[i], p[i]);
  }
  if (!(b.lo[0] <= b.hi[0]))
    for (int i = 0; i < 3; ++i)
      b.lo[i] = b.hi[i] = 0.0;
  return b;
}

Frame makeFrame(const View& view, const Mesh& mesh)
{
  return makeFrame(view, mesh.origin, meshBounds(mesh));
}

Frame makeFrame(const View& view, const double origin[3], const MeshBounds& bounds)
{
  Frame f;
  for (int r = 0; r < 3; ++r)
  {
    for (int c = 0; c < 4; ++c)
      f.e[4 * r + c] = view.dataToEye[4 * r + c];
    // dataToEye (origin + x) = dataToEye x + the matrix's 3x3 part times origin
    for (int c = 0; c < 3; ++c)
      f.e[4 * r + 3] += view.dataToEye[4 * r + c] * origin[c];
  }
  for (int i = 0; i < 16; ++i)
    f.p[i] = view.eyeToClip[i];
  f.width = view.width;
  f.height = view.height;
  f.perspective = view.projection == Projection::Perspective;
  f.nearDepth = view.nearDepth;
  f.dm = makeDepthMap(f, bounds);
  f.numClipPlanes = 0;
  for (int i = 0; i < 3; ++i)
    f.o0[i] = f.ox[i] = f.oy[i] = 0.0;
  double inv[16];
  if (!invert4(view.eyeToClip, inv))
  {
    f.d0[0] = f.d0[1] = 0.0;
    f.d0[2] = -1.0;
    for (int i = 0; i < 3; ++i)
      f.dx[i] = f.dy[i] = 0.0;
    return f;
  }
  double o[3], x[3], y[3];
  rayDirection(inv, view, 0.0, 0.0, o);
  rayDirection(inv, view, 1.0, 0.0, x);
  rayDirection(inv, view, 0.0, 1.0, y);
  for (int i = 0; i < 3; ++i)
  {
    f.d0[i] = o[i];
    f.dx[i] = f.perspective ? x[i] - o[i] : 0.0;
    f.dy[i] = f.perspective ? y[i] - o[i] : 0.0;
  }
  if (!f.perspective)
  {
    double a10[3], a01[3];
    rayOrigin(inv, view, f.d0, 0.0, 0.0, f.o0);
    rayOrigin(inv, view, f.d0, 1.0, 0.0, a10);
    rayOrigin(inv, view, f.d0, 0.0, 1.0, a01);
    for (int i = 0; i < 3; ++i)
    {
      f.ox[i] = a10[i] - f.o0[i];
      f.oy[i] = a01[i] - f.o0[i];
    }
  }
  setClipPlanes(view, f);
  return f;
}

ColorMapView indexedColorMapView(const ColorMap& colorMap, ColorMapIndex& index)
{
  const int n = static_cast<int>(colorMap.nodes.size());
  ColorMapView cm;
  cm.nodes = colorMap.nodes.data();
  cm.count = n;
  cm.clampBelow = colorMap.clampBelow ? 1 : 0;
  cm.clampAbove = colorMap.clampAbove ? 1 : 0;
  // Interval k lies between nodes k-1 and k; 0 and n are the clamped ends.
  auto& visible = index.visibleBefore;
  visible.assign(static_cast<size_t>(n) + 2, 0);
  for (int k = 0; k <= n && n > 0; ++k)
  {
    bool v;
    if (k == 0)
      v = colorMap.clampBelow && colorMap.nodes[0].tau != 0.0f;
    else if (k == n)
      v = colorMap.clampAbove && colorMap.nodes[n - 1].tau != 0.0f;
    else
      v = colorMap.nodes[k - 1].tau != 0.0f || colorMap.nodes[k].tau != 0.0f;
    visible[k + 1] = visible[k] + (v ? 1 : 0);
  }
  cm.visibleBefore = n > 0 ? visible.data() : nullptr;
  auto& start = index.start;
  start.clear();
  const double lo = n ? colorMap.nodes.front().s : 0.0, hi = n ? colorMap.nodes.back().s : 0.0;
  // Four buckets a node: a lookup then lands at most a step or two before
  // the answer, unless the nodes crowd together.
  if (n < 2 || n > 65535 || !(hi > lo) || !std::isfinite(hi - lo))
    return cm;
  const int buckets = std::min(1 << 16, 4 * n);
  const double perBucket = buckets / (hi - lo);
  if (!std::isfinite(perBucket))
    return cm;
  start.resize(buckets);
  cm.buckets = buckets;
  cm.perBucket = perBucket;
  // start[b]: the nodes whose own bucket (colorMapBucket, a monotone
  // function of s) comes before b. Every scalar of bucket b lies above
  // those, so the lookup's forward walk starts early enough.
  int k = 0;
  for (int b = 0; b < buckets; ++b)
  {
    while (k < n && colorMapBucket(cm, colorMap.nodes[k].s) < b)
      ++k;
    start[b] = static_cast<uint16_t>(k);
  }
  cm.start = start.data();
  return cm;
}

std::string blendProblem(const RenderOptions& options)
{
  const int mode = static_cast<int>(options.blend);
  if (mode < 0 || mode > static_cast<int>(BlendMode::Isosurface))
    return "blend mode " + std::to_string(mode) + " is not one of 0 (composite) to 5 (isosurface)";
  if (options.blend == BlendMode::Isosurface)
  {
    if (options.isoValues.size() > static_cast<size_t>(MaxIsoValues))
      return std::to_string(options.isoValues.size()) + " isovalues; at most " +
        std::to_string(MaxIsoValues) + " are taken";
    for (double v : options.isoValues)
      if (!std::isfinite(v))
        return "an isovalue is not finite";
  }
  const Shading& sh = options.shading;
  if (sh.enabled)
  {
    if (sh.lights.size() > static_cast<size_t>(MaxLights))
      return std::to_string(sh.lights.size()) + " lights; at most " + std::to_string(MaxLights) +
        " are taken";
    bool finite = std::isfinite(sh.ambient) && std::isfinite(sh.diffuse) &&
      std::isfinite(sh.specular) && std::isfinite(sh.specularPower);
    for (const Light& l : sh.lights)
      for (int i = 0; i < 3; ++i)
        finite = finite && std::isfinite(l.direction[i]) && std::isfinite(l.position[i]) &&
          std::isfinite(l.attenuation[i]) && std::isfinite(l.diffuse[i]) &&
          std::isfinite(l.specular[i]);
    if (!finite)
      return "a shading coefficient or light is not finite";
  }
  const bool averaged =
    options.blend == BlendMode::AverageIntensity || options.blend == BlendMode::Additive;
  if (averaged && !(std::isfinite(options.scalarRange[0]) && std::isfinite(options.scalarRange[1])))
    return "the scalar range is not finite";
  if (options.blend == BlendMode::AverageIntensity &&
    !(options.averageRange[0] <= options.averageRange[1]))
    return "the average intensity range is empty or not a number";
  return std::string();
}

ShadeParams makeShadeParams(const Shading& shading)
{
  ShadeParams sp;
  sp.on = shading.enabled ? 1 : 0;
  sp.twoSided = shading.twoSided ? 1 : 0;
  sp.ambient = shading.ambient;
  sp.specularPower = shading.specularPower;
  sp.numLights = static_cast<int>(std::min<size_t>(shading.lights.size(), MaxLights));
  for (int k = 0; k < sp.numLights; ++k)
  {
    const Light& l = shading.lights[k];
    ShadeParams::LightTerms& t = sp.light[k];
    const double len = std::sqrt(l.direction[0] * l.direction[0] + l.direction[1] * l.direction[1] +
      l.direction[2] * l.direction[2]);
    for (int i = 0; i < 3; ++i)
    {
      t.direction[i] = static_cast<float>(len > 0 ? l.direction[i] / len : 0.0);
      t.position[i] = static_cast<float>(l.position[i]);
      t.attenuation[i] = static_cast<float>(l.attenuation[i]);
      t.diffuse[i] = l.diffuse[i] * shading.diffuse;
      t.specular[i] = l.specular[i] * shading.specular;
    }
    t.positional = l.positional ? 1 : 0;
    sp.positional = sp.positional || t.positional;
    const double pi = 3.14159265358979323846;
    t.cosCone = l.coneAngle < 90.0 ? static_cast<float>(std::cos(l.coneAngle * pi / 180.0)) : -2.0f;
    t.exponent = static_cast<float>(l.exponent);
  }
  return sp;
}

void vertexGradients(const Mesh& mesh, std::vector<float>& out)
{
  const size_t nv = static_cast<size_t>(mesh.numVertices);
  out.assign(3 * nv, 0.0f);
  if (mesh.cellScalars)
    return; // constant in each tetrahedron: no gradient anywhere
  // Sums of gradient x |det| (six volumes) and of |det| per vertex; serial,
  // so that the sums, and so the pictures, are the same on every run.
  std::vector<double> sum(3 * nv, 0.0), weight(nv, 0.0);
  for (int64_t t = 0; t < mesh.numTetrahedra; ++t)
  {
    const Tetrahedron& tet = mesh.tetrahedra[t];
    double e[4][3];
    float s[4];
    bool ok = true;
    for (int k = 0; k < 4 && ok; ++k)
    {
      ok = tet.v[k] >= 0 && tet.v[k] < mesh.numVertices;
      if (!ok)
        break;
      const Vertex& v = mesh.vertices[tet.v[k]];
      e[k][0] = v.x, e[k][1] = v.y, e[k][2] = v.z;
      s[k] = v.s;
    }
    double g[3], det;
    if (!ok)
      continue;
    tetGradientTimesDet(e, s, g, det);
    if (!(std::fabs(det) > 0.0) || !std::isfinite(det) || !std::isfinite(g[0] + g[1] + g[2]))
      continue;
    const double sign = det < 0.0 ? -1.0 : 1.0;
    for (int k = 0; k < 4; ++k)
    {
      for (int i = 0; i < 3; ++i)
        sum[3 * static_cast<size_t>(tet.v[k]) + i] += g[i] * sign;
      weight[tet.v[k]] += std::fabs(det);
    }
  }
  for (size_t v = 0; v < nv; ++v)
    if (weight[v] > 0.0)
      for (int i = 0; i < 3; ++i)
        out[3 * v + i] = static_cast<float>(sum[3 * v + i] / weight[v]);
}

void gradientToEye(const Frame& f, double m[9])
{
  // Inverse transpose of A = dataToEye's 3 x 3 part: the cofactor matrix
  // over the determinant.
  const double* e = f.e;
  auto a = [e](int r, int c) { return e[4 * r + c]; };
  double cof[9];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c)
    {
      const int r1 = (r + 1) % 3, r2 = (r + 2) % 3, c1 = (c + 1) % 3, c2 = (c + 2) % 3;
      cof[3 * r + c] = a(r1, c1) * a(r2, c2) - a(r1, c2) * a(r2, c1);
    }
  const double det = a(0, 0) * cof[0] + a(0, 1) * cof[1] + a(0, 2) * cof[2];
  for (int i = 0; i < 9; ++i)
    m[i] = det != 0.0 ? cof[i] / det : (i % 4 == 0 ? 1.0 : 0.0);
}

BlendParams makeBlendParams(const RenderOptions& options, const ColorMap& colorMap)
{
  BlendParams bp;
  bp.mode = static_cast<int>(options.blend);
  bp.exact = options.integration == Integration::Exact ? 1 : 0;
  bp.samples = std::max(1, options.samplesPerCell);
  // The extremes, averages and sums need every record of a ray.
  bp.opaque = blendComposites(bp.mode) ? options.terminationAlpha : 2.0f;
  bp.unitDistance = colorMap.unitDistance > 0 ? colorMap.unitDistance : 1.0;
  const double span = options.scalarRange[1] - options.scalarRange[0];
  bp.scalarLo = options.scalarRange[0];
  bp.scalarScale = span > 0 ? 1.0 / span : 1.0;
  bp.averageLo = options.averageRange[0];
  bp.averageHi = options.averageRange[1];
  std::vector<double> iso = options.isoValues;
  std::sort(iso.begin(), iso.end());
  bp.numIso = static_cast<int>(std::min<size_t>(iso.size(), MaxIsoValues));
  std::copy(iso.begin(), iso.begin() + bp.numIso, bp.iso);
  if (blendComposites(bp.mode))
    bp.shade = makeShadeParams(options.shading);
  return bp;
}

uint64_t physicalMemoryBytes()
{
#if defined(_SC_PHYS_PAGES) && defined(_SC_PAGESIZE)
  const long pages = sysconf(_SC_PHYS_PAGES), size = sysconf(_SC_PAGESIZE);
  if (pages > 0 && size > 0)
    return static_cast<uint64_t>(pages) * static_cast<uint64_t>(size);
#endif
  return 0;
}

void fillImageBytes(Image& image)
{
  const int64_t n = static_cast<int64_t>(image.rgba.size());
  image.rgba8.resize(static_cast<size_t>(n));
  const float* src = image.rgba.data();
  uint8_t* dst = image.rgba8.data();
  // A 1024^2 frame's conversion took 5.7 ms on one core: share it out.
#pragma omp parallel for schedule(static) if (n >= (int64_t(1) << 16))
  for (int64_t i = 0; i < n; ++i)
    dst[i] = unitToByte(src[i]);
}

void blankImage(Image& image, int width, int height, bool bytes)
{
  image.width = width;
  image.height = height;
  image.rgba.assign(static_cast<size_t>(width) * height * 4, 0.0f);
  if (bytes)
    image.rgba8.assign(image.rgba.size(), 0);
}

uint64_t imageBytes(int width, int height, bool bytes)
{
  return static_cast<uint64_t>(width) * static_cast<uint64_t>(height) * (bytes ? 20u : 16u);
}

bool answerTrivialFrame(const Mesh& mesh, const ColorMap& colorMap, const View& view,
  const RenderOptions& options, Image& image, std::string& error, bool& ok)
{
  ok = false;
  if (view.width <= 0 || view.height <= 0)
  {
    error = "empty view (" + std::to_string(view.width) + " x " + std::to_string(view.height) + ")";
    return true;
  }
  bool finite = std::isfinite(view.nearDepth);
  for (int i = 0; i < 16; ++i)
    finite = finite && std::isfinite(view.dataToEye[i]) && std::isfinite(view.eyeToClip[i]);
  if (!finite)
  {
    error = "the view's matrices or near depth are not finite (a camera at its own focal point, "
            "or a NaN in the volume's matrix?)";
    return true;
  }
  // An image larger than the host's memory would end the process when it
  // is touched (or throw); say what it needs instead.
  const uint64_t need = imageBytes(view.width, view.height, options.bytes);
  const uint64_t have = physicalMemoryBytes();
  if (have && need > have / 2)
  {
    error = "a " + std::to_string(view.width) + " x " + std::to_string(view.height) +
      " image needs " + std::to_string(need >> 20) + " MiB (16 bytes a pixel" +
      (options.bytes ? " and 4 for the display" : "") + "), more than half of this machine's " +
      std::to_string(have >> 20) + " MiB";
    return true;
  }
  error = blendProblem(options);
  if (!error.empty())
    return true;
  if (mesh.numTetrahedra != 0 && !colorMap.nodes.empty())
    return false;
  blankImage(image, view.width, view.height, options.bytes);
  ok = true;
  return true;
}

} // namespace cellproj
