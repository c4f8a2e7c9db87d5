// SPDX-License-Identifier: BSD-3-Clause
// Pixel-exact display: at ImageSampleDistance 1 each pixel shows the
// engine's sample at its own centre, and nothing else.
//  1. A tetrahedralized box whose faces fall between pixel centres (parallel
//     view, one world unit a pixel) lights exactly the pixels whose centres
//     project inside it: no halo, no stretch (the display helper drew it one
//     pixel wider on every side, at about half the colour).
//     At ImageSampleDistance 2 the half-size image is filtered up by the
//     display helper instead (as the ray-cast mapper shows it): the box's
//     silhouette then holds colours between its own and the background's.
//  2. The window's pixels equal the engine's float image converted to bytes,
//     blended over what was drawn before the volume, within one level
//     everywhere: over the background, and over an opaque sphere.
// Argument "offscreen" renders into an offscreen window, else on screen.
#include "CellProjectionSceneTest.h"
#include "CellProjectionTestUtilities.h"

#include "vtkActor.h"
#include "vtkCamera.h"
#include "vtkCellProjectionMapper.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkPointData.h"
#include "vtkPolyDataMapper.h"
#include "vtkRTAnalyticSource.h"
#include "vtkRenderer.h"
#include "vtkSphereSource.h"

#include <cmath>
#include <cstring>
#include <iostream>
#include <set>

namespace
{
// A 64-pixel window on a box whose faces fall between pixel centres; returns
// the window's pixels.
vtkSmartPointer<vtkImageData> RenderBox(bool offscreen, float sampleDistance)
{
  // x and y from -10.2 to 10.3 in a 64-pixel window 64 units high: pixel i's
  // centre is at -32 + i + 0.5, so pixels 22 .. 41 lie inside on each axis.
  vtkNew<vtkImageData> box;
  box->SetDimensions(5, 5, 5);
  box->SetOrigin(-10.2, -10.2, -10.0);
  box->SetSpacing(20.5 / 4, 20.5 / 4, 5.0);
  vtkNew<vtkFloatArray> s;
  s->SetName("s");
  s->SetNumberOfValues(125);
  s->Fill(1.0f);
  box->GetPointData()->SetScalars(s);
  vtkNew<vtkCellProjectionMapper> mapper;
  CellProjectionScenes::ApplyTestBackend(mapper);
  mapper->SetInputData(CellProjectionTest::Tetrahedralize(box));
  mapper->SetImageSampleDistance(sampleDistance);
  CellProjectionTest::VolumeScene scene(
    mapper, 64, {{0.0, 1.0, 0.6, 0.3, 0.5}, {2.0, 1.0, 0.6, 0.3, 0.5}});
  scene.win->SetOffScreenRendering(offscreen);
  scene.ren->SetBackground(0, 0, 0);
  vtkCamera* cam = scene.ren->GetActiveCamera();
  cam->ParallelProjectionOn();
  cam->SetParallelScale(32);
  cam->SetFocalPoint(0, 0, 0);
  cam->SetPosition(0, 0, 100);
  cam->SetViewUp(0, 1, 0);
  scene.ren->ResetCameraClippingRange();
  scene.win->Render();
  return CellProjectionTest::Grab(scene.win);
}

bool BoxCoversExactlyItsPixels(bool offscreen)
{
  auto img = RenderBox(offscreen, 1.0f);
  int wrong = 0, lit = 0;
  for (int j = 0; j < 64; ++j)
    for (int i = 0; i < 64; ++i)
    {
      const unsigned char* p = CellProjectionTest::Pixel(img, i, j);
      const bool on = p[0] + p[1] + p[2] > 0;
      const bool inside = i >= 22 && i <= 41 && j >= 22 && j <= 41;
      lit += on;
      wrong += on != inside;
    }
  std::cout << "box: " << lit << " pixels lit, 400 expected, " << wrong << " wrong\n";
  return wrong == 0;
}

bool HalfSizeImageIsFiltered(bool offscreen)
{
  auto img = RenderBox(offscreen, 2.0f);
  std::set<int> reds;
  for (int j = 0; j < 64; ++j)
    for (int i = 0; i < 64; ++i)
      reds.insert(CellProjectionTest::Pixel(img, i, j)[0]);
  std::cout << "ImageSampleDistance 2: " << reds.size()
            << " red levels (more than background and box: filtered)\n";
  return reds.size() > 2;
}

// Largest difference, in levels, between the window and the engine's image
// blended over `under` (the same window without the volume).
int WindowVersusEngine(vtkCellProjectionMapper* mapper, vtkImageData* window, vtkImageData* under)
{
  vtkImageData* engine = mapper->GetImage();
  int dims[3];
  engine->GetDimensions(dims);
  auto* rgba = vtkFloatArray::SafeDownCast(engine->GetPointData()->GetScalars());
  int worst = 0;
  for (int j = 0; j < dims[1]; ++j)
    for (int i = 0; i < dims[0]; ++i)
    {
      const float* e = rgba->GetPointer(4 * (static_cast<vtkIdType>(j) * dims[0] + i));
      const unsigned char* w = CellProjectionTest::Pixel(window, i, j);
      const unsigned char* u = CellProjectionTest::Pixel(under, i, j);
      for (int k = 0; k < 3; ++k)
      {
        const double expected = 255.0 * e[k] + (1.0 - e[3]) * u[k];
        worst = std::max(worst, static_cast<int>(std::lround(std::abs(w[k] - expected))));
      }
    }
  return worst;
}

bool WindowIsTheEngineImage(bool offscreen, bool geometry)
{
  vtkNew<vtkRTAnalyticSource> wavelet;
  wavelet->SetWholeExtent(-8, 8, -8, 8, -8, 8);
  wavelet->Update();
  vtkNew<vtkCellProjectionMapper> mapper;
  CellProjectionScenes::ApplyTestBackend(mapper);
  mapper->SetInputData(CellProjectionTest::Tetrahedralize(wavelet->GetOutput()));
  CellProjectionTest::VolumeScene scene(
    mapper, 160, {{37, 0.2, 0.3, 1.0, 0.0}, {150, 0.9, 0.9, 0.3, 0.4}, {277, 1.0, 0.2, 0.1, 0.9}});
  scene.win->SetOffScreenRendering(offscreen);
  scene.ren->SetBackground(0.1, 0.2, 0.3);
  scene.prop->SetScalarOpacityUnitDistance(2.0);
  vtkNew<vtkSphereSource> sphere;
  sphere->SetRadius(4);
  sphere->SetThetaResolution(32);
  sphere->SetPhiResolution(32);
  vtkNew<vtkPolyDataMapper> sphereMapper;
  sphereMapper->SetInputConnection(sphere->GetOutputPort());
  vtkNew<vtkActor> actor;
  actor->SetMapper(sphereMapper);
  if (geometry)
    scene.ren->AddActor(actor);
  scene.ren->ResetCamera();
  scene.ren->GetActiveCamera()->Azimuth(30);
  scene.ren->GetActiveCamera()->Elevation(20);
  scene.ren->ResetCameraClippingRange();
  scene.win->Render();
  auto window = CellProjectionTest::Grab(scene.win);
  scene.vol->VisibilityOff();
  scene.win->Render();
  auto under = CellProjectionTest::Grab(scene.win);
  const int worst = WindowVersusEngine(mapper, window, under);
  std::cout << (geometry ? "with" : "without") << " opaque geometry: window - engine image, "
            << "largest difference " << worst << " level(s)\n";
  return worst <= 1;
}
} // namespace

int TestCellProjectionPixelExact(int argc, char* argv[])
{
  bool offscreen = false;
  for (int i = 1; i < argc; ++i)
    offscreen = offscreen || std::strcmp(argv[i], "offscreen") == 0;
  std::cout << (offscreen ? "offscreen" : "on screen") << "\n";
  bool ok = BoxCoversExactlyItsPixels(offscreen);
  ok = HalfSizeImageIsFiltered(offscreen) && ok;
  ok = WindowIsTheEngineImage(offscreen, false) && ok;
  ok = WindowIsTheEngineImage(offscreen, true) && ok;
  std::cout << (ok ? "PASSED" : "FAILED") << "\n";
  return ok ? EXIT_SUCCESS : EXIT_FAILURE;
}
