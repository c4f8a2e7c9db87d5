// SPDX-License-Identifier: BSD-3-Clause
// Reads a vtkVolumeProperty's transfer functions into the engine's colour
// map (paper section 3.1), re-reading them only when they change.
#ifndef vtkCellProjectionColorMap_h
#define vtkCellProjectionColorMap_h

#include "cellproj/Types.h"

#include "vtkType.h"

#include <cstddef>

class vtkObject;
class vtkVolumeProperty;

namespace vtkCellProjection
{

struct ColorMapCache
{
  cellproj::ColorMap map;
  vtkMTimeType key = 0;
  const void* property = nullptr;
};

// Returns false (after an error message) when the property cannot be used.
bool UpdateColorMap(vtkObject* self, vtkVolumeProperty* property, ColorMapCache& cache);

// Where the transfer functions are not linear between their nodes (HSV,
// Lab, Diverging or Step colour; midpoints, sharpness), the colour map
// gains nodes until it is within NonLinearTolerance of them (each of r, g,
// b and opacity; an eighth of a display's 8-bit step), checked at
// NonLinearChecks points of each piece, an interval halved at most
// NonLinearDepth times. A map whose adjacent nodes are close in colour
// gains few nodes; a uniform 32-fold subdivision gave every map 32 times its
// nodes, and the integration their cost.
constexpr double NonLinearTolerance = 1.0 / 2048;
constexpr int NonLinearChecks = 15;
constexpr int NonLinearDepth = 12;

// Maps with more nodes than this (sampled presets such as Viridis's 256)
// are thinned: a node goes where the chord over it stays within
// NonLinearTolerance of the functions, a chord replacing at most
// DenseChordNodes nodes. Exact integration costs a piece per node a
// segment crosses; maps with fewer nodes are kept as they are.
constexpr size_t DenseColorMapNodes = 32;
constexpr size_t DenseChordNodes = 32;

}

#endif
