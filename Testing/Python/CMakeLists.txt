# Python tests run with Debian's /usr/bin/python3 and the build tree's package.
set(cellproj_pythonpath "${CMAKE_BINARY_DIR}/${CELLPROJ_PYTHON_SITE}")
add_test(NAME CellProjection-Python-Render
  COMMAND "${Python3_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/TestCellProjectionPython.py"
    --save "${CMAKE_BINARY_DIR}/Testing/Temporary")
set_tests_properties(CellProjection-Python-Render PROPERTIES
  ENVIRONMENT "PYTHONPATH=${cellproj_pythonpath}" LABELS "CellProjection;python" TIMEOUT 300)
