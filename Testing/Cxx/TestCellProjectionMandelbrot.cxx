// SPDX-License-Identifier: BSD-3-Clause
// Scene "Mandelbrot" of CellProjectionScenes against its ray-cast baseline.
#include "CellProjectionSceneTest.h"

int TestCellProjectionMandelbrot(int argc, char* argv[])
{
  return CellProjectionScenes::RunTest(argc, argv, "Mandelbrot");
}
