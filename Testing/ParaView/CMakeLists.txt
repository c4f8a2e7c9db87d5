# SPDX-License-Identifier: BSD-3-Clause
# pvbatch tests of the CellProjection plugin, each under its own Xvfb
# (scripts/with_xvfb.sh).
#
# On Debian 12 and 13 python3-paraview conflicts with python3-vtk9, so it is
# unpacked next to the tree by scripts/setup_paraview.sh and put on
# PYTHONPATH here; on sid it is installed (ParaView 6's paraview.simple is a
# package).
find_program(CELLPROJ_PVBATCH pvbatch HINTS "${ParaView_PREFIX_PATH}/bin")
find_program(CELLPROJ_XVFB Xvfb)
find_program(CELLPROJ_MPIEXEC NAMES mpiexec mpirun)
set(CELLPROJ_PARAVIEW_PYTHONPATH
  "${CELLPROJ_PARAVIEW_DEPS_PREFIX}/usr/lib/python3/dist-packages"
  CACHE PATH "dist-packages holding ParaView's python modules (scripts/setup_paraview.sh)")
set(_cp_simple_found FALSE)
foreach (_site IN ITEMS "${CELLPROJ_PARAVIEW_PYTHONPATH}"
                        "${ParaView_PREFIX_PATH}/lib/python3/dist-packages")
  if (EXISTS "${_site}/paraview/simple.py" OR EXISTS "${_site}/paraview/simple/__init__.py")
    set(_cp_simple_found TRUE)
  endif ()
endforeach ()
if (NOT _cp_simple_found)
  message(WARNING "ParaView's python modules not found in "
    "${CELLPROJ_PARAVIEW_PYTHONPATH}: run scripts/setup_paraview.sh, or the "
    "paraview.* tests will fail.")
endif ()
set(CELLPROJ_PV_IMAGE_THRESHOLD "2.0" CACHE STRING
  "Thresholded vtkImageDifference error allowed (see cpv_common.py)")

if (NOT CELLPROJ_PVBATCH OR NOT CELLPROJ_XVFB)
  message(WARNING "pvbatch or Xvfb not found: ParaView plugin tests disabled.")
  return ()
endif ()

set(_cp_dir "${CMAKE_CURRENT_SOURCE_DIR}")
set(_cp_x "${CMAKE_SOURCE_DIR}/scripts/with_xvfb.sh")
set(_cp_out "${CMAKE_CURRENT_BINARY_DIR}/images")
file(MAKE_DIRECTORY "${_cp_out}")
set(_cp_args
  --plugin "$<TARGET_FILE:CellProjection>"
  --baselines "${CELLPROJ_SOURCE_ROOT}/Testing/Data/Baseline/ParaView"
  --output "${_cp_out}"
  --threshold "${CELLPROJ_PV_IMAGE_THRESHOLD}")
set(_cp_env
  "PYTHONPATH=${CELLPROJ_PARAVIEW_PYTHONPATH}"
  "OMPI_ALLOW_RUN_AS_ROOT=1"
  "OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1"
  "OMPI_MCA_rmaps_base_oversubscribe=1")

function (_cellproj_pv_test name)
  set_tests_properties("${name}" PROPERTIES
    ENVIRONMENT "${_cp_env}"
    LABELS "paraview"
    TIMEOUT 600
    ${ARGN})
endfunction ()

add_test(NAME paraview.representation
  COMMAND "${_cp_x}" "${CELLPROJ_PVBATCH}"
          "${_cp_dir}/test_representation.py" ${_cp_args})
_cellproj_pv_test(paraview.representation FIXTURES_SETUP cellproj_pv_serial)

add_test(NAME paraview.state_change
  COMMAND "${_cp_x}" "${CELLPROJ_PVBATCH}"
          "${_cp_dir}/test_state_change.py" ${_cp_args})
_cellproj_pv_test(paraview.state_change)

add_test(NAME paraview.blend_modes
  COMMAND "${_cp_x}" "${CELLPROJ_PVBATCH}"
          "${_cp_dir}/test_blend_modes.py" ${_cp_args})
_cellproj_pv_test(paraview.blend_modes)

add_test(NAME paraview.shading
  COMMAND "${_cp_x}" "${CELLPROJ_PVBATCH}"
          "${_cp_dir}/test_shading.py" ${_cp_args})
_cellproj_pv_test(paraview.shading)

if (CELLPROJ_MPIEXEC)
  add_test(NAME paraview.parallel_2ranks
    COMMAND "${_cp_x}"
            "${CELLPROJ_MPIEXEC}" --allow-run-as-root -n 2
            "${CELLPROJ_PVBATCH}" --symmetric
            "${_cp_dir}/test_parallel.py" ${_cp_args})
  # Compares against the 1-rank image written by paraview.representation.
  _cellproj_pv_test(paraview.parallel_2ranks FIXTURES_REQUIRED cellproj_pv_serial)
endif ()
