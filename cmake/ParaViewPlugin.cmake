# SPDX-License-Identifier: BSD-3-Clause
# Finds ParaView 5.11 and builds the CellProjection ParaView plugin (Plugin/)
# and its tests (Testing/ParaView/).
#
# Included by the top-level CMakeLists.txt when CELLPROJ_BUILD_PARAVIEW_PLUGIN
# is ON, in place of find_package(VTK): ParaView brings its own, namespaced
# VTK. It calls find_package(ParaView) itself, after working around Debian's
# packaging (Plugin/cmake/DebianParaView.cmake), so do not call it before
# this file. The vtkCellProjectionMapper module is built here, as part of the
# plugin, from vtkCellProjectionMapper/; it links CellProjectionEngine, which
# may be added (add_subdirectory(engine)) before or after this file.

get_filename_component(CELLPROJ_SOURCE_ROOT "${CMAKE_CURRENT_LIST_DIR}" DIRECTORY)
include("${CELLPROJ_SOURCE_ROOT}/Plugin/cmake/DebianParaView.cmake")

if (NOT ParaView_FOUND)
  cellproj_paraview_prefind()
  # Only what the plugin needs: no COMPONENTS would also require Qt5 dev
  # files. VTK::Python, linked through RemotingViews, wants Python3::Module.
  find_package(Python3 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(ParaView 5.11 COMPONENTS RemotingViews)
  if (NOT ParaView_FOUND)
    message(FATAL_ERROR "CellProjection: ParaView 5.11 or later (with RemotingViews) "
      "was not found, so the plugin cannot be built. Install it (Debian: "
      "scripts/setup_paraview.sh installs paraview-dev) or point ParaView_DIR at "
      "its lib/cmake/paraview-X.Y, or configure without CELLPROJ_BUILD_PARAVIEW_PLUGIN.")
  endif ()
endif ()
cellproj_paraview_postfind()
message(STATUS "CellProjection: ParaView ${ParaView_VERSION} plugin build")
set(CELLPROJ_PLUGIN_VERSION "${PROJECT_VERSION}")
if (NOT CELLPROJ_PLUGIN_VERSION)
  set(CELLPROJ_PLUGIN_VERSION "0.1")
endif ()

include(GNUInstallDirs)

paraview_plugin_scan(
  # The top-level paraview.plugin, through the link in Plugin/: ParaView adds
  # the directory holding the file it scans, and the top level cannot add itself.
  PLUGIN_FILES      "${CELLPROJ_SOURCE_ROOT}/Plugin/paraview.plugin"
  PROVIDES_PLUGINS  cellproj_plugins
  ENABLE_BY_DEFAULT ON
  HIDE_PLUGINS_FROM_CACHE ON)

# Plugins go to <libdir>/paraview-5.11/plugins/CellProjection/, the layout
# ParaView itself uses, both in the build tree and when installed. A plugin
# that LoadPlugin can open must be a shared library, and so are the two
# modules built with it (they sit next to it).
set(_cellproj_shared_save "${BUILD_SHARED_LIBS}")
set(BUILD_SHARED_LIBS ON)
paraview_plugin_build(
  PLUGINS              ${cellproj_plugins}
  TARGET               CellProjection::plugins
  RUNTIME_DESTINATION  "${CMAKE_INSTALL_BINDIR}"
  LIBRARY_DESTINATION  "${CMAKE_INSTALL_LIBDIR}"
  LIBRARY_SUBDIRECTORY "${PARAVIEW_PLUGIN_SUBDIR}"
  PLUGINS_FILE_NAME    "cellprojection.plugins.xml"
  INSTALL_HEADERS      OFF)
set(BUILD_SHARED_LIBS "${_cellproj_shared_save}")

if (BUILD_TESTING)
  add_subdirectory("${CELLPROJ_SOURCE_ROOT}/Testing/ParaView"
    "${CMAKE_BINARY_DIR}/Testing/ParaView")
endif ()
