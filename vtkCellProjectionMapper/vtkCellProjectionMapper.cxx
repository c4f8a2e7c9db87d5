// SPDX-License-Identifier: BSD-3-Clause
#include "vtkCellProjectionMapper.h"

#include "vtkCellProjectionBlend.h"
#include "vtkCellProjectionColorMap.h"
#include "vtkCellProjectionDevice.h"
#include "vtkCellProjectionDisplay.h"
#include "vtkCellProjectionMesh.h"
#include "vtkCellProjectionShading.h"
#include "vtkCellProjectionView.h"

#include "cellproj/Backend.h"
#include "cellproj/Plan.h"

#include "vtkAutoInit.h"
#include "vtkCommand.h"
#include "vtkDataSet.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkMath.h"
#include "vtkPointData.h"
#include "vtkObjectFactory.h"
#include "vtkOpenGLRenderWindow.h"
#include "vtkOpenGLState.h"
#include "vtkRayCastImageDisplayHelper.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkSmartPointer.h"
#include "vtkTextureUnitManager.h"
#include "vtkTimerLog.h"
#include "vtkVolume.h"
#include "vtkVolumeProperty.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <new>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

// The OpenGL implementation of vtkRayCastImageDisplayHelper, which draws the
// image the way the ray-cast mapper does.
VTK_MODULE_INIT(vtkRenderingVolumeOpenGL2);

vtkStandardNewMacro(vtkCellProjectionMapper);

struct vtkCellProjectionMapper::Internals
{
  vtkCellProjection::MeshCache Mesh;
  vtkCellProjection::ColorMapCache Colors;
  std::unique_ptr<cellproj::Backend> Engine;
  int EngineKind = -1;
  std::unique_ptr<cellproj::Backend> Fallback;
  std::string LastBackend;
  std::string EngineProblem;                // why the chosen backend is unavailable, said once
  const cellproj::Image* Partial = nullptr; // the image being rendered, during ProgressEvent
  cellproj::Image Image;
  std::vector<unsigned char> Texture; // the image padded to powers of two
  std::vector<float> DeviceFloats;    // GetImage()'s copy of a GPU frame's floats
  std::vector<float> Depth;
  std::map<std::pair<vtkRenderer*, vtkVolume*>, double> RenderTimes;
  vtkSmartPointer<vtkRayCastImageDisplayHelper> Display;
  vtkCellProjection::PixelExactDisplay Exact;
  vtkNew<vtkTimerLog> Timer;
  vtkNew<vtkImageData> Result;
  double FullFrameSeconds = 0; // the last frame that rendered every block
  bool BudgetShort = false;    // the last frame could not keep to the memory budget
  std::string WarnedBlend;     // the blend settings' last warning, said once
  std::string WarnedShade;     // the last shading warning
  int WarnedClipPlanes = 0;    // the number of planes last warned about (over the limit)
};

namespace
{
cellproj::BackendKind ToKind(int backend)
{
  switch (backend)
  {
    case vtkCellProjectionMapper::BACKEND_SERIAL:
      return cellproj::BackendKind::Serial;
    case vtkCellProjectionMapper::BACKEND_OPENMP:
      return cellproj::BackendKind::OpenMP;
    case vtkCellProjectionMapper::BACKEND_CUDA:
      return cellproj::BackendKind::Cuda;
    default:
      return cellproj::BackendKind::Auto;
  }
}

int NextPowerOfTwo(int n)
{
  int p = 32;
  while (p < n)
    p *= 2;
  return p;
}

// Nearest window depth of the volume's bounds, as the ray-cast mapper draws
// its image there when geometry is intermixed.
float MinimumBoundsDepth(vtkRenderer* ren, vtkVolume* vol)
{
  double b[6];
  vol->GetBounds(b);
  double minz = 1.0;
  for (int k = 0; k < 8; ++k)
  {
    ren->SetWorldPoint(b[k & 1], b[2 + ((k >> 1) & 1)], b[4 + ((k >> 2) & 1)], 1.0);
    ren->WorldToDisplay();
    minz = std::min(minz, ren->GetDisplayPoint()[2]);
  }
  return static_cast<float>(std::max(0.001, minz));
}

// Window depth of the volume's centre, where the display helper draws the
// image when no geometry is intermixed.
float CentreDepth(vtkRenderer* ren, vtkVolume* vol)
{
  const double* c = vol->GetCenter();
  ren->SetWorldPoint(c[0], c[1], c[2], 1.0);
  ren->WorldToDisplay();
  const double z = ren->GetDisplayPoint()[2];
  return static_cast<float>(std::isfinite(z) ? std::min(1.0, std::max(0.0, z)) : 0.5);
}

// The helper that draws the image as the ray-cast mapper does (colours
// premultiplied by alpha).
vtkSmartPointer<vtkRayCastImageDisplayHelper> NewDisplayHelper()
{
  auto display =
    vtkSmartPointer<vtkRayCastImageDisplayHelper>::Take(vtkRayCastImageDisplayHelper::New());
  if (display)
    display->PreMultipliedColorsOn();
  return display;
}
} // namespace

vtkCellProjectionMapper::vtkCellProjectionMapper()
  : Impl(new Internals)
{
  this->Impl->Display = NewDisplayHelper();
}

vtkCellProjectionMapper::~vtkCellProjectionMapper() = default;

const char* vtkCellProjectionMapper::GetBackendAsString()
{
  return cellproj::backendName(ToKind(this->Backend));
}

const char* vtkCellProjectionMapper::GetLastBackendUsed()
{
  return this->Impl->LastBackend.c_str();
}

void vtkCellProjectionMapper::SetNumberOfHashBlocks(int blocks)
{
  if (!cellproj::validHashBlocks(blocks))
  {
    vtkWarningMacro("NumberOfHashBlocks "
      << blocks << " is not one of 0 (automatic), 1, 4, 16 or 64; keeping "
      << this->NumberOfHashBlocks << ".");
    return;
  }
  if (blocks != this->NumberOfHashBlocks)
  {
    this->NumberOfHashBlocks = blocks;
    this->Modified();
  }
}

double* vtkCellProjectionMapper::GetBounds()
{
  double* bounds = this->Superclass::GetBounds();
  vtkDataSet* input = this->GetDataSetInput();
  // VTK 9.6 lets a non-finite point into the data set's bounds (9.1 skipped
  // it); the slow pass runs only then.
  if (input && vtkMath::AreBoundsInitialized(bounds) &&
    !std::all_of(bounds, bounds + 6, [](double b) { return std::isfinite(b); }))
  {
    vtkCellProjection::FiniteBounds(input, this->Bounds);
  }
  return this->Bounds;
}

void vtkCellProjectionMapper::ReleaseGraphicsResources(vtkWindow* win)
{
  // The image is drawn through a texture and a shader (the pixel-exact
  // display's or the display helper's), which belong to the window's
  // context: they go with it, and the next
  // render makes them again. The engine keeps no graphics resources.
  if (this->Impl->Display)
    this->Impl->Display->ReleaseGraphicsResources(win);
  this->Impl->Exact.ReleaseGraphicsResources(win);
}

void vtkCellProjectionMapper::Render(vtkRenderer* ren, vtkVolume* vol)
{
  // Nothing may escape into the application's render loop: a frame that
  // cannot be made (out of memory) is an error, and the window goes on.
  try
  {
    this->RenderFrame(ren, vol);
  }
  catch (const std::bad_alloc&)
  {
    this->Impl->Texture = std::vector<unsigned char>();
    this->Impl->Depth = std::vector<float>();
    int w = 0, h = 0;
    ren->GetTiledSize(&w, &h);
    vtkErrorMacro("Out of memory rendering a frame of the " << w << " x " << h
                                                            << " viewport; nothing is drawn.");
  }
  catch (const std::exception& e)
  {
    vtkErrorMacro("Rendering failed: " << e.what());
  }
}

// One frame's view of the scene, its engine options and image sizes.
struct vtkCellProjectionMapper::FrameSetup
{
  cellproj::View View;
  cellproj::RenderOptions Options;
  cellproj::RenderStats Stats;
  int Viewport[2] = {1, 1};     // the viewport in window pixels
  int ViewportSize[2] = {1, 1}; // the viewport in image pixels: the rendered image
  float OldSampleDistance = 1.0f;
  double EngineStart = 0.0;
};

void vtkCellProjectionMapper::RenderFrame(vtkRenderer* ren, vtkVolume* vol)
{
  // What the last frame drew: nothing, until this one draws.
  this->NumberOfTetrahedra = 0;
  this->NumberOfIntersectionRecords = 0;
  if (!this->PrepareInputs(vol))
    return;
  FrameSetup frame;
  this->Impl->Timer->StartTimer();
  this->SetUpFrame(ren, vol, frame);
  if (!this->RenderWithFallback(frame))
  {
    this->ImageSampleDistance = frame.OldSampleDistance;
    return;
  }
  this->Display(ren, vol, frame);
  this->UpdateProgress(1.0);
}

bool vtkCellProjectionMapper::PrepareInputs(vtkVolume* vol)
{
  Internals& I = *this->Impl;
  if (!this->GetInput())
  {
    vtkErrorMacro("No input.");
    return false;
  }
  this->GetInputAlgorithm()->UpdateWholeExtent();
  vtkDataSet* input = vtkDataSet::SafeDownCast(this->GetInputDataObject(0, 0));
  if (!input)
  {
    vtkErrorMacro("The input is not a vtkDataSet.");
    return false;
  }
  if (!I.Display)
  {
    vtkErrorMacro("No vtkRayCastImageDisplayHelper implementation (is "
                  "VTK::RenderingVolumeOpenGL2 loaded?); cannot display the image.");
    return false;
  }
  if (!vtkCellProjection::UpdateMesh(this, input, I.Mesh))
    return false;
  if (!vtkCellProjection::UpdateColorMap(this, vol->GetProperty(), I.Colors))
    return false;
  this->NumberOfTetrahedra = static_cast<vtkIdType>(I.Mesh.tetrahedra.size());
  return true;
}

void vtkCellProjectionMapper::SetUpFrame(vtkRenderer* ren, vtkVolume* vol, FrameSetup& frame)
{
  Internals& I = *this->Impl;
  frame.OldSampleDistance = this->ImageSampleDistance;
  if (this->AutoAdjustSampleDistances && !this->ProgressiveRendering)
  {
    // As the ray-cast mapper: scale by the square root of the time ratio.
    const auto it = I.RenderTimes.find({ren, vol});
    const double allocated = vol->GetAllocatedRenderTime();
    if (it != I.RenderTimes.end() && it->second > 0 && allocated > 0)
    {
      float d = static_cast<float>(this->ImageSampleDistance * std::sqrt(it->second / allocated));
      d = std::min(this->MaximumImageSampleDistance, std::max(this->MinimumImageSampleDistance, d));
      this->ImageSampleDistance = d;
    }
  }

  int* viewport = frame.Viewport;
  ren->GetTiledSize(&viewport[0], &viewport[1]);
  for (int k = 0; k < 2; ++k)
  {
    frame.ViewportSize[k] = std::max(1, static_cast<int>(viewport[k] / this->ImageSampleDistance));
  }

  cellproj::View& view = frame.View;
  vtkCellProjection::MakeView(ren, vol, frame.ViewportSize[0], frame.ViewportSize[1], view);
  const int planes = vtkCellProjection::SetClippingPlanes(ren, this->ClippingPlanes, view);
  if (planes > cellproj::MaxClipPlanes && planes != I.WarnedClipPlanes)
  {
    vtkWarningMacro(<< planes << " clipping planes given; the first " << cellproj::MaxClipPlanes
                    << " are used.");
  }
  I.WarnedClipPlanes = planes > cellproj::MaxClipPlanes ? planes : 0;
  if (this->IntermixIntersectingGeometry && ren->GetNumberOfPropsRendered())
  {
    double* vp = ren->GetViewport();
    int* win = ren->GetRenderWindow()->GetSize();
    const int x1 = static_cast<int>(vp[0] * win[0]), y1 = static_cast<int>(vp[1] * win[1]);
    const std::unique_ptr<float[]> zbuffer(
      ren->GetRenderWindow()->GetZbufferData(x1, y1, x1 + viewport[0] - 1, y1 + viewport[1] - 1));
    if (zbuffer)
    {
      vtkCellProjection::DepthFromZBuffer(view, zbuffer.get(), viewport[0], viewport[1], I.Depth);
      view.maxDepth = I.Depth.data();
    }
  }

  cellproj::RenderOptions& options = frame.Options;
  options.integration = this->Integration == INTEGRATION_SAMPLED ? cellproj::Integration::Sampled
                                                                 : cellproj::Integration::Exact;
  options.samplesPerCell = this->NumberOfSamples;
  vtkCellProjection::SetBlendOptions(this, this->BlendMode, this->AverageIPScalarRange,
    vol->GetProperty(), I.Mesh.scalarRange, options, I.WarnedBlend);
  vtkCellProjection::SetShadingOptions(this, ren, vol->GetProperty(), options, I.WarnedShade);
  options.shading.gradient =
    this->ShadingGradient == GRADIENT_CELL ? cellproj::Gradient::Cell : cellproj::Gradient::Smooth;
  options.numThreads = this->NumberOfThreads;
  options.terminationAlpha = this->TerminationOpacity;
  options.memoryBudget = static_cast<uint64_t>(this->MemoryBudget);
  options.device = vtkCellProjection::SelectDevice(
    this->CUDADevice, vtkCellProjection::LocalRank(), cellproj::cudaDeviceCount());
  options.hashBlocks = this->NumberOfHashBlocks;
  // The texture is bytes: the GPU converts and sends only those.
  options.bytes = true;
  // With hashBlocks 0 the engine's plan picks the blocks of a partial frame.
  options.blocksToRender = this->BlocksForThisFrame(vol);
  options.onBlock = [this, ren](int done, int blocks, const cellproj::Image& image) {
    this->NumberOfBlocks = blocks;
    this->NumberOfBlocksRendered = done;
    if (this->HasObserver(vtkCommand::ProgressEvent))
    {
      this->Impl->Partial = &image;
      this->UpdateProgress(static_cast<double>(done) / blocks);
      this->Impl->Partial = nullptr;
    }
    return !ren->GetRenderWindow()->GetAbortRender();
  };
}

bool vtkCellProjectionMapper::RenderWithFallback(FrameSetup& frame)
{
  Internals& I = *this->Impl;
  if (!I.Engine || I.EngineKind != this->Backend)
  {
    std::string why;
    I.Engine = cellproj::createBackend(ToKind(this->Backend), why);
    I.EngineKind = this->Backend;
    if (!why.empty() && why != I.EngineProblem)
    {
      vtkWarningMacro("Backend " << this->GetBackendAsString() << ": " << why);
    }
    I.EngineProblem = why;
  }
  const cellproj::Mesh mesh = I.Mesh.view();
  frame.EngineStart = vtkTimerLog::GetUniversalTime();
  std::string error;
  bool ok = I.Engine &&
    I.Engine->render(mesh, I.Colors.map, frame.View, frame.Options, I.Image, frame.Stats, error);
  I.LastBackend = I.Engine ? I.Engine->name() : "";
  this->CUDADeviceUsed = (ok && I.LastBackend == "CUDA") ? frame.Options.device : -1;
  if (ok)
    return true;
  if (I.LastBackend == "OpenMP" || I.LastBackend == "Serial")
  {
    // The CPU is the fallback: failing there, the frame cannot be made.
    vtkErrorMacro("Rendering failed: " << error);
    return false;
  }
  // An unavailable backend was reported when it was chosen; a failing one
  // is reported every frame it fails.
  if (I.Engine)
  {
    vtkWarningMacro("Backend " << I.Engine->name() << " failed (" << error
                               << "); rendering this frame with OpenMP.");
  }
  std::string why;
  if (!I.Fallback)
    I.Fallback = cellproj::createBackend(cellproj::BackendKind::OpenMP, why);
  ok =
    I.Fallback->render(mesh, I.Colors.map, frame.View, frame.Options, I.Image, frame.Stats, error);
  I.LastBackend = I.Fallback->name();
  if (!ok)
  {
    vtkErrorMacro("Rendering failed: " << error);
  }
  return ok;
}

void vtkCellProjectionMapper::Display(vtkRenderer* ren, vtkVolume* vol, FrameSetup& frame)
{
  Internals& I = *this->Impl;
  const double displayStart = vtkTimerLog::GetUniversalTime();
  this->LastEngineTime = displayStart - frame.EngineStart;
  this->NumberOfIntersectionRecords = static_cast<vtkIdType>(frame.Stats.records);
  this->NumberOfBlocks = frame.Stats.hashBlocks;
  this->NumberOfBlocksRendered = frame.Stats.blocksRendered;
  // Said when it starts, not every frame.
  if (frame.Stats.budgetExceeded && !I.BudgetShort)
  {
    vtkWarningMacro("The memory budget ("
      << (this->MemoryBudget ? std::to_string(this->MemoryBudget) + " bytes"
                             : std::string("default"))
      << ") cannot be met at " << frame.ViewportSize[0] << " x " << frame.ViewportSize[1]
      << " by any tile size or number of hash blocks; this frame used " << frame.Stats.peakWorkBytes
      << " bytes of working memory.");
  }
  I.BudgetShort = frame.Stats.budgetExceeded;

  if (ren->GetRenderWindow()->GetAbortRender())
  {
    this->ImageSampleDistance = frame.OldSampleDistance;
    return;
  }
  const float depth = this->IntermixIntersectingGeometry ? MinimumBoundsDepth(ren, vol) : -1.0f;
  RepairTextureUnits(ren->GetRenderWindow());
  const int* inUse = frame.ViewportSize; // the image covers the viewport
  // A whole frame at the viewport's size is shown pixel for pixel; a smaller
  // image (ImageSampleDistance > 1) or a progressive frame's blocks are
  // filtered up by the display helper, as the ray-cast mapper shows them.
  if (inUse[0] == frame.Viewport[0] && inUse[1] == frame.Viewport[1] &&
    frame.Stats.blocksRendered == frame.Stats.hashBlocks)
  {
    if (!I.Exact.Draw(
          ren, I.Image.rgba8.data(), inUse[0], inUse[1], depth > 0 ? depth : CentreDepth(ren, vol)))
    {
      vtkErrorMacro("The window could not take the image as a texture (its graphics "
                    "resources released and not yet made again?); this frame is not drawn.");
    }
  }
  else
  {
    // The display helper wants a power-of-two RGBA8 texture: the engine's
    // bytes themselves when the image is one, else copied into one.
    int memorySize[2] = {NextPowerOfTwo(inUse[0]), NextPowerOfTwo(inUse[1])};
    unsigned char* texture = I.Image.rgba8.data();
    if (memorySize[0] != inUse[0] || memorySize[1] != inUse[1])
    {
      I.Texture.resize(static_cast<size_t>(memorySize[0]) * memorySize[1] * 4);
      for (int j = 0; j < inUse[1]; ++j)
        std::copy_n(&I.Image.rgba8[static_cast<size_t>(j) * inUse[0] * 4], inUse[0] * 4,
          &I.Texture[static_cast<size_t>(j) * memorySize[0] * 4]);
      texture = I.Texture.data();
    }
    int origin[2] = {0, 0};
    I.Display->RenderTexture(
      vol, ren, memorySize, frame.ViewportSize, frame.ViewportSize, origin, depth, texture);
  }
  I.Timer->StopTimer();
  this->LastDisplayTime = vtkTimerLog::GetUniversalTime() - displayStart;
  this->LastRenderTime = I.Timer->GetElapsedTime();
  this->TimeToDraw = this->LastRenderTime;
  I.RenderTimes[{ren, vol}] = this->LastRenderTime;
  if (frame.Stats.blocksRendered == frame.Stats.hashBlocks)
  {
    I.FullFrameSeconds = this->LastRenderTime;
  }
}

void vtkCellProjectionMapper::RepairTextureUnits(vtkRenderWindow* win)
{
  // vtkOpenGLRenderWindow::ReleaseGraphicsResources (VTK 9.1 to 9.6) gives
  // the window's state a new texture unit manager and never initializes it,
  // so every texture drawn after it fails: VTK 9.6 then aborts in
  // vtkTextureObject::Bind, inside the display helper. The units are the
  // context's own, so asking the current context for them is safe.
  auto* glwin = vtkOpenGLRenderWindow::SafeDownCast(win);
  vtkOpenGLState* state = glwin ? glwin->GetState() : nullptr;
  vtkTextureUnitManager* units = state ? state->GetTextureUnitManager() : nullptr;
  if (units && units->GetNumberOfTextureUnits() == 0)
  {
    glwin->MakeCurrent();
    units->Initialize();
    vtkDebugMacro("initialized the window's texture units after a release: "
      << units->GetNumberOfTextureUnits());
  }
}

int vtkCellProjectionMapper::BlocksForThisFrame(vtkVolume* vol)
{
  // All blocks unless interaction leaves less time than a full frame took.
  const Internals& I = *this->Impl;
  if (!this->ProgressiveRendering || I.FullFrameSeconds <= 0)
    return -1;
  const double allocated = vol->GetAllocatedRenderTime();
  if (!(allocated > 0) || allocated >= I.FullFrameSeconds)
    return -1;
  const int blocks = cellproj::plannedHashBlocks(this->NumberOfHashBlocks, 1);
  // A full frame's time, spread over the blocks it would have had.
  const double perBlock = I.FullFrameSeconds / blocks;
  return std::max(1, std::min(blocks, static_cast<int>(allocated / perBlock)));
}

vtkImageData* vtkCellProjectionMapper::GetImage()
{
  Internals& I = *this->Impl;
  const cellproj::Image& img = I.Partial ? *I.Partial : I.Image;
  const size_t floats = static_cast<size_t>(img.width) * img.height * 4;
  // A GPU frame left its floats on the device (only the bytes came back).
  const std::vector<float>* src = &img.rgba;
  if (img.rgba.size() != floats)
  {
    if (I.Engine && I.Engine->readFloatImage(I.DeviceFloats) && I.DeviceFloats.size() == floats)
      src = &I.DeviceFloats;
    else
    {
      vtkErrorMacro("The float image of the last frame is not available.");
      I.Result->Initialize();
      return I.Result;
    }
  }
  I.Result->SetDimensions(img.width, img.height, 1);
  vtkNew<vtkFloatArray> rgba;
  rgba->SetName("RGBA");
  rgba->SetNumberOfComponents(4);
  rgba->SetNumberOfTuples(static_cast<vtkIdType>(img.width) * img.height);
  std::copy(src->begin(), src->end(), rgba->GetPointer(0));
  I.Result->GetPointData()->SetScalars(rgba);
  return I.Result;
}

void vtkCellProjectionMapper::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Backend: " << this->GetBackendAsString() << "\n";
  os << indent << "LastBackendUsed: " << this->Impl->LastBackend << "\n";
  os << indent << "AverageIPScalarRange: " << this->AverageIPScalarRange[0] << ", "
     << this->AverageIPScalarRange[1] << "\n";
  os << indent << "Integration: " << (this->Integration == INTEGRATION_EXACT ? "Exact" : "Sampled")
     << "\n";
  os << indent
     << "ShadingGradient: " << (this->ShadingGradient == GRADIENT_CELL ? "Cell" : "Smooth") << "\n";
  os << indent << "NumberOfSamples: " << this->NumberOfSamples << "\n";
  os << indent << "NumberOfThreads: " << this->NumberOfThreads << "\n";
  os << indent << "TerminationOpacity: " << this->TerminationOpacity << "\n";
  os << indent << "ImageSampleDistance: " << this->ImageSampleDistance << "\n";
  os << indent << "MinimumImageSampleDistance: " << this->MinimumImageSampleDistance << "\n";
  os << indent << "MaximumImageSampleDistance: " << this->MaximumImageSampleDistance << "\n";
  os << indent << "AutoAdjustSampleDistances: " << this->AutoAdjustSampleDistances << "\n";
  os << indent << "IntermixIntersectingGeometry: " << this->IntermixIntersectingGeometry << "\n";
  os << indent << "LastRenderTime: " << this->LastRenderTime << "\n";
  os << indent << "LastEngineTime: " << this->LastEngineTime << "\n";
  os << indent << "LastDisplayTime: " << this->LastDisplayTime << "\n";
  os << indent << "NumberOfIntersectionRecords: " << this->NumberOfIntersectionRecords << "\n";
  os << indent << "NumberOfTetrahedra: " << this->NumberOfTetrahedra << "\n";
  os << indent << "NumberOfHashBlocks: " << this->NumberOfHashBlocks << "\n";
  os << indent << "MemoryBudget: " << this->MemoryBudget << "\n";
  os << indent << "ProgressiveRendering: " << this->ProgressiveRendering << "\n";
  os << indent << "CUDADevice: " << this->CUDADevice << " (used: " << this->CUDADeviceUsed << ")\n";
  os << indent << "NumberOfBlocksRendered: " << this->NumberOfBlocksRendered << " of "
     << this->NumberOfBlocks << "\n";
}
