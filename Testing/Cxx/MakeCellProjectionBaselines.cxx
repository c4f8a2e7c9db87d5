// SPDX-License-Identifier: BSD-3-Clause
// Renders every CellProjectionScenes scene with
// vtkUnstructuredGridVolumeRayCastMapper and writes the baselines
// TestCellProjection<Scene>.png into the directory given as argument.
// Run through scripts/make_baselines.sh.
//
// The integrator is vtkUnstructuredGridLinearRayIntegrator (point scalars):
// the default pre-integration table differs visibly from the exact integral;
// for cell scalars, vtkUnstructuredGridHomogeneousRayIntegrator, which is
// exact for constant scalars. Scenes the ray-cast mapper cannot render (a
// camera inside the mesh) get the independent reference renderer's image.
#include "CellProjectionReferenceBaseline.h"
#include "CellProjectionScenes.h"

#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPNGWriter.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkUnstructuredGridHomogeneousRayIntegrator.h"
#include "vtkUnstructuredGridLinearRayIntegrator.h"
#include "vtkUnstructuredGridVolumeRayCastMapper.h"
#include "vtkWindowToImageFilter.h"

#include <iostream>
#include <string>

int MakeCellProjectionBaselines(int argc, char* argv[])
{
  if (argc < 2)
  {
    std::cerr << "usage: MakeCellProjectionBaselines <output directory> [scene...]\n";
    return 1;
  }
  const std::string dir = argv[1];
  for (const auto& scene : CellProjectionScenes::All())
  {
    bool wanted = argc == 2;
    for (int i = 2; i < argc; ++i)
      wanted = wanted || scene.name == std::string(argv[i]);
    if (!wanted)
      continue;
    vtkNew<vtkRenderWindow> win;
    vtkNew<vtkRenderer> ren;
    CellProjectionScenes::MakeWindow(win, ren);
    vtkNew<vtkUnstructuredGridVolumeRayCastMapper> mapper;
    if (scene.cellScalars)
    {
      vtkNew<vtkUnstructuredGridHomogeneousRayIntegrator> integrator;
      mapper->SetRayIntegrator(integrator);
    }
    else
    {
      vtkNew<vtkUnstructuredGridLinearRayIntegrator> integrator;
      mapper->SetRayIntegrator(integrator);
    }
    mapper->AutoAdjustSampleDistancesOff();
    mapper->SetImageSampleDistance(1.0);
    vtkVolume* volume = CellProjectionScenes::Build(scene, ren, mapper);
    vtkNew<vtkPNGWriter> png;
    const std::string file = dir + "/TestCellProjection" + scene.name + ".png";
    png->SetFileName(file.c_str());
    if (scene.referenceBaseline)
    {
      int* size = win->GetSize();
      png->SetInputData(CellProjectionScenes::RenderReference(ren, volume, size[0], size[1]));
    }
    else
    {
      win->Render();
      vtkNew<vtkWindowToImageFilter> grab;
      grab->SetInput(win);
      grab->ReadFrontBufferOff();
      grab->Update();
      png->SetInputConnection(grab->GetOutputPort());
    }
    png->Write();
    std::cout << "wrote " << file << "\n";
  }
  return 0;
}
