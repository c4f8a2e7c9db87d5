// SPDX-License-Identifier: BSD-3-Clause
// Scene "CellScalars" of CellProjectionScenes against its ray-cast baseline.
#include "CellProjectionSceneTest.h"

int TestCellProjectionCellScalars(int argc, char* argv[])
{
  return CellProjectionScenes::RunTest(argc, argv, "CellScalars");
}
