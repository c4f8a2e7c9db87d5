// SPDX-License-Identifier: BSD-3-Clause
// Host-side checks of a mesh before it is rendered: which tetrahedra are
// usable (finite scalars, non-zero volume), done once per input change and
// in parallel, since on large meshes this is most of a first frame.
#pragma once

#include "Types.h"

#include <cstdint>
#include <vector>

namespace cellproj
{

struct MeshCheck
{
  int64_t nonFinitePositions = 0; // a NaN or infinite vertex coordinate: dropped
  int64_t nonFinite = 0;          // NaN or infinite scalars: dropped
  int64_t degenerate = 0;         // zero volume (relative to the longest edge): dropped
  int64_t inverted = 0;           // negative orientation: kept (the renderer does not care)
  double range[2] = {0.0, 0.0};   // scalars of the kept tetrahedra
};

// Where a mesh's float positions are measured from (Mesh::origin) and their
// bounds from there (Mesh::bounds).
struct Placement
{
  double origin[3] = {0.0, 0.0, 0.0};
  double bounds[6] = {1.0, 0.0, 1.0, 0.0, 1.0, 0.0};
};

// Writes the positions xyz (3 doubles a point) into out[i].x, y, z relative
// to the middle of their finite bounds, so that a mesh far from zero (UTM,
// geocentric) keeps its shape in floats; Vertex::s is left as it is.
Placement placeVertices(const double* xyz, int64_t n, Vertex* out);

// Removes, in place and keeping the order, the tetrahedra that cannot be
// rendered; cellScalars (one per tetrahedron, or empty for point scalars)
// shrink with them. Indices must already be valid. threads: 0 = all.
MeshCheck keepUsableTetrahedra(const std::vector<Vertex>& vertices,
  std::vector<Tetrahedron>& tetrahedra, std::vector<float>& cellScalars, int threads = 0);

}
