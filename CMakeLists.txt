# SPDX-License-Identifier: BSD-3-Clause
cmake_minimum_required(VERSION 3.16)
project(CellProjection VERSION 0.1.0 LANGUAGES C CXX)

# Direct volume rendering of tetrahedral meshes by cell projection
# (Okuyan & Gudukbay 2013): a VTK-free engine with serial, OpenMP and CUDA
# backends, the VTK mapper vtkCellProjectionMapper, and a ParaView plugin.

option(CELLPROJ_ENABLE_OPENMP "Build the OpenMP backend" ON)
option(CELLPROJ_ENABLE_CUDA "Build the CUDA backend" OFF)
option(CELLPROJ_BUILD_PARAVIEW_PLUGIN
  "Build the ParaView plugin (against ParaView's own VTK instead of VTK)" OFF)
option(CELLPROJ_WRAP_PYTHON "Wrap the mapper for Python" ON)
option(CELLPROJ_BUILD_BENCHMARKS
  "Build the benchmarks (bench/vtk beside VTK's mappers, bench/cpu's ceiling, bench/gpu, bench/multigpu's sort-last)" ON)
option(BUILD_SHARED_LIBS "Build the VTK module as a shared library" ON)
# The GPU machine's build (preset engine-only): the VTK-free engine, its
# tests and its benchmarks, with no VTK, Python or ParaView to find.
option(CELLPROJ_ENGINE_ONLY "Build only the engine, its tests and benchmarks (no VTK)" OFF)
set(CELLPROJ_GTEST_DIR "" CACHE PATH
  "GoogleTest's sources, built with the project (where GoogleTest is not installed)")

# AddressSanitizer and UndefinedBehaviorSanitizer over the project's own
# code (scripts/test_sanitizers.sh): every UB report is an error.
option(CELLPROJ_SANITIZE "Build with -fsanitize=address,undefined" OFF)
if(CELLPROJ_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# The project's own C++ files fail on a deprecated VTK or ParaView call
# (scripts/test_in_debian.sh sets it on the newest stack), so that a newer
# VTK's deprecations are found before they become removals.
option(CELLPROJ_WERROR_DEPRECATED "Make deprecated-declarations warnings errors" OFF)
if(CELLPROJ_WERROR_DEPRECATED)
  add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-Werror=deprecated-declarations>)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

if(CELLPROJ_ENABLE_CUDA)
  if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES)
    # Hopper (the H100/H200 we test on) and Turing, the oldest we promise
    # (CUDA 13 no longer builds for Volta).
    set(CMAKE_CUDA_ARCHITECTURES 75 90)
  endif()
  enable_language(CUDA)
endif()

include(CTest)
include(GNUInstallDirs)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}")

if(BUILD_TESTING AND CELLPROJ_GTEST_DIR)
  set(BUILD_GMOCK OFF CACHE BOOL "" FORCE)
  set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
  # Static, so that the test programs run where they are copied to alone
  # (scripts/device/prepare.sh --prebuilt).
  set(BUILD_SHARED_LIBS OFF)
  add_subdirectory("${CELLPROJ_GTEST_DIR}" googletest EXCLUDE_FROM_ALL)
  unset(BUILD_SHARED_LIBS) # the cache option's value again
  list(PREPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake/gtest-from-sources")
endif()

add_subdirectory(engine)
set(CELLPROJ_REPO_ROOT "${CMAKE_CURRENT_SOURCE_DIR}")
if(CELLPROJ_BUILD_BENCHMARKS)
  add_subdirectory(bench/cpu)
  add_subdirectory(bench/gpu)
  add_subdirectory(bench/multigpu)
endif()
if(CELLPROJ_ENGINE_ONLY)
  return()
endif()

if(CELLPROJ_BUILD_PARAVIEW_PLUGIN)
  # Finds ParaView itself (Debian's paraview-dev needs some help there).
  include(cmake/ParaViewPlugin.cmake)
else()
  set(cellproj_vtk_components
    CommonCore CommonDataModel CommonExecutionModel CommonMath CommonSystem
    FiltersCore FiltersGeneral FiltersSources ImagingCore ImagingSources
    InteractionStyle IOImage IOLegacy IOXML RenderingCore RenderingOpenGL2
    RenderingVolume RenderingVolumeOpenGL2 TestingCore TestingRendering)
  if(CELLPROJ_WRAP_PYTHON)
    list(APPEND cellproj_vtk_components Python WrappingPythonCore)
  endif()
  find_package(VTK 9.1 REQUIRED COMPONENTS ${cellproj_vtk_components})
  include(cmake/VTKModule.cmake)
endif()
