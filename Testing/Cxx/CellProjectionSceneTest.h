// Renders a scene of CellProjectionScenes with vtkCellProjectionMapper and
// compares it with its baseline (vtkRegressionTestImageThreshold).
#ifndef CellProjectionSceneTest_h
#define CellProjectionSceneTest_h

class vtkCellProjectionMapper;

namespace CellProjectionScenes
{
int RunTest(int argc, char* argv[], const char* scene);

// CELLPROJ_TEST_BACKEND=Serial|OpenMP|CUDA|Auto picks the backend (default Auto).
void ApplyTestBackend(vtkCellProjectionMapper* mapper);
}

#endif
