// SPDX-License-Identifier: BSD-3-Clause
// Clipping planes (vtkAbstractMapper::AddClippingPlane, in world
// coordinates, the side the normal points to kept): the clipped image equals
// that of the mesh cut by vtkTableBasedClipDataSet with the same planes.
// Both integrate the same linear scalar over the same part of each ray (the
// filter's cut points lie on the tetrahedra's edges, where the scalar is
// interpolated linearly, as along the rays), so they differ only by float
// rounding of the cut's positions: at most 2 levels in any channel.
// Also: more than 6 planes (a warning, the first 6 used), a plane that
// removes everything (an empty image, no error), and the volume's matrix.
#include "CellProjectionSceneTest.h"
#include "CellProjectionTestUtilities.h"

#include "vtkCamera.h"
#include "vtkCellProjectionMapper.h"
#include "vtkCommand.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPlane.h"
#include "vtkPlaneCollection.h"
#include "vtkRTAnalyticSource.h"
#include "vtkRenderer.h"
#include "vtkTableBasedClipDataSet.h"
#include "vtkTestErrorObserver.h"
#include "vtkTransform.h"
#include "vtkUnstructuredGrid.h"

#include <iostream>
#include <vector>

namespace
{
vtkSmartPointer<vtkPlane> Plane(double ox, double oy, double oz, double nx, double ny, double nz)
{
  auto p = vtkSmartPointer<vtkPlane>::New();
  p->SetOrigin(ox, oy, oz);
  p->SetNormal(nx, ny, nz);
  return p;
}

struct Frame
{
  vtkSmartPointer<vtkImageData> pixels;
  bool errors = false, warnings = false;
  std::string messages;
};

Frame Render(
  vtkDataSet* grid, const std::vector<vtkSmartPointer<vtkPlane>>& planes, bool rotated = false)
{
  vtkNew<vtkCellProjectionMapper> mapper;
  CellProjectionScenes::ApplyTestBackend(mapper);
  vtkNew<vtkTest::ErrorObserver> observer;
  mapper->AddObserver(vtkCommand::ErrorEvent, observer);
  mapper->AddObserver(vtkCommand::WarningEvent, observer);
  mapper->SetInputData(grid);
  for (const auto& p : planes)
    mapper->AddClippingPlane(p);
  CellProjectionTest::VolumeScene scene(
    mapper, 200, {{37, 0.2, 0.3, 1.0, 0.0}, {150, 0.9, 0.9, 0.3, 0.5}, {277, 1.0, 0.2, 0.1, 1.0}});
  scene.prop->SetScalarOpacityUnitDistance(3.0);
  if (rotated)
    scene.vol->RotateZ(30); // the planes stay in world coordinates
  vtkCamera* cam = scene.ren->GetActiveCamera();
  cam->SetFocalPoint(0, 0, 0);
  cam->SetPosition(20, 30, 45);
  cam->SetViewUp(0, 0, 1);
  // The whole wavelet's bounds, whatever part of it is drawn: the same view
  // for the clipped mesh and the cut one.
  const double bounds[6] = {-10, 10, -10, 10, -10, 10};
  scene.ren->ResetCamera(bounds);
  scene.win->Render();
  Frame f;
  f.pixels = CellProjectionTest::Grab(scene.win);
  f.errors = observer->GetError();
  f.warnings = observer->GetWarning();
  f.messages = observer->GetErrorMessage() + observer->GetWarningMessage();
  return f;
}
} // namespace

int TestCellProjectionClipPlanes(int, char*[])
{
  vtkNew<vtkRTAnalyticSource> wavelet;
  wavelet->SetWholeExtent(-10, 10, -10, 10, -10, 10);
  wavelet->Update();
  auto tets = CellProjectionTest::Tetrahedralize(wavelet->GetOutput());
  const unsigned char black[3] = {0, 0, 0};
  bool ok = true;

  const std::vector<std::vector<vtkSmartPointer<vtkPlane>>> cases = {
    {Plane(1.3, -0.7, 0.4, 0.6, 0.3, -0.74)},
    {Plane(0, 0, 3, 0, 0, -1), Plane(0, 0, -4, 0.1, 0, 1)},
    {Plane(6, 0, 0, -1, 0, 0), Plane(-5, 0, 0, 1, 0, 0), Plane(0, 7, 0, 0, -1, 0),
      Plane(0, -6, 0, 0, 1, 0), Plane(0, 0, 5, 0, 0, -1), Plane(0, 0, -8, 0, 0, 1)}};
  const int whole = CellProjectionTest::CountNonBackground(Render(tets, {}).pixels, black);
  for (const auto& planes : cases)
  {
    // The mesh cut by the same planes, one after the other.
    vtkSmartPointer<vtkUnstructuredGrid> cut = tets;
    for (const auto& p : planes)
    {
      vtkNew<vtkTableBasedClipDataSet> clip;
      clip->SetInputData(cut);
      clip->SetClipFunction(p);
      clip->Update();
      cut = CellProjectionTest::Tetrahedralize(clip->GetOutput());
    }
    const Frame clipped = Render(tets, planes);
    const Frame reference = Render(cut, {});
    const int diff = CellProjectionTest::MaxDifference(clipped.pixels, reference.pixels);
    const int lit = CellProjectionTest::CountNonBackground(clipped.pixels, black);
    std::cout << planes.size() << " plane(s): " << lit << " of " << whole
              << " pixels lit; against vtkTableBasedClipDataSet, largest difference " << diff
              << " level(s)\n";
    ok = ok && diff <= 2 && lit > 500 && lit < whole && !clipped.errors && !clipped.warnings;
  }

  // Seven planes: the seventh (which would remove everything) is ignored.
  auto seven = cases[2];
  seven.push_back(Plane(0, 0, -100, 0, 0, -1));
  const Frame six = Render(tets, cases[2]);
  const Frame more = Render(tets, seven);
  const int d7 = CellProjectionTest::MaxDifference(six.pixels, more.pixels);
  std::cout << "7 planes: " << more.messages << "difference to 6 planes " << d7 << "\n";
  ok = ok && more.warnings && more.messages.find("the first 6 are used") != std::string::npos &&
    d7 == 0;

  // A plane that removes everything: an empty image and no error.
  const Frame none = Render(tets, {Plane(0, 0, -100, 0, 0, -1)});
  const int left = CellProjectionTest::CountNonBackground(none.pixels, black);
  std::cout << "everything removed: " << left << " pixels lit, messages '" << none.messages
            << "'\n";
  ok = ok && left == 0 && !none.errors;

  // The volume rotated: planes stay in world coordinates, as the reference's.
  {
    vtkNew<vtkTableBasedClipDataSet> clip;
    vtkNew<vtkPlane> plane;
    plane->SetOrigin(1.3, -0.7, 0.4);
    plane->SetNormal(0.6, 0.3, -0.74);
    // The filter evaluates the plane at T x for a point x of the data; T is
    // the volume's matrix, which takes it to the world.
    vtkNew<vtkTransform> toData;
    toData->RotateZ(30);
    plane->SetTransform(toData);
    clip->SetInputData(tets);
    clip->SetClipFunction(plane);
    clip->Update();
    const Frame a = Render(tets, {Plane(1.3, -0.7, 0.4, 0.6, 0.3, -0.74)}, true);
    const Frame b = Render(CellProjectionTest::Tetrahedralize(clip->GetOutput()), {}, true);
    const int diff = CellProjectionTest::MaxDifference(a.pixels, b.pixels);
    std::cout << "rotated volume: largest difference " << diff << " level(s)\n";
    ok = ok && diff <= 2;
  }
  std::cout << (ok ? "PASSED" : "FAILED") << "\n";
  return ok ? EXIT_SUCCESS : EXIT_FAILURE;
}
