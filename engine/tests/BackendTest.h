// SPDX-License-Identifier: BSD-3-Clause
// A test fixture over the backends a test is instantiated with ("serial",
// "openmp", "host", "cuda"; see hostexec::testBackend): Backend is ready in
// the test, and the CUDA cases skip with the reason where there is no device.
#pragma once

#include "cuda/HostExec.h"

#include <gtest/gtest.h>

#include <memory>
#include <string>

class BackendTest : public ::testing::TestWithParam<std::string>
{
public:
  void SetUp() override
  {
    std::string why;
    Backend = hostexec::testBackend(GetParam(), why);
    if (!Backend && GetParam() == "cuda")
      GTEST_SKIP() << why;
    ASSERT_TRUE(Backend) << why;
  }

  std::unique_ptr<cellproj::Backend> Backend;
};
