# SPDX-License-Identifier: BSD-3-Clause
# find_package(GTest) for the engine's tests in the engine-only build: the
# GoogleTest targets come from add_subdirectory of the carried sources.
if(TARGET GTest::gtest_main)
  set(GTest_FOUND TRUE)
  set(GTEST_FOUND TRUE)
else()
  set(GTest_FOUND FALSE)
endif()
