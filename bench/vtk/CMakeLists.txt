# SPDX-License-Identifier: BSD-3-Clause
# The VTK-level benchmark: vtkCellProjectionMapper's backends beside VTK's own
# ray-cast and projected-tetrahedra mappers in one C++ program, so it also runs
# where there is no Python VTK (the GPU machine, with the runtime that
# scripts/device/prepare_vtk.sh carries).
add_executable(cellproj_bench_vtk bench_vtk.cxx)
target_link_libraries(cellproj_bench_vtk PRIVATE CellProjection::vtkCellProjectionMapper
  VTK::CommonCore VTK::FiltersGeneral VTK::ImagingCore VTK::IOImage VTK::IOXML VTK::RenderingCore
  VTK::RenderingOpenGL2 VTK::RenderingVolume VTK::RenderingVolumeOpenGL2 VTK::InteractionStyle)
vtk_module_autoinit(TARGETS cellproj_bench_vtk MODULES VTK::RenderingOpenGL2
  VTK::RenderingVolumeOpenGL2 VTK::InteractionStyle)

# Its export for the GPU peers (bench/gpu/peers) is what their reader takes.
if(BUILD_TESTING AND Python3_EXECUTABLE)
  add_test(NAME CellProjection-BenchVtk-Export
    COMMAND "${Python3_EXECUTABLE}" "${CMAKE_SOURCE_DIR}/Testing/Python/TestBenchExport.py"
      "$<TARGET_FILE:cellproj_bench_vtk>" "${CMAKE_SOURCE_DIR}" "${CMAKE_BINARY_DIR}/Testing/Temporary")
  set_tests_properties(CellProjection-BenchVtk-Export PROPERTIES
    LABELS "CellProjection;python" TIMEOUT 300 PASS_REGULAR_EXPRESSION "PASSED")
endif()
