// SPDX-License-Identifier: BSD-3-Clause
// Plain, VTK-free data the engine renders (paper section 3.1).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

namespace cellproj
{

// 16 bytes, as in the paper: position and the point scalar.
struct Vertex
{
  float x, y, z, s;
};

// 16 bytes: four vertex indices.
struct Tetrahedron
{
  int32_t v[4];
};

// Non-owning view of the mesh. cellScalars, when set, holds one scalar per
// tetrahedron (constant inside it) and overrides Vertex::s.
struct Mesh
{
  // Vertex positions are relative to origin: a mesh far from zero (UTM or
  // geocentric coordinates) keeps the precision of its floats when the
  // origin lies in it. Mesh coordinates = origin + (x, y, z).
  double origin[3] = {0.0, 0.0, 0.0};
  // The vertices' bounds relative to origin (x0, x1, y0, y1, z0, z1); empty
  // (x0 > x1): computed from the vertices when a frame needs them.
  double bounds[6] = {1.0, 0.0, 1.0, 0.0, 1.0, 0.0};
  const Vertex* vertices = nullptr;
  int64_t numVertices = 0;
  const Tetrahedron* tetrahedra = nullptr;
  int64_t numTetrahedra = 0;
  const float* cellScalars = nullptr;
  // Changes whenever vertices/tetrahedra/scalars change, so backends that
  // keep a copy (the GPU) know when to re-upload.
  uint64_t version = 0;
};

// A view of mesh data held in vectors (no cell scalars when cellScalars is
// empty).
inline Mesh meshView(const std::vector<Vertex>& vertices,
  const std::vector<Tetrahedron>& tetrahedra, const std::vector<float>& cellScalars,
  uint64_t version = 0)
{
  Mesh m;
  m.vertices = vertices.data();
  m.numVertices = static_cast<int64_t>(vertices.size());
  m.tetrahedra = tetrahedra.data();
  m.numTetrahedra = static_cast<int64_t>(tetrahedra.size());
  m.cellScalars = cellScalars.empty() ? nullptr : cellScalars.data();
  m.version = version;
  return m;
}

// One control point of the piecewise-linear transfer function. tau is the
// extinction coefficient: opacity / ScalarOpacityUnitDistance.
struct ColorMapNode
{
  double s;
  float r, g, b, tau;
};

// The colour map: nodes sorted by s; between nodes colour and tau are linear.
// Outside [front, back] the end values continue when clamped, else zero.
struct ColorMap
{
  std::vector<ColorMapNode> nodes;
  bool clampBelow = true;
  bool clampAbove = true;
  // The distance tau is per: opacity = tau * unitDistance. The blend modes
  // other than composite read the opacity, as VTK's volume mappers do.
  double unitDistance = 1.0;
  uint64_t version = 0;
};

// Device-copyable view of a colour map. The optional interval index maps a
// bucket of scalar values (buckets of width 1 / perBucket from nodes[0].s)
// to the number of nodes at or below the bucket's start, so finding the
// interval of a scalar is one lookup and a step or two instead of a binary
// search; without it (start == nullptr) the search is binary.
struct ColorMapView
{
  const ColorMapNode* nodes;
  int count;
  int clampBelow, clampAbove;
  const uint16_t* start = nullptr;
  int buckets = 0;
  double perBucket = 0;
  // visibleBefore[k]: how many of the intervals 0 .. k-1 have non-zero
  // extinction somewhere (count + 2 entries); nullptr: not known.
  const uint32_t* visibleBefore = nullptr;
};

enum class Projection
{
  Parallel,
  Perspective
};

// What the camera sees. Image pixels are row-major from the bottom row, as in
// VTK; pixel (i, j) is sampled at its centre (i + 0.5, j + 0.5).
// VTK's volume mappers take up to six clipping planes.
constexpr int MaxClipPlanes = 6;

struct View
{
  int width = 0, height = 0;
  double dataToEye[16]; // row-major; mesh coordinates to eye coordinates
  double eyeToClip[16]; // row-major projection (OpenGL/VTK conventions)
  Projection projection = Projection::Perspective;
  double nearDepth = 0; // rays start at this eye-space depth (-z_eye)
  // Optional per-pixel eye-space depth of opaque geometry (width*height):
  // rays stop there. nullptr: no geometry.
  const float* maxDepth = nullptr;
  // Clipping planes in eye coordinates: a point (x, y, z) is kept where
  // a x + b y + c z + d >= 0 for each plane (a, b, c, d). The volume is cut
  // exactly: every ray keeps the part of it inside all of them.
  int numClipPlanes = 0;
  double clipPlanes[MaxClipPlanes][4] = {};
};

// Premultiplied RGBA, row-major from the bottom row: 4 floats a pixel and,
// when RenderOptions::bytes asks for it, the display's 4 bytes a pixel
// (unitToByte of each float, ImageBytes.h).
struct Image
{
  int width = 0, height = 0;
  std::vector<float> rgba;
  std::vector<uint8_t> rgba8;
};

enum class Integration
{
  Exact,  // closed form per transfer-function piece (partial pre-integration)
  Sampled // the paper's fixed number of samples per tetrahedron
};

// How the OpenMP backend integrates composited records (exact or sampled):
// each record's own colour a SIMD vector of records at a time, in float
// (the default; within 1e-4 of the long-double reference), or one at a
// time in double as the Serial backend does (then its image is
// bit-identical to Serial's).
enum class CpuRecords
{
  Vector,
  Scalar
};

// How a ray's segments make its pixel; the values of vtkVolumeMapper's
// BlendModes, so VTK's and ParaView's settings carry over. Each is exact on
// a segment, where the scalar is linear (vtkGPUVolumeRayCastMapper's
// meaning, without its sampling):
// - MaximumIntensity, MinimumIntensity: the extreme scalar v along the ray
//   (a segment's are at its ends); the pixel is colour(v) opacity(v),
//   opacity(v).
// - AverageIntensity: the length-weighted mean of opacity(s) x s' over the
//   parts of the ray whose scalar lies in averageRange, s' being s mapped
//   from scalarRange to [0, 1]; a grey, opaque pixel (clamped to [0, 1]);
//   none where no part lies in the range.
// - Additive: the integral of opacity(s) x s' along the ray per
//   unitDistance (the sum of VTK's samples when they are unitDistance
//   apart), clamped to [0, 1]; grey and opaque where the ray meets the mesh.
// - Isosurface: each crossing of an isovalue v, front to back, composited
//   with colour(v) and opacity(v).
// Integration and samplesPerCell apply to Composite only.
enum class BlendMode
{
  Composite = 0,
  MaximumIntensity = 1,
  MinimumIntensity = 2,
  AverageIntensity = 3,
  Additive = 4,
  Isosurface = 5
};

// Isovalues a frame takes (more are left out, and the frame says so).
constexpr int MaxIsoValues = 16;

// Lights a frame takes (more are an error).
constexpr int MaxLights = 8;

// A light in eye coordinates (the mapper turns VTK's lights into these).
// The colours are the light's colour times its intensity.
struct Light
{
  // Directional: the unit direction from the volume towards the light.
  // Positional: the direction the light points along (a spot's axis).
  double direction[3] = {0.0, 0.0, 1.0};
  bool positional = false;
  double position[3] = {0.0, 0.0, 0.0};
  // Positional only: 1 / (a0 + a1 d + a2 d^2) at distance d, and a spot's
  // cone (half angle in degrees; 90 or more: no cone) and exponent.
  double attenuation[3] = {1.0, 0.0, 0.0};
  double coneAngle = 180.0, exponent = 1.0;
  float diffuse[3] = {1.0f, 1.0f, 1.0f};
  float specular[3] = {1.0f, 1.0f, 1.0f};
};

// Where shading takes its normal from (Shading::gradient).
enum class Gradient
{
  // The linear interpolant's gradient, constant in each tetrahedron: the
  // lighting is constant along a segment and the integral exact; the faces
  // of the tetrahedra show where the gradient turns between them.
  Cell,
  // Each vertex's gradient, the volume-weighted mean of its tetrahedra's,
  // interpolated linearly inside a tetrahedron and taken at each segment's
  // midpoint (an isosurface's at its crossing): smooth across faces, at the
  // price of lighting a composited segment once, with its midpoint's normal.
  Smooth
};

// Gradient shading of BlendMode::Composite and Isosurface (the modes that
// vtkGPUVolumeRayCastMapper shades). The normal comes from the scalar's
// gradient (see Gradient); a composited segment takes one normal, so its
// shaded colour is colour x A + S with A and S constant along it and the
// integral keeps its closed form; an isosurface takes the normal at its
// crossing. For light i, n the unit normal (pointing
// to lower scalars), v the unit vector towards the eye and l_i towards the
// light, h_i = normalize(l_i + v):
//   A = ambient + diffuse sum_i a_i diffuse_i max(n.l_i, 0)
//   S = specular sum_i a_i specular_i max(n.h_i, 0)^specularPower
// (twoSided: |n.l_i| and |n.h_i|), a_i the attenuation. Where the gradient
// is zero (a constant scalar, cell scalars) there is no normal: ambient
// only. Positional lights are evaluated at each segment's midpoint.
struct Shading
{
  bool enabled = false;
  Gradient gradient = Gradient::Smooth;
  float ambient = 0.1f, diffuse = 0.7f, specular = 0.2f, specularPower = 10.0f;
  bool twoSided = true;
  std::vector<Light> lights;
};

struct RenderOptions
{
  Integration integration = Integration::Exact;
  BlendMode blend = BlendMode::Composite;
  // BlendMode::AverageIntensity and Additive: the scalars' range, mapped to
  // [0, 1], and the scalars an average takes.
  double scalarRange[2] = {0.0, 1.0};
  double averageRange[2] = {-1e300, 1e300};
  // BlendMode::Isosurface: the isovalues, in any order (non-finite ones
  // and those past MaxIsoValues are an error).
  std::vector<double> isoValues;
  Shading shading;
  int samplesPerCell = 8;          // Integration::Sampled only
  int numThreads = 0;              // 0: all cores (OpenMP backend)
  float terminationAlpha = 0.999f; // early ray termination (paper: 0.9999)
  int tileSize = 64;               // CPU: pixels per tile side
  // The OpenMP backend's composited records (Serial's are always Scalar).
  CpuRecords cpuRecords = CpuRecords::Vector;
  // Hash blocks (paper section 4): a pixel's block is the low bits of its x
  // and y, so every block is a subsampling of the whole image. 0: the backend
  // chooses (from the memory budget); else 1, 4, 16 or 64.
  int hashBlocks = 0;
  // Render only the first blocksToRender blocks in progressive order and fill
  // the other pixels from their nearest computed one (-1: all blocks).
  int blocksToRender = -1;
  // Working memory the backend may use beyond the mesh (bytes; 0: 1 GiB on
  // the CPU, a quarter of the card's memory, at least 1 GiB, on CUDA).
  uint64_t memoryBudget = 0;
  // Device memory the mesh may take with the arrays a frame keeps for each
  // of its tetrahedra and vertices (bytes; 0: what the card has free beyond
  // memoryBudget, less a tenth). A mesh that needs more is streamed through
  // the device in chunks every frame, its vertices staying (see
  // MeshResidency in Plan.h); shaded frames need it resident. CUDA only.
  uint64_t meshBudget = 0;
  // CUDA device ordinal (the mapper picks one per MPI rank); -1: device 0.
  int device = -1;
  // Fill Image::rgba8 too. The CUDA backend then converts on the device and
  // sends only the bytes to the host (a quarter of the floats), leaving
  // Image::rgba empty: Backend::readFloatImage fetches it when wanted.
  bool bytes = false;
  // Called on the rendering thread after each hash block with the blocks
  // done, their number and the image so far (its other pixels not yet
  // filled); return false to stop there (the rest is filled from the blocks
  // done, as in progressive rendering).
  std::function<bool(int done, int blocks, const Image& image)> onBlock;
};

struct RenderStats
{
  double seconds = 0;
  double projectSeconds = 0, binSeconds = 0, tileSeconds = 0;
  uint64_t records = 0;           // intersection records extracted
  uint64_t recordsComposited = 0; // records integrated before termination
  uint64_t pixelsResorted = 0;    // GPU: pixels whose records came too far out of depth order
  // GPU: tetrahedra (and near-clipped pieces) with records in the frame:
  // the ones its passes count and emit again.
  uint64_t tetrahedraWithRecords = 0;
  // Degenerate in this view (no area or volume) / culled; the CPU backends
  // count them among the tetrahedra they set up, not those whose pixels are
  // all opaque already.
  int64_t skippedTetrahedra = 0;
  // The working memory that RenderOptions::memoryBudget bounds; beside it
  // (CPU backends) what the frame keeps for each vertex and tetrahedron,
  // which grows with the mesh and is not charged to the budget.
  uint64_t peakWorkBytes = 0;
  uint64_t meshFrameBytes = 0;
  int64_t transparentTetrahedra = 0; // all scalars where extinction is zero: skipped
  int hashBlocks = 1, blocksRendered = 1, passes = 1;
  // CPU backends: the layout the budget left (tile side in pixels, threads).
  int tileSize = 0, threads = 0;
  bool budgetExceeded = false; // no layout fits the budget
  // Backends with device timers fill these (seconds).
  double extractSeconds = 0, effectSeconds = 0, sortSeconds = 0, compositeSeconds = 0,
         transferSeconds = 0;
  uint64_t deviceBytes = 0;
  // Mesh bytes sent to the device this frame (0 while it stays resident).
  uint64_t meshUploadBytes = 0;
  // GPU: device time spent sending a streamed mesh's chunks beside the
  // kernels (transferSeconds has the part of it the kernels waited for).
  double sendSeconds = 0;
  // GPU: times this frame sent the tetrahedra through the device (0: they
  // are resident; else 1 to plan the passes and 1 per pass).
  int meshSweeps = 0;
  // GPU: chunks of a streamed mesh whose send began only when a sweep
  // needed them, not beside the chunk or the pass before (1 a frame: the
  // first).
  int coldChunkSends = 0;
};

} // namespace cellproj
