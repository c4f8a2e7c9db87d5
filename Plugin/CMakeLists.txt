# SPDX-License-Identifier: BSD-3-Clause
# The CellProjection ParaView plugin: the vtkCellProjectionMapper module
# (sources in <repo>/vtkCellProjectionMapper, not copied), the representation
# module and the server-manager XML that adds "Cell Projection Volume" to
# unstructured grids. Both modules are built by paraview_add_plugin and land
# next to the plugin library.
paraview_add_plugin(CellProjection
  VERSION "${CELLPROJ_PLUGIN_VERSION}"
  MODULES
    CellProjection::vtkCellProjectionMapper
    CellProjection::vtkCellProjectionRepresentation
  MODULE_FILES
    "${CELLPROJ_SOURCE_ROOT}/vtkCellProjectionMapper/vtk.module"
    "${CMAKE_CURRENT_SOURCE_DIR}/Representation/vtk.module"
  SERVER_MANAGER_XML
    CellProjectionRepresentation.xml
  XML_DOCUMENTATION OFF)
