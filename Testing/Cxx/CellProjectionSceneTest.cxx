// SPDX-License-Identifier: BSD-3-Clause
#include "CellProjectionSceneTest.h"
#include "CellProjectionScenes.h"

#include "vtkCellProjectionMapper.h"
#include "vtkNew.h"
#include "vtkRegressionTestImage.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"

#include <cstdlib>
#include <iostream>
#include <string>

namespace CellProjectionScenes
{

void ApplyTestBackend(vtkCellProjectionMapper* mapper)
{
  const char* env = std::getenv("CELLPROJ_TEST_BACKEND");
  const std::string b = env ? env : "Auto";
  if (b == "Serial")
    mapper->SetBackendToSerial();
  else if (b == "OpenMP")
    mapper->SetBackendToOpenMP();
  else if (b == "CUDA")
    mapper->SetBackendToCUDA();
  else
    mapper->SetBackendToAuto();
}

bool UsedTestBackend(vtkCellProjectionMapper* mapper)
{
  const char* env = std::getenv("CELLPROJ_TEST_BACKEND");
  const std::string want = env ? env : "Auto";
  const std::string used = mapper->GetLastBackendUsed() ? mapper->GetLastBackendUsed() : "";
  if (want == "Auto" || want == used)
    return true;
  std::cerr << "CELLPROJ_TEST_BACKEND=" << want << " but the frame was drawn by '" << used << "'\n";
  return false;
}

int RunTest(int argc, char* argv[], const char* name)
{
  const Scene* scene = Find(name);
  if (!scene)
  {
    std::cerr << "unknown scene " << name << "\n";
    return EXIT_FAILURE;
  }
  vtkNew<vtkRenderWindow> win;
  vtkNew<vtkRenderer> ren;
  MakeWindow(win, ren);
  vtkNew<vtkCellProjectionMapper> mapper;
  ApplyTestBackend(mapper);
  Build(*scene, ren, mapper);
  win->Render();
  std::cout << "Scene " << name << ": backend " << mapper->GetLastBackendUsed() << ", "
            << mapper->GetNumberOfTetrahedra() << " tetrahedra, "
            << mapper->GetNumberOfIntersectionRecords() << " records, "
            << mapper->GetLastRenderTime() << " s\n"
            << "Threshold " << scene->threshold << ": " << scene->why << "\n";
  const int result = vtkRegressionTestImageThreshold(win, scene->threshold);
  const bool backendOk = UsedTestBackend(mapper);
  return result == vtkRegressionTester::FAILED || !backendOk ? EXIT_FAILURE : EXIT_SUCCESS;
}

} // namespace CellProjectionScenes
