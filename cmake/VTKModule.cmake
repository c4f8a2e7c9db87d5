# SPDX-License-Identifier: BSD-3-Clause
# Builds the vtkCellProjectionMapper VTK module against VTK, its Python
# wrapping, and its tests (Testing/, beside the module as VTK's layout has it).
vtk_module_scan(
  MODULE_FILES      "${CMAKE_SOURCE_DIR}/vtkCellProjectionMapper/vtk.module"
  REQUEST_MODULES   CellProjection::vtkCellProjectionMapper
  PROVIDES_MODULES  cellproj_modules
  ENABLE_TESTS      "${BUILD_TESTING}")

# Where the Python package goes, in the build tree and under the prefix (the
# tests, added by vtk_module_build below, need it). Under scikit-build-core
# (pip install .) the prefix is the wheel's site-packages, and the module's
# libraries go into the package beside the extension that loads them.
# The wheel needs no headers or CMake package.
if(SKBUILD)
  set(CELLPROJ_PYTHON_SITE ".")
  set(cellproj_library_destination "cellprojection")
  set(cellproj_cmake_destination "cellprojection/cmake")
  set(cellproj_install_headers OFF)
  set(cellproj_library_version "") # a wheel holds files, not the soname links
  set(CMAKE_INSTALL_RPATH "$ORIGIN")
else()
  set(CELLPROJ_PYTHON_SITE "${CMAKE_INSTALL_LIBDIR}/python3/dist-packages")
  set(cellproj_library_destination "${CMAKE_INSTALL_LIBDIR}")
  set(cellproj_cmake_destination "${CMAKE_INSTALL_LIBDIR}/cmake/cellprojection")
  set(cellproj_install_headers ON)
  set(cellproj_library_version "${PROJECT_VERSION}")
endif()

# Baselines live in the source tree as plain files; ExternalData only needs
# somewhere to look for content links, of which there are none.
set(ExternalData_OBJECT_STORES "${CMAKE_BINARY_DIR}/ExternalData/Objects")

vtk_module_build(
  MODULES             ${cellproj_modules}
  INSTALL_EXPORT      CellProjection
  ARCHIVE_DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  LIBRARY_DESTINATION "${cellproj_library_destination}"
  HEADERS_DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/cellprojection"
  INSTALL_HEADERS     "${cellproj_install_headers}"
  CMAKE_DESTINATION   "${cellproj_cmake_destination}"
  VERSION             "${cellproj_library_version}"
  TEST_DIRECTORY_NAME "../Testing"
  TEST_DATA_TARGET    CellProjectionData
  TEST_INPUT_DATA_DIRECTORY  "${CMAKE_SOURCE_DIR}/Testing"
  TEST_OUTPUT_DATA_DIRECTORY "${CMAKE_BINARY_DIR}/ExternalData/Testing"
  TEST_OUTPUT_DIRECTORY      "${CMAKE_BINARY_DIR}/Testing/Temporary")

if(BUILD_TESTING)
  include(ExternalData)
  ExternalData_Add_Target(CellProjectionData)
endif()

if(CELLPROJ_WRAP_PYTHON)
  find_package(Python3 REQUIRED COMPONENTS Interpreter Development)
  vtk_module_wrap_python(
    MODULES             ${cellproj_modules}
    TARGET              CellProjection::Python
    PYTHON_PACKAGE      "cellprojection"
    MODULE_DESTINATION  "${CELLPROJ_PYTHON_SITE}"
    CMAKE_DESTINATION   "${cellproj_cmake_destination}"
    LIBRARY_DESTINATION "${cellproj_library_destination}"
    INSTALL_HEADERS     OFF
    BUILD_STATIC        OFF
    INSTALL_EXPORT      CellProjectionPython)
  include("${CMAKE_SOURCE_DIR}/python/CellProjectionPythonPackage.cmake")
endif()

# The C++ benchmark beside VTK's ray-cast mapper (bench/vtk).
if(CELLPROJ_BUILD_BENCHMARKS)
  add_subdirectory("${CMAKE_SOURCE_DIR}/bench/vtk" bench-vtk)
endif()
