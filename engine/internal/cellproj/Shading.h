// SPDX-License-Identifier: BSD-3-Clause
// Gradient shading (RenderOptions::shading, whose comment gives the model):
// a tetrahedron's normal, and a record's shading terms A and S, with which
// a segment's colour c becomes c x A + S. Written once for every backend.
#pragma once

#include "Geometry.h"
#include "Integration.h"

namespace cellproj
{

// Device-copyable per-frame numbers of the shading (makeShadeParams).
struct ShadeParams
{
  int on = 0;
  int twoSided = 1;
  int numLights = 0;
  int positional = 0; // some light is positional
  float ambient = 0.0f, specularPower = 1.0f;
  struct LightTerms
  {
    float direction[3];
    float position[3];
    float attenuation[3];
    float cosCone; // -2: no cone
    float exponent;
    int positional;
    float diffuse[3];  // light colour x material diffuse
    float specular[3]; // light colour x material specular
  } light[MaxLights];
};

// What a record's colour becomes: c x a + s.
struct ShadeTerms
{
  float a[3], s[3];
};

// With edges a, b, c from vertex 0 of a tetrahedron with vertices e: the
// rows k = 1, 2, 3 of its cofactors, cof[0] = b x c, cof[1] = c x a,
// cof[2] = a x b, and the determinant det = a . (b x c) (six times its
// signed volume). [a; b; c]^-1 = [cof[0] cof[1] cof[2]] / det.
CP_INLINE double tetCofactors(const double e[4][3], double cof[3][3])
{
  double a[3], b[3], c[3];
  for (int i = 0; i < 3; ++i)
  {
    a[i] = e[1][i] - e[0][i];
    b[i] = e[2][i] - e[0][i];
    c[i] = e[3][i] - e[0][i];
  }
  const double* edge[3] = {a, b, c};
  for (int k = 0; k < 3; ++k)
  {
    const double* u = edge[(k + 1) % 3];
    const double* w = edge[(k + 2) % 3];
    cof[k][0] = u[1] * w[2] - u[2] * w[1];
    cof[k][1] = u[2] * w[0] - u[0] * w[2];
    cof[k][2] = u[0] * w[1] - u[1] * w[0];
  }
  return a[0] * cof[0][0] + a[1] * cof[0][1] + a[2] * cof[0][2];
}

// The gradient of the linear interpolant of scalars s over a tetrahedron
// with vertices e, times its determinant det: g det = ds1 (b x c) + ds2
// (c x a) + ds3 (a x b), Cramer's rule for [a; b; c] g = (s1 - s0, s2 - s0,
// s3 - s0).
CP_INLINE void tetGradientTimesDet(const double e[4][3], const float s[4], double g[3], double& det)
{
  double cof[3][3];
  det = tetCofactors(e, cof);
  const double d1 = static_cast<double>(s[1]) - s[0], d2 = static_cast<double>(s[2]) - s[0],
               d3 = static_cast<double>(s[3]) - s[0];
  for (int i = 0; i < 3; ++i)
    g[i] = d1 * cof[0][i] + d2 * cof[1][i] + d3 * cof[2][i];
}

// The unit normal of a tetrahedron with eye-space vertices e and scalars s:
// minus the gradient of the linear interpolant, normalized; zero where the
// scalar is constant or the tetrahedron flat.
CP_INLINE void tetNormal(const double e[4][3], const float s[4], float n[3])
{
  double g[3], det;
  tetGradientTimesDet(e, s, g, det);
  for (int i = 0; i < 3; ++i)
    g[i] *= det < 0.0 ? -1.0 : 1.0; // the direction of g det / det
  const double len = sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
  const bool ok = det != 0.0 && len > 0.0 && len < INFINITY;
  for (int i = 0; i < 3; ++i)
    n[i] = ok ? static_cast<float>(-g[i] / len) : 0.0f;
}

// Cell gradients: the normal of tetrahedron tet of a mesh (tetNormal of its
// eye-space vertices); zero for a bad vertex index.
CP_INLINE void meshTetNormal(
  const Frame& f, const Vertex* vertices, int64_t numVertices, const Tetrahedron& tet, float n[3])
{
  n[0] = n[1] = n[2] = 0.0f;
  double e[4][3];
  float s[4];
  for (int k = 0; k < 4; ++k)
  {
    if (tet.v[k] < 0 || tet.v[k] >= numVertices)
      return;
    const Vertex v = vertices[tet.v[k]];
    toEye(f, v, e[k]);
    s[k] = v.s;
  }
  tetNormal(e, s, n);
}

// Where a record's normal comes from (Gradient): per id, or from the
// vertices' gradients at a point. Device-copyable; the arrays are the
// backend's.
struct NormalSource
{
  const float* cellNormals = nullptr; // Cell: 3 an id, eye space, unit
  // Smooth: 3 a vertex, mesh coordinates; with the mesh to find the point's
  // tetrahedron coordinates, and the pieces' parents.
  const float* vertexGradients = nullptr;
  const Vertex* vertices = nullptr;
  const Tetrahedron* tetrahedra = nullptr;
  int64_t numTetrahedra = 0;
  const uint32_t* pieceParent = nullptr;
  // Mesh-coordinate gradients to eye space: the inverse transpose of
  // dataToEye's 3 x 3 part, row-major.
  double toEye[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
};

// The unit normal of record id's tetrahedron (or piece) at eye point p
// (Smooth; Cell ignores p): minus the gradient, normalized, or zero.
CP_INLINE void recordNormal(
  const NormalSource& ns, const Frame& f, uint32_t id, const double p[3], float n[3])
{
  n[0] = n[1] = n[2] = 0.0f;
  if (ns.cellNormals)
  {
    for (int i = 0; i < 3; ++i)
      n[i] = ns.cellNormals[3 * static_cast<size_t>(id) + i];
    return;
  }
  if (!ns.vertexGradients)
    return;
  const uint32_t t =
    id < ns.numTetrahedra ? id : ns.pieceParent[id - static_cast<uint32_t>(ns.numTetrahedra)];
  const Tetrahedron tet = ns.tetrahedra[t];
  double e[4][3];
  for (int k = 0; k < 4; ++k)
    toEye(f, ns.vertices[tet.v[k]], e[k]);
  // p's barycentric coordinates: w_k = (p - e0) . cof[k - 1] / det.
  double cof[3][3];
  const double det = tetCofactors(e, cof);
  if (!(det != 0.0))
    return;
  double w[4];
  for (int k = 1; k < 4; ++k)
    w[k] = ((p[0] - e[0][0]) * cof[k - 1][0] + (p[1] - e[0][1]) * cof[k - 1][1] +
             (p[2] - e[0][2]) * cof[k - 1][2]) /
      det;
  w[0] = 1.0 - w[1] - w[2] - w[3];
  double gm[3] = {0.0, 0.0, 0.0};
  for (int k = 0; k < 4; ++k)
    for (int i = 0; i < 3; ++i)
      gm[i] += w[k] * ns.vertexGradients[3 * static_cast<size_t>(tet.v[k]) + i];
  double g[3], len = 0.0;
  for (int i = 0; i < 3; ++i)
  {
    g[i] = ns.toEye[3 * i] * gm[0] + ns.toEye[3 * i + 1] * gm[1] + ns.toEye[3 * i + 2] * gm[2];
    len += g[i] * g[i];
  }
  len = sqrt(len);
  if (len > 0.0 && len < INFINITY)
    for (int i = 0; i < 3; ++i)
      n[i] = static_cast<float>(-g[i] / len);
}

// The ray through a pixel centre, for the shading: v the unit vector
// towards the eye, and the eye-space point at a depth (o + depth d).
struct ShadeRay
{
  double v[3], o[3], d[3];
};

CP_INLINE ShadeRay shadeRay(const Frame& f, double px, double py)
{
  ShadeRay r;
  eyeRay(f, px, py, r.o, r.d);
  const double len = sqrt(r.d[0] * r.d[0] + r.d[1] * r.d[1] + r.d[2] * r.d[2]);
  for (int i = 0; i < 3; ++i)
    r.v[i] = len > 0.0 ? -r.d[i] / len : (i == 2 ? 1.0 : 0.0);
  return r;
}

// The shading terms at eye point p on the ray, where the normal is n.
CP_INLINE ShadeTerms shadeTerms(
  const ShadeParams& sp, const ShadeRay& ray, const float n[3], const double p[3])
{
  ShadeTerms t;
  for (int i = 0; i < 3; ++i)
    t.a[i] = sp.ambient, t.s[i] = 0.0f;
  if (n[0] == 0.0f && n[1] == 0.0f && n[2] == 0.0f)
    return t;
  for (int k = 0; k < sp.numLights; ++k)
  {
    const ShadeParams::LightTerms& L = sp.light[k];
    double l[3], att = 1.0;
    if (L.positional)
    {
      double d2 = 0.0;
      for (int i = 0; i < 3; ++i)
      {
        l[i] = L.position[i] - p[i];
        d2 += l[i] * l[i];
      }
      const double d = sqrt(d2);
      if (!(d > 0.0))
        continue;
      for (int i = 0; i < 3; ++i)
        l[i] /= d;
      const double q = L.attenuation[0] + L.attenuation[1] * d + L.attenuation[2] * d2;
      att = q > 0.0 ? 1.0 / q : 0.0;
      if (L.cosCone > -1.5f)
      {
        // The light's axis against the direction from it to the point.
        const double c = -(l[0] * L.direction[0] + l[1] * L.direction[1] + l[2] * L.direction[2]);
        att = c >= L.cosCone ? att * pow(c, static_cast<double>(L.exponent)) : 0.0;
      }
    }
    else
      for (int i = 0; i < 3; ++i)
        l[i] = L.direction[i];
    if (!(att > 0.0))
      continue;
    double h[3], hl = 0.0;
    for (int i = 0; i < 3; ++i)
    {
      h[i] = l[i] + ray.v[i];
      hl += h[i] * h[i];
    }
    hl = sqrt(hl);
    double nl = n[0] * l[0] + n[1] * l[1] + n[2] * l[2];
    double nh = hl > 0.0 ? (n[0] * h[0] + n[1] * h[1] + n[2] * h[2]) / hl : 0.0;
    if (sp.twoSided)
      nl = fabs(nl), nh = fabs(nh);
    const double diffuse = nl > 0.0 ? att * nl : 0.0;
    const double specular = nh > 0.0 ? att * pow(nh, static_cast<double>(sp.specularPower)) : 0.0;
    for (int i = 0; i < 3; ++i)
    {
      t.a[i] += static_cast<float>(diffuse * L.diffuse[i]);
      t.s[i] += static_cast<float>(specular * L.specular[i]);
    }
  }
  return t;
}

// A premultiplied contribution c (alpha c.a) shaded: c x A + S c.a.
CP_INLINE Rgba shadeContribution(const ShadeTerms& t, const Rgba& c)
{
  return Rgba{
    c.r * t.a[0] + t.s[0] * c.a, c.g * t.a[1] + t.s[1] * c.a, c.b * t.a[2] + t.s[2] * c.a, c.a};
}

} // namespace cellproj
