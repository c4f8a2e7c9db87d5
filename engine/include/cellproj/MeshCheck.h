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
  int64_t nonFinite = 0;  // NaN or infinite scalars: dropped
  int64_t degenerate = 0; // zero volume (relative to the longest edge): dropped
  int64_t inverted = 0;   // negative orientation: kept (the renderer does not care)
  double range[2] = {0.0, 0.0}; // scalars of the kept tetrahedra
};

// Removes, in place and keeping the order, the tetrahedra that cannot be
// rendered; cellScalars (one per tetrahedron, or empty for point scalars)
// shrink with them. Indices must already be valid. threads: 0 = all.
MeshCheck keepUsableTetrahedra(const std::vector<Vertex>& vertices,
  std::vector<Tetrahedron>& tetrahedra, std::vector<float>& cellScalars, int threads = 0);

}
