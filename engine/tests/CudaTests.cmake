# SPDX-License-Identifier: BSD-3-Clause
# The CUDA backend's tests. They build without CUDA too: the "host" cases run
# the GPU pipeline on the CPU, the "cuda" cases skip without a device.
# Included from engine/tests/CMakeLists.txt (and from the engine-only build
# in scripts/device/engine-only).
get_target_property(_cellproj_test_sources CellProjectionEngineTests SOURCES)
if(NOT "${_cellproj_test_sources}" MATCHES "TestCudaBackend.cxx")
  target_sources(CellProjectionEngineTests PRIVATE "${CMAKE_CURRENT_LIST_DIR}/TestCudaBackend.cxx")
endif()
unset(_cellproj_test_sources)
