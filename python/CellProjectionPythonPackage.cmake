# SPDX-License-Identifier: BSD-3-Clause
# The pure-Python part of the cellprojection package (python/cellprojection/)
# beside the wrapped module, in the build tree (where the tests import it) and
# under the install prefix; with it the bundled brain, the CLI's default input.
set(cellproj_package_dir "${CMAKE_BINARY_DIR}/${CELLPROJ_PYTHON_SITE}/cellprojection")
set(CELLPROJ_BUILT_FOR_VTK "${VTK_VERSION}")
configure_file("${CMAKE_SOURCE_DIR}/python/cellprojection/_build_info.py.in"
  "${cellproj_package_dir}/_build_info.py" @ONLY)
file(GLOB cellproj_package_sources CONFIGURE_DEPENDS
  "${CMAKE_SOURCE_DIR}/python/cellprojection/*.py"
  "${CMAKE_SOURCE_DIR}/python/cellprojection/*.json")
set(cellproj_package_files "${cellproj_package_dir}/_build_info.py")
foreach(source IN LISTS cellproj_package_sources)
  get_filename_component(name "${source}" NAME)
  configure_file("${source}" "${cellproj_package_dir}/${name}" COPYONLY)
  list(APPEND cellproj_package_files "${cellproj_package_dir}/${name}")
endforeach()
configure_file("${CMAKE_SOURCE_DIR}/Data/mni152_t1_3mm.vtu"
  "${cellproj_package_dir}/data/mni152_t1_3mm.vtu" COPYONLY)
install(FILES ${cellproj_package_files}
  DESTINATION "${CELLPROJ_PYTHON_SITE}/cellprojection" COMPONENT python)
install(FILES "${cellproj_package_dir}/data/mni152_t1_3mm.vtu"
  DESTINATION "${CELLPROJ_PYTHON_SITE}/cellprojection/data" COMPONENT python)
