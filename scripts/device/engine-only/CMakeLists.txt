# SPDX-License-Identifier: BSD-3-Clause
# The engine alone, for the GPU machine (no VTK, no installed GoogleTest):
# the engine with its CUDA backend, its tests, and the GPU benchmark.
# GoogleTest comes from the sources scripts/device/prepare.sh copies into
# .device/googletest.
cmake_minimum_required(VERSION 3.18)
if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES)
  set(CMAKE_CUDA_ARCHITECTURES 90) # the H100/H200 it runs on
endif()
project(CellProjectionEngineOnly LANGUAGES C CXX CUDA)

get_filename_component(CELLPROJ_REPO "${CMAKE_CURRENT_LIST_DIR}/../../.." ABSOLUTE)
set(CELLPROJ_GTEST_DIR "${CELLPROJ_REPO}/.device/googletest" CACHE PATH "GoogleTest sources")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CELLPROJ_ENABLE_CUDA ON)
set(CELLPROJ_ENABLE_OPENMP ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")

include(CTest)
include(GNUInstallDirs)
set(BUILD_GMOCK OFF CACHE BOOL "" FORCE)
set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
add_subdirectory("${CELLPROJ_GTEST_DIR}" googletest EXCLUDE_FROM_ALL)
list(PREPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_LIST_DIR}/cmake")

add_subdirectory("${CELLPROJ_REPO}/engine" engine)
include("${CELLPROJ_REPO}/engine/tests/CudaTests.cmake")
add_subdirectory("${CELLPROJ_REPO}/bench/gpu" bench)
set(CELLPROJ_REPO_ROOT "${CELLPROJ_REPO}")
add_subdirectory("${CELLPROJ_REPO}/bench/multigpu" multigpu)
