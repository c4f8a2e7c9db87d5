// SPDX-License-Identifier: BSD-3-Clause
// Scene "PerspectiveInside" of CellProjectionScenes against its ray-cast baseline.
#include "CellProjectionSceneTest.h"

int TestCellProjectionPerspectiveInside(int argc, char* argv[])
{
  return CellProjectionScenes::RunTest(argc, argv, "PerspectiveInside");
}
