// SPDX-License-Identifier: BSD-3-Clause
// One GPU per MPI rank: the selection rule (local rank modulo the visible
// devices, overridable), and the mapper's use of it: with a device the rank's
// frame runs there; without one (CPU-only ranks) the frame falls back to
// OpenMP and no device is reported.
#include "CellProjectionTestUtilities.h"
#include "vtkCellProjectionDevice.h"

#include "vtkCellProjectionMapper.h"
#include "vtkDataSetTriangleFilter.h"
#include "vtkRTAnalyticSource.h"

#include <cstdlib>
#include <iostream>
#include <string>

int TestCellProjectionDevices(int, char*[])
{
  int failures = 0;
  auto check = [&failures](bool ok, const std::string& what) {
    std::cout << (ok ? "ok: " : "FAILED: ") << what << "\n";
    failures += !ok;
  };
  using vtkCellProjection::SelectDevice;
  check(SelectDevice(-1, 0, 4) == 0 && SelectDevice(-1, 3, 4) == 3 && SelectDevice(-1, 5, 4) == 1,
    "rank r takes device r mod 4");
  check(SelectDevice(-1, 1, 1) == 0, "two ranks on one GPU share it (as they must)");
  check(
    SelectDevice(2, 0, 4) == 2 && SelectDevice(9, 0, 4) == 3, "a requested device wins, clamped");
  check(SelectDevice(-1, 3, 0) == -1 && SelectDevice(1, 0, 0) == -1, "no device: none selected");
  // Eight ranks over eight GPUs use each once.
  int used[8] = {0};
  for (int r = 0; r < 8; ++r)
    ++used[SelectDevice(-1, r, 8)];
  bool once = true;
  for (int u : used)
    once = once && u == 1;
  check(once, "8 ranks, 8 GPUs: no device shared by accident");

  setenv("OMPI_COMM_WORLD_LOCAL_RANK", "3", 1);
  check(vtkCellProjection::LocalRank() == 3, "local rank read from Open MPI's environment");

  // The mapper in this process, as rank 3 of a run.
  vtkNew<vtkRTAnalyticSource> src;
  src->SetWholeExtent(-6, 6, -6, 6, -6, 6);
  vtkNew<vtkDataSetTriangleFilter> tet;
  tet->SetInputConnection(src->GetOutputPort());
  vtkNew<vtkCellProjectionMapper> mapper;
  mapper->SetInputConnection(tet->GetOutputPort());
  mapper->SetBackendToCUDA();
  CellProjectionTest::VolumeScene scene(
    mapper, 96, {{37, 0.2, 0.3, 0.8, 0.0}, {277, 0.9, 0.3, 0.1, 0.4}});
  vtkRenderWindow* win = scene.win;
  win->Render();
  const std::string used0 = mapper->GetLastBackendUsed();
  std::cout << "backend " << used0 << ", device " << mapper->GetCUDADeviceUsed() << "\n";
  const unsigned char black[3] = {0, 0, 0};
  check(CellProjectionTest::CountNonBackground(CellProjectionTest::Grab(win), black) > 500,
    "the frame is rendered");
  if (used0 == "CUDA")
    check(mapper->GetCUDADeviceUsed() >= 0, "a CUDA frame names its device");
  else
    check(
      mapper->GetCUDADeviceUsed() == -1 && used0 == "OpenMP", "CPU-only rank: OpenMP, no device");
  return failures ? EXIT_FAILURE : EXIT_SUCCESS;
}
