# SPDX-License-Identifier: BSD-3-Clause
# Sort-last rendering over several devices (engine only): the multi-GPU code
# path and its scaling benchmark; with CPU backends, a test of the same path.
add_executable(cellproj_sort_last sort_last.cxx
  "${CELLPROJ_REPO_ROOT}/vtkCellProjectionMapper/vtkCellProjectionDevice.cxx")
target_include_directories(cellproj_sort_last PRIVATE "${CELLPROJ_REPO_ROOT}/vtkCellProjectionMapper")
target_link_libraries(cellproj_sort_last PRIVATE CellProjectionEngineTesting)
find_package(Threads REQUIRED)
target_link_libraries(cellproj_sort_last PRIVATE Threads::Threads)
if(BUILD_TESTING)
  add_test(NAME CellProjection-SortLast-2ranks
    COMMAND cellproj_sort_last --ranks 2 --cells 24 --size 160 --frames 1 --backend auto --check)
  add_test(NAME CellProjection-SortLast-4ranks
    COMMAND cellproj_sort_last --ranks 4 --cells 24 --size 160 --frames 1 --backend auto --check)
  set_tests_properties(CellProjection-SortLast-2ranks CellProjection-SortLast-4ranks PROPERTIES
    LABELS "engine;multigpu" PASS_REGULAR_EXPRESSION "PASSED" TIMEOUT 300)
endif()
