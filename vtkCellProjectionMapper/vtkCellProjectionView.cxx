// SPDX-License-Identifier: BSD-3-Clause
#include "vtkCellProjectionView.h"

#include "vtkCamera.h"
#include "vtkMatrix4x4.h"
#include "vtkNew.h"
#include "vtkRenderer.h"
#include "vtkVolume.h"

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
