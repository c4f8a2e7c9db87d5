# SPDX-License-Identifier: BSD-3-Clause
set(classes
  vtkCellProjectionMapper)
# Adapters from VTK to the engine; internal, not wrapped.
set(private_sources
  vtkCellProjectionBlend.cxx
  vtkCellProjectionColorMap.cxx
  vtkCellProjectionDevice.cxx
  vtkCellProjectionDisplay.cxx
  vtkCellProjectionMesh.cxx
  vtkCellProjectionShading.cxx
  vtkCellProjectionView.cxx)
set(private_headers
  vtkCellProjectionBlend.h
  vtkCellProjectionColorMap.h
  vtkCellProjectionDevice.h
  vtkCellProjectionDisplay.h
  vtkCellProjectionMesh.h
  vtkCellProjectionShading.h
  vtkCellProjectionView.h)

vtk_module_add_module(CellProjection::vtkCellProjectionMapper
  CLASSES ${classes}
  SOURCES ${private_sources}
  PRIVATE_HEADERS ${private_headers})
# The engine is a static, PIC library folded into the module.
vtk_module_link(CellProjection::vtkCellProjectionMapper PRIVATE CellProjectionEngine)
