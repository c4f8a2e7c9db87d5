// SPDX-License-Identifier: BSD-3-Clause
// The blend modes (RenderOptions::blend) against the brute-force reference,
// on every backend: Serial, OpenMP, the GPU pipeline on the host, and CUDA
// where there is a device. Then the frame's layouts (hash blocks, a small
// memory budget) with each mode, and the bad settings.
#include "BackendTest.h"
#include "Reference.h"
#include "Scenes.h"
#include "cellproj/Backend.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

namespace
{
using cellproj::BlendMode;
using cellproj::Image;
using scenes::alphaSum;
using scenes::compare;
using scenes::Diff;

// Opacity zero below 0.4, so that some tetrahedra are transparent (which the
// extremes and averages must still read), and a unit distance that is not 1
// (the modes read opacity = tau x unit distance).
cellproj::ColorMap blendColorMap()
{
  cellproj::ColorMap cm;
  cm.unitDistance = 0.5;
  cm.nodes = {{-0.5, 0.1f, 0.2f, 0.9f, 0.0f}, {0.4, 0.2f, 0.8f, 0.6f, 0.0f},
    {0.8, 0.9f, 0.9f, 0.2f, 1.4f}, {1.6, 0.8f, 0.1f, 0.1f, 2.0f}};
  return cm;
}

const scenes::OwnedMesh& mesh()
{
  // Scalars 0.5 + 0.4 x + 0.3 y^2 - 0.2 z on [-1, 1]^3: -0.1 to 1.4.
  static const scenes::OwnedMesh m = scenes::smoothGrid(4, 0.25);
  return m;
}

struct Mode
{
  const char* name;
  BlendMode blend;
  std::vector<double> iso;
};

cellproj::RenderOptions optionsFor(const Mode& m)
{
  cellproj::RenderOptions o;
  o.blend = m.blend;
  o.scalarRange[0] = -0.1;
  o.scalarRange[1] = 1.4;
  o.averageRange[0] = 0.2;
  o.averageRange[1] = 1.2;
  o.isoValues = m.iso;
  o.tileSize = 16;
  return o;
}

const Mode Modes[] = {{"maximum intensity", BlendMode::MaximumIntensity, {}},
  {"minimum intensity", BlendMode::MinimumIntensity, {}},
  {"average intensity", BlendMode::AverageIntensity, {}}, {"additive", BlendMode::Additive, {}},
  {"isosurface", BlendMode::Isosurface, {1.05, 0.62, 0.3}}};

class BlendModeTest : public BackendTest
{
public:
  Image render(const cellproj::ColorMap& cm, const cellproj::View& v,
    const cellproj::RenderOptions& o, cellproj::RenderStats* statsOut = nullptr)
  {
    Image img;
    cellproj::RenderStats stats;
    std::string error;
    EXPECT_TRUE(Backend->render(mesh().view(), cm, v, o, img, stats, error)) << error;
    if (statsOut)
      *statsOut = stats;
    return img;
  }
};

const double Eye[3] = {1.4, 0.9, 3.2}, Target[3] = {0, 0, 0};

TEST_P(BlendModeTest, EachModeMatchesTheBruteForceReference)
{
  const auto cm = blendColorMap();
  for (const bool perspective : {true, false})
  {
    const cellproj::View view =
      scenes::makeView(40, 36, Eye, Target, perspective, perspective ? 45.0 : 1.3, 0.5, 10.0);
    const double composite = alphaSum(render(cm, view, cellproj::RenderOptions()));
    for (const Mode& m : Modes)
    {
      const cellproj::RenderOptions o = optionsFor(m);
      const Image ref = reference::renderBlend(mesh().view(), cm, view, o);
      const Image img = render(cm, view, o);
      const Diff d = compare(img, ref);
      std::cout << "[" << GetParam() << "] " << (perspective ? "perspective " : "parallel ")
                << m.name << ": max " << d.max << " mean " << d.mean << ", coverage "
                << alphaSum(ref) << " (composite " << composite << ")\n";
      // Not a blank or a composite picture that happens to agree.
      EXPECT_GT(alphaSum(ref), 30.0) << m.name;
      EXPECT_GT(compare(img, render(cm, view, cellproj::RenderOptions())).max, 0.05) << m.name;
      // The float error budget of the engine's records (issue 16: 1e-4).
      // Measured: at most 1.1e-5 (the average: the reference's midpoint
      // rule at the ends of the average range), 2.4e-7 for the others.
      EXPECT_LT(d.max, 1e-4) << m.name;
      EXPECT_LT(d.mean, 1e-6) << m.name;
    }
  }
}

// Hash blocks and a budget that forces small tiles or several passes
// change how the records reach a pixel, not the picture.
TEST_P(BlendModeTest, LayoutsGiveTheSameImage)
{
  const auto cm = blendColorMap();
  const cellproj::View view = scenes::makeView(64, 56, Eye, Target, true, 45.0, 0.5, 10.0);
  for (const Mode& m : Modes)
  {
    const cellproj::RenderOptions o = optionsFor(m);
    const Image whole = render(cm, view, o);
    cellproj::RenderOptions blocks = o;
    blocks.hashBlocks = 16;
    cellproj::RenderOptions small = o;
    small.memoryBudget = 160 * 1000; // the image (57 kB) and a little more
    cellproj::RenderStats stats;
    EXPECT_EQ(compare(render(cm, view, blocks), whole).max, 0.0) << m.name;
    EXPECT_LT(compare(render(cm, view, small, &stats), whole).max, 1e-6) << m.name;
    EXPECT_GT(stats.hashBlocks * stats.passes, 1) << m.name << ": the budget split nothing";
  }
}

TEST_P(BlendModeTest, BadSettingsAreErrorsOrEmptyImages)
{
  const auto cm = blendColorMap();
  const cellproj::View view = scenes::makeView(24, 20, Eye, Target, true, 45.0, 0.5, 10.0);
  Image img;
  cellproj::RenderStats stats;
  std::string error;
  cellproj::RenderOptions o;
  o.blend = BlendMode::Isosurface;
  o.isoValues = {0.5, NAN};
  EXPECT_FALSE(Backend->render(mesh().view(), cm, view, o, img, stats, error));
  EXPECT_NE(error.find("isovalue"), std::string::npos) << error;
  o.isoValues.assign(cellproj::MaxIsoValues + 1, 0.5);
  error.clear();
  EXPECT_FALSE(Backend->render(mesh().view(), cm, view, o, img, stats, error));
  EXPECT_NE(error.find("isovalues"), std::string::npos) << error;
  // Isovalues outside the data: nothing to show, and no error.
  o.isoValues = {-5.0, 7.0};
  EXPECT_EQ(alphaSum(render(cm, view, o)), 0.0);
  o = cellproj::RenderOptions();
  o.blend = static_cast<BlendMode>(9);
  error.clear();
  EXPECT_FALSE(Backend->render(mesh().view(), cm, view, o, img, stats, error));
  EXPECT_NE(error.find("blend mode 9"), std::string::npos) << error;
  o.blend = BlendMode::AverageIntensity;
  o.averageRange[0] = 2.0; // above the range's top
  o.averageRange[1] = 1.0;
  error.clear();
  EXPECT_FALSE(Backend->render(mesh().view(), cm, view, o, img, stats, error));
  EXPECT_NE(error.find("average"), std::string::npos) << error;
  // A range the data never reaches: no pixel has an average.
  o.averageRange[0] = 5.0;
  o.averageRange[1] = 6.0;
  EXPECT_EQ(alphaSum(render(cm, view, o)), 0.0);
}

INSTANTIATE_TEST_SUITE_P(Backends, BlendModeTest,
  ::testing::Values("serial", "openmp", "host", "cuda"),
  [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });
} // namespace
