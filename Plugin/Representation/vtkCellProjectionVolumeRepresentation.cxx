// SPDX-License-Identifier: BSD-3-Clause
#include "vtkCellProjectionVolumeRepresentation.h"

#include "vtkCellProjectionMapper.h"
#include "vtkContourValues.h"
#include "vtkObjectFactory.h"
#include "vtkPVLODVolume.h"
#include "vtkVolumeProperty.h"

vtkStandardNewMacro(vtkCellProjectionVolumeRepresentation);

//----------------------------------------------------------------------------
vtkCellProjectionVolumeRepresentation::vtkCellProjectionVolumeRepresentation()
{
  this->AddVolumeMapper(GetCellProjectionMapperName(), this->CellProjectionMapper);
  this->Superclass::SetActiveVolumeMapper(GetCellProjectionMapperName());
}

//----------------------------------------------------------------------------
vtkCellProjectionVolumeRepresentation::~vtkCellProjectionVolumeRepresentation() = default;

//----------------------------------------------------------------------------
void vtkCellProjectionVolumeRepresentation::SetActiveVolumeMapper(const char*)
{
  // The inherited "SelectMapper" property pushes ParaView's default
  // ("Projected tetra") here; this representation exists to use our mapper.
  this->Superclass::SetActiveVolumeMapper(GetCellProjectionMapperName());
}

//----------------------------------------------------------------------------
void vtkCellProjectionVolumeRepresentation::SetBackend(int backend)
{
  this->CellProjectionMapper->SetBackend(backend);
}

//----------------------------------------------------------------------------
int vtkCellProjectionVolumeRepresentation::GetBackend()
{
  return this->CellProjectionMapper->GetBackend();
}

//----------------------------------------------------------------------------
void vtkCellProjectionVolumeRepresentation::SetIntegration(int integration)
{
  this->CellProjectionMapper->SetIntegration(integration);
}

//----------------------------------------------------------------------------
int vtkCellProjectionVolumeRepresentation::GetIntegration()
{
  return this->CellProjectionMapper->GetIntegration();
}

//----------------------------------------------------------------------------
void vtkCellProjectionVolumeRepresentation::SetNumberOfSamples(int samples)
{
  this->CellProjectionMapper->SetNumberOfSamples(samples);
}

//----------------------------------------------------------------------------
int vtkCellProjectionVolumeRepresentation::GetNumberOfSamples()
{
  return this->CellProjectionMapper->GetNumberOfSamples();
}

//----------------------------------------------------------------------------
void vtkCellProjectionVolumeRepresentation::SetNumberOfThreads(int threads)
{
  this->CellProjectionMapper->SetNumberOfThreads(threads);
}

//----------------------------------------------------------------------------
int vtkCellProjectionVolumeRepresentation::GetNumberOfThreads()
{
  return this->CellProjectionMapper->GetNumberOfThreads();
}

//----------------------------------------------------------------------------
void vtkCellProjectionVolumeRepresentation::SetNumberOfHashBlocks(int blocks)
{
  this->CellProjectionMapper->SetNumberOfHashBlocks(blocks);
}

//----------------------------------------------------------------------------
int vtkCellProjectionVolumeRepresentation::GetNumberOfHashBlocks()
{
  return this->CellProjectionMapper->GetNumberOfHashBlocks();
}

//----------------------------------------------------------------------------
void vtkCellProjectionVolumeRepresentation::SetMemoryBudgetMiB(int mib)
{
  this->CellProjectionMapper->SetMemoryBudget(static_cast<vtkTypeInt64>(mib) << 20);
}

//----------------------------------------------------------------------------
int vtkCellProjectionVolumeRepresentation::GetMemoryBudgetMiB()
{
  return static_cast<int>(this->CellProjectionMapper->GetMemoryBudget() >> 20);
}

//----------------------------------------------------------------------------
void vtkCellProjectionVolumeRepresentation::SetProgressiveRendering(int on)
{
  this->CellProjectionMapper->SetProgressiveRendering(on);
}

//----------------------------------------------------------------------------
int vtkCellProjectionVolumeRepresentation::GetProgressiveRendering()
{
  return this->CellProjectionMapper->GetProgressiveRendering();
}

//----------------------------------------------------------------------------
void vtkCellProjectionVolumeRepresentation::SetBlendMode(int mode)
{
  this->CellProjectionMapper->SetBlendMode(mode);
}

//----------------------------------------------------------------------------
int vtkCellProjectionVolumeRepresentation::GetBlendMode()
{
  return this->CellProjectionMapper->GetBlendMode();
}

//----------------------------------------------------------------------------
void vtkCellProjectionVolumeRepresentation::SetIsosurfaceValue(int i, double value)
{
  this->Property->GetIsoSurfaceValues()->SetValue(i, value);
}

//----------------------------------------------------------------------------
void vtkCellProjectionVolumeRepresentation::SetNumberOfIsosurfaces(int number)
{
  this->Property->GetIsoSurfaceValues()->SetNumberOfContours(number);
}

//----------------------------------------------------------------------------
void vtkCellProjectionVolumeRepresentation::SetShadingGradient(int gradient)
{
  this->CellProjectionMapper->SetShadingGradient(gradient);
}

//----------------------------------------------------------------------------
int vtkCellProjectionVolumeRepresentation::GetShadingGradient()
{
  return this->CellProjectionMapper->GetShadingGradient();
}

//----------------------------------------------------------------------------
void vtkCellProjectionVolumeRepresentation::SetShade(bool on)
{
  this->Property->SetShade(on ? 1 : 0);
}

//----------------------------------------------------------------------------
int vtkCellProjectionVolumeRepresentation::GetShade()
{
  return this->Actor->GetProperty()->GetShade(0);
}

//----------------------------------------------------------------------------
void vtkCellProjectionVolumeRepresentation::SetAmbient(double value)
{
  this->Property->SetAmbient(value);
}

//----------------------------------------------------------------------------
double vtkCellProjectionVolumeRepresentation::GetAmbient()
{
  return this->Actor->GetProperty()->GetAmbient(0);
}

//----------------------------------------------------------------------------
void vtkCellProjectionVolumeRepresentation::SetDiffuse(double value)
{
  this->Property->SetDiffuse(value);
}

//----------------------------------------------------------------------------
double vtkCellProjectionVolumeRepresentation::GetDiffuse()
{
  return this->Actor->GetProperty()->GetDiffuse(0);
}

//----------------------------------------------------------------------------
void vtkCellProjectionVolumeRepresentation::SetSpecular(double value)
{
  this->Property->SetSpecular(value);
}

//----------------------------------------------------------------------------
double vtkCellProjectionVolumeRepresentation::GetSpecular()
{
  return this->Actor->GetProperty()->GetSpecular(0);
}

//----------------------------------------------------------------------------
void vtkCellProjectionVolumeRepresentation::SetSpecularPower(double value)
{
  this->Property->SetSpecularPower(value);
}

//----------------------------------------------------------------------------
double vtkCellProjectionVolumeRepresentation::GetSpecularPower()
{
  return this->Actor->GetProperty()->GetSpecularPower(0);
}

//----------------------------------------------------------------------------
void vtkCellProjectionVolumeRepresentation::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "CellProjectionMapper:\n";
  this->CellProjectionMapper->PrintSelf(os, indent.GetNextIndent());
}
