// SPDX-License-Identifier: BSD-3-Clause
// "No cracks, no double counting": a tetrahedralized box of constant scalars
// seen along its axes with parallel rays through pixel centres that lie
// exactly on vertices, edges and faces. Every pixel inside the box must have
// the same colour. The ray-cast mapper draws dark lines here; its count of
// off pixels is printed for comparison, not asserted.
#include "CellProjectionSceneTest.h"
#include "CellProjectionTestUtilities.h"

#include "vtkCamera.h"
#include "vtkCellProjectionMapper.h"
#include "vtkDataSetTriangleFilter.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkPointData.h"
#include "vtkRenderer.h"
#include "vtkUnstructuredGridLinearRayIntegrator.h"
#include "vtkUnstructuredGridVolumeRayCastMapper.h"

#include <iostream>

namespace
{
// Pixels inside the box (2 pixels in from its silhouette) that differ from the
// centre pixel by more than one level.
int OffPixels(vtkUnstructuredGridVolumeMapper* mapper, const double direction[3])
{
  vtkNew<vtkImageData> box;
  box->SetDimensions(9, 9, 9);
  vtkNew<vtkFloatArray> s;
  s->SetName("s");
  s->SetNumberOfValues(9 * 9 * 9);
  s->Fill(1.0f);
  box->GetPointData()->SetScalars(s);
  vtkNew<vtkDataSetTriangleFilter> tet;
  tet->SetInputData(box);
  mapper->SetInputConnection(tet->GetOutputPort());

  CellProjectionTest::VolumeScene scene(
    mapper, 300, {{0.0, 1.0, 0.6, 0.3, 0.08}, {2.0, 1.0, 0.6, 0.3, 0.08}});
  vtkRenderWindow* win = scene.win;
  vtkRenderer* ren = scene.ren;
  ren->SetBackground(0, 0, 0);
  // 0.05 units a pixel, focal point half a pixel off the box centre: vertices
  // (at integer coordinates) fall on pixel centres.
  vtkCamera* cam = ren->GetActiveCamera();
  cam->ParallelProjectionOn();
  cam->SetParallelScale(7.5);
  const double f[3] = {4.025, 4.025, 4.025};
  cam->SetFocalPoint(f);
  cam->SetPosition(f[0] + 30 * direction[0], f[1] + 30 * direction[1], f[2] + 30 * direction[2]);
  cam->SetViewUp(0, 1, 0);
  ren->ResetCameraClippingRange();
  win->Render();
  auto img = CellProjectionTest::Grab(win);
  // The box spans pixels 69 .. 229 on both axes (vertex k at pixel 69 + 20 k).
  const unsigned char* c = CellProjectionTest::Pixel(img, 150, 150);
  int off = 0;
  for (int j = 71; j <= 227; ++j)
    for (int i = 71; i <= 227; ++i)
    {
      const unsigned char* p = CellProjectionTest::Pixel(img, i, j);
      off += std::abs(p[0] - c[0]) > 1 || std::abs(p[1] - c[1]) > 1 || std::abs(p[2] - c[2]) > 1;
    }
  std::cout << "  centre pixel " << int(c[0]) << "," << int(c[1]) << "," << int(c[2]) << "\n";
  return c[0] > 20 ? off : -1;
}
} // namespace

int TestCellProjectionNoCracks(int, char*[])
{
  int failures = 0;
  const double directions[2][3] = {{0, 0, 1}, {1, 0, 0}};
  for (const auto& d : directions)
  {
    vtkNew<vtkCellProjectionMapper> mapper;
    CellProjectionScenes::ApplyTestBackend(mapper);
    const int off = OffPixels(mapper, d);
    std::cout << "vtkCellProjectionMapper, view (" << d[0] << "," << d[1] << "," << d[2]
              << "): " << off << " off pixels inside the box\n";
    failures += off != 0;
    failures += !CellProjectionScenes::UsedTestBackend(mapper);

    vtkNew<vtkUnstructuredGridVolumeRayCastMapper> rc;
    vtkNew<vtkUnstructuredGridLinearRayIntegrator> integrator;
    rc->SetRayIntegrator(integrator);
    std::cout << "vtkUnstructuredGridVolumeRayCastMapper, same view: " << OffPixels(rc, d)
              << " off pixels (its grazing-ray artifacts)\n";
  }
  return failures ? EXIT_FAILURE : EXIT_SUCCESS;
}
