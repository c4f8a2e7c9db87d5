# SPDX-License-Identifier: BSD-3-Clause
# Workarounds for building against Debian 12's or 13's paraview-dev without
# python3-paraview installed.
#
# python3-paraview conflicts with python3-vtk9 (which the plain VTK build
# uses), so scripts/setup_paraview.sh unpacks it under
# CELLPROJ_PARAVIEW_DEPS_PREFIX instead of installing it. But paraview-dev's
# CMake package refers to files that only python3-paraview ships:
#  1. the Python-module and pvpython targets, whose missing files make
#     find_package(ParaView) fail;
#  2. the VTK/ParaView wrapping hierarchy files, which the ClientServer
#     wrapping of the plugin's modules reads.
# cellproj_paraview_prefind() handles 1 (call before find_package(ParaView)),
# cellproj_paraview_postfind() handles 2 (call after).

set(CELLPROJ_PARAVIEW_DEPS_PREFIX
  "${CMAKE_SOURCE_DIR}/build-deps/paraview-python"
  CACHE PATH "Where scripts/setup_paraview.sh unpacked python3-paraview")

# The plugin uses none of the Python-module or tool targets, so stand-ins are
# declared for each such export set whose files are missing, which makes its
# targets file return early instead of failing.
function (cellproj_paraview_prefind)
  set(_dir "${ParaView_DIR}")
  if (NOT EXISTS "${_dir}/paraview-config.cmake")
    set(_dir "")
    foreach (_prefix IN LISTS CMAKE_PREFIX_PATH CMAKE_SYSTEM_PREFIX_PATH)
      file(GLOB _candidates
        "${_prefix}/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/paraview-*/paraview-config.cmake"
        "${_prefix}/lib/cmake/paraview-*/paraview-config.cmake")
      if (NOT _dir AND _candidates)
        list(GET _candidates 0 _config)
        get_filename_component(_dir "${_config}" DIRECTORY)
      endif ()
    endforeach ()
  endif ()
  if (NOT _dir)
    return ()  # let find_package(ParaView) report it
  endif ()
  # <prefix> is four levels above vtk/VTKPython-targets.cmake.
  get_filename_component(_prefix "${_dir}/../../../.." ABSOLUTE)
  # Every export set is checked: which ones ship files that python3-paraview
  # holds, or name a file Debian installs under another name (sid's
  # ParaViewPythonIncubator: vtkPVIncubatorCore.so for the installed
  # vtkPVIncubatorCore.cpython-*.so), varies with the release.
  file(GLOB _exports RELATIVE "${_dir}" "${_dir}/*-targets.cmake" "${_dir}/vtk/*-targets.cmake")
  list(TRANSFORM _exports REPLACE "-targets\\.cmake$" "")
  foreach (_export IN LISTS _exports)
    set(_missing FALSE)
    file(GLOB _configs "${_dir}/${_export}-targets-*.cmake")
    foreach (_config IN LISTS _configs)
      file(STRINGS "${_config}" _checks REGEX "_cmake_import_check_files_for_")
      foreach (_check IN LISTS _checks)
        if (_check MATCHES "\"\\\${_IMPORT_PREFIX}([^\"]*)\"")
          if (NOT EXISTS "${_prefix}${CMAKE_MATCH_1}")
            set(_missing TRUE)
          endif ()
        endif ()
      endforeach ()
    endforeach ()
    if (NOT _missing OR NOT EXISTS "${_dir}/${_export}-targets.cmake")
      continue ()
    endif ()
    file(STRINGS "${_dir}/${_export}-targets.cmake" _line
      REGEX "foreach\\(_cmake_expected_target IN ITEMS")
    string(REGEX REPLACE ".*IN ITEMS ([^)]*)\\).*" "\\1" _targets "${_line}")
    separate_arguments(_targets UNIX_COMMAND "${_targets}")
    message(STATUS "CellProjection: files of ${_export} targets missing "
      "(python3-paraview not installed, or named otherwise); using stand-in targets.")
    file(STRINGS "${_dir}/${_export}-targets.cmake" _executables
      REGEX "^add_executable\\(")
    foreach (_target IN LISTS _targets)
      if (TARGET "${_target}")
        continue ()
      endif ()
      if (_executables MATCHES "add_executable\\(${_target} ")
        add_executable("${_target}" IMPORTED GLOBAL)
        string(REGEX REPLACE ".*::" "" _name "${_target}")
        if (EXISTS "${_prefix}/bin/${_name}")
          set_target_properties("${_target}" PROPERTIES
            IMPORTED_LOCATION "${_prefix}/bin/${_name}")
        endif ()
      else ()
        add_library("${_target}" INTERFACE IMPORTED GLOBAL)
      endif ()
    endforeach ()
  endforeach ()
endfunction ()

# Points module targets whose wrapping hierarchy file is missing at the copy
# unpacked under CELLPROJ_PARAVIEW_DEPS_PREFIX. And stands in for the
# third-party targets that ParaView's own VTK names in link interfaces but
# only finds for the modules that use them (Debian 13's ParaView 5.13:
# hdf5::hdf5, NetCDF::NetCDF): the plugin calls none of them, and the shared
# libraries that do carry their own dependencies.
function (cellproj_paraview_postfind)
  get_directory_property(_targets IMPORTED_TARGETS)
  set(_stand_ins)
  foreach (_target IN LISTS _targets)
    get_target_property(_links "${_target}" INTERFACE_LINK_LIBRARIES)
    foreach (_link IN LISTS _links)
      if (_link MATCHES "^[A-Za-z0-9_]+::[A-Za-z0-9_]+$" AND NOT TARGET "${_link}"
          AND NOT _link MATCHES "^(VTK|ParaView)::")
        add_library("${_link}" INTERFACE IMPORTED GLOBAL)
        list(APPEND _stand_ins "${_link}")
      endif ()
    endforeach ()
  endforeach ()
  if (_stand_ins)
    message(STATUS "CellProjection: stand-in targets for ${_stand_ins} (named by "
      "ParaView's VTK, not found for the modules the plugin uses)")
  endif ()
  set(_unresolved)
  foreach (_target IN LISTS _targets)
    get_target_property(_hierarchy "${_target}" INTERFACE_vtk_module_hierarchy)
    if (NOT _hierarchy OR EXISTS "${_hierarchy}")
      continue ()
    endif ()
    set(_aside "${CELLPROJ_PARAVIEW_DEPS_PREFIX}${_hierarchy}")
    if (EXISTS "${_aside}")
      set_target_properties("${_target}" PROPERTIES
        INTERFACE_vtk_module_hierarchy "${_aside}")
    else ()
      list(APPEND _unresolved "${_target}")
    endif ()
  endforeach ()
  if (_unresolved)
    message(WARNING "CellProjection: no wrapping hierarchy file for "
      "${_unresolved}; run scripts/setup_paraview.sh (or install "
      "python3-paraview) or set CELLPROJ_PARAVIEW_DEPS_PREFIX.")
  endif ()
endfunction ()
