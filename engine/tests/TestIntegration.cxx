// SPDX-License-Identifier: BSD-3-Clause
// The closed-form segment integral against RK4 on the transport equation.
#include "RandomSegments.h"
#include "Reference.h"
#include "cellproj/Integration.h"

#include <gtest/gtest.h>

#include <random>

TEST(Integration, ExactMatchesTransportEquation)
{
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst = 0;
  for (int trial = 0; trial < 400; ++trial)
  {
    const cellproj::ColorMap cm = randomColorMap(rng, trial % 3 != 0);
    const Segment g = randomSegment(rng, cm, trial, false);
    const double s0 = g.s0, s1 = g.s1, len = g.length;
    // Start from a partly filled ray so compositing is exercised too.
    cellproj::Rgba acc = {0.1f, 0.05f, 0.02f, 0.2f};
    cellproj::integrateExact(viewOf(cm), s0, s1, len, 2.0f, acc);
    reference::Accum ref;
    ref.c[0] = 0.1L, ref.c[1] = 0.05L, ref.c[2] = 0.02L, ref.T = 0.8L;
    reference::integrate(cm, s0, s1, len, ref, 2000);
    const double err[4] = {std::fabs(acc.r - static_cast<double>(ref.c[0])),
      std::fabs(acc.g - static_cast<double>(ref.c[1])),
      std::fabs(acc.b - static_cast<double>(ref.c[2])),
      std::fabs(acc.a - static_cast<double>(1 - ref.T))};
    for (double e : err)
    {
      worst = std::max(worst, e);
      ASSERT_LT(e, 1e-4) << "trial " << trial << " s0=" << s0 << " s1=" << s1 << " len=" << len;
    }
  }
  // Float accumulation bounds the error; the closed form itself is exact.
  EXPECT_LT(worst, 2e-6);
  std::cout << "worst |exact - RK4| = " << worst << "\n";
}

TEST(Integration, SampledConvergesToExact)
{
  cellproj::ColorMap cm;
  cm.nodes = {{0.0, 1.0f, 0.0f, 0.0f, 0.0f}, {1.0, 0.0f, 0.0f, 1.0f, 4.0f}};
  cellproj::Rgba exact = {0, 0, 0, 0};
  cellproj::integrateExact(viewOf(cm), 0.0, 1.0, 1.0, 2.0f, exact);
  double prev = 1e9;
  for (int n : {4, 16, 64, 256})
  {
    cellproj::Rgba acc = {0, 0, 0, 0};
    cellproj::integrateSampled(viewOf(cm), 0.0, 1.0, 1.0, n, 2.0f, acc);
    const double e = std::fabs(acc.a - exact.a) + std::fabs(acc.b - exact.b);
    EXPECT_LT(e, prev);
    prev = e;
  }
  EXPECT_LT(prev, 0.02);
}

// The sampled mode's running products (transmittance and colour stepped
// from sample to sample) give Algorithm 2's result, across nodes, in both
// directions and over transparent intervals.
TEST(Integration, SampledIsThePapersAlgorithm)
{
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst = 0;
  for (int trial = 0; trial < 400; ++trial)
  {
    const cellproj::ColorMap cm = randomColorMap(rng, trial % 3 != 0);
    // Some end on a NaN scalar (bad data): the samples from there take the
    // map's lower end, as colorMapInterval says.
    const Segment g = randomSegment(rng, cm, trial, true);
    const double s0 = g.s0, s1 = g.s1, len = g.length;
    const int n = 1 + trial % 24;
    cellproj::Rgba acc = {0.1f, 0.05f, 0.02f, 0.2f};
    cellproj::integrateSampled(viewOf(cm), s0, s1, len, n, 2.0f, acc);
    long double c[3] = {0.1L, 0.05L, 0.02L}, through = 0.8L;
    sampledByDefinition(cm, s0, s1, len, n, c, through);
    const double err[4] = {std::fabs(acc.r - static_cast<double>(c[0])),
      std::fabs(acc.g - static_cast<double>(c[1])), std::fabs(acc.b - static_cast<double>(c[2])),
      std::fabs(acc.a - static_cast<double>(1 - through))};
    for (double e : err)
    {
      worst = std::max(worst, e);
      ASSERT_LT(e, 1e-5) << "trial " << trial << " s0=" << s0 << " s1=" << s1 << " n=" << n;
    }
  }
  // Float colours bound the error.
  EXPECT_LT(worst, 2e-6);
  std::cout << "worst |sampled - Algorithm 2| = " << worst << "\n";
}

TEST(Integration, ConstantTransferFunctionIsBeerLambert)
{
  const cellproj::ColorMap cm = [] {
    cellproj::ColorMap c;
    c.nodes = {{0.0, 0.5f, 0.25f, 1.0f, 1.5f}};
    return c;
  }();
  cellproj::Rgba acc = {0, 0, 0, 0};
  cellproj::integrateExact(viewOf(cm), -3.0, 2.0, 0.8, 2.0f, acc);
  const double alpha = 1.0 - std::exp(-1.5 * 0.8);
  EXPECT_NEAR(acc.a, alpha, 1e-7);
  EXPECT_NEAR(acc.r, 0.5 * alpha, 1e-7);
  EXPECT_NEAR(acc.b, 1.0 * alpha, 1e-7);
}

TEST(Integration, UnclampedIsEmptyOutsideTheRange)
{
  cellproj::ColorMap cm;
  cm.nodes = {{0.0, 1.0f, 1.0f, 1.0f, 3.0f}, {1.0, 1.0f, 1.0f, 1.0f, 3.0f}};
  cm.clampBelow = cm.clampAbove = false;
  cellproj::Rgba acc = {0, 0, 0, 0};
  // Half of the segment lies inside [0, 1].
  cellproj::integrateExact(viewOf(cm), -1.0, 1.0, 2.0, 2.0f, acc);
  EXPECT_NEAR(acc.a, 1.0 - std::exp(-3.0), 1e-6);
}

TEST(Compositing, OverIsAssociativeAndOrdered)
{
  const float a[4] = {0.3f, 0.1f, 0.0f, 0.4f}, b[4] = {0.0f, 0.5f, 0.1f, 0.6f},
              c[4] = {0.2f, 0.2f, 0.2f, 0.3f};
  cellproj::Rgba left = {0, 0, 0, 0};
  for (const float* x : {a, b, c})
    cellproj::compositeUnder(left, x[0], x[1], x[2], x[3]);
  // b over c first, then a over that.
  cellproj::Rgba bc = {0, 0, 0, 0};
  cellproj::compositeUnder(bc, b[0], b[1], b[2], b[3]);
  cellproj::compositeUnder(bc, c[0], c[1], c[2], c[3]);
  cellproj::Rgba right = {0, 0, 0, 0};
  cellproj::compositeUnder(right, a[0], a[1], a[2], a[3]);
  cellproj::compositeUnder(right, bc.r, bc.g, bc.b, bc.a);
  EXPECT_NEAR(left.r, right.r, 1e-7);
  EXPECT_NEAR(left.g, right.g, 1e-7);
  EXPECT_NEAR(left.a, right.a, 1e-7);
  // Order matters: c in front gives another colour.
  cellproj::Rgba rev = {0, 0, 0, 0};
  for (const float* x : {c, b, a})
    cellproj::compositeUnder(rev, x[0], x[1], x[2], x[3]);
  EXPECT_GT(std::fabs(rev.r - left.r), 1e-3);
  EXPECT_NEAR(rev.a, left.a, 1e-7);
}

// The interval index (indexedColorMapView) must give colorMapInterval's
// binary-search answer for every scalar: nodes crowded or repeated (steps),
// scalars on nodes, between, outside, and NaN.
#include "cellproj/Frame.h"

#include <cmath>

TEST(Integration, IntervalIndexMatchesBinarySearch)
{
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int checked = 0;
  for (int trial = 0; trial < 300; ++trial)
  {
    cellproj::ColorMap cm;
    const int n = 2 + static_cast<int>(u(rng) * (trial % 10 == 0 ? 300 : 12));
    double s = -50.0 + 100.0 * u(rng);
    for (int i = 0; i < n; ++i)
    {
      const double r = u(rng);
      // Some steps (repeated s), some crowded nodes, some far apart.
      s += r < 0.15 ? 0.0 : (r < 0.3 ? 1e-9 * u(rng) : (trial % 7 == 0 ? 1e4 : 1.0) * u(rng));
      cm.nodes.push_back({s, 0.5f, 0.5f, 0.5f, 1.0f});
    }
    cellproj::ColorMapIndex index;
    const cellproj::ColorMapView indexed = cellproj::indexedColorMapView(cm, index);
    cellproj::ColorMapView plain = indexed;
    plain.start = nullptr;
    const double lo = cm.nodes.front().s, hi = cm.nodes.back().s, span = hi - lo + 1.0;
    std::vector<double> probes = {lo, hi, std::nextafter(lo, -1e300), std::nextafter(hi, 1e300),
      lo - span, hi + span, std::nan(""), 1e300, -1e300};
    for (const auto& node : cm.nodes)
      probes.insert(
        probes.end(), {node.s, std::nextafter(node.s, -1e300), std::nextafter(node.s, 1e300)});
    for (int i = 0; i < 200; ++i)
      probes.push_back(lo - 0.1 * span + 1.2 * span * u(rng));
    for (double p : probes)
    {
      ASSERT_EQ(cellproj::colorMapInterval(indexed, p), cellproj::colorMapInterval(plain, p))
        << "trial " << trial << " s " << p << " nodes " << n;
      ++checked;
    }
  }
  EXPECT_GT(checked, 50000);
}
