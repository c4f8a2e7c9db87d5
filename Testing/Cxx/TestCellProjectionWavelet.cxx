// SPDX-License-Identifier: BSD-3-Clause
// Scene "Wavelet" of CellProjectionScenes against its ray-cast baseline.
#include "CellProjectionSceneTest.h"

int TestCellProjectionWavelet(int argc, char* argv[])
{
  return CellProjectionScenes::RunTest(argc, argv, "Wavelet");
}
