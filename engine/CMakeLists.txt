# SPDX-License-Identifier: BSD-3-Clause
# The VTK-free rendering engine: plain structures in, premultiplied image out.
set(sources
  src/Backend.cxx
  src/CpuBackend.cxx
  src/cpu/NarrowCover.cxx
  src/cpu/RecordColors.cxx
  src/cpu/SortKeys.cxx
  src/cpu/TetRecords.cxx
  src/Frame.cxx
  src/MeshCheck.cxx
  src/Plan.cxx)
if(CELLPROJ_ENABLE_CUDA)
  # ParallelCopy: host code (OpenMP) that the CUDA backend calls.
  list(APPEND sources src/CudaBackend.cu src/cuda/ParallelCopy.cxx)
else()
  list(APPEND sources src/NoCudaBackend.cxx)
endif()

add_library(CellProjectionEngine STATIC ${sources})
add_library(CellProjection::Engine ALIAS CellProjectionEngine)
# include/: what the mapper, the benchmarks and the tests use (the backend
# interface, plain types, the frame plan, the mesh checks). internal/: the
# per-record math the backends share, for the engine and its unit tests.
target_include_directories(CellProjectionEngine PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/internal)
target_compile_features(CellProjectionEngine PUBLIC cxx_std_17)
set_target_properties(CellProjectionEngine PROPERTIES POSITION_INDEPENDENT_CODE ON)
if(CELLPROJ_ENABLE_OPENMP)
  find_package(OpenMP REQUIRED COMPONENTS CXX)
  target_link_libraries(CellProjectionEngine PUBLIC OpenMP::OpenMP_CXX)
endif()
# Highway: the CPU's vector kernels (src/cpu) and its sort (hwy_contrib's
# VQSort), one binary for every x86 instruction set, chosen at run time.
# Without it they are scalar.
find_package(hwy QUIET)
if(hwy_FOUND)
  target_link_libraries(CellProjectionEngine PRIVATE $<BUILD_INTERFACE:hwy::hwy>
    $<BUILD_INTERFACE:hwy::hwy_contrib>)
  target_compile_definitions(CellProjectionEngine PRIVATE CELLPROJ_HAVE_HWY=1)
  message(STATUS "CellProjection: CPU vector kernels with Highway ${hwy_VERSION}")
else()
  message(STATUS "CellProjection: Highway not found (libhwy-dev): scalar CPU kernels")
endif()
# tetRecords and narrowCover must round as the scalar evaluateRecord does, step by step: no
# fused multiply-adds (the scalar code is built for x86-64's baseline, which
# has none; the kernel's AVX2 and AVX-512 targets have them).
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(src/cpu/TetRecords.cxx src/cpu/NarrowCover.cxx
    PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
endif()
# src/: the kernels' per-target re-include (HWY_TARGET_INCLUDE) is found there.
target_include_directories(CellProjectionEngine PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
if(CELLPROJ_ENABLE_CUDA)
  find_package(CUDAToolkit REQUIRED)
  target_link_libraries(CellProjectionEngine PRIVATE CUDA::cudart_static)
  set_target_properties(CellProjectionEngine PROPERTIES CUDA_SEPARABLE_COMPILATION OFF
    CUDA_STANDARD 17 CUDA_STANDARD_REQUIRED ON)
  # -lineinfo: compute-sanitizer and ncu reports point at source lines.
  target_compile_options(CellProjectionEngine PRIVATE $<$<COMPILE_LANGUAGE:CUDA>:-lineinfo>)
  target_compile_definitions(CellProjectionEngine PUBLIC CELLPROJ_HAVE_CUDA=1)
endif()

# What the tests and benchmarks share (header only): scene builders
# (Scenes.h) and the independent long-double reference renderer
# (Reference.h). Not part of the engine's product.
add_library(CellProjectionEngineTesting INTERFACE)
add_library(CellProjection::EngineTesting ALIAS CellProjectionEngineTesting)
target_include_directories(CellProjectionEngineTesting INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/testing>)
target_link_libraries(CellProjectionEngineTesting INTERFACE CellProjectionEngine)

if(BUILD_TESTING)
  add_subdirectory(tests)
endif()

# Static and private to the mapper, but CMake's export of the mapper needs it
# in the same export set (in a wheel, beside that export).
if(SKBUILD)
  set(cellproj_engine_destination "cellprojection/cmake")
else()
  set(cellproj_engine_destination "${CMAKE_INSTALL_LIBDIR}")
endif()
install(TARGETS CellProjectionEngine EXPORT CellProjection
  ARCHIVE DESTINATION "${cellproj_engine_destination}")
