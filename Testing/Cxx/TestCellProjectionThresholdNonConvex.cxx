// SPDX-License-Identifier: BSD-3-Clause
// Scene "ThresholdNonConvex" of CellProjectionScenes against its ray-cast baseline.
#include "CellProjectionSceneTest.h"

int TestCellProjectionThresholdNonConvex(int argc, char* argv[])
{
  return CellProjectionScenes::RunTest(argc, argv, "ThresholdNonConvex");
}
