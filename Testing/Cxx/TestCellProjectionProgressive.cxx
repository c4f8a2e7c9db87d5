// SPDX-License-Identifier: BSD-3-Clause
// Progressive rendering as a VTK user sees it: ProgressEvent reports the
// fraction of hash blocks done and GetImage() shows the image so far; during
// interaction (a high desired update rate) only the blocks that fit the
// allocated time are rendered; the still render draws them all.
#include "CellProjectionSceneTest.h"
#include "CellProjectionTestUtilities.h"

#include "vtkCallbackCommand.h"
#include "vtkCamera.h"
#include "vtkCellProjectionMapper.h"
#include "vtkDataSetTriangleFilter.h"
#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkPointData.h"
#include "vtkNew.h"
#include "vtkRTAnalyticSource.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"

#include <iostream>
#include <vector>

namespace
{
struct Progress
{
  std::vector<double> fractions;
  int imageWidth = 0;
};

void OnProgress(vtkObject* caller, unsigned long, void* cd, void* data)
{
  auto* p = static_cast<Progress*>(cd);
  p->fractions.push_back(*static_cast<double*>(data));
  p->imageWidth = static_cast<vtkCellProjectionMapper*>(caller)->GetImage()->GetDimensions()[0];
}
} // namespace

int TestCellProjectionProgressive(int, char*[])
{
  vtkNew<vtkRTAnalyticSource> src;
  src->SetWholeExtent(-12, 12, -12, 12, -12, 12);
  vtkNew<vtkDataSetTriangleFilter> tet;
  tet->SetInputConnection(src->GetOutputPort());
  vtkNew<vtkCellProjectionMapper> mapper;
  CellProjectionScenes::ApplyTestBackend(mapper);
  mapper->SetInputConnection(tet->GetOutputPort());
  CellProjectionTest::VolumeScene scene(
    mapper, 256, {{37, 0.2, 0.3, 0.8, 0.0}, {277, 0.9, 0.3, 0.1, 0.2}});
  vtkRenderWindow* win = scene.win;
  vtkRenderer* ren = scene.ren;
  ren->GetActiveCamera()->Azimuth(20);

  int failures = 0;
  auto check = [&failures](bool ok, const char* what) {
    std::cout << (ok ? "ok: " : "FAILED: ") << what << "\n";
    failures += !ok;
  };

  // A still render with 16 blocks: progress after each, image available.
  mapper->SetNumberOfHashBlocks(16);
  Progress progress;
  vtkNew<vtkCallbackCommand> cb;
  cb->SetCallback(OnProgress);
  cb->SetClientData(&progress);
  mapper->AddObserver(vtkCommand::ProgressEvent, cb);
  win->SetDesiredUpdateRate(0.0001);
  win->Render();
  check(mapper->GetNumberOfBlocks() == 16 && mapper->GetNumberOfBlocksRendered() == 16,
    "still render draws all 16 blocks");
  // The pipeline's own update of the mapper adds 0 and 1 before the blocks.
  size_t next = 1;
  for (double f : progress.fractions)
  {
    std::cout << f << " ";
    next += (next <= 16 && f == next / 16.0);
  }
  std::cout << "\n";
  check(next == 17, "ProgressEvent reports 1/16, 2/16 .. 16/16 in order");
  check(CellProjectionScenes::UsedTestBackend(mapper), "drawn by the backend asked for");
  check(progress.imageWidth == 256, "GetImage() during ProgressEvent has the frame's size");
  const double full = mapper->GetLastRenderTime();

  // Interaction: allow a quarter of a full frame.
  win->SetDesiredUpdateRate(4.0 / full);
  ren->GetActiveCamera()->Azimuth(5);
  win->Render();
  const int partial = mapper->GetNumberOfBlocksRendered();
  std::cout << "full frame " << full << " s; interactive frame " << mapper->GetLastRenderTime()
            << " s with " << partial << " of 16 blocks\n";
  check(partial >= 1 && partial < 16, "interactive render draws only some blocks");

  // Still again: every block.
  win->SetDesiredUpdateRate(0.0001);
  win->Render();
  check(mapper->GetNumberOfBlocksRendered() == 16, "the still render after interaction is full");

  // One block: a GPU frame then sends only the display's bytes to the host,
  // and GetImage() fetches the floats from the device.
  mapper->SetNumberOfHashBlocks(1);
  mapper->SetProgressiveRendering(false);
  win->Render();
  vtkImageData* image = mapper->GetImage();
  vtkDataArray* rgba = image->GetPointData()->GetScalars();
  int lit = 0;
  bool inRange = rgba && rgba->GetNumberOfComponents() == 4;
  for (vtkIdType i = 0; inRange && i < rgba->GetNumberOfTuples(); ++i)
  {
    for (int c = 0; c < 4; ++c)
    {
      const double v = rgba->GetComponent(i, c);
      inRange = inRange && v >= 0.0 && v <= 1.0;
    }
    lit += rgba->GetComponent(i, 3) > 0.01;
  }
  check(image->GetDimensions()[0] == 256 && image->GetDimensions()[1] == 256 && inRange &&
      lit > 256 * 256 / 10,
    "GetImage() after the frame: the float RGBA of the whole image");
  return failures ? EXIT_FAILURE : EXIT_SUCCESS;
}
