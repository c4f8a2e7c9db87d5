// SPDX-License-Identifier: BSD-3-Clause
// vtkCellProjectionMapper (the backends asked for) beside VTK's own
// unstructured-grid mappers (the peers asked for) on the same machine, scene,
// image and camera, in one run: the tetrahedralized wavelet
// (vtkRTAnalyticSource, extent -E..E; E = 32: 1.31M tetrahedra) or a mesh
// file (--input, e.g. Data/mni152_t1_3mm.vtu with --scene brain), a first
// frame and rotated frames (5 degrees of azimuth each), wall-clock time of
// vtkRenderWindow::Render() plus WaitForCompletion(), median of the rotated
// frames. The wavelet's transfer functions keep every opacity node on a
// colour node (the ray-cast integrator's opacity nodes,
// doc/vtk-peer-mappers.md: otherwise it renders another picture).
//
//   cellproj_bench_vtk [--extent 32] [--input mesh.vtu] [--scene wavelet|brain]
//     [--size 1024] [--frames 10] [--raycast-frames 3] [--peer-frames 5]
//     [--threads 0 (all)] [--backends CUDA,OpenMP] [--peers raycast,projected]
//     [--offscreen 0] [--out table.md] [--export DIR]
// --peers: raycast is vtkUnstructuredGridVolumeRayCastMapper (CPU threads),
// projected is vtkProjectedTetrahedraMapper (the window's OpenGL: what
// ParaView uses for unstructured volumes on a workstation). The first
// vtkCellProjectionMapper row is the reference of the ratio and image
// columns when raycast is not run.
// --offscreen 1 draws every mapper's frames into an offscreen window (as
// pvbatch does), which leaves out the copy to the X server that an on-screen
// window pays each frame; the images are the same.
// --export DIR writes what a renderer outside VTK needs to draw the same
// frames (bench/gpu/peers/barney_peer.py reads it): scene.json (image size,
// the transfer function as 256-entry tables, the first frame's camera and
// the rotated ones), points.f32, scalars.f32 and tets.u32 (raw, little
// endian), engine.txt (the colour map and cameras as the engine takes them,
// for bench_gpu --scene), and each mapper's first frame as a PNG.
#include "vtkCellProjectionMapper.h"

#include "vtkCamera.h"
#include "vtkCellArray.h"
#include "vtkCellArrayIterator.h"
#include "vtkColorTransferFunction.h"
#include "vtkDataArray.h"
#include "vtkDataSetTriangleFilter.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPNGWriter.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkProjectedTetrahedraMapper.h"
#include "vtkRTAnalyticSource.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkSmartPointer.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnstructuredGrid.h"
#include "vtkUnstructuredGridLinearRayIntegrator.h"
#include "vtkUnstructuredGridVolumeRayCastMapper.h"
#include "vtkVolume.h"
#include "vtkVolumeProperty.h"
#include "vtkWindowToImageFilter.h"
#include "vtkXMLUnstructuredGridReader.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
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
  std::string name, key, used;
  double first = 0, median = 0;
  // Medians of the mapper's engine and display parts (CellProjection only)
  // and of the same window's frames with the volume hidden.
  double engine = 0, display = 0, window = 0;
  int frames = 0;
  long long records = 0;
  // The first frame as 8-bit RGB (bottom row first, as VTK reads it), and
  // its difference from the reference row's: RMS over the channels in
  // 8-bit levels, and the share of pixels with a channel more than 8 apart.
  std::vector<unsigned char> rgb;
  double rms = -1, over8 = -1;
};

// What differs between the scenes: transfer functions and camera.
struct Scene
{
  std::string name;
  vtkSmartPointer<vtkColorTransferFunction> color;
  vtkSmartPointer<vtkPiecewiseFunction> opacity;
  double azimuth = 30, elevation = 20, zoom = 1;
};

// The wavelet's: cool to warm, opacity rising to 0.2 on the colour nodes.
Scene waveletScene()
{
  Scene s;
  s.name = "wavelet";
  s.color = vtkSmartPointer<vtkColorTransferFunction>::New();
  s.color->AddRGBPoint(37.35, 0.23, 0.30, 0.75);
  s.color->AddRGBPoint(157.0, 0.87, 0.87, 0.87);
  s.color->AddRGBPoint(276.8, 0.71, 0.02, 0.15);
  s.opacity = vtkSmartPointer<vtkPiecewiseFunction>::New();
  s.opacity->AddPoint(37.35, 0.0);
  s.opacity->AddPoint(157.0, 0.1);
  s.opacity->AddPoint(276.8, 0.2);
  return s;
}

// The bundled brain's view as cellprojection.scene.BRAIN_SCENE has it
// (grey scale, transparent below 37 % of the range, opaque at the top), over
// the mesh's own scalar range.
Scene brainScene(const double range[2])
{
  Scene s;
  s.name = "brain";
  const double lo = range[0], hi = range[1], w = hi - lo;
  s.color = vtkSmartPointer<vtkColorTransferFunction>::New();
  s.color->AddRGBPoint(lo, 0, 0, 0);
  s.color->AddRGBPoint(lo + 0.37 * w, 0.37, 0.37, 0.37);
  s.color->AddRGBPoint(hi, 1, 1, 1);
  s.opacity = vtkSmartPointer<vtkPiecewiseFunction>::New();
  s.opacity->AddPoint(lo, 0.0);
  s.opacity->AddPoint(lo + 0.37 * w, 0.0);
  s.opacity->AddPoint(hi, 1.0);
  s.azimuth = -130;
  s.elevation = -70;
  s.zoom = 1.35;
  return s;
}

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

std::vector<unsigned char> grab(vtkRenderWindow* win)
{
  vtkNew<vtkWindowToImageFilter> w2i;
  w2i->SetInput(win);
  w2i->SetInputBufferTypeToRGB();
  w2i->ReadFrontBufferOff();
  w2i->Update();
  auto* px = vtkUnsignedCharArray::SafeDownCast(w2i->GetOutput()->GetPointData()->GetScalars());
  std::vector<unsigned char> rgb;
  if (px && px->GetNumberOfComponents() == 3)
    rgb.assign(px->GetPointer(0), px->GetPointer(0) + 3 * px->GetNumberOfTuples());
  return rgb;
}

void writePng(const std::string& path, const std::vector<unsigned char>& rgb, int size)
{
  vtkNew<vtkImageData> img;
  img->SetDimensions(size, size, 1);
  img->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  std::copy(rgb.begin(), rgb.end(), static_cast<unsigned char*>(img->GetScalarPointer()));
  vtkNew<vtkPNGWriter> w;
  w->SetFileName(path.c_str());
  w->SetInputData(img);
  w->Write();
}

void compare(Result& r, const std::vector<unsigned char>& ref)
{
  if (r.rgb.empty() || r.rgb.size() != ref.size())
    return;
  double sq = 0;
  size_t over = 0;
  for (size_t p = 0; p < ref.size(); p += 3)
  {
    int worst = 0;
    for (size_t c = 0; c < 3; ++c)
    {
      const int d = std::abs(int(r.rgb[p + c]) - int(ref[p + c]));
      sq += double(d) * d;
      worst = std::max(worst, d);
    }
    over += worst > 8;
  }
  r.rms = std::sqrt(sq / ref.size());
  r.over8 = double(over) / (ref.size() / 3);
}

struct Camera
{
  double position[3], focal[3], up[3], angle, clip[2];
};

Camera cameraOf(vtkCamera* c)
{
  Camera k;
  c->GetPosition(k.position);
  c->GetFocalPoint(k.focal);
  c->GetViewUp(k.up);
  k.angle = c->GetViewAngle();
  c->GetClippingRange(k.clip);
  return k;
}

void setCamera(vtkRenderer* ren, const Scene& scene)
{
  ren->ResetCamera();
  ren->GetActiveCamera()->Azimuth(scene.azimuth);
  ren->GetActiveCamera()->Elevation(scene.elevation);
  ren->GetActiveCamera()->OrthogonalizeViewUp();
  ren->GetActiveCamera()->Zoom(scene.zoom);
  ren->ResetCameraClippingRange();
}

Result run(const std::string& name, const std::string& key, vtkAbstractVolumeMapper* mapper,
  vtkUnstructuredGrid* grid, const Scene& scene, int size, int frames, bool offscreen,
  std::vector<Camera>* cameras = nullptr)
{
  vtkNew<vtkVolumeProperty> prop;
  prop->SetColor(scene.color);
  prop->SetScalarOpacity(scene.opacity);
  prop->SetScalarOpacityUnitDistance(1.0);
  prop->SetInterpolationTypeToLinear();

  mapper->SetInputDataObject(grid);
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
  setCamera(ren, scene);

  auto timed = [&] {
    const auto t0 = std::chrono::steady_clock::now();
    win->Render();
    win->WaitForCompletion();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  auto* cp = vtkCellProjectionMapper::SafeDownCast(mapper);
  Result r;
  r.name = name;
  r.key = key;
  r.first = timed();
  NoteRenderer(win);
  r.rgb = grab(win);
  if (cameras)
    cameras->push_back(cameraOf(ren->GetActiveCamera()));
  std::vector<double> t, engine, display;
  for (int i = 0; i < frames; ++i)
  {
    ren->GetActiveCamera()->Azimuth(5);
    ren->ResetCameraClippingRange();
    if (cameras)
      cameras->push_back(cameraOf(ren->GetActiveCamera()));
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
    r.used = vtkProjectedTetrahedraMapper::SafeDownCast(mapper) ? "OpenGL" : "ray cast";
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

std::string json(const double* v, int n)
{
  std::ostringstream o;
  o << std::setprecision(9) << "[";
  for (int i = 0; i < n; ++i)
    o << (i ? ", " : "") << v[i];
  return o.str() + "]";
}

// engine.txt: the frames as the engine takes them, for bench_gpu --scene
// (no JSON reader there). The colour map is the mapper's for linear
// functions: a node at each of either function's nodes, opacity per unit
// distance (1 here) as tau; each camera with its clipping range.
bool exportEngineScene(
  const std::string& dir, const Scene& scene, const std::vector<Camera>& cameras)
{
  std::vector<double> xs;
  double n[6];
  for (int i = 0; i < scene.color->GetSize(); ++i)
    scene.color->GetNodeValue(i, n), xs.push_back(n[0]);
  for (int i = 0; i < scene.opacity->GetSize(); ++i)
    scene.opacity->GetNodeValue(i, n), xs.push_back(n[0]);
  std::sort(xs.begin(), xs.end());
  xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
  std::ofstream e(dir + "/engine.txt");
  const int clamp = scene.opacity->GetClamping() ? 1 : 0;
  e << std::setprecision(17) << "cellproj-scene 1\ncolormap " << xs.size() << " " << clamp << " "
    << clamp << " 1\n";
  for (double x : xs)
  {
    double rgb[3];
    scene.color->GetColor(x, rgb);
    e << x << " " << rgb[0] << " " << rgb[1] << " " << rgb[2] << " " << scene.opacity->GetValue(x)
      << "\n";
  }
  e << "cameras " << cameras.size() << "\n";
  for (const Camera& c : cameras)
  {
    for (const double* v : {c.position, c.focal, c.up})
      e << v[0] << " " << v[1] << " " << v[2] << " ";
    e << c.angle << " " << c.clip[0] << " " << c.clip[1] << "\n";
  }
  return e.good();
}

// The scene for renderers outside VTK (see the file's comment).
bool exportScene(const std::string& dir, vtkUnstructuredGrid* grid, const Scene& scene, int size,
  const std::vector<Camera>& cameras)
{
  vtkDataArray* scalars = grid->GetPointData()->GetScalars();
  if (!scalars || cameras.empty())
    return false;
  const vtkIdType np = grid->GetNumberOfPoints();
  std::vector<float> pts(3 * static_cast<size_t>(np)), val(static_cast<size_t>(np));
  for (vtkIdType i = 0; i < np; ++i)
  {
    double x[3];
    grid->GetPoint(i, x);
    for (int c = 0; c < 3; ++c)
      pts[3 * i + c] = static_cast<float>(x[c]);
    val[i] = static_cast<float>(scalars->GetComponent(i, 0));
  }
  std::vector<uint32_t> ids;
  ids.reserve(4 * static_cast<size_t>(grid->GetNumberOfCells()));
  auto it = vtk::TakeSmartPointer(grid->GetCells()->NewIterator());
  for (it->GoToFirstCell(); !it->IsDoneWithTraversal(); it->GoToNextCell())
  {
    vtkIdType n;
    const vtkIdType* c;
    it->GetCurrentCell(n, c);
    if (n != 4)
      continue;
    for (int k = 0; k < 4; ++k)
      ids.push_back(static_cast<uint32_t>(c[k]));
  }
  auto raw = [&](const std::string& f, const void* p, size_t bytes) {
    std::ofstream o(dir + "/" + f, std::ios::binary);
    o.write(static_cast<const char*>(p), static_cast<std::streamsize>(bytes));
    return o.good();
  };
  if (!raw("points.f32", pts.data(), 4 * pts.size()) ||
    !raw("scalars.f32", val.data(), 4 * val.size()) || !raw("tets.u32", ids.data(), 4 * ids.size()))
    return false;
  const int K = 256;
  double range[2];
  scalars->GetRange(range, 0);
  std::vector<double> rgb(3 * K), alpha(K);
  scene.color->GetTable(range[0], range[1], K, rgb.data());
  scene.opacity->GetTable(range[0], range[1], K, alpha.data());
  std::ofstream j(dir + "/scene.json");
  j << std::setprecision(9) << "{\n  \"name\": \"" << scene.name
    << "\",\n  \"tetrahedra\": " << ids.size() / 4 << ",\n  \"points\": " << np
    << ",\n  \"size\": [" << size << ", " << size
    << "],\n  \"background\": [0, 0, 0],\n  \"transfer\": {\"range\": " << json(range, 2)
    << ", \"unit_distance\": 1.0,\n    \"rgb\": [";
  for (int i = 0; i < K; ++i)
    j << (i ? ", " : "") << json(&rgb[3 * i], 3);
  j << "],\n    \"opacity\": " << json(alpha.data(), K) << "},\n  \"cameras\": [\n";
  for (size_t i = 0; i < cameras.size(); ++i)
    j << "    {\"position\": " << json(cameras[i].position, 3)
      << ", \"focal_point\": " << json(cameras[i].focal, 3)
      << ", \"view_up\": " << json(cameras[i].up, 3) << ", \"view_angle\": " << cameras[i].angle
      << "}" << (i + 1 < cameras.size() ? "," : "") << "\n";
  j << "  ]\n}\n";
  return j.good() && exportEngineScene(dir, scene, cameras);
}
} // namespace

int main(int argc, char* argv[])
{
  int extent = 32, size = 1024, frames = 10, rcFrames = 3, peerFrames = 5, threads = 0,
      offscreen = 0;
  std::string backends = "CUDA,OpenMP", peers = "raycast", out, input, sceneName, exportDir;
  for (int i = 1; i + 1 < argc; i += 2)
  {
    const std::string a = argv[i], b = argv[i + 1];
    if (a == "--extent")
      extent = std::atoi(b.c_str());
    else if (a == "--input")
      input = b;
    else if (a == "--scene")
      sceneName = b;
    else if (a == "--size")
      size = std::atoi(b.c_str());
    else if (a == "--frames")
      frames = std::atoi(b.c_str());
    else if (a == "--raycast-frames")
      rcFrames = std::atoi(b.c_str());
    else if (a == "--peer-frames")
      peerFrames = std::atoi(b.c_str());
    else if (a == "--threads")
      threads = std::atoi(b.c_str());
    else if (a == "--offscreen")
      offscreen = std::atoi(b.c_str());
    else if (a == "--backends")
      backends = b;
    else if (a == "--peers")
      peers = b;
    else if (a == "--out")
      out = b;
    else if (a == "--export")
      exportDir = b;
  }
  if (threads <= 0)
    threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));

  vtkSmartPointer<vtkUnstructuredGrid> grid;
  std::string what;
  if (!input.empty())
  {
    vtkNew<vtkXMLUnstructuredGridReader> reader;
    reader->SetFileName(input.c_str());
    reader->Update();
    grid = reader->GetOutput();
    if (!grid || grid->GetNumberOfCells() == 0 || !grid->GetPointData()->GetScalars())
    {
      std::cerr << "cannot read a mesh with point scalars from " << input << "\n";
      return 1;
    }
    const std::string base = input.substr(input.find_last_of('/') + 1);
    what = base.substr(0, base.find_last_of('.'));
  }
  else
  {
    vtkNew<vtkRTAnalyticSource> src;
    src->SetWholeExtent(-extent, extent, -extent, extent, -extent, extent);
    vtkNew<vtkDataSetTriangleFilter> tet;
    tet->SetInputConnection(src->GetOutputPort());
    tet->Update();
    grid = tet->GetOutput();
    what = "wavelet extent " + std::to_string(extent);
  }
  double range[2];
  grid->GetPointData()->GetScalars()->GetRange(range, 0);
  const Scene scene = (sceneName.empty() ? !input.empty() : sceneName == "brain")
    ? brainScene(range)
    : waveletScene();
  std::cout << what << ": " << grid->GetNumberOfCells() << " tetrahedra, " << size << "^2, "
            << threads << " CPU threads, scene " << scene.name << std::endl;

  std::vector<Result> results;
  std::vector<Camera> cameras;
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
    std::string key = b;
    std::transform(key.begin(), key.end(), key.begin(), ::tolower);
    results.push_back(run("vtkCellProjectionMapper " + b, key, m, grid, scene, size, frames,
      offscreen != 0, cameras.empty() ? &cameras : nullptr));
  }
  const size_t ours = results.size();
  std::stringstream plist(peers);
  for (std::string p; std::getline(plist, p, ',');)
    if (p == "raycast")
    {
      vtkNew<vtkUnstructuredGridVolumeRayCastMapper> rc;
      vtkNew<vtkUnstructuredGridLinearRayIntegrator> integrator;
      rc->SetRayIntegrator(integrator);
      rc->SetNumberOfThreads(threads);
      rc->AutoAdjustSampleDistancesOff();
      rc->SetImageSampleDistance(1.0);
      results.push_back(run("vtkUnstructuredGridVolumeRayCastMapper", "raycast", rc, grid, scene,
        size, rcFrames, offscreen != 0));
    }
    else if (p == "projected")
    {
      vtkNew<vtkProjectedTetrahedraMapper> pt;
      results.push_back(run("vtkProjectedTetrahedraMapper", "projected", pt, grid, scene, size,
        peerFrames, offscreen != 0));
    }
  if (results.empty())
    return 1;
  // The ratio's reference: the ray-cast mapper if it ran, else the first row.
  const Result* base = &results.front();
  for (const Result& r : results)
    if (r.key == "raycast")
      base = &r;
  // The images' reference: the first vtkCellProjectionMapper row.
  for (Result& r : results)
    compare(r, results.front().rgb);
  const std::string baseName = base->key == "raycast" ? "ray-cast" : base->key;

  std::ostringstream md;
  md << "| mapper | backend used | first (s) | rotated median (s) | frames | " << baseName
     << " / this, rotated | records | engine (s) | texture + draw (s) | window alone (s) | "
     << baseName
     << " / this, window excluded | image RMS vs first row (levels) | pixels > 8 levels |\n"
     << "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const Result& r : results)
    md << "| " << r.name << " | " << r.used << " | " << std::setprecision(4) << r.first << " | "
       << r.median << " | " << r.frames << " | " << std::setprecision(3)
       << (r.median > 0 ? base->median / r.median : 0) << " | " << r.records << " | "
       << std::setprecision(4) << r.engine << " | " << r.display << " | " << r.window << " | "
       << std::setprecision(3)
       << (r.median > r.window ? (base->median - base->window) / (r.median - r.window) : 0) << " | "
       << std::setprecision(3) << r.rms << " | " << std::setprecision(3) << 100 * r.over8
       << "% |\n";
  md << "\nengine: the mapper's backend call (image in host memory); texture + draw: "
        "the rest of the mapper's Render(); window alone: the same window's frame with "
        "the volume hidden; window excluded: each frame less its window's own; image: the "
        "first frame's 8-bit RGB against the first row's.\n";
  const std::string window = GLRenderer + (offscreen ? ", offscreen" : ", on screen");
  std::cout << "window: " << window << "\n" << md.str();
  if (!out.empty())
    std::ofstream(out) << what << " (" << grid->GetNumberOfCells() << " tetrahedra), scene "
                       << scene.name << ", " << size << "^2, " << threads
                       << " CPU threads, window: " << window << "\n\n"
                       << md.str();
  if (!exportDir.empty())
  {
    if (!exportScene(exportDir, grid, scene, size, cameras))
    {
      std::cerr << "cannot export the scene to " << exportDir << "\n";
      return 1;
    }
    for (size_t i = 0; i < results.size(); ++i)
      if (!results[i].rgb.empty())
        writePng(
          exportDir + "/" + (i == 0 && i < ours ? std::string("ours") : results[i].key) + ".png",
          results[i].rgb, size);
  }
  return 0;
}
