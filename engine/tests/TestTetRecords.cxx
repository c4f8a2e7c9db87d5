// SPDX-License-Identifier: BSD-3-Clause
// The OpenMP backend's vector pixels and records (src/cpu/TetRecords.cxx)
// against the scalar coverPixels and evaluateRecord they mirror, bit for
// bit, on every instruction set they were compiled for that this CPU runs:
// random tetrahedra, small and large, seen in perspective and parallel,
// with interpolated and constant scalars; the pixels on the plain image and
// on hash-block lattices, with some pixels done; the records at every pixel
// of their boxes (inside or not: the math is the same).
#include "Scenes.h"
#include "cellproj/Frame.h"
#include "cellproj/Coverage.h"
#include "cpu/RecordColors.h"
#include "cpu/TetRecords.h"

#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <string>

namespace
{
bool sameBits(float a, float b)
{
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// A random tetrahedron of the view, set up; false when it is degenerate.
bool randomTetrahedron(
  std::mt19937& rng, const cellproj::Frame& f, double size, int constant, cellproj::TetSetup& t)
{
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double c[3] = {0.6 * u(rng), 0.6 * u(rng), 0.6 * u(rng)};
  cellproj::ProjectedVertex pv[4];
  bool projected = true;
  for (auto& p : pv)
  {
    const cellproj::Vertex v = {static_cast<float>(c[0] + size * u(rng)),
      static_cast<float>(c[1] + size * u(rng)), static_cast<float>(c[2] + size * u(rng)),
      static_cast<float>(2.0 * u(rng))};
    double ep[3];
    cellproj::toEye(f, v, ep);
    projected = projected && cellproj::projectEye(f, ep, v.s, p);
  }
  return projected &&
    cellproj::setupTetrahedron(pv, f.dm, constant, 0.375f, t) == cellproj::SetupOk;
}

cellproj::Frame testFrame(bool persp, int width, int height)
{
  const double eye[3] = {0.3, 0.4, 4.0}, target[3] = {0, 0, 0};
  const cellproj::View view =
    scenes::makeView(width, height, eye, target, persp, persp ? 40.0 : 1.3);
  const double origin[3] = {0, 0, 0};
  const cellproj::MeshBounds bounds = {{-0.8, -0.8, -0.8}, {0.8, 0.8, 0.8}};
  return cellproj::makeFrame(view, origin, bounds);
}

// Returns how many pixels were compared.
int comparePixels(bool persp)
{
  std::mt19937 rng(persp ? 31 : 32);
  const int width = 160, height = 120;
  const cellproj::Frame f = testFrame(persp, width, height);
  // A tile of the image, with every fifth pixel done.
  const cellproj::TileMask tile0 = {nullptr, 16, 8, 128};
  std::vector<uint8_t> done(static_cast<size_t>(tile0.width) * (height - tile0.y0));
  for (size_t i = 0; i < done.size(); i += 5)
    done[i] = 1;
  const cellproj::TileMask tile = {done.data(), tile0.x0, tile0.y0, tile0.width};
  cellproj::TetPixels pixels;
  int compared = 0;
  for (int trial = 0; trial < 400; ++trial)
  {
    cellproj::TetSetup t;
    // Sizes from a pixel or two to most of the view: faces whose columns
    // are all tested and faces whose rows' crossings are found. Every
    // other one has its vertices on pixel centres and corners, so that
    // edges pass through pixel centres and which face owns such a pixel is
    // tested too.
    if (trial % 2)
    {
      std::uniform_int_distribution<int> cx(0, 2 * width), cy(0, 2 * height), span(1, 40);
      const int x0 = cx(rng), y0 = cy(rng), w = span(rng);
      cellproj::ProjectedVertex pv[4];
      for (int k = 0; k < 4; ++k)
        pv[k] = {0.5f * (x0 + w * (k == 1) + (k == 3) * w / 2),
          0.5f * (y0 + w * (k == 2) + (k == 3) * w / 3), 1.0f + 0.25f * k, 0.0f};
      const cellproj::DepthMap parallel = {0, 0.0, 1.0};
      if (cellproj::setupTetrahedron(pv, parallel, 0, 0.0f, t) != cellproj::SetupOk)
        continue;
    }
    else if (!randomTetrahedron(rng, f, trial % 3 == 0 ? 0.8 : trial % 3 == 1 ? 0.12 : 0.02, 0, t))
      continue;
    for (int side : {1, 2, 3})
    {
      cellproj::Region r;
      r.side = side;
      r.bx = trial % side, r.by = (trial / side) % side;
      r.lw = cellproj::latticeFloor(width - 1, r.bx, side) + 1;
      r.lx0 = cellproj::latticeCeil(tile.x0, r.bx, side);
      r.lx1 = cellproj::latticeFloor(tile.x0 + tile.width - 1, r.bx, side) + 1;
      r.ly0 = cellproj::latticeCeil(tile.y0, r.by, side);
      r.ly1 = cellproj::latticeFloor(height - 1, r.by, side) + 1;
      std::vector<uint32_t> want;
      auto emit = [&](int x, int y, uint32_t) {
        const uint32_t p = tile.index(x, y);
        if (!done[p])
          want.push_back(p);
      };
      cellproj::coverPixels(t, width, height, r, emit);
      cellproj::tetPixels(t, width, height, r, tile, pixels);
      EXPECT_EQ(pixels.n, want.size()) << "trial " << trial << " side " << side;
      if (pixels.n != want.size())
        return compared;
      for (size_t i = 0; i < want.size(); ++i)
      {
        const uint32_t p = want[i];
        const double x = tile.x0 + p % tile.width + 0.5, y = tile.y0 + p / tile.width + 0.5;
        const bool same = pixels.pixel[i] == p && pixels.x[i] == x && pixels.y[i] == y;
        EXPECT_TRUE(same) << "trial " << trial << " side " << side << " pixel " << i;
        if (!same)
          return compared;
      }
      compared += static_cast<int>(want.size());
    }
  }
  return compared;
}

// Returns how many records were compared.
int compareRecords(bool persp, bool constant)
{
  std::mt19937 rng(persp ? 21 : 22);
  const int width = 96, height = 80;
  const cellproj::Frame f = testFrame(persp, width, height);
  cellproj::TetPixels pixels;
  int compared = 0;
  for (int trial = 0; trial < 200; ++trial)
  {
    // Small tetrahedra as well as large ones: a mesh's are mostly small.
    cellproj::TetSetup t;
    if (!randomTetrahedron(rng, f, trial % 2 ? 0.8 : 0.05, constant, t))
      continue;
    const cellproj::PixelBox box = cellproj::pixelBox(t.v, width, height);
    pixels.clear();
    for (int y = box.y0; y <= box.y1; ++y)
      for (int x = box.x0; x <= box.x1; ++x)
        pixels.push(x + 0.5, y + 0.5, static_cast<uint32_t>(y * width + x));
    cellproj::tetRecords(t, f.dm, pixels);
    for (size_t i = 0; i < pixels.n; ++i)
    {
      const cellproj::Segment want = cellproj::evaluateRecord(t, f.dm, pixels.x[i], pixels.y[i]);
      const cellproj::Segment got = pixels.segment(i);
      const bool same = sameBits(got.dIn, want.dIn) && sameBits(got.length, want.length) &&
        sameBits(got.sIn, want.sIn) && sameBits(got.sOut, want.sOut);
      EXPECT_TRUE(same) << "trial " << trial << " pixel (" << pixels.x[i] << ", " << pixels.y[i]
                        << "): " << got.dIn << " " << got.length << " " << got.sIn << " "
                        << got.sOut << " against " << want.dIn << " " << want.length << " "
                        << want.sIn << " " << want.sOut;
      if (!same)
        return compared;
      ++compared;
    }
  }
  return compared;
}
} // namespace

TEST(TetRecords, EveryTargetMatchesCoverPixels)
{
  for (const std::string& target : cellproj::recordColorTargets())
  {
    ASSERT_TRUE(cellproj::useRecordColorTarget(target)) << target;
    for (bool persp : {true, false})
    {
      SCOPED_TRACE(target + (persp ? " perspective" : " parallel"));
      EXPECT_GT(comparePixels(persp), 50000);
    }
  }
  cellproj::useRecordColorTarget("");
}

TEST(TetRecords, EveryTargetMatchesEvaluateRecordBitForBit)
{
  for (const std::string& target : cellproj::recordColorTargets())
  {
    ASSERT_TRUE(cellproj::useRecordColorTarget(target)) << target;
    for (bool persp : {true, false})
      for (bool constant : {false, true})
      {
        SCOPED_TRACE(target + (persp ? " perspective" : " parallel") +
          (constant ? ", cell scalars" : ", point scalars"));
        EXPECT_GT(compareRecords(persp, constant), 5000);
      }
  }
  cellproj::useRecordColorTarget("");
}
