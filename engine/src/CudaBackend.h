// SPDX-License-Identifier: BSD-3-Clause
#pragma once

#include "cellproj/Backend.h"

namespace cellproj
{
// nullptr, with the reason, when the build has no CUDA or there is no device.
std::unique_ptr<Backend> makeCudaBackend(std::string& why);
}
