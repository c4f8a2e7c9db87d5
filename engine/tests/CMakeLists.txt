# SPDX-License-Identifier: BSD-3-Clause
find_package(GTest REQUIRED)

add_executable(CellProjectionEngineTests
  TestSpecialFunctions.cxx
  TestIntegration.cxx
  TestRecordColors.cxx
  TestTetRecords.cxx
  TestGeometry.cxx
  TestRender.cxx
  TestInvariance.cxx
  TestBlendModes.cxx
  TestShading.cxx
  TestPlan.cxx
  # The CUDA backend's tests: its pipeline on a host stand-in everywhere, on
  # the GPU where there is one (skipped, with a message, where there is none).
  TestCudaBackend.cxx)
target_link_libraries(CellProjectionEngineTests PRIVATE CellProjectionEngineTesting GTest::gtest_main)
# The unit tests check the per-record math itself, and the GPU pipeline on
# its host stand-in (src/cuda/HostExec.h).
target_include_directories(CellProjectionEngineTests PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/../internal"
  "${CMAKE_CURRENT_SOURCE_DIR}/../src")
include(GoogleTest)
gtest_discover_tests(CellProjectionEngineTests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS engine)

add_executable(CellProjectionMemoryTests TestMemoryPeak.cxx)
target_link_libraries(CellProjectionMemoryTests PRIVATE CellProjectionEngineTesting GTest::gtest_main)
gtest_discover_tests(CellProjectionMemoryTests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS engine)
