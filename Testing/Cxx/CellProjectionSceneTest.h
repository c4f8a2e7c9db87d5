// SPDX-License-Identifier: BSD-3-Clause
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

// False (and says why) when CELLPROJ_TEST_BACKEND asked for a backend that
// did not draw the last frame, e.g. CUDA falling back to OpenMP: a run meant
// to test the GPU must not pass on the CPU's picture.
bool UsedTestBackend(vtkCellProjectionMapper* mapper);
}

#endif
