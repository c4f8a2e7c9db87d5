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
