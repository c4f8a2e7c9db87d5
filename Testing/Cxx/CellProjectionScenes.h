// SPDX-License-Identifier: BSD-3-Clause
// The regression-test scenes, built the same way for vtkCellProjectionMapper
// (the tests) and vtkUnstructuredGridVolumeRayCastMapper (the baselines, see
// MakeCellProjectionBaselines.cxx and scripts/make_baselines.sh).
//
// Every transfer function puts its opacity nodes at the scalars of colour
// nodes: vtkUnstructuredGridLinearRayIntegrator keeps only the first opacity
// node that is not also a colour node, so only such functions make the
// ray-cast mapper a fair reference (doc/vtk-peer-mappers.md).
#ifndef CellProjectionScenes_h
#define CellProjectionScenes_h

#include <string>
#include <vector>

class vtkRenderWindow;
class vtkRenderer;
class vtkUnstructuredGridVolumeMapper;
class vtkVolume;

namespace CellProjectionScenes
{
struct Scene
{
  const char* name; // the regression test is TestCellProjection<name>
  double threshold; // vtkRegressionTestImageThreshold for that test
  const char* why;  // why that threshold
  bool cellScalars;
  // The baseline comes from the reference renderer instead of the ray-cast
  // mapper (which cannot render this scene).
  bool referenceBaseline = false;
};

const std::vector<Scene>& All();
const Scene* Find(const std::string& name);

// Fills ren with the scene's volume (using mapper) and props; sets the camera.
vtkVolume* Build(const Scene& scene, vtkRenderer* ren, vtkUnstructuredGridVolumeMapper* mapper);

// A 300x300 off-screen window with one renderer.
void MakeWindow(vtkRenderWindow* win, vtkRenderer* ren);
}

#endif
