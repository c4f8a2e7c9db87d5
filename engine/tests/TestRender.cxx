// SPDX-License-Identifier: BSD-3-Clause
// Whole images from the engine against the brute-force reference, and the
// invariants a user relies on: no cracks, no double counting, backends agree,
// bad input is survived.
#include "Reference.h"
#include "Scenes.h"
#include "cellproj/Backend.h"
#include "cellproj/ImageBytes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>

namespace
{
cellproj::Image renderWith(cellproj::BackendKind kind, const cellproj::Mesh& mesh,
  const cellproj::ColorMap& cm, const cellproj::View& view, float opaque = 2.0f, int threads = 0,
  cellproj::CpuRecords records = cellproj::CpuRecords::Vector,
  cellproj::Integration integration = cellproj::Integration::Exact)
{
  std::string why;
  auto backend = cellproj::createBackend(kind, why);
  EXPECT_TRUE(backend) << why;
  cellproj::RenderOptions opt;
  opt.terminationAlpha = opaque; // > 1: no early termination, like the reference
  opt.numThreads = threads;
  opt.cpuRecords = records;
  opt.integration = integration;
  opt.tileSize = 16; // several tiles even in small images
  cellproj::Image img;
  cellproj::RenderStats stats;
  std::string error;
  EXPECT_TRUE(backend->render(mesh, cm, view, opt, img, stats, error)) << error;
  return img;
}

double coverage(const cellproj::Image& a)
{
  double s = 0;
  for (size_t i = 3; i < a.rgba.size(); i += 4)
    s += a.rgba[i];
  return s;
}

using scenes::compare;
using scenes::Diff;
using scenes::smoothGrid;

void expectMatchesReference(
  const scenes::OwnedMesh& m, const cellproj::ColorMap& cm, const cellproj::View& view)
{
  const cellproj::Image ref = reference::render(m.view(), cm, view, 60);
  EXPECT_GT(coverage(ref), 10.0);
  // Serial's scalar path and OpenMP's vector one.
  for (auto kind : {cellproj::BackendKind::Serial, cellproj::BackendKind::OpenMP})
  {
    const cellproj::Image img = renderWith(kind, m.view(), cm, view);
    const Diff d = compare(img, ref);
    EXPECT_LT(d.max, 2e-3);
    EXPECT_LT(d.mean, 1e-4);
    std::cout << (kind == cellproj::BackendKind::Serial ? "Serial" : "OpenMP") << ": max " << d.max
              << " mean " << d.mean << "\n";
  }
}
} // namespace

TEST(Render, PerspectiveMatchesReference)
{
  const auto m = smoothGrid(3, 0.25);
  const double eye[3] = {1.4, 0.9, 3.2}, target[3] = {0, 0, 0};
  expectMatchesReference(
    m, scenes::rampColorMap(-0.5, 1.6, 3.0f), scenes::makeView(40, 36, eye, target, true, 45.0));
}

TEST(Render, ParallelMatchesReference)
{
  const auto m = smoothGrid(3, 0.25, 2);
  const double eye[3] = {-2.0, 1.1, 2.7}, target[3] = {0, 0, 0};
  expectMatchesReference(
    m, scenes::rampColorMap(-0.5, 1.6, 3.0f), scenes::makeView(38, 40, eye, target, false, 1.9));
}

TEST(Render, CellScalarsMatchReference)
{
  auto m = smoothGrid(3, 0.2, 3);
  scenes::addRandomCellScalars(m, 5, -0.5f, 1.6f);
  const double eye[3] = {1.0, -1.3, 3.0}, target[3] = {0, 0, 0};
  expectMatchesReference(
    m, scenes::rampColorMap(-0.5, 1.6, 2.0f), scenes::makeView(36, 36, eye, target, true, 45.0));
}

TEST(Render, CameraInsideMeshMatchesReference)
{
  const auto m = smoothGrid(4, 0.2, 4);
  const double eye[3] = {0.12, 0.07, 0.31}, target[3] = {-0.3, 0.1, -1.0};
  expectMatchesReference(m, scenes::rampColorMap(-0.5, 1.6, 2.0f),
    scenes::makeView(40, 40, eye, target, true, 70.0, 0.05, 10.0));
}

TEST(Render, OpaqueGeometryStopsRays)
{
  const auto m = smoothGrid(3, 0.2, 6);
  const double eye[3] = {0.5, 0.5, 3.5}, target[3] = {0, 0, 0};
  cellproj::View view = scenes::makeView(32, 32, eye, target, true, 45.0);
  // A wall of opaque geometry whose depth varies across the image.
  std::vector<float> depth(32 * 32);
  for (int j = 0; j < 32; ++j)
    for (int i = 0; i < 32; ++i)
      depth[j * 32 + i] = (i < 8) ? std::numeric_limits<float>::infinity() : 2.6f + 0.05f * j;
  view.maxDepth = depth.data();
  expectMatchesReference(m, scenes::rampColorMap(-0.5, 1.6, 3.0f), view);
}

TEST(Render, OpenMPEqualsSerial)
{
  const auto m = smoothGrid(5, 0.25, 8);
  const double eye[3] = {1.4, 0.9, 3.2}, target[3] = {0, 0, 0};
  const auto view = scenes::makeView(64, 60, eye, target, true, 45.0);
  const auto cm = scenes::rampColorMap(-0.5, 1.6, 3.0f);
  using cellproj::BackendKind;
  using cellproj::CpuRecords;
  for (auto mode : {cellproj::Integration::Exact, cellproj::Integration::Sampled})
  {
    const auto a =
      renderWith(BackendKind::Serial, m.view(), cm, view, 0.999f, 0, CpuRecords::Scalar, mode);
    // The scalar path: the same arithmetic in the same order.
    const auto b =
      renderWith(BackendKind::OpenMP, m.view(), cm, view, 0.999f, 2, CpuRecords::Scalar, mode);
    EXPECT_EQ(compare(a, b).max, 0.0);
    // The vector path: each record's colour in float (TestRecordColors:
    // within 3e-7 of the scalar path's), summed over a ray's few dozen
    // records.
    const auto c =
      renderWith(BackendKind::OpenMP, m.view(), cm, view, 0.999f, 2, CpuRecords::Vector, mode);
    EXPECT_LT(compare(a, c).max, 1e-5);
    EXPECT_GT(coverage(c), 10.0);
  }
}

// A box of constant extinction, tetrahedralized, seen along axes and along the
// cubes' main diagonal (the edge all six Kuhn tetrahedra share): every ray's
// alpha must be 1 - exp(-tau L) for its path length L through the box.
// Cracks show up as too little alpha, double counting as too much.
namespace
{
double slabLength(const double o[3], const double d[3], const double lo[3], const double hi[3])
{
  double t0 = -1e300, t1 = 1e300;
  for (int k = 0; k < 3; ++k)
  {
    if (d[k] == 0)
    {
      if (o[k] < lo[k] || o[k] > hi[k])
        return 0;
      continue;
    }
    double a = (lo[k] - o[k]) / d[k], b = (hi[k] - o[k]) / d[k];
    if (a > b)
      std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
  }
  return std::max(0.0, t1 - t0);
}

void checkBox(const double eye[3])
{
  const int W = 64;
  const double half = 8.0, pix = 2 * half / W;
  // Vertices on pixel centres: offset by half a pixel.
  const double origin[3] = {-4 + pix / 2, -4 + pix / 2, -4 + pix / 2};
  const auto m = scenes::grid(8, 1.0, origin, 0.0, [](double, double, double) { return 0.0; });
  const float tau = 0.3f;
  const auto cm = scenes::constantColorMap(1.0f, 0.5f, 0.25f, tau);
  const double target[3] = {origin[0] + 4, origin[1] + 4, origin[2] + 4};
  const double at[3] = {target[0] + eye[0], target[1] + eye[1], target[2] + eye[2]};
  const auto view = scenes::makeView(W, W, at, target, false, half, 0.1, 100.0);
  const auto img = renderWith(cellproj::BackendKind::Serial, m.view(), cm, view);
  // The reference's rays, analytically through the box.
  const reference::Mat4 inv =
    reference::inverse(reference::multiply(view.eyeToClip, view.dataToEye));
  const double hi[3] = {origin[0] + 8, origin[1] + 8, origin[2] + 8};
  int wrong = 0, boundary = 0, inside = 0;
  for (int j = 0; j < W; ++j)
    for (int i = 0; i < W; ++i)
    {
      const auto a = reference::apply(inv, 2 * (i + 0.5L) / W - 1, 2 * (j + 0.5L) / W - 1, -0.5L);
      const auto b = reference::apply(inv, 2 * (i + 0.5L) / W - 1, 2 * (j + 0.5L) / W - 1, 0.5L);
      double o[3], d[3];
      double dl = 0;
      for (int k = 0; k < 3; ++k)
        o[k] = static_cast<double>(a[k]), d[k] = static_cast<double>(b[k] - a[k]),
        dl += d[k] * d[k];
      for (double& x : d)
        x /= std::sqrt(dl);
      const double L = slabLength(o, d, origin, hi);
      const double expected = 1 - std::exp(-tau * L);
      const double got = img.rgba[4 * (j * W + i) + 3];
      // A ray in the box's own silhouette plane: counted or not, by the fill rule.
      const bool onBoundary = L > 0 && got == 0.0f;
      boundary += onBoundary;
      inside += L > 0;
      if (!onBoundary && std::fabs(got - expected) > 2e-5)
        ++wrong;
    }
  EXPECT_EQ(wrong, 0);
  EXPECT_GT(inside, 500);
  // At most the pixel centres on the silhouette's right column and bottom row.
  EXPECT_LE(boundary, 2 * W + 1);
}
} // namespace

TEST(Render, NoCracksAlongAxes)
{
  const double z[3] = {0, 0.0, 30.0};
  checkBox(z);
  const double x[3] = {30.0, 0.0, 0.0001};
  checkBox(x);
}

TEST(Render, NoCracksAlongCubeDiagonals)
{
  const double d[3] = {20.0, 20.0, 20.0};
  checkBox(d);
  const double d2[3] = {20.0, 0.0001, 20.0};
  checkBox(d2);
}

TEST(Render, CompositingOrderIndependentOfCellOrder)
{
  auto m = smoothGrid(3, 0.2, 9);
  const double eye[3] = {1.0, 0.5, 3.0}, target[3] = {0, 0, 0};
  const auto view = scenes::makeView(32, 32, eye, target, true, 45.0);
  const auto cm = scenes::rampColorMap(-0.5, 1.6, 3.0f);
  const auto a = renderWith(cellproj::BackendKind::Serial, m.view(), cm, view);
  std::reverse(m.tetrahedra.begin(), m.tetrahedra.end());
  const auto b = renderWith(cellproj::BackendKind::Serial, m.view(), cm, view);
  EXPECT_EQ(compare(a, b).max, 0.0);
}

TEST(Render, BadInputIsSurvived)
{
  auto m = smoothGrid(3, 0.2, 10);
  const double eye[3] = {1.0, 0.5, 3.0}, target[3] = {0, 0, 0};
  const auto view = scenes::makeView(32, 32, eye, target, true, 45.0);
  const auto cm = scenes::rampColorMap(-0.5, 1.6, 3.0f);
  const auto clean = renderWith(cellproj::BackendKind::OpenMP, m.view(), cm, view);
  // Out-of-range ids, a flat tetrahedron and one with a repeated vertex.
  const int n = static_cast<int>(m.vertices.size());
  m.tetrahedra.push_back({{0, 1, n + 5, 2}});
  m.tetrahedra.push_back({{-3, 1, 2, 3}});
  m.tetrahedra.push_back({{0, 1, 2, 3}}); // the grid's first row: collinear
  m.tetrahedra.push_back({{5, 5, 6, 7}});
  const auto dirty = renderWith(cellproj::BackendKind::OpenMP, m.view(), cm, view);
  EXPECT_EQ(compare(clean, dirty).max, 0.0);
  // NaN scalars: no crash, finite pixels.
  m.vertices[7].s = std::numeric_limits<float>::quiet_NaN();
  const auto nan = renderWith(cellproj::BackendKind::OpenMP, m.view(), cm, view);
  for (float v : nan.rgba)
    ASSERT_TRUE(std::isfinite(v));
  // An empty mesh renders an empty image.
  scenes::OwnedMesh empty;
  const auto none = renderWith(cellproj::BackendKind::Serial, empty.view(), cm, view);
  EXPECT_EQ(coverage(none), 0.0);
}

// Progressive rendering (paper section 4.2): after 1, 2, 4, 8, 16 of 16 hash
// blocks the image is the full image subsampled 1x1, 2x1, 2x2, 4x2, 4x4 per
// 4x4 window (each pixel shows its lattice cell's corner); likewise for 64.
namespace
{
cellproj::Image renderBlocks(const scenes::OwnedMesh& m, const cellproj::ColorMap& cm,
  const cellproj::View& view, int hashBlocks, int blocksToRender,
  cellproj::RenderStats* out = nullptr)
{
  std::string why, error;
  auto backend = cellproj::createBackend(cellproj::BackendKind::OpenMP, why);
  cellproj::RenderOptions opt;
  opt.tileSize = 16;
  opt.hashBlocks = hashBlocks;
  opt.blocksToRender = blocksToRender;
  cellproj::Image img;
  cellproj::RenderStats stats;
  EXPECT_TRUE(backend->render(m.view(), cm, view, opt, img, stats, error)) << error;
  if (out)
    *out = stats;
  return img;
}

void checkProgressive(int blocks)
{
  const auto m = smoothGrid(5, 0.2, 12);
  const double eye[3] = {1.2, 0.8, 3.0}, target[3] = {0, 0, 0};
  const auto view = scenes::makeView(64, 56, eye, target, true, 45.0);
  const auto cm = scenes::rampColorMap(-0.5, 1.6, 3.0f);
  const auto single = renderBlocks(m, cm, view, 1, -1);
  const auto full = renderBlocks(m, cm, view, blocks, -1);
  EXPECT_EQ(compare(single, full).max, 0.0) << "blocks change the full image";
  const int side = blocks == 64 ? 8 : 4;
  int sx = side, sy = side;
  bool refineX = true;
  for (int k = 1; k <= blocks; k *= 2)
  {
    cellproj::RenderStats stats;
    const auto part = renderBlocks(m, cm, view, blocks, k, &stats);
    EXPECT_EQ(stats.blocksRendered, k);
    EXPECT_EQ(stats.hashBlocks, blocks);
    double worst = 0;
    for (int y = 0; y < view.height; ++y)
      for (int x = 0; x < view.width; ++x)
      {
        const size_t p = 4 * (static_cast<size_t>(y) * view.width + x);
        const size_t q = 4 * (static_cast<size_t>(y - y % sy) * view.width + (x - x % sx));
        for (int c = 0; c < 4; ++c)
          worst =
            std::max(worst, static_cast<double>(std::fabs(part.rgba[p + c] - full.rgba[q + c])));
      }
    EXPECT_EQ(worst, 0.0) << k << " blocks: not the " << side / sx << "x" << side / sy
                          << " subsampling";
    // The next doubling refines x, then y, alternately.
    if (refineX && sx > 1)
      sx /= 2;
    else if (sy > 1)
      sy /= 2;
    refineX = !refineX;
  }
}
} // namespace

TEST(Progressive, SixteenBlocksAreSubsamplings)
{
  checkProgressive(16);
}

TEST(Progressive, SixtyFourBlocksAreSubsamplings)
{
  checkProgressive(64);
}

TEST(Progressive, CallbackStopsAfterABlock)
{
  const auto m = smoothGrid(3, 0.2, 13);
  const double eye[3] = {1.2, 0.8, 3.0}, target[3] = {0, 0, 0};
  const auto view = scenes::makeView(32, 32, eye, target, true, 45.0);
  std::string why, error;
  auto backend = cellproj::createBackend(cellproj::BackendKind::Serial, why);
  cellproj::RenderOptions opt;
  opt.hashBlocks = 16;
  int calls = 0;
  opt.onBlock = [&calls](int done, int blocks, const cellproj::Image&) {
    ++calls;
    EXPECT_EQ(blocks, 16);
    return done < 3;
  };
  cellproj::Image img;
  cellproj::RenderStats stats;
  ASSERT_TRUE(
    backend->render(m.view(), scenes::rampColorMap(-0.5, 1.6, 3.0f), view, opt, img, stats, error));
  EXPECT_EQ(calls, 3);
  EXPECT_EQ(stats.blocksRendered, 3);
}

namespace
{
// The budget tests' frame: a square view of the unit grid and the OpenMP
// backend.
struct BudgetFrame
{
  cellproj::View view;
  cellproj::ColorMap cm = scenes::rampColorMap(-0.5, 1.6, 3.0f);
  std::unique_ptr<cellproj::Backend> backend;
  explicit BudgetFrame(int size)
  {
    const double eye[3] = {1.2, 0.8, 3.0}, target[3] = {0, 0, 0};
    view = scenes::makeView(size, size, eye, target, true, 45.0);
    std::string why;
    backend = cellproj::createBackend(cellproj::BackendKind::OpenMP, why);
  }
};
} // namespace

TEST(MemoryBudget, SmallBudgetSameImage)
{
  const auto m = smoothGrid(6, 0.2, 14);
  BudgetFrame frame(200);
  std::string error;
  cellproj::RenderOptions opt;
  cellproj::Image a, b;
  cellproj::RenderStats sa, sb;
  ASSERT_TRUE(frame.backend->render(m.view(), frame.cm, frame.view, opt, a, sa, error));
  // A little more than the image (640 kB) and the lists: small tiles and blocks.
  opt.memoryBudget = 800 * 1000;
  ASSERT_TRUE(frame.backend->render(m.view(), frame.cm, frame.view, opt, b, sb, error));
  EXPECT_EQ(compare(a, b).max, 0.0);
  EXPECT_GT(sb.hashBlocks, 1);
  EXPECT_LE(sb.peakWorkBytes, opt.memoryBudget);
  std::cout << "budget " << opt.memoryBudget << ": " << sb.hashBlocks << " blocks, work "
            << sb.peakWorkBytes << " bytes (default layout: " << sa.peakWorkBytes << ")\n";
}

// What a frame keeps for each vertex and tetrahedron (5.8 MB here) grows
// with the mesh and no layout makes it smaller, so the budget does not
// count it. Counted, a 16 MB budget took 4 hash blocks (twice the time) and
// one of 8 MB or less 64 (26 times the time); an 84M-tetrahedron frame
// under the default budget ran for more than ten minutes, against 13 s
// uncounted. A budget below what is counted keeps the asked layout, and
// says so.
TEST(MemoryBudget, MeshArraysDoNotShrinkTheLayout)
{
  const auto m = smoothGrid(40, 0.2, 3); // 384k tetrahedra
  BudgetFrame frame(256);
  std::string error;
  cellproj::RenderOptions opt;
  opt.numThreads = 2;
  cellproj::Image a, b;
  cellproj::RenderStats s;
  ASSERT_TRUE(frame.backend->render(m.view(), frame.cm, frame.view, opt, a, s, error));
  opt.memoryBudget = 16 * 1000 * 1000;
  ASSERT_TRUE(frame.backend->render(m.view(), frame.cm, frame.view, opt, b, s, error));
  EXPECT_EQ(compare(a, b).max, 0.0);
  EXPECT_GT(s.meshFrameBytes, 5 * 1000 * 1000);
  EXPECT_EQ(s.hashBlocks, 1);
  EXPECT_FALSE(s.budgetExceeded);
  EXPECT_LE(s.peakWorkBytes, opt.memoryBudget);
  std::cout << m.tetrahedra.size() << " tetrahedra, budget " << opt.memoryBudget << ": work "
            << s.peakWorkBytes << " bytes, the frame's mesh arrays " << s.meshFrameBytes
            << " bytes, " << s.hashBlocks << " hash block(s)\n";
  // Below the image and the tile lists: no layout fits.
  opt.memoryBudget = 2 * 1000 * 1000;
  ASSERT_TRUE(frame.backend->render(m.view(), frame.cm, frame.view, opt, b, s, error));
  EXPECT_EQ(compare(a, b).max, 0.0);
  EXPECT_TRUE(s.budgetExceeded);
  EXPECT_EQ(s.hashBlocks, 1);
}

// Where the tetrahedra are smaller than a pixel, a tile's copy of their
// vertices (64 bytes each) is most of its working set. It is kept where the
// budget allows it; where it would not, the tile gathers them again from the
// mesh instead of taking smaller tiles, more hash blocks or fewer threads.
TEST(MemoryBudget, TileDropsItsVertexCopyBeforeTheLayout)
{
  const auto m = smoothGrid(60, 0.2, 5); // 1.3M tetrahedra, on about 40 x 40 pixels
  BudgetFrame frame(64);
  std::string error;
  cellproj::RenderOptions opt;
  opt.numThreads = 1;
  opt.tileSize = 64; // one tile: all of them in one working set
  cellproj::Image a, b;
  cellproj::RenderStats s;
  ASSERT_TRUE(frame.backend->render(m.view(), frame.cm, frame.view, opt, a, s, error));
  // The default budget holds the copy (74.8 MB here).
  EXPECT_GT(s.peakWorkBytes, 48 * m.tetrahedra.size());
  // Ids, depths, sort keys and order take 20 bytes a listed tetrahedron
  // (24.7 MB here). By the layout's estimate (records and vectors grown by
  // doubling counted at their most) the tile needs 251 MB with the copy and
  // 141 MB without it: 160 MB holds it without.
  opt.memoryBudget = 160 * 1000 * 1000;
  ASSERT_TRUE(frame.backend->render(m.view(), frame.cm, frame.view, opt, b, s, error));
  std::cout << m.tetrahedra.size() << " tetrahedra, " << s.records << " records: work "
            << s.peakWorkBytes << " bytes in " << s.tileSize << "-pixel tiles, " << s.hashBlocks
            << " hash block(s)\n";
  EXPECT_EQ(compare(a, b).max, 0.0);
  EXPECT_FALSE(s.budgetExceeded);
  EXPECT_LT(s.peakWorkBytes, 24 * m.tetrahedra.size());
  EXPECT_EQ(s.tileSize, 64);
  EXPECT_EQ(s.hashBlocks, 1);
  EXPECT_EQ(s.threads, 1);
}

// Tetrahedra whose scalars all lie where the extinction is zero are skipped
// (exact empty-space skipping): the image must still match the reference,
// which integrates every tetrahedron, and be bit-identical to a render in
// which no tetrahedron can be skipped.
TEST(Render, TransparentTetrahedraAreSkippedExactly)
{
  auto m = smoothGrid(6, 0.2, 9);
  // Zero extinction below 0.45 and above 1.05 (unclamped), a bump between.
  cellproj::ColorMap cm;
  cm.nodes = {{0.2, 0.3f, 0.3f, 0.9f, 0.0f}, {0.45, 0.3f, 0.3f, 0.9f, 0.0f},
    {0.7, 0.9f, 0.8f, 0.2f, 4.0f}, {1.05, 0.9f, 0.1f, 0.1f, 0.0f}};
  cm.clampBelow = true;
  cm.clampAbove = false;
  const double eye[3] = {1.3, 1.0, 3.0}, target[3] = {0, 0, 0};
  const cellproj::View view = scenes::makeView(48, 44, eye, target, true, 45.0);
  expectMatchesReference(m, cm, view);

  std::string why;
  auto backend = cellproj::createBackend(cellproj::BackendKind::Serial, why);
  cellproj::RenderOptions opt;
  opt.tileSize = 16;
  cellproj::Image skipped, full;
  cellproj::RenderStats stats, fullStats;
  std::string error;
  ASSERT_TRUE(backend->render(m.view(), cm, view, opt, skipped, stats, error)) << error;
  EXPECT_GT(stats.transparentTetrahedra, static_cast<int64_t>(m.tetrahedra.size() / 10));
  EXPECT_LT(stats.transparentTetrahedra, static_cast<int64_t>(m.tetrahedra.size()));
  // The same extinction with a tiny floor everywhere: nothing is skipped,
  // and the floor adds less than one part in 1e6 of a level.
  cellproj::ColorMap floorCm = cm;
  for (auto& n : floorCm.nodes)
    n.tau = n.tau == 0.0f ? 1e-30f : n.tau;
  floorCm.clampAbove = true;
  floorCm.nodes.push_back({1.05 + 1e-9, 0.0f, 0.0f, 0.0f, 1e-30f});
  ASSERT_TRUE(backend->render(m.view(), floorCm, view, opt, full, fullStats, error)) << error;
  EXPECT_EQ(fullStats.transparentTetrahedra, 0);
  EXPECT_LT(compare(skipped, full).max, 1e-6);
  EXPECT_LT(stats.records, fullStats.records);
}

// The display's bytes: the nearest of 0..255, NaN and negatives 0, above
// one 255; the CPU backends fill them beside the floats when asked.
TEST(Render, BytesRoundToNearest)
{
  using cellproj::unitToByte;
  EXPECT_EQ(unitToByte(0.0f), 0);
  EXPECT_EQ(unitToByte(1.0f), 255);
  EXPECT_EQ(unitToByte(0.5f), 128);
  EXPECT_EQ(unitToByte(1.49f / 255), 1);
  EXPECT_EQ(unitToByte(1.51f / 255), 2);
  EXPECT_EQ(unitToByte(-0.5f), 0);
  EXPECT_EQ(unitToByte(7.0f), 255);
  EXPECT_EQ(unitToByte(std::numeric_limits<float>::quiet_NaN()), 0);
  EXPECT_EQ(unitToByte(std::numeric_limits<float>::infinity()), 255);

  const auto m = smoothGrid(4, 0.2, 3);
  const double eye[3] = {1.3, 1.0, 3.0}, target[3] = {0, 0, 0};
  std::string why, error;
  auto backend = cellproj::createBackend(cellproj::BackendKind::OpenMP, why);
  ASSERT_TRUE(backend) << why;
  cellproj::RenderOptions opt;
  opt.bytes = true;
  cellproj::Image img;
  cellproj::RenderStats stats;
  ASSERT_TRUE(backend->render(m.view(), scenes::rampColorMap(-0.5, 1.6, 3.0f),
    scenes::makeView(40, 36, eye, target, true, 45.0), opt, img, stats, error))
    << error;
  ASSERT_EQ(img.rgba8.size(), img.rgba.size());
  int lit = 0;
  for (size_t i = 0; i < img.rgba.size(); ++i)
  {
    const double v = std::min(1.0, std::max(0.0, static_cast<double>(img.rgba[i])));
    ASSERT_EQ(img.rgba8[i], static_cast<int>(std::floor(v * 255.0 + 0.5))) << "byte " << i;
    lit += img.rgba8[i] > 0;
  }
  EXPECT_GT(lit, 100);
}

// An image larger than the host could hold: a failed frame that says what
// it needs, on every host backend, instead of std::bad_alloc escaping
// render() and ending the process.
TEST(Render, HugeImageIsAnErrorThatSaysWhatItNeeds)
{
  const auto m = smoothGrid(2, 0.0);
  const double eye[3] = {1.4, 0.9, 3.2}, target[3] = {0, 0, 0};
  const cellproj::View view = scenes::makeView(100000, 100000, eye, target, true, 45.0);
  for (auto kind : {cellproj::BackendKind::Serial, cellproj::BackendKind::OpenMP})
  {
    std::string why, error;
    auto backend = cellproj::createBackend(kind, why);
    cellproj::RenderOptions opt;
    opt.bytes = true;
    cellproj::Image img;
    cellproj::RenderStats stats;
    EXPECT_FALSE(backend->render(
      m.view(), scenes::rampColorMap(-0.5, 1.6, 3.0f), view, opt, img, stats, error));
    std::cout << backend->name() << ": " << error << "\n";
    EXPECT_NE(error.find("100000 x 100000 image needs 190734 MiB"), std::string::npos) << error;
  }
}

// A hash-block count the options do not document is an error of the frame
// (the plan's), not rounded to another count.
TEST(Render, UndocumentedHashBlocksAreRefused)
{
  const auto m = smoothGrid(2, 0.0);
  const double eye[3] = {1.4, 0.9, 3.2}, target[3] = {0, 0, 0};
  const cellproj::View view = scenes::makeView(20, 20, eye, target, true, 45.0);
  std::string why, error;
  auto backend = cellproj::createBackend(cellproj::BackendKind::OpenMP, why);
  cellproj::RenderOptions opt;
  opt.hashBlocks = 5;
  cellproj::Image img;
  cellproj::RenderStats stats;
  EXPECT_FALSE(
    backend->render(m.view(), scenes::rampColorMap(-0.5, 1.6, 3.0f), view, opt, img, stats, error));
  EXPECT_NE(error.find("hashBlocks 5 is not one of"), std::string::npos) << error;
}
