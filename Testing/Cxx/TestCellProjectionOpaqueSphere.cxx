// Scene "OpaqueSphere" of CellProjectionScenes against its ray-cast baseline.
#include "CellProjectionSceneTest.h"

int TestCellProjectionOpaqueSphere(int argc, char* argv[])
{
  return CellProjectionScenes::RunTest(argc, argv, "OpaqueSphere");
}
