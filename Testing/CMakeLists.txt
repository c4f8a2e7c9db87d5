# SPDX-License-Identifier: BSD-3-Clause
add_subdirectory(Cxx)
if(CELLPROJ_WRAP_PYTHON)
  add_subdirectory(Python)
endif()
