// SPDX-License-Identifier: BSD-3-Clause
// Host-side preparation of the per-frame numbers from a View.
#pragma once

#include "Blend.h"
#include "Geometry.h"

#include <string>

#include <vector>

namespace cellproj
{
// The mesh's bounds relative to its origin: Mesh::bounds when set, else
// from its vertices (non-finite ones left out).
struct MeshBounds
{
  double lo[3], hi[3];
};
MeshBounds meshBounds(const Mesh& mesh);

// The frame of a view of a mesh: the mesh origin folded into dataToEye, and
// the depth map referred to the middle of the mesh's bounds.
Frame makeFrame(const View& view, const double origin[3], const MeshBounds& bounds);
Frame makeFrame(const View& view, const Mesh& mesh);

// What indexedColorMapView builds; must outlive the views made from it.
struct ColorMapIndex
{
  std::vector<uint16_t> start;
  std::vector<uint32_t> visibleBefore;
};

// The colour map's view with its interval index and visible intervals (see
// ColorMapView), built in `index`.
ColorMapView indexedColorMapView(const ColorMap& colorMap, ColorMapIndex& index);

// What is wrong with the options' blend settings (empty: nothing).
std::string blendProblem(const RenderOptions& options);

// The shading's per-frame numbers (ShadeParams::on is the switch).
ShadeParams makeShadeParams(const Shading& shading);

// Each vertex's scalar gradient (Gradient::Smooth), 3 floats a vertex in
// mesh coordinates: the mean of its tetrahedra's gradients weighted by
// their volumes; zero where no tetrahedron has a volume, and everywhere
// for cell scalars.
void vertexGradients(const Mesh& mesh, std::vector<float>& out);

// What takes mesh-coordinate gradients to eye space (NormalSource::toEye).
void gradientToEye(const Frame& f, double m[9]);

// The blend mode's per-frame numbers, from options that blendProblem
// accepts: the termination policy, the scalar mapping, sorted isovalues,
// the shading (composite and isosurface).
BlendParams makeBlendParams(const RenderOptions& options, const ColorMap& colorMap);
}
