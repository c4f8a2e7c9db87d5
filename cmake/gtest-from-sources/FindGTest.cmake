# SPDX-License-Identifier: BSD-3-Clause
# find_package(GTest) where GoogleTest is built from its sources
# (CELLPROJ_GTEST_DIR, as on the GPU machine): the targets come from
# add_subdirectory of those sources in the top-level CMakeLists.txt.
if(TARGET GTest::gtest_main)
  set(GTest_FOUND TRUE)
  set(GTEST_FOUND TRUE)
else()
  set(GTest_FOUND FALSE)
endif()
