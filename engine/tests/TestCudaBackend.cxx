// SPDX-License-Identifier: BSD-3-Clause
// The CUDA backend against the Serial one, scene by scene. Each test runs
// on the GPU ("cuda"; skipped without a device) and as the same pipeline on
// the host (HostExec.h): "host" walks the records as the GPU's warp kernels
// do, "host_per_thread" as the per-thread functors do. The host runs check
// the GPU orchestration everywhere, CI included.
#include "cuda/HostExec.h"
#include "Scenes.h"
#include "cellproj/Backend.h"
#include "cellproj/HashBlocks.h"
#include "cellproj/ImageBytes.h"
#include "cellproj/Plan.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>
#include <array>
#include <random>
#include <algorithm>
#include <numeric>
#include <vector>

namespace
{
using cellproj::BackendKind;
using cellproj::Image;
using cellproj::RenderOptions;
using cellproj::RenderStats;

using scenes::smoothGrid;

double maxDiff(const Image& a, const Image& b)
{
  EXPECT_EQ(a.width, b.width);
  EXPECT_EQ(a.height, b.height);
  EXPECT_EQ(a.rgba.size(), b.rgba.size());
  double d = 0;
  for (size_t i = 0; i < a.rgba.size() && i < b.rgba.size(); ++i)
  {
    const double e = std::fabs(static_cast<double>(a.rgba[i]) - b.rgba[i]);
    d = std::isnan(e) ? 1e30 : std::max(d, e);
  }
  return d;
}

using scenes::alphaSum;

RenderOptions baseOptions(float opaque = 0.999f)
{
  RenderOptions o;
  o.terminationAlpha = opaque;
  o.tileSize = 16;
  return o;
}

Image renderSerial(const cellproj::Mesh& m, const cellproj::ColorMap& cm, const cellproj::View& v,
  const RenderOptions& o, RenderStats* stats = nullptr)
{
  std::string why, error;
  auto serial = cellproj::createBackend(BackendKind::Serial, why);
  Image img;
  RenderStats s;
  EXPECT_TRUE(serial->render(m, cm, v, o, img, s, error)) << error;
  if (stats)
    *stats = s;
  return img;
}

class CudaBackendTest : public ::testing::TestWithParam<std::string>
{
protected:
  void SetUp() override
  {
    if (GetParam() == "cuda")
    {
      std::string why;
      if (!cellproj::cudaDeviceAvailable(&why))
        GTEST_SKIP() << why;
      Backend = cellproj::createBackend(BackendKind::Cuda, why);
      ASSERT_TRUE(Backend) << why;
    }
    else
    {
      auto host = std::make_unique<hostexec::HostPipelineBackend>();
      host->Exec.WarpRaster = GetParam() == "host";
      Backend = std::move(host);
    }
  }

  Image render(const cellproj::Mesh& m, const cellproj::ColorMap& cm, const cellproj::View& v,
    const RenderOptions& o, RenderStats* stats = nullptr)
  {
    Image img;
    RenderStats s;
    std::string error;
    EXPECT_TRUE(Backend->render(m, cm, v, o, img, s, error)) << error;
    if (stats)
      *stats = s;
    return img;
  }

  // Renders with this backend and Serial; they must agree to 1/255 (in
  // practice to float rounding: the host pipeline exactly).
  double expectMatchesSerial(const cellproj::Mesh& m, const cellproj::ColorMap& cm,
    const cellproj::View& v, const RenderOptions& o, RenderStats* stats = nullptr)
  {
    RenderStats cs, ss;
    const Image a = render(m, cm, v, o, &cs);
    const Image b = renderSerial(m, cm, v, o, &ss);
    const double d = maxDiff(a, b);
    EXPECT_LE(d, 1.0 / 255.0);
    if (GetParam() != "cuda")
      EXPECT_LE(d, HostTolerance);
    EXPECT_GT(alphaSum(b), 1.0);
    // The CPU backends skip records of pixels already opaque; this one
    // extracts them all.
    if (cs.blocksRendered == cs.hashBlocks)
      EXPECT_GE(cs.records, ss.records);
    std::cout << "[" << GetParam() << "] max |diff| " << d << ", records " << cs.records
              << ", resorted pixels " << cs.pixelsResorted << ", passes " << cs.passes
              << ", blocks " << cs.blocksRendered << "/" << cs.hashBlocks << "\n";
    if (stats)
      *stats = cs;
    return d;
  }

  std::unique_ptr<cellproj::Backend> Backend;
  // The host pipeline against Serial: float rounding, unless a test says
  // why more.
  double HostTolerance = 1e-5;
};

const double Eye[3] = {1.4, 0.9, 3.2}, Origin[3] = {0, 0, 0};
} // namespace

TEST_P(CudaBackendTest, Perspective)
{
  const auto m = smoothGrid(5, 0.25, 8);
  const auto cm = scenes::rampColorMap(-0.5, 1.6, 3.0f);
  const auto v = scenes::makeView(64, 60, Eye, Origin, true, 45.0);
  expectMatchesSerial(m.view(), cm, v, baseOptions());
  expectMatchesSerial(m.view(), cm, v, baseOptions(2.0f)); // no early termination
}

// As the VTK mapper asks: the device converts to the display's bytes and
// sends only those; the floats stay there until asked for.
TEST_P(CudaBackendTest, BytesOnlyMatchSerialAndKeepTheFloats)
{
  const auto m = smoothGrid(5, 0.25, 8);
  const auto cm = scenes::rampColorMap(-0.5, 1.6, 3.0f);
  const auto v = scenes::makeView(64, 60, Eye, Origin, true, 45.0);
  auto o = baseOptions();
  o.bytes = true;
  const Image serial = renderSerial(m.view(), cm, v, o);
  ASSERT_EQ(serial.rgba8.size(), serial.rgba.size());
  Image img = render(m.view(), cm, v, o);
  ASSERT_EQ(img.rgba8.size(), static_cast<size_t>(64 * 60 * 4));
  EXPECT_TRUE(img.rgba.empty()) << "the floats should have stayed on the device";
  ASSERT_TRUE(Backend->readFloatImage(img.rgba));
  EXPECT_LE(maxDiff(img, serial), GetParam() == "cuda" ? 1.0 / 255.0 : 1e-5);
  int worst = 0;
  for (size_t i = 0; i < img.rgba8.size(); ++i)
  {
    EXPECT_EQ(img.rgba8[i], cellproj::unitToByte(img.rgba[i])) << "byte " << i;
    worst = std::max(worst, std::abs(int(img.rgba8[i]) - int(serial.rgba8[i])));
  }
  EXPECT_LE(worst, 1);
  EXPECT_GT(alphaSum(img), 1.0);

  // Watched block by block, the floats come back too, and so do the bytes.
  o.hashBlocks = 16;
  o.onBlock = [](int, int, const Image&) { return true; };
  Image blocks = render(m.view(), cm, v, o);
  EXPECT_EQ(blocks.rgba.size(), blocks.rgba8.size());
  EXPECT_LE(maxDiff(blocks, serial), GetParam() == "cuda" ? 1.0 / 255.0 : 1e-5);
  for (size_t i = 0; i < blocks.rgba8.size() && i < blocks.rgba.size(); ++i)
    ASSERT_EQ(blocks.rgba8[i], cellproj::unitToByte(blocks.rgba[i])) << "byte " << i;

  // Some blocks, nobody watching: the host fills the others from the floats.
  o.onBlock = nullptr;
  o.blocksToRender = 3;
  const Image some = render(m.view(), cm, v, o);
  ASSERT_EQ(some.rgba.size(), some.rgba8.size());
  for (size_t i = 0; i < some.rgba8.size(); ++i)
    ASSERT_EQ(some.rgba8[i], cellproj::unitToByte(some.rgba[i])) << "byte " << i;
  auto floatsOnly = o;
  floatsOnly.bytes = false;
  EXPECT_EQ(maxDiff(some, render(m.view(), cm, v, floatsOnly)), 0.0);

  // Nothing to draw: bytes of zero.
  cellproj::Mesh none = m.view();
  none.numTetrahedra = 0;
  o = baseOptions();
  o.bytes = true;
  const Image empty = render(none, cm, v, o);
  ASSERT_EQ(empty.rgba8.size(), static_cast<size_t>(64 * 60 * 4));
  EXPECT_EQ(*std::max_element(empty.rgba8.begin(), empty.rgba8.end()), 0);
}

TEST_P(CudaBackendTest, Parallel)
{
  const auto m = smoothGrid(4, 0.25, 2);
  const double eye[3] = {-2.0, 1.1, 2.7};
  expectMatchesSerial(m.view(), scenes::rampColorMap(-0.5, 1.6, 3.0f),
    scenes::makeView(58, 61, eye, Origin, false, 1.9), baseOptions());
}

TEST_P(CudaBackendTest, Sampled)
{
  const auto m = smoothGrid(4, 0.2, 3);
  auto o = baseOptions();
  o.integration = cellproj::Integration::Sampled;
  o.samplesPerCell = 5;
  expectMatchesSerial(m.view(), scenes::rampColorMap(-0.5, 1.6, 3.0f),
    scenes::makeView(48, 48, Eye, Origin, true, 45.0), o);
}

TEST_P(CudaBackendTest, CellScalars)
{
  auto m = smoothGrid(4, 0.2, 3);
  scenes::addRandomCellScalars(m, 5, -0.5f, 1.6f);
  const double eye[3] = {1.0, -1.3, 3.0};
  expectMatchesSerial(m.view(), scenes::rampColorMap(-0.5, 1.6, 2.0f),
    scenes::makeView(50, 44, eye, Origin, true, 45.0), baseOptions());
}

TEST_P(CudaBackendTest, CameraInsideMesh)
{
  const auto m = smoothGrid(6, 0.2, 4);
  const double eye[3] = {0.12, 0.07, 0.31}, target[3] = {-0.3, 0.1, -1.0};
  expectMatchesSerial(m.view(), scenes::rampColorMap(-0.5, 1.6, 2.0f),
    scenes::makeView(64, 64, eye, target, true, 70.0, 0.05, 10.0), baseOptions(2.0f));
  // Cell scalars through the clipped pieces too.
  auto c = m;
  for (size_t i = 0; i < c.tetrahedra.size(); ++i)
    c.cellScalars.push_back(static_cast<float>(-0.5 + 2.1 * ((i * 37) % 101) / 100.0));
  expectMatchesSerial(c.view(), scenes::rampColorMap(-0.5, 1.6, 2.0f),
    scenes::makeView(64, 64, eye, target, true, 70.0, 0.05, 10.0), baseOptions(2.0f));
}

TEST_P(CudaBackendTest, OpaqueGeometryStopsRays)
{
  const auto m = smoothGrid(4, 0.2, 6);
  const double eye[3] = {0.5, 0.5, 3.5};
  cellproj::View v = scenes::makeView(40, 40, eye, Origin, true, 45.0);
  std::vector<float> depth(40 * 40);
  for (int j = 0; j < 40; ++j)
    for (int i = 0; i < 40; ++i)
      depth[j * 40 + i] = (i < 10) ? std::numeric_limits<float>::infinity() : 2.6f + 0.04f * j;
  v.maxDepth = depth.data();
  expectMatchesSerial(m.view(), scenes::rampColorMap(-0.5, 1.6, 3.0f), v, baseOptions());
}

TEST_P(CudaBackendTest, HashBlocksAndProgressive)
{
  const auto m = smoothGrid(5, 0.25, 8);
  const auto cm = scenes::rampColorMap(-0.5, 1.6, 3.0f);
  const auto v = scenes::makeView(67, 61, Eye, Origin, true, 45.0);
  for (int blocks : {4, 16, 64})
    for (int k : {1, 2, 3, 5, 16, -1})
    {
      auto o = baseOptions();
      o.hashBlocks = blocks;
      o.blocksToRender = k;
      RenderStats s;
      expectMatchesSerial(m.view(), cm, v, o, &s);
      EXPECT_EQ(s.hashBlocks, blocks);
      EXPECT_EQ(s.blocksRendered, k < 0 ? blocks : std::min(k, blocks));
    }
}

TEST_P(CudaBackendTest, SmallBudgetForcesPasses)
{
  const auto m = smoothGrid(8, 0.25, 9);
  const auto cm = scenes::rampColorMap(-0.5, 1.6, 3.0f);
  const auto v = scenes::makeView(96, 90, Eye, Origin, true, 40.0);
  auto o = baseOptions();
  o.memoryBudget = 1; // below any frame: passes of the smallest size
  RenderStats s;
  expectMatchesSerial(m.view(), cm, v, o, &s);
  EXPECT_GT(s.passes, 4);
  // With hash blocks, some drawn in several bands.
  o.hashBlocks = 4;
  o.blocksToRender = 3;
  expectMatchesSerial(m.view(), cm, v, o, &s);
  EXPECT_GT(s.passes, 3);
  EXPECT_EQ(s.blocksRendered, 3);
}

// What a frame keeps for each tetrahedron and vertex of a resident mesh
// (count, order keys, order, projection) is charged to the mesh budget
// (planMeshResidency), not to the working memory: a working budget smaller
// than those arrays still has its room for records. (A billion tetrahedra
// on an H100 once failed here: their 23 GB of such arrays took all of the
// 20 GB working budget, and a pass had room for 4096 records.)
TEST_P(CudaBackendTest, MeshFrameArraysLeaveTheWorkBudgetToRecords)
{
  const auto m = smoothGrid(20, 0.25, 5);
  const auto cm = scenes::rampColorMap(-0.5, 1.6, 2.0f);
  const auto v = scenes::makeView(480, 40, Eye, Origin, true, 40.0);
  const uint64_t arrays = m.tetrahedra.size() * (cellproj::deviceBytesPerTetrahedron(false) - 16) +
    m.vertices.size() * cellproj::DeviceBytesPerVertex / 2;
  auto o = baseOptions();
  o.memoryBudget = arrays; // the records' room and the image, no more
  RenderStats s;
  expectMatchesSerial(m.view(), cm, v, o, &s);
  EXPECT_GT(s.passes, 1);
  EXPECT_LT(s.passes * 4096, s.records) << "passes no larger than the smallest (4096 records)";
  std::cout << "[" << GetParam() << "] work budget " << o.memoryBudget << " bytes, " << s.passes
            << " passes, " << s.records << " records\n";
}

// Most tetrahedra of a fine mesh in a small image cover no pixel centre:
// after the whole image's count only those with records are ordered, and
// every pass counts and emits those alone (issue 18, item 4).
TEST_P(CudaBackendTest, SubPixelTetrahedraDropOutAfterTheFirstCount)
{
  const auto m = smoothGrid(20, 0.25, 5);
  const auto cm = scenes::rampColorMap(-0.5, 1.6, 2.0f);
  const auto v = scenes::makeView(16, 15, Eye, Origin, true, 40.0);
  for (uint64_t budget : {uint64_t(0), uint64_t(1)})
  {
    auto o = baseOptions();
    o.memoryBudget = budget; // 1: passes of the smallest size
    RenderStats s;
    expectMatchesSerial(m.view(), cm, v, o, &s);
    EXPECT_GT(s.tetrahedraWithRecords, 0u);
    EXPECT_LE(s.tetrahedraWithRecords, s.records);
    EXPECT_LT(s.tetrahedraWithRecords, m.tetrahedra.size() / 2);
    if (budget)
      EXPECT_GT(s.passes, 1);
    std::cout << "[" << GetParam() << "] " << s.tetrahedraWithRecords << " of "
              << m.tetrahedra.size() << " tetrahedra have records, " << s.passes << " passes\n";
  }
}

// The emission order (OrderChoice.h). A grid of cubes split into six
// tetrahedra each, as the bundled brain is: in power-distance order the
// cubes a ray crosses come in order, and the mean depth orders each cube's
// six, so hardly a pixel needs the composite's re-sort (2 here, against 84
// in mean-depth order alone), and the order is kept. The same grid
// jittered, whose faces are often not locally
// Delaunay: after a frame that re-sorted pixels the other order is tried,
// and then the one that re-sorted fewer is kept. Every frame matches Serial.
TEST_P(CudaBackendTest, EmissionOrderFollowsTheResorts)
{
  if (!cellproj::gpu::OrderPolicy::PowerDistance)
    GTEST_SKIP() << "built with the mean-depth order alone";
  const auto cm = scenes::rampColorMap(-0.5, 1.6, 2.0f);
  const auto v = scenes::makeView(96, 90, Eye, Origin, true, 40.0);
  RenderStats s;
  const auto cubes = smoothGrid(24, 0.0);
  for (int frame = 0; frame < 2; ++frame)
  {
    expectMatchesSerial(cubes.view(), cm, v, baseOptions(), &s);
    EXPECT_LE(s.pixelsResorted, cellproj::gpu::OrderPolicy::TryOtherAbove) << "frame " << frame;
  }
  const auto jittered = smoothGrid(24, 0.3, 3);
  uint64_t resorted[3];
  for (int frame = 0; frame < 3; ++frame)
  {
    expectMatchesSerial(jittered.view(), cm, v, baseOptions(), &s);
    resorted[frame] = s.pixelsResorted;
  }
  std::cout << "[" << GetParam() << "] jittered: " << resorted[0] << " pixels re-sorted (power), "
            << resorted[1] << " (mean depth), then " << resorted[2] << "\n";
  EXPECT_GT(resorted[0], cellproj::gpu::OrderPolicy::TryOtherAbove);
  EXPECT_NE(resorted[1], resorted[0]) << "the second frame tried the other order";
  EXPECT_EQ(resorted[2], std::min(resorted[0], resorted[1]));
}

// A mesh budget below the mesh (issue 18, item 3): the vertices stay on the
// device and the tetrahedra go through it in chunks, once to plan and once
// a pass, each chunk sent beside the work on the one before; every kind of
// frame still matches Serial. (On the host pipeline a chunk sent beside is
// poisoned until awaited: drawing from it too early, or sending into the
// buffers still drawn, changes the image.)
TEST_P(CudaBackendTest, MeshLargerThanItsBudgetStreams)
{
  auto m = smoothGrid(20, 0.25, 5);
  // The jitter turned one of this mesh's tetrahedra inside out, so it
  // overlaps its neighbours: where their records enter a pixel at the same
  // depth, the composite takes them in the order they were emitted, which
  // is Serial's only by chance (a pixel of the parallel view differs by
  // 1.3e-5 in the power-distance order).
  HostTolerance = 5e-5;
  const auto cm = scenes::rampColorMap(-0.5, 1.6, 2.0f);
  const uint64_t vertexBytes = cellproj::DeviceBytesPerVertex * m.vertices.size();
  const uint64_t chunk = 5000; // ten chunks
  auto streamed = [&](const cellproj::Mesh& mesh) {
    auto o = baseOptions();
    o.meshBudget = vertexBytes + chunk * cellproj::streamedBytesPerTetrahedron(mesh.cellScalars);
    return o;
  };
  const double eye[3] = {2.2, 1.5, 2.9};
  const auto v = scenes::makeView(96, 90, eye, Origin, true, 40.0);
  const cellproj::Mesh mesh = m.view();
  const uint64_t tetBytes = m.tetrahedra.size() * sizeof(cellproj::Tetrahedron);

  RenderStats s;
  auto o = streamed(mesh);
  expectMatchesSerial(mesh, cm, v, o, &s);
  EXPECT_EQ(s.meshSweeps, 2); // plan, and one pass
  EXPECT_GE(s.meshUploadBytes, tetBytes);
  // What stays on the device: the vertices, two chunks and the colour map.
  EXPECT_LT(s.deviceBytes - s.peakWorkBytes, vertexBytes + tetBytes / 4);
  if (GetParam() == "cuda")
    EXPECT_GT(s.sendSeconds, 0.0) << "the chunks are sent beside the kernels";
  // Sent again next frame: nothing of the tetrahedra stays. The records fit
  // the room the first frame's make, so the planning sweep emits them: the
  // mesh is sent once. The frame after takes the device memory this one did.
  expectMatchesSerial(mesh, cm, v, o, &s);
  EXPECT_GE(s.meshUploadBytes, tetBytes);
  EXPECT_LT(s.meshUploadBytes, 2 * tetBytes);
  EXPECT_EQ(s.meshSweeps, 1);
  const uint64_t secondBytes = s.deviceBytes;
  expectMatchesSerial(mesh, cm, v, o, &s);
  EXPECT_EQ(s.meshSweeps, 1);
  EXPECT_EQ(s.deviceBytes, secondBytes);

  // Passes, each a sweep of the chunks that reach its strip of the image.
  o.memoryBudget = 1;
  expectMatchesSerial(mesh, cm, v, o, &s);
  EXPECT_GT(s.passes, 2);
  EXPECT_GE(s.meshSweeps, s.passes + 1);
  // The next frame's planning sweep emits the first strip's records too:
  // the mesh is sent once less.
  const int firstSweeps = s.meshSweeps;
  expectMatchesSerial(mesh, cm, v, o, &s);
  EXPECT_GT(s.passes, 2);
  EXPECT_GE(s.meshSweeps, s.passes);
  EXPECT_LT(s.meshSweeps, firstSweeps);
  // Each pass's first chunk was sent beside the composite of the pass
  // before: only the frame's first chunk was sent when it was needed.
  EXPECT_EQ(s.coldChunkSends, 1);
  std::cout << "[" << GetParam() << "] slabs of z: " << s.passes << " passes, " << s.meshSweeps
            << " sweeps (the frame before " << firstSweeps << "), " << s.coldChunkSends
            << " chunks sent only when needed\n";
  // The camera turned a little: the new strips start from the old first
  // one, whose records the planning sweep emitted.
  const double turned[3] = {2.25, 1.45, 2.9};
  expectMatchesSerial(mesh, cm, scenes::makeView(96, 90, turned, Origin, true, 42.0), o, &s);
  EXPECT_GT(s.passes, 2);
  EXPECT_GE(s.meshSweeps, s.passes);
  EXPECT_LT(s.meshSweeps, s.passes + 1);
  // Stored in slabs of z, each chunk reaches most rows of this view. Stored
  // in slabs of y (the view's up), a strip's pass sends only its own slabs.
  auto slabs = m;
  std::stable_sort(slabs.tetrahedra.begin(), slabs.tetrahedra.end(),
    [&](const cellproj::Tetrahedron& a, const cellproj::Tetrahedron& b) {
      auto y = [&](const cellproj::Tetrahedron& t) {
        return slabs.vertices[t.v[0]].y + slabs.vertices[t.v[1]].y + slabs.vertices[t.v[2]].y +
          slabs.vertices[t.v[3]].y;
      };
      return y(a) < y(b);
    });
  expectMatchesSerial(slabs.view(), cm, v, o, &s);
  EXPECT_GT(s.passes, 2);
  // (Sending every chunk with records, a sweep sent the whole mesh; those
  // that reach the strips, 0.48.)
  EXPECT_LT(s.meshUploadBytes, s.meshSweeps * tetBytes * 6 / 10)
    << "strips send the chunks they reach";
  std::cout << "[" << GetParam() << "] slabs of y: " << s.passes << " passes, " << s.meshSweeps
            << " sweeps, " << s.meshUploadBytes << " bytes sent, the mesh's tetrahedra " << tetBytes
            << "\n";
  // Hash blocks watched one by one, and the frame stopped after three.
  o = streamed(mesh);
  o.hashBlocks = 4;
  o.blocksToRender = 3;
  expectMatchesSerial(mesh, cm, v, o, &s);
  EXPECT_EQ(s.blocksRendered, 3);
  EXPECT_EQ(s.coldChunkSends, 1) << "each block's first chunk sent beside the block before";
  // Parallel, sampled, opaque geometry.
  o = streamed(mesh);
  expectMatchesSerial(mesh, cm, scenes::makeView(64, 70, eye, Origin, false, 1.9), o);
  o.integration = cellproj::Integration::Sampled;
  o.samplesPerCell = 5;
  expectMatchesSerial(mesh, cm, v, o);
  cellproj::View opaque = v;
  std::vector<float> depth(size_t(v.width) * v.height);
  for (size_t i = 0; i < depth.size(); ++i)
    depth[i] = i % 3 ? std::numeric_limits<float>::infinity() : 3.2f + 0.002f * (i % 700);
  opaque.maxDepth = depth.data();
  expectMatchesSerial(mesh, cm, opaque, streamed(mesh));
  // The camera inside: each chunk clips its own pieces; and cell scalars.
  const double inside[3] = {0.12, 0.07, 0.31}, target[3] = {-0.3, 0.1, -1.0};
  const auto near = scenes::makeView(64, 64, inside, target, true, 70.0, 0.05, 10.0);
  // (Fewer records than the frame before: emitted by the planning sweep.
  // With cell scalars the mesh is a new one, whose first frame sweeps twice.)
  expectMatchesSerial(mesh, cm, near, streamed(mesh), &s);
  EXPECT_EQ(s.meshSweeps, 1);
  scenes::addRandomCellScalars(m, 5, -0.5f, 1.6f);
  expectMatchesSerial(m.view(), cm, near, streamed(m.view()), &s);
  EXPECT_EQ(s.meshSweeps, 2);

  // Shading needs the mesh on the device: a clear error, then frames go on.
  o = streamed(mesh);
  o.shading.enabled = true;
  o.shading.lights.push_back(cellproj::Light());
  Image img;
  std::string error;
  EXPECT_FALSE(Backend->render(mesh, cm, v, o, img, s, error));
  EXPECT_NE(error.find("shading"), std::string::npos) << error;
  // Not even the vertices fit: a clear error too.
  o = baseOptions();
  o.meshBudget = vertexBytes / 2;
  EXPECT_FALSE(Backend->render(mesh, cm, v, o, img, s, error));
  EXPECT_NE(error.find("vertices"), std::string::npos) << error;
  // Resident again when the budget allows.
  expectMatchesSerial(mesh, cm, v, baseOptions(), &s);
  EXPECT_EQ(s.meshSweeps, 0);
}

TEST_P(CudaBackendTest, OnBlockCanStop)
{
  const auto m = smoothGrid(5, 0.25, 8);
  const auto cm = scenes::rampColorMap(-0.5, 1.6, 3.0f);
  const auto v = scenes::makeView(64, 64, Eye, Origin, true, 45.0);
  auto o = baseOptions();
  o.hashBlocks = 16;
  int calls = 0;
  o.onBlock = [&](int done, int blocks, const Image& img) {
    ++calls;
    EXPECT_EQ(done, calls);
    EXPECT_EQ(blocks, 16);
    EXPECT_EQ(img.width, 64);
    return done < 3;
  };
  RenderStats s;
  const Image a = render(m.view(), cm, v, o, &s);
  EXPECT_EQ(calls, 3);
  EXPECT_EQ(s.blocksRendered, 3);
  auto ref = baseOptions();
  ref.hashBlocks = 16;
  ref.blocksToRender = 3;
  EXPECT_LE(maxDiff(a, renderSerial(m.view(), cm, v, ref)), 1.0 / 255.0);
}

TEST_P(CudaBackendTest, ManyRecords)
{
  const auto m = smoothGrid(14, 0.3, 11);
  const double eye[3] = {2.2, 1.5, 2.9};
  expectMatchesSerial(m.view(), scenes::rampColorMap(-0.5, 1.6, 1.5f),
    scenes::makeView(256, 240, eye, Origin, true, 40.0), baseOptions());
}

// A mesh larger than both pinned upload buffers together (StagingPolicy in
// cuda/Tuning.cuh: two of 64 MiB; 8.4M tetrahedra are 135 MB) goes up
// through them in turn, each refilled once the copy before has left: the
// same image as Serial, and again for the mesh's next version (sent again
// through the same buffers).
TEST_P(CudaBackendTest, LargeMeshUploadsThroughPinnedBuffers)
{
  if (GetParam() != "cuda")
    GTEST_SKIP() << "the pinned uploads are the device's (the host pipeline copies)";
  const auto m = smoothGrid(112, 0.25, 5);
  cellproj::Mesh mv = m.view();
  ASSERT_GT(mv.numTetrahedra * sizeof(cellproj::Tetrahedron), size_t(128) << 20);
  const double eye[3] = {2.2, 1.5, 2.9};
  const auto v = scenes::makeView(48, 44, eye, Origin, true, 40.0);
  const auto cm = scenes::rampColorMap(-0.5, 1.6, 1.5f);
  expectMatchesSerial(mv, cm, v, baseOptions());
  mv.version = 1;
  expectMatchesSerial(mv, cm, v, baseOptions());
}

TEST_P(CudaBackendTest, NoCracksInBox)
{
  // Vertices on pixel centres, seen along an axis and along the cubes'
  // diagonal: the top-left rule decides many records.
  const int W = 64;
  const double half = 8.0, pix = 2 * half / W;
  const double origin[3] = {-4 + pix / 2, -4 + pix / 2, -4 + pix / 2};
  const auto m = scenes::grid(8, 1.0, origin, 0.0, [](double, double, double) { return 0.0; });
  const auto cm = scenes::constantColorMap(1.0f, 0.5f, 0.25f, 0.3f);
  const double target[3] = {origin[0] + 4, origin[1] + 4, origin[2] + 4};
  for (const auto& dir : {std::array<double, 3>{0, 0, 30}, std::array<double, 3>{20, 20, 20}})
  {
    const double at[3] = {target[0] + dir[0], target[1] + dir[1], target[2] + dir[2]};
    expectMatchesSerial(
      m.view(), cm, scenes::makeView(W, W, at, target, false, half, 0.1, 100.0), baseOptions(2.0f));
  }
}

TEST_P(CudaBackendTest, MeshStaysResident)
{
  auto m = smoothGrid(5, 0.25, 8);
  const auto cm = scenes::rampColorMap(-0.5, 1.6, 3.0f);
  auto v = scenes::makeView(64, 60, Eye, Origin, true, 45.0);
  RenderStats s1, s2, s3, s4;
  const Image a = render(m.view(), cm, v, baseOptions(), &s1);
  const Image b = render(m.view(), cm, v, baseOptions(), &s2);
  EXPECT_GT(s1.meshUploadBytes, 0u);
  EXPECT_EQ(s2.meshUploadBytes, 0u);
  EXPECT_EQ(maxDiff(a, b), 0.0);
  // What stays on the device between frames: at most 32 B a tetrahedron
  // and 16 B a vertex (issue 4's bound), and the colour map's nodes.
  const uint64_t resident = s2.deviceBytes - s2.peakWorkBytes;
  EXPECT_GT(resident, 0u);
  EXPECT_LE(resident,
    32u * m.tetrahedra.size() + 16u * m.vertices.size() +
      cm.nodes.size() * sizeof(cellproj::ColorMapNode));
  const double eye2[3] = {-1.0, 0.7, 3.1};
  v = scenes::makeView(64, 60, eye2, Origin, true, 45.0);
  render(m.view(), cm, v, baseOptions(), &s3);
  EXPECT_EQ(s3.meshUploadBytes, 0u);
  // Changed in place: the version says so.
  for (auto& x : m.vertices)
    x.s = 1.1f - x.s;
  cellproj::Mesh changed = m.view();
  changed.version = 1;
  const Image c = render(changed, cm, v, baseOptions(), &s4);
  EXPECT_GT(s4.meshUploadBytes, 0u);
  EXPECT_LE(maxDiff(c, renderSerial(changed, cm, v, baseOptions())), 1.0 / 255.0);
  std::cout << "[" << GetParam() << "] first frame transfer " << s1.transferSeconds << " s, second "
            << s2.transferSeconds << " s, device bytes " << s2.deviceBytes << ", resident "
            << resident << " for " << m.tetrahedra.size() << " tetrahedra and " << m.vertices.size()
            << " vertices\n";
}

TEST_P(CudaBackendTest, ColorMapChangeIsSeen)
{
  const auto m = smoothGrid(4, 0.25, 8);
  const auto v = scenes::makeView(48, 48, Eye, Origin, true, 45.0);
  render(m.view(), scenes::rampColorMap(-0.5, 1.6, 3.0f), v, baseOptions());
  // Same version (0), other nodes: must not reuse the old map.
  expectMatchesSerial(m.view(), scenes::rampColorMap(-0.2, 1.2, 1.0f), v, baseOptions());
  auto clamped = scenes::rampColorMap(0.2, 1.0, 2.0f);
  clamped.clampBelow = false;
  expectMatchesSerial(m.view(), clamped, v, baseOptions());
}

TEST_P(CudaBackendTest, BadInputIsSurvived)
{
  auto m = smoothGrid(3, 0.2, 10);
  const double eye[3] = {1.0, 0.5, 3.0};
  const auto v = scenes::makeView(32, 32, eye, Origin, true, 45.0);
  const auto cm = scenes::rampColorMap(-0.5, 1.6, 3.0f);
  const Image clean = render(m.view(), cm, v, baseOptions(2.0f));
  const int n = static_cast<int>(m.vertices.size());
  m.tetrahedra.push_back({{0, 1, n + 5, 2}});
  m.tetrahedra.push_back({{-3, 1, 2, 3}});
  m.tetrahedra.push_back({{0, 1, 2, 3}});
  m.tetrahedra.push_back({{5, 5, 6, 7}});
  const Image dirty = render(m.view(), cm, v, baseOptions(2.0f));
  EXPECT_EQ(maxDiff(clean, dirty), 0.0);
  m.vertices[7].s = std::numeric_limits<float>::quiet_NaN();
  const Image nan = render(m.view(), cm, v, baseOptions(2.0f));
  for (float x : nan.rgba)
    ASSERT_TRUE(std::isfinite(x));
  scenes::OwnedMesh empty;
  EXPECT_EQ(alphaSum(render(empty.view(), cm, v, baseOptions())), 0.0);
}

// A thousand frames cycling through meshes, image sizes, colour maps and
// budgets: the pipeline's device memory (its own accounting of every
// allocation) peaks in the first cycles and never above that later.
TEST_P(CudaBackendTest, SoakKeepsDeviceMemoryFlat)
{
  const scenes::OwnedMesh meshes[3] = {
    smoothGrid(3, 0.2, 1), smoothGrid(5, 0.25, 2), smoothGrid(4, 0.1, 3)};
  uint64_t early = 0, later = 0;
  for (int f = 0; f < 1000; ++f)
  {
    const int k = f % 10;
    cellproj::Mesh mesh = meshes[k % 3].view();
    mesh.version = static_cast<uint64_t>(k % 3 + 1);
    // Ten cameras in turn, so every later frame repeats one of the first
    // hundred: any growth after them is a leak.
    const double eye[3] = {1.4 * std::cos(0.6 * k), 0.9, 3.2 + 0.3 * std::sin(0.6 * k)};
    const auto v = scenes::makeView(
      32 + 8 * (k % 4), 30 + 6 * (k % 3), eye, Origin, k % 5 != 0, k % 5 ? 45.0 : 1.3);
    auto cm = scenes::rampColorMap(-0.5, 1.6, 1.0f + 0.5f * (k % 4));
    cm.version = static_cast<uint64_t>(f);
    RenderOptions o = baseOptions();
    o.hashBlocks = k % 2 ? 4 : 0;
    o.memoryBudget = k == 7 ? (uint64_t(1) << 16) : 0; // passes now and then
    RenderStats st;
    render(mesh, cm, v, o, &st);
    (f < 100 ? early : later) = std::max(f < 100 ? early : later, st.deviceBytes);
  }
  std::cout << "[" << GetParam() << "] device bytes: peak " << early << " in the first 100 frames, "
            << later << " in the 900 after\n";
  EXPECT_GT(early, 0u);
  EXPECT_LE(later, early);
}

INSTANTIATE_TEST_SUITE_P(Pipelines, CudaBackendTest,
  ::testing::Values("host", "host_per_thread", "cuda"),
  [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });

// Without a device the factory says why, and never crashes.
TEST(CudaBackendAvailability, FactoryReportsWhy)
{
  std::string why;
  const bool available = cellproj::cudaDeviceAvailable(&why);
  std::string why2;
  auto b = cellproj::createBackend(BackendKind::Cuda, why2);
  if (!available)
  {
    EXPECT_FALSE(b);
    // No device, or (CELLPROJ_ENABLE_CUDA=OFF) no CUDA backend at all.
    EXPECT_TRUE(why.find("no CUDA device") != std::string::npos ||
      why.find("no CUDA backend") != std::string::npos)
      << why;
    EXPECT_FALSE(why2.empty());
    GTEST_SKIP() << why;
  }
  ASSERT_TRUE(b) << why2;
  EXPECT_STREQ(b->name(), "CUDA");
}

// RenderOptions::device: an ordinal past the visible devices fails cleanly
// (the caller falls back), and the backend then renders on device 0 again.
TEST(CudaBackendDevice, BadOrdinalFailsCleanly)
{
  std::string why;
  if (!cellproj::cudaDeviceAvailable(&why))
    GTEST_SKIP() << why;
  auto b = cellproj::createBackend(BackendKind::Cuda, why);
  ASSERT_TRUE(b) << why;
  const auto m = smoothGrid(4, 0.25, 8);
  const auto cm = scenes::rampColorMap(-0.5, 1.6, 3.0f);
  const auto v = scenes::makeView(40, 40, Eye, Origin, true, 45.0);
  RenderOptions o = baseOptions();
  Image img;
  RenderStats s;
  std::string error;
  o.device = cellproj::cudaDeviceCount();
  EXPECT_FALSE(b->render(m.view(), cm, v, o, img, s, error));
  EXPECT_NE(error.find("no CUDA device"), std::string::npos) << error;
  for (int d = 0; d < std::min(2, cellproj::cudaDeviceCount()); ++d)
  {
    o.device = d;
    error.clear();
    ASSERT_TRUE(b->render(m.view(), cm, v, o, img, s, error)) << error;
    EXPECT_LE(maxDiff(img, renderSerial(m.view(), cm, v, o)), 1.0 / 255.0);
  }
}

// The composite's depth order: one pixel's records handed over sorted,
// moved by less than the window, shuffled, reversed and with depth ties.
// Each must give the colour of the sorted walk exactly; only the ones the
// window cannot order may fall back to sorting the pixel's range.
TEST(CudaComposite, RecordsAnyOrderCompositeInDepthOrder)
{
  using namespace cellproj::gpu;
  const auto cmap = scenes::rampColorMap(-0.5, 1.6, 3.0f);
  const cellproj::ColorMapView cm = {cmap.nodes.data(), static_cast<int>(cmap.nodes.size()), 0, 0};
  const auto view = scenes::makeView(1, 1, Eye, Origin, false, 45.0);
  const double origin[3] = {0, 0, 0};
  const cellproj::MeshBounds bounds = {{-1, -1, -1}, {1, 1, 1}};
  const cellproj::Frame f = cellproj::makeFrame(view, origin, bounds);
  const cellproj::Region r = fullImageRegion(1, 1);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const uint32_t n = 300;
  std::vector<Seg4> segs(n);
  float d = 0.0f;
  for (uint32_t i = 0; i < n; ++i)
  {
    // Every fifth record ties with the one before it, with no length.
    const bool tie = i % 5 == 4;
    segs[i] =
      Seg4{d, tie ? 0.0f : 0.01f + 0.02f * u(rng), -0.5f + 2.0f * u(rng), -0.5f + 2.0f * u(rng)};
    if (!tie)
      d += segs[i].length;
  }
  // The kernel of the frame's kind (compositeKind), or the blend modes' and
  // the shaded one, which must give the same pixel.
  auto compositeAs = [&](auto kind, const std::vector<uint32_t>& order, float opaque, int exact,
                       Tally& t) {
    std::vector<uint32_t> keys(n, 0u);
    std::vector<uint32_t> values = order;
    const uint32_t first = 0, last = n;
    Pixel4 px;
    cellproj::BlendParams bp;
    bp.opaque = opaque;
    bp.exact = exact;
    CompositeItem<decltype(kind)::value> c{
      f, r, cm, bp, keys.data(), values.data(), segs.data(), nullptr, {}, &first, &last, &px};
    c(0, t);
    return px;
  };
  using Unshaded = std::integral_constant<CompositeKind, CompositeKind::Unshaded>;
  using Shaded = std::integral_constant<CompositeKind, CompositeKind::Shaded>;
  for (const int exact : {1, 0})
    for (float opaque : {0.999f, 0.5f})
    {
      cellproj::BlendParams frame;
      frame.exact = exact;
      ASSERT_EQ(compositeKind(frame), exact ? CompositeKind::Exact : CompositeKind::Sampled);
      auto composite = [&](const std::vector<uint32_t>& order, float o, Tally& t) {
        return exact ? compositeAs(std::integral_constant<CompositeKind, CompositeKind::Exact>(),
                         order, o, exact, t)
                     : compositeAs(std::integral_constant<CompositeKind, CompositeKind::Sampled>(),
                         order, o, exact, t);
      };
      std::vector<uint32_t> sorted(n);
      std::iota(sorted.begin(), sorted.end(), 0u);
      Tally ts, tu, tsh;
      const Pixel4 want = composite(sorted, opaque, ts);
      EXPECT_EQ(ts.b, 0u);
      EXPECT_GT(want.a, 0.1f);
      const Pixel4 general[2] = {compositeAs(Unshaded(), sorted, opaque, exact, tu),
        compositeAs(Shaded(), sorted, opaque, exact, tsh)};
      for (const Pixel4& g : general)
      {
        EXPECT_EQ(g.r, want.r);
        EXPECT_EQ(g.g, want.g);
        EXPECT_EQ(g.b, want.b);
        EXPECT_EQ(g.a, want.a);
      }
      EXPECT_EQ(tu.a, ts.a);
      EXPECT_EQ(tsh.a, ts.a);
      std::vector<uint32_t> near = sorted;
      const uint32_t w = static_cast<uint32_t>(WindowSize); // moves the window repairs
      for (uint32_t i = 0; i + w < n; i += w)
        std::reverse(near.begin() + i, near.begin() + i + w);
      std::vector<uint32_t> shuffled = sorted;
      std::shuffle(shuffled.begin(), shuffled.end(), rng);
      std::vector<uint32_t> reversed(sorted.rbegin(), sorted.rend());
      std::vector<uint32_t> late = sorted; // one record 20 places late: past the window
      std::rotate(late.begin() + 10, late.begin() + 11, late.begin() + 31);
      const std::vector<uint32_t>* cases[] = {&near, &shuffled, &reversed, &late};
      for (int k = 0; k < 4; ++k)
      {
        Tally t;
        const Pixel4 got = composite(*cases[k], opaque, t);
        EXPECT_EQ(got.r, want.r) << "case " << k;
        EXPECT_EQ(got.g, want.g) << "case " << k;
        EXPECT_EQ(got.b, want.b) << "case " << k;
        EXPECT_EQ(got.a, want.a) << "case " << k;
        EXPECT_EQ(t.a, ts.a) << "case " << k << ": records composited";
        EXPECT_EQ(t.b, k == 0 ? 0u : 1u) << "case " << k << ": pixels sorted again";
      }
    }
}
