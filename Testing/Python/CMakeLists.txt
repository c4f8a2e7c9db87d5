# SPDX-License-Identifier: BSD-3-Clause
# Python tests run with Debian's /usr/bin/python3 and the build tree's package.
set(cellproj_pythonpath "${CMAKE_BINARY_DIR}/${CELLPROJ_PYTHON_SITE}")
add_test(NAME CellProjection-Python-Render
  COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/TestCellProjectionPython.py"
    --save "${CMAKE_BINARY_DIR}/Testing/Temporary")
set_tests_properties(CellProjection-Python-Render PROPERTIES
  ENVIRONMENT "PYTHONPATH=${cellproj_pythonpath}" LABELS "CellProjection;python" TIMEOUT 300)

# The main job as a user runs it: no arguments renders the bundled brain.
add_test(NAME CellProjection-CLI-Default
  COMMAND "${Python3_EXECUTABLE}" "${CMAKE_SOURCE_DIR}/apps/cellproj_render.py"
    -o "${CMAKE_BINARY_DIR}/Testing/Temporary/cellprojection-default.png" --time)
set_tests_properties(CellProjection-CLI-Default PROPERTIES
  ENVIRONMENT "PYTHONPATH=${cellproj_pythonpath}" LABELS "CellProjection;python" TIMEOUT 300
  PASS_REGULAR_EXPRESSION "wrote .*cellprojection-default.png")

# Importable from an install prefix too, not just the build tree.
set(cellproj_test_prefix "${CMAKE_BINARY_DIR}/Testing/Temporary/install-prefix")
add_test(NAME CellProjection-Python-InstallPrefix
  COMMAND sh -c "rm -rf '${cellproj_test_prefix}' && '${CMAKE_COMMAND}' --install '${CMAKE_BINARY_DIR}' --prefix '${cellproj_test_prefix}' > /dev/null && PYTHONPATH='${cellproj_test_prefix}/${CELLPROJ_PYTHON_SITE}' '${Python3_EXECUTABLE}' -c 'from cellprojection.vtkCellProjectionMapper import vtkCellProjectionMapper as M; import sys; m = M(); print(m.GetClassName(), m.GetBackendAsString()); sys.exit(m.GetClassName() != \"vtkCellProjectionMapper\")'")
set_tests_properties(CellProjection-Python-InstallPrefix PROPERTIES
  LABELS "CellProjection;python" TIMEOUT 120 PASS_REGULAR_EXPRESSION "vtkCellProjectionMapper Auto")

# The brain at every scale and offset gives the same window (issue: wrong
# pictures at large coordinates).
add_test(NAME CellProjection-Python-ScaleInvariance
  COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/TestCellProjectionScaleInvariance.py")
set_tests_properties(CellProjection-Python-ScaleInvariance PROPERTIES
  ENVIRONMENT "PYTHONPATH=${cellproj_pythonpath}" LABELS "CellProjection;python" TIMEOUT 300
  PASS_REGULAR_EXPRESSION "PASSED")

# Each blend mode against vtkGPUVolumeRayCastMapper on the field resampled
# to image data.
add_test(NAME CellProjection-Python-BlendModes
  COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/TestCellProjectionBlendModes.py"
    --save "${CMAKE_BINARY_DIR}/Testing/Temporary")
set_tests_properties(CellProjection-Python-BlendModes PROPERTIES
  ENVIRONMENT "PYTHONPATH=${cellproj_pythonpath}" LABELS "CellProjection;python" TIMEOUT 300
  PASS_REGULAR_EXPRESSION "PASSED")

# The CLI's errors: non-zero exit codes and one line saying why.
add_test(NAME CellProjection-Python-CLIErrors
  COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/TestCellProjectionCLI.py"
    "${CMAKE_BINARY_DIR}/Testing/Temporary")
set_tests_properties(CellProjection-Python-CLIErrors PROPERTIES
  ENVIRONMENT "PYTHONPATH=${cellproj_pythonpath}" LABELS "CellProjection;python" TIMEOUT 300
  PASS_REGULAR_EXPRESSION "PASSED")

# cellprojection.pyvista against PyVista's own add_volume (skipped where
# PyVista is not installed: Debian 12).
add_test(NAME CellProjection-Python-PyVista
  COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/TestCellProjectionPyVista.py")
set_tests_properties(CellProjection-Python-PyVista PROPERTIES
  ENVIRONMENT "PYTHONPATH=${cellproj_pythonpath}" LABELS "CellProjection;python" TIMEOUT 300
  SKIP_RETURN_CODE 77)

# pip install . into a virtual environment, the console script, and the
# refusal to load into another VTK.
add_test(NAME CellProjection-Python-Package
  COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/TestCellProjectionPackage.py"
    "${CMAKE_SOURCE_DIR}" "${CMAKE_BINARY_DIR}/Testing/Temporary/package")
set_tests_properties(CellProjection-Python-Package PROPERTIES
  LABELS "CellProjection;python;package" TIMEOUT 1200 PASS_REGULAR_EXPRESSION "PASSED")
