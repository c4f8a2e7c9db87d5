// SPDX-License-Identifier: BSD-3-Clause
#include "CellProjectionScenes.h"

#include "vtkActor.h"
#include "vtkCamera.h"
#include "vtkColorTransferFunction.h"
#include "vtkDataSetTriangleFilter.h"
#include "vtkImageMandelbrotSource.h"
#include "vtkNew.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPointDataToCellData.h"
#include "vtkPolyDataMapper.h"
#include "vtkProperty.h"
#include "vtkRTAnalyticSource.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkSmartPointer.h"
#include "vtkSphereSource.h"
#include "vtkThreshold.h"
#include "vtkUnstructuredGridVolumeMapper.h"
#include "vtkVolume.h"
#include "vtkVolumeProperty.h"

namespace CellProjectionScenes
{
namespace
{
struct Node
{
  double x, r, g, b, a;
};

vtkSmartPointer<vtkVolumeProperty> MakeProperty(const std::vector<Node>& nodes, double unit)
{
  vtkNew<vtkColorTransferFunction> ctf;
  vtkNew<vtkPiecewiseFunction> otf;
  for (const Node& n : nodes)
  {
    ctf->AddRGBPoint(n.x, n.r, n.g, n.b);
    otf->AddPoint(n.x, n.a);
  }
  auto p = vtkSmartPointer<vtkVolumeProperty>::New();
  p->SetColor(ctf);
  p->SetScalarOpacity(otf);
  p->SetScalarOpacityUnitDistance(unit);
  p->ShadeOff();
  p->SetInterpolationTypeToLinear();
  return p;
}

// Wavelet scalars run from about 37 to 277 at these extents.
const std::vector<Node> WaveletNodes = {{37, 0.23, 0.30, 0.75, 0.0}, {110, 0.35, 0.70, 0.90, 0.03},
  {160, 0.95, 0.90, 0.45, 0.08}, {210, 0.90, 0.45, 0.20, 0.15}, {277, 0.70, 0.02, 0.15, 0.35}};

vtkSmartPointer<vtkAlgorithm> Wavelet(int half)
{
  auto src = vtkSmartPointer<vtkRTAnalyticSource>::New();
  src->SetWholeExtent(-half, half, -half, half, -half, half);
  auto tet = vtkSmartPointer<vtkDataSetTriangleFilter>::New();
  tet->SetInputConnection(src->GetOutputPort());
  return tet;
}

void View(vtkRenderer* ren, double azimuth, double elevation, double zoom)
{
  ren->ResetCamera();
  vtkCamera* cam = ren->GetActiveCamera();
  cam->Azimuth(azimuth);
  cam->Elevation(elevation);
  cam->OrthogonalizeViewUp();
  cam->Zoom(zoom);
  ren->ResetCameraClippingRange();
}
} // namespace

const std::vector<Scene>& All()
{
  static const std::vector<Scene> scenes = {
    {"Wavelet", 10.0,
      "the ray-cast reference draws dark lines where rays graze shared faces and "
      "tabulates its integral; both stay below this threshold",
      false},
    {"Mandelbrot", 10.0, "as Wavelet; VTK's former ray-cast tests used this scene", false},
    {"ThresholdNonConvex", 10.0,
      "as Wavelet, plus silhouette pixels of the holes where the reference's "
      "corner-sampled image is shifted by up to a pixel",
      false},
    {"PerspectiveInside", 10.0,
      "camera inside the mesh. vtkUnstructuredGridVolumeRayCastMapper enters the mesh "
      "through boundary faces only and renders this view wrongly, so the baseline is the "
      "independent long-double reference renderer (engine/testing/Reference.h); the "
      "threshold covers 8-bit rounding",
      false, true},
    {"OpaqueSphere", 12.0,
      "both stop rays at the sphere's depth; the reference reads the z-buffer at pixel "
      "corners, so the sphere's rim differs by a pixel",
      false},
    {"CellScalars", 10.0,
      "constant scalars per tetrahedron; the reference uses its homogeneous integrator, "
      "exact for this case, so only grazing lines differ",
      true},
  };
  return scenes;
}

const Scene* Find(const std::string& name)
{
  for (const Scene& s : All())
    if (name == s.name)
      return &s;
  return nullptr;
}

void MakeWindow(vtkRenderWindow* win, vtkRenderer* ren)
{
  win->SetSize(300, 300);
  win->SetMultiSamples(0);
  win->AddRenderer(ren);
  ren->SetBackground(0.1, 0.1, 0.15);
}

vtkVolume* Build(const Scene& scene, vtkRenderer* ren, vtkUnstructuredGridVolumeMapper* mapper)
{
  const std::string name = scene.name;
  vtkNew<vtkVolume> volume;
  volume->SetMapper(mapper);
  ren->AddVolume(volume);
  if (name == "Wavelet")
  {
    mapper->SetInputConnection(Wavelet(10)->GetOutputPort());
    volume->SetProperty(MakeProperty(WaveletNodes, 1.0));
    View(ren, 30, 20, 1.3);
  }
  else if (name == "Mandelbrot")
  {
    vtkNew<vtkImageMandelbrotSource> src;
    src->SetWholeExtent(0, 24, 0, 24, 0, 24);
    src->SetOriginCX(-1.75, -1.25, 0.0, 0.0);
    src->SetSizeCX(2.5, 2.5, 2.0, 1.5);
    src->SetMaximumNumberOfIterations(60);
    vtkNew<vtkDataSetTriangleFilter> tet;
    tet->SetInputConnection(src->GetOutputPort());
    mapper->SetInputConnection(tet->GetOutputPort());
    volume->SetProperty(MakeProperty({{0, 0.0, 0.0, 0.2, 0.0}, {5, 0.2, 0.3, 0.9, 1.0},
                                       {15, 0.9, 0.8, 0.3, 3.0}, {60, 1.0, 0.2, 0.1, 8.0}},
      0.25));
    View(ren, 40, 25, 1.2);
  }
  else if (name == "ThresholdNonConvex")
  {
    vtkNew<vtkRTAnalyticSource> src;
    src->SetWholeExtent(-12, 12, -12, 12, -12, 12);
    vtkNew<vtkThreshold> th;
    th->SetInputConnection(src->GetOutputPort());
    th->SetInputArrayToProcess(0, 0, 0, 0, "RTData");
    th->SetLowerThreshold(140);
    th->SetUpperThreshold(400);
    th->SetThresholdFunction(vtkThreshold::THRESHOLD_BETWEEN);
    vtkNew<vtkDataSetTriangleFilter> tet;
    tet->SetInputConnection(th->GetOutputPort());
    mapper->SetInputConnection(tet->GetOutputPort());
    volume->SetProperty(MakeProperty(WaveletNodes, 1.0));
    View(ren, -35, 30, 1.3);
  }
  else if (name == "PerspectiveInside")
  {
    mapper->SetInputConnection(Wavelet(8)->GetOutputPort());
    volume->SetProperty(MakeProperty(WaveletNodes, 1.0));
    vtkCamera* cam = ren->GetActiveCamera();
    cam->SetPosition(2.3, 1.4, 3.1);
    cam->SetFocalPoint(-3.0, -1.0, -8.0);
    cam->SetViewUp(0, 1, 0);
    cam->SetViewAngle(60);
    ren->ResetCameraClippingRange();
  }
  else if (name == "OpaqueSphere")
  {
    mapper->SetInputConnection(Wavelet(10)->GetOutputPort());
    volume->SetProperty(MakeProperty(WaveletNodes, 1.0));
    vtkNew<vtkSphereSource> sphere;
    sphere->SetCenter(4, 2, 0);
    sphere->SetRadius(6);
    sphere->SetThetaResolution(48);
    sphere->SetPhiResolution(48);
    vtkNew<vtkPolyDataMapper> pm;
    pm->SetInputConnection(sphere->GetOutputPort());
    vtkNew<vtkActor> actor;
    actor->SetMapper(pm);
    actor->GetProperty()->SetColor(0.9, 0.9, 0.9);
    ren->AddActor(actor);
    View(ren, 30, 20, 1.3);
  }
  else if (name == "CellScalars")
  {
    vtkNew<vtkRTAnalyticSource> src;
    src->SetWholeExtent(-10, 10, -10, 10, -10, 10);
    vtkNew<vtkPointDataToCellData> p2c;
    p2c->SetInputConnection(src->GetOutputPort());
    vtkNew<vtkDataSetTriangleFilter> tet;
    tet->SetInputConnection(p2c->GetOutputPort());
    mapper->SetInputConnection(tet->GetOutputPort());
    mapper->SetScalarModeToUseCellData();
    volume->SetProperty(MakeProperty(WaveletNodes, 1.0));
    View(ren, 30, 20, 1.3);
  }
  return volume;
}

} // namespace CellProjectionScenes
