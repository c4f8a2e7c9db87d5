# SPDX-License-Identifier: BSD-3-Clause
# The ParaView side of the plugin: a vtkUnstructuredGridVolumeRepresentation
# whose volume is drawn by vtkCellProjectionMapper.
vtk_module_add_module(CellProjection::vtkCellProjectionRepresentation
  CLASSES vtkCellProjectionVolumeRepresentation)
