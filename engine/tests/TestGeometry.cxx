// SPDX-License-Identifier: BSD-3-Clause
// Ray-tetrahedron intersection and scalar interpolation (the engine's
// per-record math) against the barycentric long-double reference.
#include "Reference.h"
#include "Scenes.h"
#include "cellproj/Frame.h"
#include "cellproj/Geometry.h"
#include "cpu/NarrowCover.h"
#include "cpu/RecordColors.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <iostream>
#include <random>
#include <string>
#include <tuple>
#include <vector>

namespace
{
struct Case
{
  bool persp;
};

void checkRandomTetrahedra(bool persp)
{
  std::mt19937 rng(persp ? 11 : 12);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double eye[3] = {0.3, 0.4, 4.0}, target[3] = {0, 0, 0};
  const cellproj::View view = scenes::makeView(96, 80, eye, target, persp, persp ? 40.0 : 1.3);
  const double origin[3] = {0, 0, 0};
  const cellproj::MeshBounds bounds = {{-0.8, -0.8, -0.8}, {0.8, 0.8, 0.8}};
  const cellproj::Frame f = cellproj::makeFrame(view, origin, bounds);
  const reference::Mat4 dataFromClip =
    reference::inverse(reference::multiply(view.eyeToClip, view.dataToEye));
  reference::Mat4 e{};
  for (int i = 0; i < 16; ++i)
    e[i] = view.dataToEye[i];
  const reference::Mat4 dataFromEye = reference::inverse(e);
  const reference::Vec3 eo = reference::apply(dataFromEye, 0, 0, 0);
  int checked = 0;
  for (int trial = 0; trial < 300; ++trial)
  {
    cellproj::Vertex v[4];
    for (auto& x : v)
      x = {static_cast<float>(0.8 * u(rng)), static_cast<float>(0.8 * u(rng)),
        static_cast<float>(0.8 * u(rng)), static_cast<float>(2.0 * u(rng))};
    cellproj::ProjectedVertex pv[4];
    for (int i = 0; i < 4; ++i)
    {
      double ep[3];
      cellproj::toEye(f, v[i], ep);
      ASSERT_TRUE(cellproj::projectEye(f, ep, v[i].s, pv[i]));
    }
    cellproj::TetSetup t;
    if (cellproj::setupTetrahedron(pv, f.dm, 0, 0.0f, t) != cellproj::SetupOk)
      continue;
    reference::Vec3 p[4];
    reference::R s[4];
    for (int i = 0; i < 4; ++i)
      p[i] = {v[i].x, v[i].y, v[i].z}, s[i] = v[i].s;
    for (int py = 0; py < view.height; py += 3)
      for (int px = 0; px < view.width; px += 3)
      {
        const double cx = px + 0.5, cy = py + 0.5;
        bool covered = false;
        for (int fc = 0; fc < 4; ++fc)
        {
          int fv[3];
          cellproj::faceVertices(fc, fv);
          covered = covered ||
            ((t.cover >> fc) & 1) &&
              cellproj::insideTriangle(pv[fv[0]], pv[fv[1]], pv[fv[2]], cx, cy);
        }
        const reference::R nx = 2 * cx / view.width - 1, ny = 2 * cy / view.height - 1;
        const reference::Vec3 a = reference::apply(dataFromClip, nx, ny, -0.5L);
        const reference::Vec3 b = reference::apply(dataFromClip, nx, ny, 0.5L);
        reference::Vec3 d = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        const reference::R dl = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        for (auto& x : d)
          x /= dl;
        const reference::Vec3 o = persp ? eo : a;
        reference::R t0, t1, l0[4], l1[4];
        const bool hit = reference::intersect(p, o, d, t0, t1, l0, l1);
        const reference::R len = hit ? t1 - t0 : 0;
        // Coverage agrees with the reference except within float noise of
        // the silhouette, where the segment is vanishingly short.
        if (covered != (hit && len > 1e-4L))
        {
          EXPECT_LT(static_cast<double>(len), 2e-3) << "coverage differs on a long segment";
          continue;
        }
        if (!covered)
          continue;
        const cellproj::Segment seg = cellproj::evaluateRecord(t, f.dm, cx, cy);
        const double scale = cellproj::rayScale(f, cx, cy);
        // Depth of the entry point along the view axis.
        const reference::Vec3 q = {o[0] + t0 * d[0], o[1] + t0 * d[1], o[2] + t0 * d[2]};
        reference::R qe[3];
        for (int r = 0; r < 3; ++r)
          qe[r] = view.dataToEye[4 * r] * q[0] + view.dataToEye[4 * r + 1] * q[1] +
            view.dataToEye[4 * r + 2] * q[2] + view.dataToEye[4 * r + 3];
        reference::R s0 = 0, s1 = 0;
        for (int k = 0; k < 4; ++k)
          s0 += (l0[k] + l1[k] * t0) * s[k], s1 += (l0[k] + l1[k] * t1) * s[k];
        EXPECT_NEAR(seg.dIn, static_cast<double>(-qe[2]) - f.dm.ref, 2e-5);
        EXPECT_NEAR(seg.length * scale, static_cast<double>(len), 2e-4);
        EXPECT_NEAR(seg.sIn, static_cast<double>(s0), 2e-3);
        EXPECT_NEAR(seg.sOut, static_cast<double>(s1), 2e-3);
        ++checked;
      }
  }
  EXPECT_GT(checked, 1000);
}
} // namespace

TEST(Geometry, PerspectiveRecordsMatchReference)
{
  checkRandomTetrahedra(true);
}

TEST(Geometry, ParallelRecordsMatchReference)
{
  checkRandomTetrahedra(false);
}

TEST(Geometry, EdgeFunctionIsAntisymmetric)
{
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-500.f, 500.f);
  for (int i = 0; i < 10000; ++i)
  {
    const float ax = u(rng), ay = u(rng), bx = u(rng), by = u(rng);
    const double px = u(rng), py = u(rng);
    EXPECT_EQ(cellproj::edgeFunction(ax, ay, bx, by, px, py),
      -cellproj::edgeFunction(bx, by, ax, ay, px, py));
  }
}

TEST(Geometry, FlatTetrahedronIsDegenerate)
{
  cellproj::ProjectedVertex pv[4] = {{0, 0, 1, 0}, {10, 0, 1, 0}, {0, 10, 1, 0}, {5, 5, 1, 0}};
  cellproj::TetSetup t;
  const cellproj::DepthMap parallel = {0, 0.0, 1.0};
  EXPECT_EQ(cellproj::setupTetrahedron(pv, parallel, 0, 0.0f, t), cellproj::SetupDegenerate);
}

// coverPixels tests only the pixels near a face's edges (rowSpan); the set
// it returns must be exactly the set that testing every pixel gives, also
// for slivers, nearly horizontal edges, far-off coordinates and hash-block
// lattices, or shared edges could crack.
#include "cellproj/Coverage.h"

#include <set>
#include <tuple>

namespace
{
std::set<std::tuple<int, int, uint32_t>> bruteForceCover(
  const cellproj::TetSetup& t, int width, int height, const cellproj::Region& r)
{
  std::set<std::tuple<int, int, uint32_t>> out;
  for (int face = 0; face < 4; ++face)
  {
    if (!(t.cover & (1u << face)))
      continue;
    int fv[3];
    cellproj::faceVertices(face, fv);
    cellproj::FaceBox box;
    if (!cellproj::faceBox(t.v[fv[0]], t.v[fv[1]], t.v[fv[2]], width, height, r, box))
      continue;
    const auto tri = cellproj::makeTriangleTest(t.v[fv[0]], t.v[fv[1]], t.v[fv[2]]);
    for (int ly = box.ly0; ly < box.ly0 + box.ny; ++ly)
      for (int lx = box.lx0; lx < box.lx0 + box.nx; ++lx)
      {
        const int x = r.bx + lx * r.side, y = r.by + ly * r.side;
        if (cellproj::triangleContains(tri, x + 0.5, y + 0.5))
          out.insert({x, y, static_cast<uint32_t>(ly - r.ly0) * r.lw + lx});
      }
  }
  return out;
}
} // namespace

TEST(Geometry, RowSpansCoverExactlyTheTestedPixels)
{
  std::mt19937 rng(7);
  const int W = 300, H = 200;
  std::uniform_real_distribution<float> ux(-20.0f, W + 20.0f), uy(-20.0f, H + 20.0f),
    uz(0.1f, 1.0f), small(-3.0f, 3.0f), tiny(-1e-4f, 1e-4f);
  int checked = 0, pixels = 0;
  for (int trial = 0; trial < 1500; ++trial)
  {
    cellproj::ProjectedVertex v[4];
    const int mode = trial % 5;
    const float cx = ux(rng), cy = uy(rng);
    for (int i = 0; i < 4; ++i)
    {
      if (mode == 0) // large
        v[i] = {ux(rng), uy(rng), uz(rng), 0.0f};
      else if (mode == 1) // a few pixels
        v[i] = {cx + small(rng), cy + small(rng), uz(rng), 0.0f};
      else if (mode == 2) // nearly horizontal edges: y within 1e-4 of a row
        v[i] = {ux(rng), std::floor(cy) + 0.5f + (i < 2 ? tiny(rng) : small(rng)), uz(rng), 0.0f};
      else if (mode == 3) // vertices on pixel centres (ties everywhere)
        v[i] = {std::floor(cx) + 0.5f + std::floor(small(rng)),
          std::floor(cy) + 0.5f + std::floor(small(rng)), uz(rng), 0.0f};
      else // far off-screen and crossing it
        v[i] = {ux(rng) * 8.0f - 1200.0f, uy(rng) * 8.0f - 800.0f, uz(rng), 0.0f};
    }
    cellproj::TetSetup t;
    const cellproj::DepthMap dm = {1, 1.0, 1.0};
    if (cellproj::setupTetrahedron(v, dm, 0, 0.0f, t) != cellproj::SetupOk)
      continue;
    const int side = 1 << (trial % 4); // 1, 2, 4, 8
    cellproj::Region r;
    r.side = side;
    r.bx = static_cast<int>(rng() % side);
    r.by = static_cast<int>(rng() % side);
    r.lw = cellproj::latticeFloor(W - 1, r.bx, side) + 1;
    r.ly0 = 0;
    r.ly1 = cellproj::latticeFloor(H - 1, r.by, side) + 1;
    std::set<std::tuple<int, int, uint32_t>> got;
    auto collect = [&](int x, int y, uint32_t p) {
      EXPECT_TRUE(got.insert({x, y, p}).second) << "pixel reported twice";
    };
    const uint32_t n = cellproj::coverPixels(t, W, H, r, collect);
    const auto want = bruteForceCover(t, W, H, r);
    ASSERT_EQ(got, want) << "trial " << trial << " mode " << mode << " side " << side;
    EXPECT_EQ(n, want.size());
    ++checked;
    pixels += static_cast<int>(n);
  }
  EXPECT_GT(checked, 1000);
  EXPECT_GT(pixels, 50000);
}

namespace
{
// Tetrahedra whose pixel boxes are narrow (narrowBox), each with a region to
// cover: within a pixel or two, vertices on pixel centres and edges (ties),
// slivers, at the image's borders, on hash-block lattices and in cut
// regions.
struct NarrowCase
{
  cellproj::TetSetup t; // set up unless degenerate
  cellproj::PixelBox box;
  cellproj::Region r;
  bool degenerate;
};
constexpr int NarrowW = 40, NarrowH = 30;

std::vector<NarrowCase> narrowCases(const cellproj::DepthMap& dm = {1, 1.0, 1.0})
{
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> us(-2.0f, 3.0f);
  const int W = NarrowW, H = NarrowH;
  std::uniform_real_distribution<float> ux(-1.0f, W + 1.0f), uy(-1.0f, H + 1.0f), uz(0.1f, 1.0f),
    near(-1.0f, 1.0f);
  std::uniform_int_distribution<int> half(-2, 2);
  std::vector<NarrowCase> cases;
  for (int trial = 0; trial < 20000; ++trial)
  {
    cellproj::ProjectedVertex v[4];
    const int mode = trial % 3;
    const float cx = ux(rng), cy = uy(rng);
    for (int i = 0; i < 4; ++i)
    {
      if (mode == 0) // within a pixel or so
        v[i] = {cx + near(rng), cy + near(rng), uz(rng), 0.0f};
      else if (mode == 1) // on the half-pixel grid: through centres and corners
        v[i] = {
          std::floor(cx) + 0.5f * half(rng), std::floor(cy) + 0.5f * half(rng), uz(rng), 0.0f};
      else // slivers: two vertices almost together
        v[i] = {cx + (i < 2 ? 1e-5f * near(rng) : near(rng)),
          cy + (i < 2 ? 1e-5f * near(rng) : near(rng)), uz(rng), 0.0f};
      v[i].s = us(rng);
    }
    NarrowCase c;
    const int constant = trial % 5 == 0; // cell scalars
    const float cell = us(rng);
    if (mode == 2 && trial % 7 == 0) // flat: degenerate
      v[3] = {0.5f * (v[0].x + v[1].x), 0.5f * (v[0].y + v[1].y), 0.5f * (v[0].z + v[1].z), v[3].s};
    c.degenerate = cellproj::setupCoverage(v, dm, constant, cell, c.t) != cellproj::SetupOk;
    if (c.degenerate)
    {
      // What the backend hands narrowCover: the vertices and scalars alone.
      for (int i = 0; i < 4; ++i)
        c.t.v[i] = v[i];
      c.t.constant = static_cast<uint8_t>(constant);
      c.t.cellScalar = cell;
    }
    c.box = cellproj::pixelBox(c.t.v, W, H);
    if (!cellproj::narrowBox(c.box))
      continue;
    const int side = 1 + trial % 3;
    cellproj::Region& r = c.r;
    r.side = side;
    r.bx = static_cast<int>(rng() % side);
    r.by = static_cast<int>(rng() % side);
    r.lw = cellproj::latticeFloor(W - 1, r.bx, side) + 1;
    // A tile's part of the lattice: cut on every side now and then.
    const bool cut = trial % 4 == 0;
    r.ly0 = cut ? cellproj::latticeCeil(H / 2, r.by, side) : 0;
    r.ly1 = cellproj::latticeFloor(H - 1, r.by, side) + 1;
    r.lx0 = cut ? cellproj::latticeCeil(W / 3, r.bx, side) : 0;
    r.lx1 = cut ? cellproj::latticeFloor(2 * W / 3, r.bx, side) + 1 : r.lw;
    cases.push_back(c);
  }
  return cases;
}

using Hits = std::vector<std::tuple<int, int, uint32_t>>;
} // namespace

// coverNarrowBox stands in for coverPixels where a tetrahedron's pixel box
// is at most 2 x 2 (the CPU's far views): the same pixels, as often.
TEST(Geometry, NarrowBoxesCoverWhatCoverPixelsCovers)
{
  int checked = 0, pixels = 0;
  for (const NarrowCase& c : narrowCases())
  {
    if (c.degenerate)
      continue;
    Hits want, got;
    auto intoWant = [&](int x, int y, uint32_t p) { want.emplace_back(x, y, p); };
    auto intoGot = [&](int x, int y, uint32_t p) { got.emplace_back(x, y, p); };
    const uint32_t nw = cellproj::coverPixels(c.t, NarrowW, NarrowH, c.r, intoWant);
    const uint32_t ng =
      cellproj::coverNarrowBox(c.t, cellproj::narrowLattice(c.box, c.r), c.r, intoGot);
    std::sort(want.begin(), want.end());
    std::sort(got.begin(), got.end());
    ASSERT_EQ(got, want) << "case " << checked << " side " << c.r.side;
    EXPECT_EQ(ng, nw);
    ++checked;
    pixels += static_cast<int>(nw);
  }
  EXPECT_GT(checked, 10000);
  EXPECT_GT(pixels, 3000);
  std::cout << "narrow boxes: " << checked << " tetrahedra, " << pixels << " pixels\n";
}

namespace
{
bool sameSegment(const cellproj::Segment& a, const cellproj::Segment& b)
{
  return std::memcmp(&a, &b, sizeof a) == 0;
}

void checkNarrowCover(const cellproj::DepthMap& dm)
{
  const std::vector<NarrowCase> cases = narrowCases(dm);
  // The cases of one region together, as a tile's are in the backend.
  auto regionOf = [&](size_t i) {
    const cellproj::Region& r = cases[i].r;
    return std::make_tuple(r.side, r.bx, r.by, r.ly0, r.lx0, r.lx1);
  };
  std::vector<size_t> order(cases.size());
  for (size_t i = 0; i < order.size(); ++i)
    order[i] = i;
  std::stable_sort(
    order.begin(), order.end(), [&](size_t a, size_t b) { return regionOf(a) < regionOf(b); });
  Hits want;
  std::vector<cellproj::Segment> wantSeg;
  std::vector<bool> wantDegenerate, gotDegenerate;
  for (const size_t i : order)
  {
    const NarrowCase& c = cases[i];
    wantDegenerate.push_back(c.degenerate);
    if (c.degenerate)
      continue;
    cellproj::TetSetup t = c.t;
    cellproj::setupPlanes(t);
    auto into = [&](int x, int y, uint32_t p) {
      want.emplace_back(x, y, p);
      wantSeg.push_back(cellproj::evaluateRecord(t, dm, x + 0.5, y + 0.5));
    };
    cellproj::coverNarrowBox(c.t, cellproj::narrowLattice(c.box, c.r), c.r, into);
  }
  Hits got;
  std::vector<cellproj::Segment> gotSeg;
  // Batches of one region each, full ones (whole vectors) and short ones
  // (part of a vector, and below NarrowBatch::minVector).
  const int sizes[] = {cellproj::NarrowBatch::capacity, 7, cellproj::NarrowBatch::capacity, 3, 1,
    cellproj::NarrowBatch::capacity, 4, 5};
  int batches = 0;
  cellproj::NarrowBatch b;
  for (size_t at = 0; at < order.size(); ++batches)
  {
    b.n = 0;
    const size_t first = at;
    const int most = sizes[batches % (sizeof sizes / sizeof sizes[0])];
    for (; at < order.size() && b.n < most && regionOf(order[at]) == regionOf(order[first]); ++at)
    {
      const NarrowCase& c = cases[order[at]];
      b.add(c.t, cellproj::narrowLattice(c.box, c.r), static_cast<uint32_t>(at));
    }
    const cellproj::Region& r = cases[order[first]].r;
    cellproj::narrowCover(r, dm, b);
    for (int k = 0; k < b.n; ++k)
    {
      gotDegenerate.push_back(b.degenerate[k]);
      if (b.degenerate[k])
        continue;
      for (int slot = 0; slot < 4; ++slot)
        for (int h = 0; h < b.hits[k][slot]; ++h)
        {
          const int lx = b.box[k].lx0 + slot % 2, ly = b.box[k].ly0 + slot / 2;
          got.emplace_back(r.x(lx), r.y(ly), r.index(lx, ly));
          gotSeg.push_back(b.seg[k][slot]);
        }
    }
  }
  EXPECT_EQ(gotDegenerate, wantDegenerate);
  EXPECT_GT(std::count(wantDegenerate.begin(), wantDegenerate.end(), true), 20);
  ASSERT_EQ(got.size(), want.size());
  EXPECT_EQ(got, want);
  int differ = 0;
  for (size_t i = 0; i < gotSeg.size(); ++i)
    differ += !sameSegment(gotSeg[i], wantSeg[i]);
  EXPECT_EQ(differ, 0) << "of " << gotSeg.size() << " records";
  EXPECT_GT(want.size(), 3000u);
}
} // namespace

// narrowCover, a vector of tetrahedra at a time, on every instruction set
// it was compiled for that this CPU runs, in perspective and parallel:
// coverNarrowBox's pixels, as often and in its order, batch after batch (the
// last one part full), and each pixel's record bit for bit evaluateRecord's
// after setupPlanes.
TEST(Geometry, NarrowCoverMatchesCoverNarrowBoxOnEveryTarget)
{
  for (const cellproj::DepthMap dm :
    {cellproj::DepthMap{1, 3.0, 0.01}, cellproj::DepthMap{0, 2.0, 0.5}})
    for (const std::string& target : cellproj::recordColorTargets())
    {
      ASSERT_TRUE(cellproj::useRecordColorTarget(target)) << target;
      SCOPED_TRACE(target + (dm.perspective ? " perspective" : " parallel"));
      checkNarrowCover(dm);
    }
  cellproj::useRecordColorTarget("");
}
