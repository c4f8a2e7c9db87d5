// SPDX-License-Identifier: BSD-3-Clause
#include "vtkCellProjectionView.h"

#include "vtkCamera.h"
#include "vtkMatrix4x4.h"
#include "vtkNew.h"
#include "vtkPlane.h"
#include "vtkPlaneCollection.h"
#include "vtkRenderer.h"
#include "vtkVolume.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace vtkCellProjection
{

void MakeView(vtkRenderer* ren, vtkVolume* vol, int width, int height, cellproj::View& view)
{
  vtkCamera* cam = ren->GetActiveCamera();
  const double aspect = ren->GetTiledAspectRatio();
  vtkNew<vtkMatrix4x4> dataToEye;
  vtkMatrix4x4::Multiply4x4(cam->GetViewTransformMatrix(), vol->GetMatrix(), dataToEye);
  vtkMatrix4x4* proj = cam->GetProjectionTransformMatrix(aspect, -1, 1);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
    {
      view.dataToEye[4 * r + c] = dataToEye->GetElement(r, c);
      view.eyeToClip[4 * r + c] = proj->GetElement(r, c);
    }
  view.width = width;
  view.height = height;
  view.projection = cam->GetParallelProjection() ? cellproj::Projection::Parallel
                                                 : cellproj::Projection::Perspective;
  view.nearDepth = cam->GetClippingRange()[0];
  view.maxDepth = nullptr;
  view.numClipPlanes = 0;
}

int SetClippingPlanes(vtkRenderer* ren, vtkPlaneCollection* planes, cellproj::View& view)
{
  view.numClipPlanes = 0;
  const int given = planes ? planes->GetNumberOfItems() : 0;
  if (given == 0)
    return 0;
  // A world plane as a row vector (n, -n.o), times eye-to-world, is the same
  // plane in eye coordinates.
  vtkNew<vtkMatrix4x4> eyeToWorld;
  vtkMatrix4x4::Invert(ren->GetActiveCamera()->GetViewTransformMatrix(), eyeToWorld);
  for (int i = 0; i < given && view.numClipPlanes < cellproj::MaxClipPlanes; ++i)
  {
    vtkPlane* plane = planes->GetItem(i);
    if (!plane)
      continue;
    const double* n = plane->GetNormal();
    const double* o = plane->GetOrigin();
    const double w[4] = {n[0], n[1], n[2], -(n[0] * o[0] + n[1] * o[1] + n[2] * o[2])};
    double e[4] = {0, 0, 0, 0};
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r)
        e[c] += w[r] * eyeToWorld->GetElement(r, c);
    if (!(std::isfinite(e[0]) && std::isfinite(e[1]) && std::isfinite(e[2]) &&
          std::isfinite(e[3])) ||
      (e[0] == 0 && e[1] == 0 && e[2] == 0))
      continue; // no plane (a zero or non-finite normal): it cuts nothing
    std::copy_n(e, 4, view.clipPlanes[view.numClipPlanes++]);
  }
  return given;
}

void DepthFromZBuffer(
  const cellproj::View& view, const float* zbuffer, int zw, int zh, std::vector<float>& depth)
{
  // VTK's projections keep depth independent of x and y: clip z and w come
  // from the eye z alone, so ndc z maps back to one eye depth.
  const double* p = view.eyeToClip;
  depth.resize(static_cast<size_t>(view.width) * view.height);
  for (int j = 0; j < view.height; ++j)
  {
    const int zj = std::min(zh - 1, static_cast<int>((j + 0.5) * zh / view.height));
    for (int i = 0; i < view.width; ++i)
    {
      const int zi = std::min(zw - 1, static_cast<int>((i + 0.5) * zw / view.width));
      const double zwin = zbuffer[static_cast<size_t>(zj) * zw + zi];
      float d = std::numeric_limits<float>::infinity();
      if (zwin < 1.0)
      {
        const double ndc = 2.0 * zwin - 1.0;
        const double ze = (p[11] - ndc * p[15]) / (ndc * p[14] - p[10]);
        d = static_cast<float>(-ze);
      }
      depth[static_cast<size_t>(j) * view.width + i] = d;
    }
  }
}

} // namespace vtkCellProjection
