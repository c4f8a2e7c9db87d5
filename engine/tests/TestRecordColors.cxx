// SPDX-License-Identifier: BSD-3-Clause
// The OpenMP backend's vector kernel (src/cpu/RecordColors.cxx) against the
// scalar integrateExact it mirrors and the long-double reference, on every
// instruction set it was compiled for that this CPU runs.
#include "RandomSegments.h"
#include "Reference.h"
#include "Scenes.h"
#include "cellproj/Integration.h"
#include "cpu/RecordColors.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <string>
#include <vector>

namespace
{
struct Worst
{
  double scalar = 0, reference = 0;
};

// A Step-like map (two nodes at one scalar: a jump) and one with the
// smallest opacity a node can have.
cellproj::ColorMap stepColorMap()
{
  cellproj::ColorMap cm;
  cm.nodes = {{0.0, 0.2f, 0.4f, 0.9f, 0.5f}, {1.0, 0.2f, 0.4f, 0.9f, 0.5f},
    {1.0, 0.9f, 0.3f, 0.1f, 3.0f}, {2.0, 0.9f, 0.3f, 0.1f, 3.0f}};
  cm.clampBelow = cm.clampAbove = false;
  return cm;
}

// Every record of the batch: the kernel's colour against the scalar path's
// (given the same float inputs) and, for the first `checked`, the
// reference's. Lengths are the batch's own.
void check(const cellproj::ColorMap& cm, const cellproj::RecordBatch& batch, size_t checked,
  const std::string& what, Worst& worst)
{
  for (size_t i = 0; i < batch.size(); ++i)
  {
    const double s0 = batch.sIn[i], s1 = batch.sOut[i], len = batch.length[i];
    cellproj::Rgba own = {0.0f, 0.0f, 0.0f, 0.0f};
    cellproj::integrateExact(viewOf(cm), s0, s1, len, 2.0f, own);
    const cellproj::Rgba got = batch.color(i);
    const double scalar = std::max({std::fabs(got.r - own.r), std::fabs(got.g - own.g),
      std::fabs(got.b - own.b), std::fabs(got.a - own.a)});
    worst.scalar = std::max(worst.scalar, scalar);
    ASSERT_LT(scalar, 2e-5) << what << " record " << i << " s0=" << s0 << " s1=" << s1
                            << " len=" << len;
    if (i >= checked || !(len > 0.0) || std::isnan(s0 + s1))
      continue;
    reference::Accum ref;
    reference::integrate(cm, s0, s1, len, ref, 2000);
    const double e = std::max({std::fabs(got.r - static_cast<double>(ref.c[0])),
      std::fabs(got.g - static_cast<double>(ref.c[1])),
      std::fabs(got.b - static_cast<double>(ref.c[2])),
      std::fabs(got.a - static_cast<double>(1 - ref.T))});
    worst.reference = std::max(worst.reference, e);
    ASSERT_LT(e, 1e-4) << what << " record " << i << " s0=" << s0 << " s1=" << s1 << " len=" << len;
  }
}
} // namespace

TEST(RecordColors, MatchesScalarPathOnEveryTarget)
{
  const auto targets = cellproj::recordColorTargets();
  ASSERT_FALSE(targets.empty());
  for (const std::string& target : targets)
  {
    ASSERT_TRUE(cellproj::useRecordColorTarget(target)) << target;
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Worst worst;
    std::vector<cellproj::ColorMap> maps;
    for (int m = 0; m < 12; ++m)
      maps.push_back(randomColorMap(rng, m % 3 != 0));
    maps.push_back(stepColorMap());
    // Maps the lanes gather from, with the ends open and clamped, and one
    // with a jump at every other node.
    maps.push_back(randomColorMap(rng, false, 48));
    maps.push_back(randomColorMap(rng, true, 48));
    cellproj::ColorMap jumps = randomColorMap(rng, false, 48);
    for (size_t j = 1; j < jumps.nodes.size(); j += 2)
      jumps.nodes[j].s = jumps.nodes[j - 1].s;
    maps.push_back(jumps);
    maps.push_back(scenes::denseColorMap(256));
    maps.push_back(scenes::denseColorMap(2));
    maps.push_back(scenes::constantColorMap(0.3f, 0.6f, 0.9f, 2.0f));
    for (size_t m = 0; m < maps.size(); ++m)
    {
      const cellproj::ColorMap& cm = maps[m];
      cellproj::IntervalTable table;
      table.build(viewOf(cm));
      cellproj::RecordBatch batch;
      // Batch sizes that leave partial vectors on every target.
      const int n = 1 + static_cast<int>(u(rng) * 90);
      const double span = cm.nodes.back().s - cm.nodes.front().s;
      for (int trial = 0; trial < n; ++trial)
      {
        Segment g = randomSegment(rng, cm, trial, true);
        if (span > 100) // the dense map: lengths as its tau (0.1 at most) needs
          g.length *= 20.0;
        if (trial % 23 == 5)
          g.length = 0.0;
        batch.push(
          static_cast<float>(g.s0), static_cast<float>(g.s1), static_cast<float>(g.length));
      }
      cellproj::recordColors(table, batch);
      check(cm, batch, 8, target + " map " + std::to_string(m), worst);
      if (HasFatalFailure())
        return;
    }
    std::cout << target << ": worst |kernel - scalar| = " << worst.scalar
              << ", |kernel - reference| = " << worst.reference << "\n";
  }
  cellproj::useRecordColorTarget("");
}

// Thin records across a dense map, as a fine mesh gives: within float
// rounding of the scalar path, and nothing is lost when the lanes' records
// cross different numbers of nodes.
TEST(RecordColors, ThinRecordsAcrossADenseMap)
{
  const cellproj::ColorMap cm = scenes::denseColorMap(256);
  cellproj::IntervalTable table;
  table.build(viewOf(cm));
  cellproj::RecordBatch batch;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 2000; ++i)
  {
    const double s0 = 30 + 250 * u(rng), s1 = s0 + (u(rng) - 0.5) * (i % 10 == 0 ? 200 : 4);
    batch.push(static_cast<float>(s0), static_cast<float>(s1), static_cast<float>(0.5 * u(rng)));
  }
  cellproj::recordColors(table, batch);
  Worst worst;
  check(cm, batch, 20, "dense", worst);
  EXPECT_LT(worst.scalar, 1e-6);
  std::cout << "dense map: worst |kernel - scalar| = " << worst.scalar
            << ", |kernel - reference| = " << worst.reference << "\n";
}

// A dense map's batch is evaluated grouped by the intervals its records
// span, and a sampled batch splits into the records that take the closed
// form and the rest (recordColors): each colour is the one the record gets
// alone, bit for bit, exact and sampled, on every target, for a dense map
// and one held in registers.
TEST(RecordColors, GroupingRecordsKeepsEachColour)
{
  // Listed once: forcing a target narrows what the list returns.
  const auto targets = cellproj::recordColorTargets();
  std::mt19937 mapRng(23);
  for (const cellproj::ColorMap& cm : {scenes::denseColorMap(256), randomColorMap(mapRng, true)})
  {
    cellproj::IntervalTable table;
    table.build(viewOf(cm));
    // The dense map's nodes span 37 to 277; the other's records are those
    // scaled onto its nodes.
    const double scale = (cm.nodes.back().s - cm.nodes.front().s) / 240.0,
                 offset = cm.nodes.front().s - 37.0 * scale;
    for (const std::string& target : targets)
    {
      ASSERT_TRUE(cellproj::useRecordColorTarget(target)) << target;
      std::mt19937 rng(17);
      std::uniform_real_distribution<double> u(0.0, 1.0);
      cellproj::RecordBatch batch;
      for (int i = 0; i < 500; ++i)
      {
        const double s0 = offset + scale * (20 + 260 * u(rng)),
                     s1 = s0 + scale * (u(rng) - 0.5) * (i % 7 == 0 ? 300 : 6);
        batch.push(static_cast<float>(s0), static_cast<float>(s1),
          i % 31 == 4 ? 0.0f : static_cast<float>(2.0 * u(rng)));
      }
      for (int samples : {0, 8})
      {
        cellproj::recordColors(table, batch, samples);
        size_t differ = 0;
        for (size_t i = 0; i < batch.size(); ++i)
        {
          cellproj::RecordBatch one;
          one.push(batch.sIn[i], batch.sOut[i], batch.length[i]);
          cellproj::recordColors(table, one, samples);
          const cellproj::Rgba a = batch.color(i), b = one.color(0);
          differ += !(a.r == b.r && a.g == b.g && a.b == b.b && a.a == b.a);
        }
        EXPECT_EQ(differ, 0u) << target << ", samples " << samples << ", " << cm.nodes.size()
                              << " nodes";
      }
    }
  }
  cellproj::useRecordColorTarget("");
}

// A map whose opacity is zero over some ranges (below the first node with
// clamping on, in the middle, at the top), with nodes zeroed where `zero`
// says so.
template <class Zero>
cellproj::ColorMap withClearRuns(int nodes, Zero zero)
{
  cellproj::ColorMap cm = scenes::denseColorMap(nodes);
  for (size_t j = 0; j < cm.nodes.size(); ++j)
    if (zero(static_cast<int>(j)))
      cm.nodes[j].tau = 0.0f;
  return cm;
}

// The kernel crosses each run of intervals without extinction as one
// piece; the colours stay the scalar path's, which walks every node, on
// every target, up and down, NaN ends too: with a dense map (the table
// gathered) and with one the vectors hold in registers.
TEST(RecordColors, RunsWithoutExtinctionAreOnePiece)
{
  const cellproj::ColorMap dense =
    withClearRuns(256, [](int j) { return j < 60 || (j >= 100 && j < 140) || j >= 236; });
  cellproj::IntervalTable table;
  table.build(viewOf(dense));
  ASSERT_TRUE(table.runs);
  // Interval k lies between nodes k - 1 and k: 0 .. 59 run below (the
  // clamped interval under the map included), 101 .. 139 in the middle.
  EXPECT_EQ(table.exitUp(0), 59.0f);
  EXPECT_EQ(table.exitDown(30), -1.0f);
  EXPECT_EQ(table.exitUp(120), 139.0f);
  EXPECT_EQ(table.exitDown(120), 100.0f);
  EXPECT_EQ(table.exitUp(80), 80.0f);
  EXPECT_EQ(table.exitDown(80), 79.0f);
  EXPECT_EQ(table.exitUp(256), 256.0f); // above the map: past its end
  const cellproj::ColorMap small = withClearRuns(7, [](int j) { return j < 2 || j == 4 || j > 4; });
  const auto targets = cellproj::recordColorTargets();
  for (const cellproj::ColorMap* cm : {&dense, &small})
  {
    table.build(viewOf(*cm));
    ASSERT_TRUE(table.runs);
    const double lo = cm->nodes.front().s, hi = cm->nodes.back().s;
    for (const std::string& target : targets)
    {
      ASSERT_TRUE(cellproj::useRecordColorTarget(target)) << target;
      std::mt19937 rng(17);
      std::uniform_real_distribution<double> u(0.0, 1.0);
      cellproj::RecordBatch batch;
      for (int i = 0; i < 1000; ++i)
      {
        const double s0 = lo - 10 + (hi - lo + 20) * u(rng);
        const double s1 = i % 3 == 0 ? lo - 10 + (hi - lo + 20) * u(rng) : s0 + (u(rng) - 0.5) * 8;
        batch.push(static_cast<float>(s0), static_cast<float>(i % 401 == 7 ? NAN : s1),
          static_cast<float>((i % 3 == 0 ? 2.0 : 0.5) * u(rng)));
      }
      cellproj::recordColors(table, batch);
      Worst worst;
      const std::string what = target + (cm == &dense ? " dense" : " small") + " runs";
      check(*cm, batch, 12, what, worst);
      if (HasFatalFailure())
        return;
      EXPECT_LT(worst.scalar, 1e-6) << what;
      std::cout << what << ": worst |kernel - scalar| = " << worst.scalar
                << ", |kernel - reference| = " << worst.reference << "\n";
    }
  }
  cellproj::useRecordColorTarget("");
}

TEST(RecordColors, EmptyMapGivesNothing)
{
  cellproj::ColorMap cm;
  cellproj::IntervalTable table;
  table.build(viewOf(cm));
  cellproj::RecordBatch batch;
  batch.push(0.0f, 1.0f, 1.0f);
  cellproj::recordColors(table, batch);
  ASSERT_EQ(batch.size(), 1u);
  EXPECT_EQ(batch.color(0).a, 0.0f);
}

// The sampled kernel against integrateSampled (the same float inputs) and
// the paper's Algorithm 2 in long double, on every target, over sample
// counts, NaN ends (interval 0's colour, as the scalar path) and empty
// records.
TEST(RecordColors, SampledMatchesAlgorithmTwoOnEveryTarget)
{
  for (const std::string& target : cellproj::recordColorTargets())
  {
    ASSERT_TRUE(cellproj::useRecordColorTarget(target)) << target;
    std::mt19937 rng(5);
    double worstScalar = 0, worstDefinition = 0;
    for (int m = 0; m < 12; ++m)
    {
      const cellproj::ColorMap cm =
        m == 11 ? scenes::denseColorMap(64) : randomColorMap(rng, m % 3 != 0);
      cellproj::IntervalTable table;
      table.build(viewOf(cm));
      const int samples = 1 + (m * 5) % 17;
      cellproj::RecordBatch batch;
      for (int trial = 0; trial < 37; ++trial)
      {
        const Segment g = randomSegment(rng, cm, trial, true);
        batch.push(static_cast<float>(g.s0), static_cast<float>(g.s1),
          trial % 19 == 3 ? 0.0f : static_cast<float>(g.length));
      }
      cellproj::recordColors(table, batch, samples);
      for (size_t i = 0; i < batch.size(); ++i)
      {
        const double s0 = batch.sIn[i], s1 = batch.sOut[i], len = batch.length[i];
        cellproj::Rgba own = {0.0f, 0.0f, 0.0f, 0.0f};
        cellproj::integrateSampled(viewOf(cm), s0, s1, len, samples, 2.0f, own);
        const cellproj::Rgba got = batch.color(i);
        const double e = std::max({std::fabs(got.r - own.r), std::fabs(got.g - own.g),
          std::fabs(got.b - own.b), std::fabs(got.a - own.a)});
        worstScalar = std::max(worstScalar, e);
        ASSERT_LT(e, 2e-5) << target << " map " << m << " record " << i << " s0=" << s0
                           << " s1=" << s1 << " len=" << len << " samples " << samples;
        if (!(len > 0.0) || std::isnan(s0 + s1))
          continue;
        long double c[3] = {0, 0, 0}, through = 1;
        sampledByDefinition(cm, s0, s1, len, samples, c, through);
        const double d = std::max({std::fabs(got.r - static_cast<double>(c[0])),
          std::fabs(got.g - static_cast<double>(c[1])),
          std::fabs(got.b - static_cast<double>(c[2])),
          std::fabs(got.a - static_cast<double>(1 - through))});
        worstDefinition = std::max(worstDefinition, d);
        ASSERT_LT(d, 1e-4) << target << " map " << m << " record " << i;
      }
    }
    std::cout << target << ": sampled, worst |kernel - scalar| = " << worstScalar
              << ", |kernel - Algorithm 2| = " << worstDefinition << "\n";
  }
  cellproj::useRecordColorTarget("");
}
