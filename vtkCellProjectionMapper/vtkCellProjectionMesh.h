// SPDX-License-Identifier: BSD-3-Clause
// Adapts a VTK unstructured grid to the engine's plain mesh: tetrahedralizes
// other cells, drops cells the engine cannot use (bad point ids, NaN/inf
// scalars, zero volume) and says so once per input.
#ifndef vtkCellProjectionMesh_h
#define vtkCellProjectionMesh_h

#include "cellproj/MeshCheck.h"
#include "cellproj/Types.h"

#include "vtkType.h"

#include <string>
#include <vector>

class vtkDataSet;
class vtkObject;
class vtkUnstructuredGridVolumeMapper;

namespace vtkCellProjection
{

struct MeshCache
{
  std::vector<cellproj::Vertex> vertices;
  std::vector<cellproj::Tetrahedron> tetrahedra;
  std::vector<float> cellScalars; // empty for point scalars
  cellproj::Placement placement;  // the float positions' origin and bounds
  double scalarRange[2] = {0.0, 0.0};
  // What the cache was built from: rebuilt when any of it changes.
  vtkMTimeType inputMTime = 0, scalarsMTime = 0;
  const void* scalarsArray = nullptr;
  int scalarMode = -1, accessMode = -1, arrayId = -1;
  std::string arrayName;
  uint64_t version = 0;

  cellproj::Mesh view() const;
};

// Rebuilds cache from the mapper's input when anything it depends on changed.
// Returns false (after vtkErrorMacro) when there is nothing to render.
bool UpdateMesh(vtkUnstructuredGridVolumeMapper* mapper, vtkDataSet* input, MeshCache& cache);

// The bounds of the data set's points that have finite coordinates (all
// uninitialized when none has).
void FiniteBounds(vtkDataSet* ds, double bounds[6]);

}

#endif
