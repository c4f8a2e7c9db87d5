// SPDX-License-Identifier: BSD-3-Clause
// vtkCellProjectionMapper (the backends asked for) beside
// vtkUnstructuredGridVolumeRayCastMapper on the same machine, scene, image
// and camera, in one run: the tetrahedralized wavelet (vtkRTAnalyticSource,
// extent -E..E; E = 32: 1.31M tetrahedra), a first frame and rotated frames
// (5 degrees of azimuth each), wall-clock time of vtkRenderWindow::Render()
// plus WaitForCompletion(), median of the rotated frames. The transfer
// functions keep every opacity node on a colour node (the ray-cast
// integrator's opacity nodes, doc/vtk-peer-mappers.md: otherwise it renders another picture).
//
//   cellproj_bench_vtk [--extent 32] [--size 1024] [--frames 10]
//     [--raycast-frames 3] [--threads 0 (all)] [--backends CUDA,OpenMP]
//     [--offscreen 0] [--out table.md]
// --offscreen 1 draws every mapper's frames into an offscreen window (as
// pvbatch does), which leaves out the copy to the X server that an on-screen
// window pays each frame; the images are the same.
#include "vtkCellProjectionMapper.h"

#include "vtkCamera.h"
#include "vtkColorTransferFunction.h"
#include "vtkDataSetTriangleFilter.h"
#include "vtkNew.h"
#include "vtkPiecewiseFunction.h"
#include "vtkRTAnalyticSource.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkSmartPointer.h"
#include "vtkUnstructuredGrid.h"
#include "vtkUnstructuredGridLinearRayIntegrator.h"
#include "vtkUnstructuredGridVolumeRayCastMapper.h"
#include "vtkVolume.h"
#include "vtkVolumeProperty.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace
{
struct Result
{
  std::string name, used;
  double first = 0, median = 0;
  // Medians of the mapper's engine and display parts (CellProjection only)
  // and of the same window's frames with the volume hidden.
  double engine = 0, display = 0, window = 0;
  int frames = 0;
  long long records = 0;
};

// The window's OpenGL renderer (llvmpipe or a GPU's): it draws every
// mapper's frame, so the rows' window costs depend on it.
std::string GLRenderer;

void NoteRenderer(vtkRenderWindow* win)
{
  if (!GLRenderer.empty())
    return;
  std::istringstream caps(win->ReportCapabilities());
  for (std::string line; std::getline(caps, line);)
    if (line.rfind("OpenGL renderer string:", 0) == 0)
      GLRenderer = line.substr(line.find_first_not_of(' ', line.find(':') + 1));
}

double median(std::vector<double> v)
{
  if (v.empty())
    return 0;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

Result run(const std::string& name, vtkUnstructuredGridVolumeMapper* mapper,
  vtkUnstructuredGrid* grid, int size, int frames, bool offscreen)
{
  vtkNew<vtkColorTransferFunction> color;
  color->AddRGBPoint(37.35, 0.23, 0.30, 0.75);
  color->AddRGBPoint(157.0, 0.87, 0.87, 0.87);
  color->AddRGBPoint(276.8, 0.71, 0.02, 0.15);
  vtkNew<vtkPiecewiseFunction> opacity;
  opacity->AddPoint(37.35, 0.0);
  opacity->AddPoint(157.0, 0.1);
  opacity->AddPoint(276.8, 0.2);
  vtkNew<vtkVolumeProperty> prop;
  prop->SetColor(color);
  prop->SetScalarOpacity(opacity);
  prop->SetScalarOpacityUnitDistance(1.0);
  prop->SetInterpolationTypeToLinear();

  mapper->SetInputData(grid);
  vtkNew<vtkVolume> volume;
  volume->SetMapper(mapper);
  volume->SetProperty(prop);
  vtkNew<vtkRenderer> ren;
  ren->AddVolume(volume);
  vtkNew<vtkRenderWindow> win;
  win->SetSize(size, size);
  win->SetMultiSamples(0);
  win->SetOffScreenRendering(offscreen);
  win->AddRenderer(ren);
  ren->ResetCamera();
  ren->GetActiveCamera()->Azimuth(30);
  ren->GetActiveCamera()->Elevation(20);
  ren->ResetCameraClippingRange();

  auto timed = [&] {
    const auto t0 = std::chrono::steady_clock::now();
    win->Render();
    win->WaitForCompletion();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  auto* cp = vtkCellProjectionMapper::SafeDownCast(mapper);
  Result r;
  r.name = name;
  r.first = timed();
  NoteRenderer(win);
  std::vector<double> t, engine, display;
  for (int i = 0; i < frames; ++i)
  {
    ren->GetActiveCamera()->Azimuth(5);
    ren->ResetCameraClippingRange();
    t.push_back(timed());
    if (cp)
    {
      engine.push_back(cp->GetLastEngineTime());
      display.push_back(cp->GetLastDisplayTime());
    }
  }
  r.median = median(t);
  r.engine = median(engine);
  r.display = median(display);
  r.frames = frames;
  if (cp)
  {
    r.used = cp->GetLastBackendUsed();
    r.records = cp->GetNumberOfIntersectionRecords();
  }
  else
    r.used = "ray cast";
  if (frames > 0)
  {
    // What the window costs without the volume: the floor under every row.
    volume->VisibilityOff();
    std::vector<double> w;
    for (int i = 0; i < frames; ++i)
      w.push_back(timed());
    r.window = median(w);
  }
  std::cout << name << ": first " << r.first << " s, rotated median " << r.median << " s over "
            << frames << " frames (" << r.used << ")" << std::endl;
  return r;
}
} // namespace

int main(int argc, char* argv[])
{
  int extent = 32, size = 1024, frames = 10, rcFrames = 3, threads = 0, offscreen = 0;
  std::string backends = "CUDA,OpenMP", out;
  for (int i = 1; i + 1 < argc; i += 2)
  {
    const std::string a = argv[i], b = argv[i + 1];
    if (a == "--extent")
      extent = std::atoi(b.c_str());
    else if (a == "--size")
      size = std::atoi(b.c_str());
    else if (a == "--frames")
      frames = std::atoi(b.c_str());
    else if (a == "--raycast-frames")
      rcFrames = std::atoi(b.c_str());
    else if (a == "--threads")
      threads = std::atoi(b.c_str());
    else if (a == "--offscreen")
      offscreen = std::atoi(b.c_str());
    else if (a == "--backends")
      backends = b;
    else if (a == "--out")
      out = b;
  }
  if (threads <= 0)
    threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));

  vtkNew<vtkRTAnalyticSource> src;
  src->SetWholeExtent(-extent, extent, -extent, extent, -extent, extent);
  vtkNew<vtkDataSetTriangleFilter> tet;
  tet->SetInputConnection(src->GetOutputPort());
  tet->Update();
  vtkUnstructuredGrid* grid = tet->GetOutput();
  std::cout << "wavelet extent " << extent << ": " << grid->GetNumberOfCells() << " tetrahedra, "
            << size << "^2, " << threads << " CPU threads" << std::endl;

  std::vector<Result> results;
  std::stringstream list(backends);
  for (std::string b; std::getline(list, b, ',');)
  {
    vtkNew<vtkCellProjectionMapper> m;
    if (b == "CUDA")
      m->SetBackendToCUDA();
    else if (b == "OpenMP")
      m->SetBackendToOpenMP();
    else if (b == "Serial")
      m->SetBackendToSerial();
    else
      continue;
    m->SetNumberOfThreads(threads);
    m->AutoAdjustSampleDistancesOff();
    m->SetProgressiveRendering(false);
    results.push_back(run("vtkCellProjectionMapper " + b, m, grid, size, frames, offscreen != 0));
  }
  {
    vtkNew<vtkUnstructuredGridVolumeRayCastMapper> rc;
    vtkNew<vtkUnstructuredGridLinearRayIntegrator> integrator;
    rc->SetRayIntegrator(integrator);
    rc->SetNumberOfThreads(threads);
    rc->AutoAdjustSampleDistancesOff();
    rc->SetImageSampleDistance(1.0);
    results.push_back(
      run("vtkUnstructuredGridVolumeRayCastMapper", rc, grid, size, rcFrames, offscreen != 0));
  }

  const Result& rc = results.back();
  std::ostringstream md;
  md << "| mapper | backend used | first (s) | rotated median (s) | frames | ray-cast / this, "
        "rotated | "
        "records | engine (s) | texture + draw (s) | window alone (s) | ray-cast / this, window "
        "excluded |\n"
     << "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const Result& r : results)
    md << "| " << r.name << " | " << r.used << " | " << std::setprecision(4) << r.first << " | "
       << r.median << " | " << r.frames << " | " << std::setprecision(3)
       << (r.median > 0 ? rc.median / r.median : 0) << " | " << r.records << " | "
       << std::setprecision(4) << r.engine << " | " << r.display << " | " << r.window << " | "
       << std::setprecision(3)
       << (r.median > r.window ? (rc.median - rc.window) / (r.median - r.window) : 0) << " |\n";
  md << "\nengine: the mapper's backend call (image in host memory); texture + draw: "
        "the rest of the mapper's Render(); window alone: the same window's frame with "
        "the volume hidden; window excluded: each frame less its window's own.\n";
  const std::string window = GLRenderer + (offscreen ? ", offscreen" : ", on screen");
  std::cout << "window: " << window << "\n" << md.str();
  if (!out.empty())
    std::ofstream(out) << "wavelet extent " << extent << " (" << grid->GetNumberOfCells()
                       << " tetrahedra), " << size << "^2, " << threads
                       << " CPU threads, window: " << window << "\n\n"
                       << md.str();
  return 0;
}
