// SPDX-License-Identifier: BSD-3-Clause
// The mapper as a VTK user drives it: properties, PrintSelf, transfer-function
// and array changes re-read, backends agree, the volume's matrix is honoured.
#include "CellProjectionTestUtilities.h"

#include "vtkArrayCalculator.h"
#include "vtkCallbackCommand.h"
#include "vtkCamera.h"
#include "vtkCellProjectionMapper.h"
#include "vtkColorTransferFunction.h"
#include "vtkDataSetTriangleFilter.h"
#include "vtkPiecewiseFunction.h"
#include "vtkRTAnalyticSource.h"
#include "vtkRenderer.h"
#include "vtkTransform.h"
#include "vtkTransformFilter.h"
#include "vtkVolume.h"
#include "vtkVolumeProperty.h"

#include <iostream>
#include <sstream>

#define CHECK(x)                                                                                   \
  do                                                                                               \
  {                                                                                                \
    if (!(x))                                                                                      \
    {                                                                                              \
      std::cerr << "FAILED: " #x " (line " << __LINE__ << ")\n";                                   \
      return EXIT_FAILURE;                                                                         \
    }                                                                                              \
  } while (0)

namespace
{
struct Scene
{
  vtkNew<vtkRenderWindow> win;
  vtkNew<vtkRenderer> ren;
  vtkNew<vtkCellProjectionMapper> mapper;
  vtkNew<vtkVolume> vol;
  vtkNew<vtkVolumeProperty> prop;
  vtkNew<vtkColorTransferFunction> ctf;
  vtkNew<vtkPiecewiseFunction> otf;

  explicit Scene(vtkAlgorithm* input)
  {
    win->SetSize(160, 160);
    win->SetMultiSamples(0);
    win->AddRenderer(ren);
    mapper->SetInputConnection(input->GetOutputPort());
    ctf->AddRGBPoint(37, 0.2, 0.3, 0.8);
    ctf->AddRGBPoint(160, 0.9, 0.9, 0.4);
    ctf->AddRGBPoint(277, 0.8, 0.1, 0.1);
    otf->AddPoint(37, 0.0);
    otf->AddPoint(160, 0.08);
    otf->AddPoint(277, 0.3);
    prop->SetColor(ctf);
    prop->SetScalarOpacity(otf);
    vol->SetMapper(mapper);
    vol->SetProperty(prop);
    ren->AddVolume(vol);
    ren->ResetCamera();
    ren->GetActiveCamera()->Azimuth(25);
    ren->GetActiveCamera()->Elevation(15);
    ren->ResetCameraClippingRange();
  }
  vtkSmartPointer<vtkImageData> Render()
  {
    win->Render();
    return CellProjectionTest::Grab(win);
  }
};
} // namespace

int TestCellProjectionProperties(int, char*[])
{
  vtkNew<vtkCellProjectionMapper> m;
  CHECK(m->GetBackend() == vtkCellProjectionMapper::BACKEND_AUTO);
  CHECK(m->GetIntegration() == vtkCellProjectionMapper::INTEGRATION_EXACT);
  m->SetBackendToSerial();
  CHECK(std::string(m->GetBackendAsString()) == "Serial");
  m->SetNumberOfSamples(0);
  CHECK(m->GetNumberOfSamples() == 1);
  std::ostringstream os;
  m->Print(os);
  CHECK(os.str().find("Backend: Serial") != std::string::npos);

  vtkNew<vtkRTAnalyticSource> src;
  src->SetWholeExtent(-8, 8, -8, 8, -8, 8);
  // A second array, so array selection can be switched.
  vtkNew<vtkArrayCalculator> calc;
  calc->SetInputConnection(src->GetOutputPort());
  calc->AddScalarArrayName("RTData");
  calc->SetFunction("330 - RTData");
  calc->SetResultArrayName("Flipped");
  vtkNew<vtkDataSetTriangleFilter> tet;
  tet->SetInputConnection(calc->GetOutputPort());

  Scene s(tet);
  int progress = 0;
  vtkNew<vtkCallbackCommand> onProgress;
  onProgress->SetClientData(&progress);
  onProgress->SetCallback(
    [](vtkObject*, unsigned long, void* cd, void*) { ++*static_cast<int*>(cd); });
  s.mapper->AddObserver(vtkCommand::ProgressEvent, onProgress);

  // vtkArrayCalculator made "Flipped" the active scalars: pick RTData by name.
  s.mapper->SetScalarModeToUsePointFieldData();
  s.mapper->SelectScalarArray("RTData");
  s.mapper->SetBackendToSerial();
  auto serial = s.Render();
  CHECK(std::string(s.mapper->GetLastBackendUsed()) == "Serial");
  CHECK(s.mapper->GetNumberOfTetrahedra() == 16 * 16 * 16 * 5);
  CHECK(s.mapper->GetNumberOfIntersectionRecords() > 0);
  CHECK(progress > 0);
  const unsigned char black[3] = {0, 0, 0};
  CHECK(CellProjectionTest::CountNonBackground(serial, black) > 2000);

  s.mapper->SetBackendToOpenMP();
  auto omp = s.Render();
  CHECK(CellProjectionTest::MaxDifference(serial, omp) == 0);

  // A changed opacity function is re-read.
  s.otf->AddPoint(160, 0.3);
  auto denser = s.Render();
  CHECK(CellProjectionTest::MaxDifference(serial, denser) > 20);
  s.otf->AddPoint(160, 0.08);
  CHECK(CellProjectionTest::MaxDifference(serial, s.Render()) == 0);

  // Another array is picked up.
  s.mapper->SelectScalarArray("Flipped");
  auto flipped = s.Render();
  CHECK(CellProjectionTest::MaxDifference(serial, flipped) > 20);
  s.mapper->SelectScalarArray("RTData");
  CHECK(CellProjectionTest::MaxDifference(serial, s.Render()) == 0);

  // Sampled integration converges to the exact one.
  s.mapper->SetIntegrationToSampled();
  s.mapper->SetNumberOfSamples(64);
  CHECK(CellProjectionTest::MaxDifference(serial, s.Render()) <= 3);
  s.mapper->SetIntegrationToExact();

  // Coarser image sample distance still renders the volume.
  s.mapper->AutoAdjustSampleDistancesOff();
  s.mapper->SetImageSampleDistance(2.0);
  CHECK(CellProjectionTest::CountNonBackground(s.Render(), black) > 2000);
  s.mapper->SetImageSampleDistance(1.0);

  // The volume's matrix: rotating and moving the volume equals transforming
  // the data (same camera).
  vtkNew<vtkTransform> xf;
  xf->Translate(1.5, -0.5, 0.25);
  xf->RotateWXYZ(30, 0.3, 1, 0.2);
  vtkNew<vtkTransformFilter> moved;
  moved->SetTransform(xf);
  moved->SetInputConnection(tet->GetOutputPort());
  Scene a(moved);
  Scene b(tet);
  b.vol->SetUserTransform(xf);
  b.ren->SetActiveCamera(a.ren->GetActiveCamera());
  auto ia = a.Render();
  auto ib = b.Render();
  const int d = CellProjectionTest::MaxDifference(ia, ib);
  std::cout << "volume matrix vs transformed data: max difference " << d << "\n";
  CHECK(d <= 2);
  return EXIT_SUCCESS;
}
