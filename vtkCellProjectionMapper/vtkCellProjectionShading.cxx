// SPDX-License-Identifier: BSD-3-Clause
#include "vtkCellProjectionShading.h"

#include "vtkCamera.h"
#include "vtkLight.h"
#include "vtkLightCollection.h"
#include "vtkMatrix4x4.h"
#include "vtkObject.h"
#include "vtkRenderer.h"
#include "vtkVolumeProperty.h"

#include <cmath>
#include <sstream>

namespace vtkCellProjection
{
namespace
{
// A vtkLight in the eye coordinates of `view` (world to eye). The
// transformed position and focal point are world coordinates for every
// light type: the renderer has moved headlights and camera lights with the
// camera before the volume renders.
cellproj::Light EyeLight(vtkLight* light, vtkMatrix4x4* view)
{
  cellproj::Light l;
  double p[3], f[3];
  light->GetTransformedPosition(p);
  light->GetTransformedFocalPoint(f);
  const double* m = view->GetData(); // row-major
  double pe[3], fe[3];
  for (int r = 0; r < 3; ++r)
  {
    pe[r] = m[4 * r] * p[0] + m[4 * r + 1] * p[1] + m[4 * r + 2] * p[2] + m[4 * r + 3];
    fe[r] = m[4 * r] * f[0] + m[4 * r + 1] * f[1] + m[4 * r + 2] * f[2] + m[4 * r + 3];
  }
  l.positional = light->GetPositional() != 0;
  for (int i = 0; i < 3; ++i)
  {
    // Directional: towards the light; positional: the way it shines.
    l.direction[i] = l.positional ? fe[i] - pe[i] : pe[i] - fe[i];
    l.position[i] = pe[i];
  }
  const double* a = light->GetAttenuationValues();
  for (int i = 0; i < 3; ++i)
    l.attenuation[i] = a[i];
  l.coneAngle = light->GetConeAngle();
  l.exponent = light->GetExponent();
  const double intensity = light->GetIntensity();
  const double* d = light->GetDiffuseColor();
  const double* s = light->GetSpecularColor();
  for (int i = 0; i < 3; ++i)
  {
    l.diffuse[i] = static_cast<float>(d[i] * intensity);
    l.specular[i] = static_cast<float>(s[i] * intensity);
  }
  return l;
}

bool Finite(const cellproj::Light& l)
{
  bool ok = std::isfinite(l.coneAngle) && std::isfinite(l.exponent);
  for (int i = 0; i < 3; ++i)
    ok = ok && std::isfinite(l.direction[i]) && std::isfinite(l.position[i]) &&
      std::isfinite(l.attenuation[i]) && std::isfinite(l.diffuse[i]) &&
      std::isfinite(l.specular[i]);
  return ok;
}
}

void SetShadingOptions(vtkObject* self, vtkRenderer* ren, vtkVolumeProperty* property,
  cellproj::RenderOptions& options, std::string& warned)
{
  cellproj::Shading& sh = options.shading;
  sh = cellproj::Shading();
  std::ostringstream why;
  sh.enabled = property && property->GetShade(0) != 0;
  if (sh.enabled)
  {
    auto value = [&why](double v, const char* name, double fallback) {
      if (std::isfinite(v))
        return static_cast<float>(v);
      why << name << " is not finite; using " << fallback << ". ";
      return static_cast<float>(fallback);
    };
    sh.ambient = value(property->GetAmbient(0), "Ambient", 0.1);
    sh.diffuse = value(property->GetDiffuse(0), "Diffuse", 0.7);
    sh.specular = value(property->GetSpecular(0), "Specular", 0.2);
    sh.specularPower = value(property->GetSpecularPower(0), "SpecularPower", 10.0);
    sh.twoSided = ren->GetTwoSidedLighting() != 0;
    vtkMatrix4x4* view = ren->GetActiveCamera()->GetViewTransformMatrix();
    vtkLightCollection* lights = ren->GetLights();
    vtkCollectionSimpleIterator it;
    lights->InitTraversal(it);
    int on = 0, bad = 0;
    while (vtkLight* light = lights->GetNextLight(it))
    {
      if (!light->GetSwitch())
        continue;
      ++on;
      const cellproj::Light l = EyeLight(light, view);
      if (!Finite(l))
        ++bad;
      else if (sh.lights.size() < static_cast<size_t>(cellproj::MaxLights))
        sh.lights.push_back(l);
    }
    if (on == 0)
      why << "Shading is on but the renderer has no light switched on: ambient only. ";
    if (bad)
      why << bad << " light(s) with a non-finite position, colour or attenuation left out. ";
    if (on - bad > cellproj::MaxLights)
      why << on << " lights are on; the first " << cellproj::MaxLights << " are used.";
  }
  if (why.str() != warned && !why.str().empty())
  {
    vtkWarningWithObjectMacro(self, << why.str());
  }
  warned = why.str();
}

}
