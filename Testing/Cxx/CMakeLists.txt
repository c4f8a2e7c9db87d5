# SPDX-License-Identifier: BSD-3-Clause
# Regression tests: each scene rendered by vtkCellProjectionMapper against a
# baseline rendered by vtkUnstructuredGridVolumeRayCastMapper (see
# MakeCellProjectionBaselines.cxx). Thresholds and why: CellProjectionScenes.cxx.
vtk_add_test_cxx(vtkCellProjectionMapperCxxTests tests
  TestCellProjectionWavelet.cxx
  TestCellProjectionMandelbrot.cxx
  TestCellProjectionThresholdNonConvex.cxx
  TestCellProjectionPerspectiveInside.cxx
  TestCellProjectionOpaqueSphere.cxx
  TestCellProjectionCellScalars.cxx
  TestCellProjectionNoCracks.cxx,NO_VALID
  TestCellProjectionProperties.cxx,NO_VALID
  TestCellProjectionProgressive.cxx,NO_VALID
  TestCellProjectionDevices.cxx,NO_VALID
  TestCellProjectionColorMap.cxx,NO_VALID)
# Entries of the same driver that are not image tests: the baseline generator
# and the bad-input cases (one CTest test each, below).
set(driver_entries ${tests}
  MakeCellProjectionBaselines.cxx
  TestCellProjectionBadInput.cxx
  TestCellProjectionFuzz.cxx
  TestCellProjectionPixelExact.cxx
  TestCellProjectionClipPlanes.cxx
  TestCellProjectionSoak.cxx)
vtk_test_cxx_executable(vtkCellProjectionMapperCxxTests driver_entries RENDERING_FACTORY
  CellProjectionScenes.cxx
  CellProjectionSceneTest.cxx
  CellProjectionReferenceBaseline.cxx
  # Internal to the module, so compiled in: the device-selection rule and the
  # camera adapter (the reference baseline sees the camera as the mapper does),
  # the transfer functions' reader.
  "${CMAKE_SOURCE_DIR}/vtkCellProjectionMapper/vtkCellProjectionColorMap.cxx"
  "${CMAKE_SOURCE_DIR}/vtkCellProjectionMapper/vtkCellProjectionDevice.cxx"
  "${CMAKE_SOURCE_DIR}/vtkCellProjectionMapper/vtkCellProjectionView.cxx")
# The independent reference renderer of the engine's tests (Reference.h).
target_include_directories(vtkCellProjectionMapperCxxTests PRIVATE
  "${CMAKE_SOURCE_DIR}/engine/testing" "${CMAKE_SOURCE_DIR}/engine/include"
  "${CMAKE_SOURCE_DIR}/vtkCellProjectionMapper")

foreach(case empty nontetra missing nonnumeric nan degenerate inverted badids nogpu
    shortscalars shortcellscalars badtetra nonfinitepoints nanopacity hashblocks cellstorage lifecycle
    blendmodes)
  add_test(NAME CellProjection-BadInput-${case}
    COMMAND vtkCellProjectionMapperCxxTests TestCellProjectionBadInput ${case})
  set_tests_properties(CellProjection-BadInput-${case} PROPERTIES
    LABELS "CellProjection;badinput" TIMEOUT 120)
endforeach()

# Each pixel shows its own sample (ImageSampleDistance 1), on screen and
# offscreen.
foreach(mode onscreen offscreen)
  add_test(NAME CellProjection-PixelExact-${mode}
    COMMAND vtkCellProjectionMapperCxxTests TestCellProjectionPixelExact ${mode})
  set_tests_properties(CellProjection-PixelExact-${mode} PROPERTIES
    LABELS "CellProjection" TIMEOUT 120 PASS_REGULAR_EXPRESSION "PASSED")
endforeach()

# Clipping planes against the mesh cut by vtkTableBasedClipDataSet.
add_test(NAME CellProjection-ClipPlanes
  COMMAND vtkCellProjectionMapperCxxTests TestCellProjectionClipPlanes)
set_tests_properties(CellProjection-ClipPlanes PROPERTIES
  LABELS "CellProjection" TIMEOUT 300 PASS_REGULAR_EXPRESSION "PASSED")

# Random bad input for a bounded time (seed, seconds): no crash, and every
# frame draws or says why not.
add_test(NAME CellProjection-Fuzz
  COMMAND vtkCellProjectionMapperCxxTests TestCellProjectionFuzz 1 20)
set_tests_properties(CellProjection-Fuzz PROPERTIES
  LABELS "CellProjection;badinput" TIMEOUT 300 PASS_REGULAR_EXPRESSION "PASSED")

# A thousand frames with changing cameras, transfer functions and inputs:
# resident memory stays flat.
add_test(NAME CellProjection-Soak
  COMMAND vtkCellProjectionMapperCxxTests TestCellProjectionSoak 1000)
set_tests_properties(CellProjection-Soak PROPERTIES
  LABELS "CellProjection;soak" TIMEOUT 600 PASS_REGULAR_EXPRESSION "PASSED")
