// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkCellProjectionMapper
 * @brief   Cell-projection volume mapper for tetrahedral unstructured grids.
 *
 * A drop-in replacement for vtkUnstructuredGridVolumeRayCastMapper and
 * vtkProjectedTetrahedraMapper. It implements the cell-projection algorithm of
 * Okuyan & Gudukbay (2013): project the vertices, extract the intersection
 * records of each tetrahedron's silhouette, compute and sort each pixel's
 * intersection effects, and composite them front to back. With the default
 * exact integration, every ray segment is split at the transfer function's
 * control points and integrated in closed form, so images show no banding at
 * any zoom; shared faces, edges and vertices are counted exactly once, so
 * tetrahedralized grids show no cracks.
 *
 * It reads the vtkVolumeProperty's colour transfer function (or grey
 * function), scalar opacity function and ScalarOpacityUnitDistance: extinction
 * is opacity / unit distance, as in VTK's unstructured-grid ray integrators.
 * Point scalars are linear inside each tetrahedron; cell scalars are constant.
 * Cells that are not tetrahedra are tetrahedralized (vtkDataSetTriangleFilter).
 *
 * The image is composited over the frame buffer like the ray-cast mapper's
 * (premultiplied RGBA, no depth written), at ImageSampleDistance 1 one sample
 * per pixel centre, shown in exactly that pixel. With
 * IntermixIntersectingGeometry on, rays stop at opaque geometry already in the
 * z-buffer.
 *
 * Clipping planes (vtkAbstractMapper::AddClippingPlane, world coordinates,
 * the side the normal points to kept, as vtkBoxWidget cropping uses them): up
 * to six; each ray keeps the part inside all of them, so the cut is exact and
 * has no cracks. More than six: a warning, the first six are used.
 *
 * Blend modes (SetBlendMode, with vtkVolumeMapper's values, so that
 * VTK's and ParaView's settings carry over): composite, maximum and minimum
 * intensity, average intensity (over AverageIPScalarRange), additive and
 * isosurface (the vtkVolumeProperty's GetIsoSurfaceValues(), at most 16).
 * Each is exact on every ray segment and means what it means in
 * vtkGPUVolumeRayCastMapper: the extremes are coloured by the transfer
 * functions at the extreme scalar; average and additive give grey from
 * opacity x scalar, the scalar mapped from its range to [0, 1], the sum
 * taken per ScalarOpacityUnitDistance; isosurfaces are composited front to
 * back in the transfer functions' colour and opacity at each isovalue.
 * Slice blending is not supported: a warning, and the frame is composited.
 * Shading (vtkVolumeProperty::ShadeOn, with its Ambient, Diffuse, Specular
 * and SpecularPower of component 0) lights composite and isosurface
 * blending, as in vtkGPUVolumeRayCastMapper, with the renderer's lights
 * that are switched on (headlight, scene and camera lights, a vtkLightKit;
 * up to eight) and its TwoSidedLighting: colour c becomes c (ambient +
 * diffuse sum of the lights' n.l) + specular sum of (n.h)^power, the normal
 * n from the scalar's gradient (ShadingGradient: smooth vertex gradients by
 * default, or each tetrahedron's own). Where the gradient is zero (cell
 * data) there is no normal: ambient light only. Positional lights are
 * taken at each segment's midpoint.
 *
 * Backends: Serial (the reference), OpenMP, CUDA; Auto picks CUDA when a device
 * is present, else OpenMP. A backend that fails falls back to OpenMP for that
 * frame with a warning.
 */
#ifndef vtkCellProjectionMapper_h
#define vtkCellProjectionMapper_h

#include "vtkCellProjectionMapperModule.h" // For export macro
#include "vtkUnstructuredGridVolumeMapper.h"

#include <memory> // For std::unique_ptr

class vtkImageData;
class vtkRayCastImageDisplayHelper;
class vtkRenderWindow;
class vtkRenderer;
class vtkTimerLog;
class vtkVolume;
class vtkWindow;

class VTKCELLPROJECTIONMAPPER_EXPORT vtkCellProjectionMapper
  : public vtkUnstructuredGridVolumeMapper
{
public:
  static vtkCellProjectionMapper* New();
  vtkTypeMacro(vtkCellProjectionMapper, vtkUnstructuredGridVolumeMapper);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum BackendType
  {
    BACKEND_AUTO = 0,
    BACKEND_SERIAL = 1,
    BACKEND_OPENMP = 2,
    BACKEND_CUDA = 3
  };

  /**
   * The blend modes vtkUnstructuredGridVolumeMapper lacks, with the values
   * of vtkVolumeMapper::BlendModes (COMPOSITE_BLEND and
   * MAXIMUM_INTENSITY_BLEND are the superclass's).
   */
  enum ExtraBlendModes
  {
    MINIMUM_INTENSITY_BLEND = 2,
    AVERAGE_INTENSITY_BLEND = 3,
    ADDITIVE_BLEND = 4,
    ISOSURFACE_BLEND = 5
  };

  ///@{
  /**
   * Set the blend mode to one that vtkUnstructuredGridVolumeMapper has no
   * setter for.
   */
  void SetBlendModeToMinimumIntensity() { this->SetBlendMode(MINIMUM_INTENSITY_BLEND); }
  void SetBlendModeToAverageIntensity() { this->SetBlendMode(AVERAGE_INTENSITY_BLEND); }
  void SetBlendModeToAdditive() { this->SetBlendMode(ADDITIVE_BLEND); }
  void SetBlendModeToIsoSurface() { this->SetBlendMode(ISOSURFACE_BLEND); }
  ///@}

  ///@{
  /**
   * The scalars that average-intensity blending takes, as in
   * vtkVolumeMapper. Default: all.
   */
  vtkSetVector2Macro(AverageIPScalarRange, double);
  vtkGetVectorMacro(AverageIPScalarRange, double, 2);
  ///@}

  enum IntegrationType
  {
    INTEGRATION_EXACT = 0,
    INTEGRATION_SAMPLED = 1
  };

  enum ShadingGradientType
  {
    GRADIENT_SMOOTH = 0,
    GRADIENT_CELL = 1
  };

  ///@{
  /**
   * Where shading (ShadeOn) takes its normal from. GRADIENT_SMOOTH
   * (default): each vertex's gradient, the volume-weighted mean of its
   * tetrahedra's, interpolated inside each tetrahedron; a composited segment
   * is lit with the normal at its midpoint, an isosurface at its crossing.
   * It is the default because a field sampled on a grid and cut into
   * tetrahedra has a gradient that jumps from tetrahedron to tetrahedron,
   * and lit by those gradients every tetrahedron's facet shows.
   * GRADIENT_CELL: the linear interpolant's own gradient, constant in each
   * tetrahedron, so the lighting is constant along each segment and the
   * shaded integral exact; what vtkGPUVolumeRayCastMapper shows of the same
   * field resampled finely to image data.
   */
  vtkSetClampMacro(ShadingGradient, int, GRADIENT_SMOOTH, GRADIENT_CELL);
  vtkGetMacro(ShadingGradient, int);
  void SetShadingGradientToSmooth() { this->SetShadingGradient(GRADIENT_SMOOTH); }
  void SetShadingGradientToCell() { this->SetShadingGradient(GRADIENT_CELL); }
  ///@}

  ///@{
  /**
   * Which backend renders. Default: BACKEND_AUTO.
   */
  vtkSetClampMacro(Backend, int, BACKEND_AUTO, BACKEND_CUDA);
  vtkGetMacro(Backend, int);
  void SetBackendToAuto() { this->SetBackend(BACKEND_AUTO); }
  void SetBackendToSerial() { this->SetBackend(BACKEND_SERIAL); }
  void SetBackendToOpenMP() { this->SetBackend(BACKEND_OPENMP); }
  void SetBackendToCUDA() { this->SetBackend(BACKEND_CUDA); }
  const char* GetBackendAsString();
  ///@}

  /**
   * The backend that rendered the last frame ("Serial", "OpenMP", "CUDA"), or
   * "" before the first frame.
   */
  const char* GetLastBackendUsed();

  ///@{
  /**
   * How each ray segment is integrated. INTEGRATION_EXACT (default) is exact
   * for piecewise-linear transfer functions; INTEGRATION_SAMPLED takes
   * NumberOfSamples constant pieces per tetrahedron, as the paper does.
   */
  vtkSetClampMacro(Integration, int, INTEGRATION_EXACT, INTEGRATION_SAMPLED);
  vtkGetMacro(Integration, int);
  void SetIntegrationToExact() { this->SetIntegration(INTEGRATION_EXACT); }
  void SetIntegrationToSampled() { this->SetIntegration(INTEGRATION_SAMPLED); }
  vtkSetClampMacro(NumberOfSamples, int, 1, 4096);
  vtkGetMacro(NumberOfSamples, int);
  ///@}

  ///@{
  /**
   * Threads of the OpenMP backend; 0 (default) uses all cores.
   */
  vtkSetClampMacro(NumberOfThreads, int, 0, 4096);
  vtkGetMacro(NumberOfThreads, int);
  ///@}

  ///@{
  /**
   * Accumulated opacity at which a ray stops (early ray termination).
   * Default 0.999.
   */
  vtkSetClampMacro(TerminationOpacity, float, 0.5f, 1.0f);
  vtkGetMacro(TerminationOpacity, float);
  ///@}

  ///@{
  /**
   * As in vtkUnstructuredGridVolumeRayCastMapper: the image is rendered at
   * (viewport size / ImageSampleDistance) and stretched over the viewport;
   * with AutoAdjustSampleDistances on, the distance adapts to the volume's
   * allocated render time within [Minimum, Maximum]ImageSampleDistance.
   */
  vtkSetClampMacro(ImageSampleDistance, float, 0.1f, 100.0f);
  vtkGetMacro(ImageSampleDistance, float);
  vtkSetClampMacro(MinimumImageSampleDistance, float, 0.1f, 100.0f);
  vtkGetMacro(MinimumImageSampleDistance, float);
  vtkSetClampMacro(MaximumImageSampleDistance, float, 0.1f, 100.0f);
  vtkGetMacro(MaximumImageSampleDistance, float);
  vtkSetClampMacro(AutoAdjustSampleDistances, vtkTypeBool, 0, 1);
  vtkGetMacro(AutoAdjustSampleDistances, vtkTypeBool);
  vtkBooleanMacro(AutoAdjustSampleDistances, vtkTypeBool);
  ///@}

  ///@{
  /**
   * Stop rays at opaque geometry already rendered (read from the z-buffer).
   * Default on.
   */
  vtkSetClampMacro(IntermixIntersectingGeometry, vtkTypeBool, 0, 1);
  vtkGetMacro(IntermixIntersectingGeometry, vtkTypeBool);
  vtkBooleanMacro(IntermixIntersectingGeometry, vtkTypeBool);
  ///@}

  ///@{
  /**
   * Hash blocks (paper section 4): pixel (x, y) belongs to block
   * (x mod S, y mod S), so each block is a subsampling of the image. 0 (default)
   * lets the renderer choose from the memory budget; else 1, 4, 16 or 64.
   * Other values are refused with a warning (the value is kept).
   */
  virtual void SetNumberOfHashBlocks(int blocks);
  vtkGetMacro(NumberOfHashBlocks, int);
  ///@}

  ///@{
  /**
   * Working memory (bytes) the renderer keeps to beyond the mesh, whatever
   * the image size, by choosing tile sizes, hash blocks and passes itself.
   * 0 (default) means 1 GiB on the CPU and a quarter of the device's memory
   * (at least 1 GiB, at most half of what is free) with the CUDA backend.
   */
  vtkSetClampMacro(MemoryBudget, vtkTypeInt64, 0, VTK_TYPE_INT64_MAX);
  vtkGetMacro(MemoryBudget, vtkTypeInt64);
  ///@}

  ///@{
  /**
   * Progressive rendering (paper section 4.2). On (default): during
   * interaction, when the volume's allocated render time is shorter than a
   * full frame takes, only as many hash blocks as fit that time are rendered
   * (in the order that doubles resolution alternately in x and y) and the other
   * pixels show their nearest rendered one; the still render draws them all.
   * It replaces AutoAdjustSampleDistances while on. ProgressEvent reports the
   * fraction of blocks done; GetImage() holds the image so far.
   */
  vtkSetMacro(ProgressiveRendering, vtkTypeBool);
  vtkGetMacro(ProgressiveRendering, vtkTypeBool);
  vtkBooleanMacro(ProgressiveRendering, vtkTypeBool);
  ///@}

  ///@{
  /**
   * The CUDA device to render on. -1 (default): in an MPI run, the rank's
   * local rank modulo the visible devices (so the ranks of a node spread over
   * its GPUs), else device 0. GetCUDADeviceUsed() says which one the last
   * CUDA frame used (-1: none).
   */
  vtkSetClampMacro(CUDADevice, int, -1, 1024);
  vtkGetMacro(CUDADevice, int);
  vtkGetMacro(CUDADeviceUsed, int);
  ///@}

  /**
   * The last (or, during ProgressEvent, the current) image: float RGBA,
   * premultiplied, at the rendered size.
   */
  vtkImageData* GetImage();

  ///@{
  /**
   * Statistics of the last frame. LastEngineTime is the part of
   * LastRenderTime the backend took (the image computed and in host memory),
   * LastDisplayTime the part that turned it into a texture and drew it.
   */
  vtkGetMacro(LastRenderTime, double);
  vtkGetMacro(LastEngineTime, double);
  vtkGetMacro(LastDisplayTime, double);
  vtkGetMacro(NumberOfIntersectionRecords, vtkIdType);
  vtkGetMacro(NumberOfTetrahedra, vtkIdType);
  vtkGetMacro(NumberOfBlocksRendered, int);
  vtkGetMacro(NumberOfBlocks, int);
  ///@}

  /**
   * WARNING: INTERNAL METHOD - NOT INTENDED FOR GENERAL USE.
   * Renders the volume.
   */
  void Render(vtkRenderer* ren, vtkVolume* vol) override;

  void ReleaseGraphicsResources(vtkWindow*) override;

  /**
   * The bounds of the input's finite points. Points with a NaN or infinite
   * coordinate are not rendered (with a warning), so they do not widen the
   * bounds that the renderer's ResetCamera and clipping range use either.
   */
  double* GetBounds() VTK_SIZEHINT(6) override;
  void GetBounds(double bounds[6]) override { this->Superclass::GetBounds(bounds); }

protected:
  vtkCellProjectionMapper();
  ~vtkCellProjectionMapper() override;

  int Backend = BACKEND_AUTO;
  double AverageIPScalarRange[2] = {VTK_DOUBLE_MIN, VTK_DOUBLE_MAX};
  int Integration = INTEGRATION_EXACT;
  int ShadingGradient = GRADIENT_SMOOTH;
  int NumberOfSamples = 8;
  int NumberOfThreads = 0;
  float TerminationOpacity = 0.999f;
  float ImageSampleDistance = 1.0f;
  float MinimumImageSampleDistance = 1.0f;
  float MaximumImageSampleDistance = 10.0f;
  vtkTypeBool AutoAdjustSampleDistances = 1;
  vtkTypeBool IntermixIntersectingGeometry = 1;
  int NumberOfHashBlocks = 0;
  vtkTypeInt64 MemoryBudget = 0;
  vtkTypeBool ProgressiveRendering = 1;
  int CUDADevice = -1;
  int CUDADeviceUsed = -1;
  int NumberOfBlocksRendered = 0;
  int NumberOfBlocks = 0;

  double LastRenderTime = 0.0;
  double LastEngineTime = 0.0;
  double LastDisplayTime = 0.0;
  vtkIdType NumberOfIntersectionRecords = 0;
  vtkIdType NumberOfTetrahedra = 0;

private:
  vtkCellProjectionMapper(const vtkCellProjectionMapper&) = delete;
  void operator=(const vtkCellProjectionMapper&) = delete;

  // Blocks to render this frame (-1: all), from the allocated render time.
  int BlocksForThisFrame(vtkVolume* vol);
  // Gives the window back the texture units its release took away.
  void RepairTextureUnits(vtkRenderWindow* win);
  // Render's steps: the inputs checked and converted, the frame's view and
  // options, the engine (CUDA falling back to OpenMP), the image drawn.
  struct FrameSetup;
  void RenderFrame(vtkRenderer* ren, vtkVolume* vol);
  bool PrepareInputs(vtkVolume* vol);
  void SetUpFrame(vtkRenderer* ren, vtkVolume* vol, FrameSetup& frame);
  bool RenderWithFallback(FrameSetup& frame);
  void Display(vtkRenderer* ren, vtkVolume* vol, FrameSetup& frame);

  struct Internals;
  std::unique_ptr<Internals> Impl;
};

#endif
