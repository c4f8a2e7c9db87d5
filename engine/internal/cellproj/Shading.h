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

// The unit normal of a tetrahedron with eye-space vertices e and scalars s:
// minus the gradient of the linear interpolant, normalized; zero where the
// scalar is constant or the tetrahedron flat.
CP_INLINE void tetNormal(const double e[4][3], const float s[4], float n[3])
{
  double a[3], b[3], c[3];
  for (int i = 0; i < 3; ++i)
  {
    a[i] = e[1][i] - e[0][i];
    b[i] = e[2][i] - e[0][i];
    c[i] = e[3][i] - e[0][i];
  }
  // g solves [a; b; c] g = (s1 - s0, s2 - s0, s3 - s0): by Cramer's rule,
  // g det = ds1 (b x c) + ds2 (c x a) + ds3 (a x b).
  const double bc[3] = {
    b[1] * c[2] - b[2] * c[1], b[2] * c[0] - b[0] * c[2], b[0] * c[1] - b[1] * c[0]};
  const double ca[3] = {
    c[1] * a[2] - c[2] * a[1], c[2] * a[0] - c[0] * a[2], c[0] * a[1] - c[1] * a[0]};
  const double ab[3] = {
    a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  const double det = a[0] * bc[0] + a[1] * bc[1] + a[2] * bc[2];
  const double d1 = static_cast<double>(s[1]) - s[0], d2 = static_cast<double>(s[2]) - s[0],
               d3 = static_cast<double>(s[3]) - s[0];
  double g[3];
  for (int i = 0; i < 3; ++i)
    g[i] = (d1 * bc[i] + d2 * ca[i] + d3 * ab[i]) * (det < 0.0 ? -1.0 : 1.0);
  const double len = sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
  const bool ok = det != 0.0 && len > 0.0 && len < INFINITY;
  for (int i = 0; i < 3; ++i)
    n[i] = ok ? static_cast<float>(-g[i] / len) : 0.0f;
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

// The shading terms of a record of a tetrahedron with normal n whose
// segment's midpoint lies at eye depth `depth` on the ray.
CP_INLINE ShadeTerms shadeTerms(
  const ShadeParams& sp, const ShadeRay& ray, const float n[3], double depth)
{
  ShadeTerms t;
  for (int i = 0; i < 3; ++i)
    t.a[i] = sp.ambient, t.s[i] = 0.0f;
  if (n[0] == 0.0f && n[1] == 0.0f && n[2] == 0.0f)
    return t;
  double p[3] = {0.0, 0.0, 0.0};
  if (sp.positional)
    for (int i = 0; i < 3; ++i)
      p[i] = ray.o[i] + depth * ray.d[i];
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
