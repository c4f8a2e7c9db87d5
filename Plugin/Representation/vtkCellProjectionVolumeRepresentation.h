// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkCellProjectionVolumeRepresentation
 * @brief   ParaView volume representation for unstructured grids that renders
 *          with vtkCellProjectionMapper.
 *
 * This is vtkUnstructuredGridVolumeRepresentation (preprocessing to
 * tetrahedra, LOD, ordered compositing / redistribution for parallel
 * rendering, colour and opacity transfer functions, scalar selection) with
 * one difference: the volume is always drawn by a vtkCellProjectionMapper.
 * The superclass keeps a table of named mappers; this class registers its
 * mapper there and pins the active mapper to it, so the stock "Select
 * Mapper" property (SetActiveVolumeMapper) cannot switch it away.
 *
 * The mapper's own settings are forwarded so that the server-manager XML can
 * expose them as representation properties.
 */

#ifndef vtkCellProjectionVolumeRepresentation_h
#define vtkCellProjectionVolumeRepresentation_h

#include "vtkCellProjectionMapper.h"               // for vtkCellProjectionMapper
#include "vtkCellProjectionRepresentationModule.h" // for export macro
#include "vtkNew.h"                                // for vtkNew
#include "vtkUnstructuredGridVolumeRepresentation.h"

class VTKCELLPROJECTIONREPRESENTATION_EXPORT vtkCellProjectionVolumeRepresentation
  : public vtkUnstructuredGridVolumeRepresentation
{
public:
  static vtkCellProjectionVolumeRepresentation* New();
  vtkTypeMacro(vtkCellProjectionVolumeRepresentation, vtkUnstructuredGridVolumeRepresentation);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /**
   * Name under which the mapper is registered with the superclass.
   */
  static const char* GetCellProjectionMapperName() { return "Cell Projection"; }

  /**
   * Always selects the cell-projection mapper, whatever name is given.
   */
  void SetActiveVolumeMapper(const char* name) override;

  /**
   * The mapper used to draw the volume.
   */
  vtkCellProjectionMapper* GetCellProjectionMapper() { return this->CellProjectionMapper; }

  ///@{
  /**
   * Forwarded to vtkCellProjectionMapper.
   */
  void SetBackend(int backend);
  int GetBackend();
  void SetIntegration(int integration);
  int GetIntegration();
  void SetNumberOfSamples(int samples);
  int GetNumberOfSamples();
  void SetNumberOfThreads(int threads);
  int GetNumberOfThreads();
  void SetNumberOfHashBlocks(int blocks);
  int GetNumberOfHashBlocks();
  // In MiB here (ParaView's int properties); the mapper takes bytes.
  void SetMemoryBudgetMiB(int mib);
  int GetMemoryBudgetMiB();
  void SetProgressiveRendering(int on);
  int GetProgressiveRendering();
  void SetBlendMode(int mode);
  int GetBlendMode();
  void SetShadingGradient(int gradient);
  int GetShadingGradient();
  ///@}

  ///@{
  /**
   * The isovalues of isosurface blending, in the volume property (as
   * ParaView's image volume representation keeps them).
   */
  void SetIsosurfaceValue(int i, double value);
  void SetNumberOfIsosurfaces(int number);
  ///@}

  ///@{
  /**
   * Shading, in the volume property (all components; the mapper reads
   * component 0), as vtkImageVolumeRepresentation sets it: ParaView's
   * vtkVolumeRepresentation has no such setters and the unstructured grid
   * representation we derive from has none either. The getters read back
   * the property of the actor the mapper renders.
   */
  void SetShade(bool on);
  int GetShade();
  void SetAmbient(double value);
  double GetAmbient();
  void SetDiffuse(double value);
  double GetDiffuse();
  void SetSpecular(double value);
  double GetSpecular();
  void SetSpecularPower(double value);
  double GetSpecularPower();
  ///@}

protected:
  vtkCellProjectionVolumeRepresentation();
  ~vtkCellProjectionVolumeRepresentation() override;

  vtkNew<vtkCellProjectionMapper> CellProjectionMapper;

private:
  vtkCellProjectionVolumeRepresentation(const vtkCellProjectionVolumeRepresentation&) = delete;
  void operator=(const vtkCellProjectionVolumeRepresentation&) = delete;
};

#endif
