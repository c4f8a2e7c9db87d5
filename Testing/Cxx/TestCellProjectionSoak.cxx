// SPDX-License-Identifier: BSD-3-Clause
// A long session as an application has it: frames with the camera turning,
// the transfer functions and the scalar array changing, the input replaced
// by new grids, the window resized, hash blocks switched. The process's
// resident memory must stay flat: what one frame allocates, the next
// reuses or gives back.
//   TestCellProjectionSoak [frames]
#include "CellProjectionSceneTest.h"
#include "CellProjectionTestUtilities.h"

#include "vtkCamera.h"
#include "vtkCellProjectionMapper.h"
#include "vtkDataSetTriangleFilter.h"
#include "vtkFloatArray.h"
#include "vtkPointData.h"
#include "vtkRTAnalyticSource.h"
#include "vtkUnstructuredGrid.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <unistd.h>

namespace
{
// Resident set size in MiB (Linux: /proc/self/statm).
double ResidentMiB()
{
  long pages = 0, resident = 0;
  if (FILE* f = std::fopen("/proc/self/statm", "r"))
  {
    if (std::fscanf(f, "%ld %ld", &pages, &resident) != 2)
      resident = 0;
    std::fclose(f);
  }
  return static_cast<double>(resident) * sysconf(_SC_PAGESIZE) / (1 << 20);
}

// A tetrahedralized wavelet of half-extent e with a second array "t".
vtkSmartPointer<vtkUnstructuredGrid> Wavelet(int e)
{
  vtkNew<vtkRTAnalyticSource> src;
  src->SetWholeExtent(-e, e, -e, e, -e, e);
  vtkNew<vtkDataSetTriangleFilter> tet;
  tet->SetInputConnection(src->GetOutputPort());
  tet->Update();
  auto ug = vtkSmartPointer<vtkUnstructuredGrid>::New();
  ug->DeepCopy(tet->GetOutput());
  vtkNew<vtkFloatArray> t;
  t->SetName("t");
  t->SetNumberOfTuples(ug->GetNumberOfPoints());
  for (vtkIdType i = 0; i < ug->GetNumberOfPoints(); ++i)
    t->SetValue(i, static_cast<float>(ug->GetPoint(i)[0] * 10.0 + 150.0));
  ug->GetPointData()->AddArray(t);
  return ug;
}
} // namespace

int TestCellProjectionSoak(int argc, char* argv[])
{
  const int frames = argc > 1 ? std::atoi(argv[1]) : 1000;
  vtkNew<vtkCellProjectionMapper> mapper;
  CellProjectionScenes::ApplyTestBackend(mapper);
  mapper->SetInputData(Wavelet(6));
  mapper->SetScalarModeToUsePointFieldData();
  mapper->SelectScalarArray("RTData");
  CellProjectionTest::VolumeScene scene(
    mapper, 96, {{37, 0.2, 0.3, 0.8, 0.0}, {160, 0.9, 0.9, 0.4, 0.1}, {277, 0.7, 0.0, 0.1, 0.4}});
  // Every combination of window size, grid, array, hash blocks and opacity
  // node comes round within 600 frames; after those, memory must not grow.
  const int warmup = frames * 3 / 5;
  double settled = 0, peakLater = 0;
  for (int f = 0; f < frames; ++f)
  {
    vtkCamera* cam = scene.ren->GetActiveCamera();
    cam->Azimuth(7.0);
    cam->Elevation(f % 2 ? 3.0 : -3.0);
    cam->OrthogonalizeViewUp();
    if (f % 10 == 0)
      scene.otf->AddPoint(100 + f % 120, 0.02 + 0.001 * (f % 50));
    if (f % 10 == 5)
      scene.otf->RemovePoint(100 + (f - 5) % 120);
    if (f % 25 == 0)
      mapper->SelectScalarArray(f % 50 ? "t" : "RTData");
    if (f % 50 == 0)
      mapper->SetInputData(Wavelet(4 + (f / 50) % 4));
    if (f % 100 == 0)
      scene.win->SetSize(64 + (f / 100) % 3 * 32, 64 + (f / 100) % 2 * 48);
    if (f % 30 == 0)
      mapper->SetNumberOfHashBlocks((f / 30) % 2 ? 4 : 0);
    scene.ren->ResetCameraClippingRange();
    scene.win->Render();
    const double rss = ResidentMiB();
    if (f == warmup)
      settled = rss;
    if (f > warmup)
      peakLater = std::max(peakLater, rss);
    if (f % 200 == 0)
      std::cout << "frame " << f << ": resident " << rss << " MiB, records "
                << mapper->GetNumberOfIntersectionRecords() << "\n";
  }
  // Allocators keep a little back; a leak of even one small image a frame
  // (64 x 64 floats: 64 KiB) would pass 2 MiB within 32 frames.
  const double growth = peakLater - settled;
  std::cout << frames << " frames: resident " << settled << " MiB after " << warmup << ", at most "
            << peakLater << " MiB after (growth " << growth << " MiB)\n";
  const bool ok = settled > 0 && growth < 2.0 && mapper->GetNumberOfIntersectionRecords() > 0;
  std::cout << (ok ? "PASSED" : "FAILED") << "\n";
  return ok ? EXIT_SUCCESS : EXIT_FAILURE;
}
