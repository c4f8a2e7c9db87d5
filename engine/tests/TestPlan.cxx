// SPDX-License-Identifier: BSD-3-Clause
// The frame plan alone: one meaning for each option, for every backend.
#include "cellproj/Plan.h"

#include <gtest/gtest.h>

namespace
{
cellproj::BackendCaps cpu()
{
  cellproj::BackendCaps c;
  c.defaultBudget = cellproj::CpuDefaultBudget;
  c.budgetPicksBlocks = true;
  return c;
}

cellproj::BackendCaps gpu()
{
  cellproj::BackendCaps c;
  c.defaultBudget = cellproj::cudaDefaultBudget(uint64_t(60) << 30, uint64_t(80) << 30);
  return c;
}
} // namespace

TEST(Plan, DefaultBudgetPerBackend)
{
  cellproj::RenderOptions o;
  EXPECT_EQ(cellproj::planFrame(o, cpu()).budget, uint64_t(1) << 30);
  EXPECT_EQ(cellproj::planFrame(o, gpu()).budget, uint64_t(20) << 30); // a quarter of 80 GiB
  // At most half of what is free, at least 1 GiB.
  EXPECT_EQ(cellproj::cudaDefaultBudget(uint64_t(10) << 30, uint64_t(80) << 30), uint64_t(5) << 30);
  EXPECT_EQ(cellproj::cudaDefaultBudget(uint64_t(1) << 29, uint64_t(2) << 30), uint64_t(1) << 30);
  o.memoryBudget = 12345;
  EXPECT_EQ(cellproj::planFrame(o, cpu()).budget, 12345u);
  EXPECT_EQ(cellproj::planFrame(o, gpu()).budget, 12345u);
}

TEST(Plan, AutomaticBlocks)
{
  cellproj::RenderOptions o; // hashBlocks 0, every block
  const auto c = cellproj::planFrame(o, cpu());
  EXPECT_EQ(c.hashSide, 1);
  EXPECT_TRUE(c.sideMayGrow); // the CPU may take more blocks to fit its budget
  EXPECT_EQ(c.blocksToRender, 1);
  const auto g = cellproj::planFrame(o, gpu());
  EXPECT_EQ(g.hashSide, 1);
  EXPECT_FALSE(g.sideMayGrow); // the GPU cuts strips instead
}

TEST(Plan, PartialFramesHaveSixteenBlocksUnlessAsked)
{
  cellproj::RenderOptions o;
  o.blocksToRender = 3;
  for (const auto& caps : {cpu(), gpu()})
  {
    const auto p = cellproj::planFrame(o, caps);
    EXPECT_EQ(p.hashSide, 4);
    EXPECT_FALSE(p.sideMayGrow);
    EXPECT_EQ(p.blocksToRender, 3);
  }
  EXPECT_EQ(cellproj::plannedHashBlocks(0, 3), cellproj::ProgressiveHashBlocks);
  EXPECT_EQ(cellproj::plannedHashBlocks(0, -1), 1);
  o.hashBlocks = 64;
  o.blocksToRender = 100;
  const auto p = cellproj::planFrame(o, cpu());
  EXPECT_EQ(p.hashSide, 8);
  EXPECT_EQ(p.blocksToRender, 64);
  o.blocksToRender = 0;
  EXPECT_EQ(cellproj::planFrame(o, cpu()).blocksToRender, 1); // at least one
}

TEST(Plan, OnlyTheDocumentedBlockCounts)
{
  for (int n : {0, 1, 4, 16, 64})
  {
    cellproj::RenderOptions o;
    o.hashBlocks = n;
    EXPECT_TRUE(cellproj::validHashBlocks(n));
    const auto p = cellproj::planFrame(o, cpu());
    EXPECT_TRUE(p.problem.empty()) << n;
    EXPECT_EQ(p.hashSide * p.hashSide, n ? n : 1);
  }
  for (int n : {-1, 2, 3, 5, 15, 32, 65, 1000})
  {
    cellproj::RenderOptions o;
    o.hashBlocks = n;
    EXPECT_FALSE(cellproj::validHashBlocks(n));
    EXPECT_NE(cellproj::planFrame(o, gpu()).problem.find("is not one of"), std::string::npos) << n;
  }
}

// Issue 18's billion on an 80 GB card stays resident; four billion stream in
// chunks whose frame arrays take a quarter of the working budget at most; a
// budget below the vertices is a problem to report, not a frame to try.
TEST(Plan, MeshResidency)
{
  const uint64_t GiB = uint64_t(1) << 30;
  const int64_t billion = 1000000000;
  const uint64_t perTet = cellproj::deviceBytesPerTetrahedron(false);
  EXPECT_EQ(perTet, 36u);
  EXPECT_EQ(cellproj::deviceBytesPerTetrahedron(true), 40u);
  // A chunk's tetrahedra twice: one sent while the other is drawn.
  const uint64_t perChunkTet = cellproj::streamedBytesPerTetrahedron(false);
  EXPECT_EQ(perChunkTet, 52u);
  EXPECT_EQ(cellproj::streamedBytesPerTetrahedron(true), 60u);
  const uint64_t work = 19 * GiB; // a quarter of the card
  const uint64_t card = cellproj::cudaDefaultMeshBudget(76 * GiB, 0, work);
  EXPECT_EQ(card, (57 * GiB) / 10 * 9);
  // What this renderer holds already counts as free.
  EXPECT_EQ(cellproj::cudaDefaultMeshBudget(70 * GiB, 6 * GiB, work), card);
  EXPECT_EQ(cellproj::cudaDefaultMeshBudget(GiB, 0, 2 * GiB), 0u);
  const uint64_t byWork = work / 4 / cellproj::FrameBytesPerTetrahedron;

  auto one = cellproj::planMeshResidency(billion / 5, billion, false, card, work);
  EXPECT_FALSE(one.streamed);
  EXPECT_TRUE(one.problem.empty());
  // Past 32-bit names: streamed whatever the budget, in chunks of at most 2^29.
  const uint64_t huge = uint64_t(1) << 50;
  auto named = cellproj::planMeshResidency(billion / 2, 3 * billion, false, huge, huge);
  EXPECT_TRUE(named.streamed);
  EXPECT_EQ(named.chunkTetrahedra, cellproj::MaxChunkTetrahedra);

  auto four = cellproj::planMeshResidency(4 * billion / 5, 4 * billion, false, card, work);
  EXPECT_TRUE(four.streamed);
  EXPECT_TRUE(four.problem.empty());
  EXPECT_EQ(four.chunkTetrahedra, byWork);
  const uint64_t vertexBytes = cellproj::DeviceBytesPerVertex * uint64_t(4 * billion / 5);
  EXPECT_LE(vertexBytes + four.chunkTetrahedra * perChunkTet, card);
  // A tighter mesh budget: chunks as large as what the vertices leave.
  const uint64_t tighter = vertexBytes + GiB;
  EXPECT_EQ(
    cellproj::planMeshResidency(4 * billion / 5, 4 * billion, false, tighter, work).chunkTetrahedra,
    GiB / perChunkTet);

  auto tight = cellproj::planMeshResidency(1000, 100000, true, 1000 * 32 + 10, work);
  EXPECT_TRUE(tight.streamed);
  EXPECT_NE(tight.problem.find("vertices"), std::string::npos) << tight.problem;
  // Chunks as large as the budget allows, and never below the smallest,
  // however small the working budget.
  auto small = cellproj::planMeshResidency(10, 5000, false, 10 * 32 + 3000 * perChunkTet, work);
  EXPECT_TRUE(small.streamed);
  EXPECT_EQ(small.chunkTetrahedra, 3000u);
  EXPECT_EQ(
    cellproj::planMeshResidency(10, 5000, false, 10 * 32 + 3000 * perChunkTet, 1).chunkTetrahedra,
    cellproj::MinChunkTetrahedra);
  EXPECT_FALSE(
    cellproj::planMeshResidency(10, 5000, false, 10 * 32 + 5000 * perTet, work).streamed);
  auto least = cellproj::planMeshResidency(
    10, 5000, false, 10 * 32 + cellproj::MinChunkTetrahedra * perChunkTet - 1, work);
  EXPECT_FALSE(least.problem.empty());
}
