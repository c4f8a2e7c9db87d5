// SPDX-License-Identifier: BSD-3-Clause
// Gradient shading (RenderOptions::shading) against the long-double
// reference, which evaluates the lighting at every point of every ray, on
// every backend. Then the limits of the model (no lights, constant scalars),
// the layouts and the bad settings.
#include "BackendTest.h"
#include "Reference.h"
#include "Scenes.h"
#include "cellproj/Backend.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <string>
#include <vector>

namespace
{
using cellproj::BlendMode;
using cellproj::Image;
using cellproj::Light;
using scenes::alphaSum;
using scenes::compare;
using scenes::Diff;

cellproj::ColorMap shadeColorMap()
{
  cellproj::ColorMap cm;
  cm.unitDistance = 0.5;
  cm.nodes = {
    {-0.1, 0.2f, 0.3f, 0.9f, 0.2f}, {0.6, 0.3f, 0.8f, 0.5f, 0.9f}, {1.4, 0.9f, 0.4f, 0.2f, 2.4f}};
  return cm;
}

const scenes::OwnedMesh& mesh()
{
  // Scalars 0.5 + 0.4 x + 0.3 y^2 - 0.2 z on [-1, 1]^3: the gradient turns
  // with y, so the normals differ from tetrahedron to tetrahedron.
  static const scenes::OwnedMesh m = scenes::smoothGrid(4, 0.25);
  return m;
}

Light directional(double x, double y, double z, float r, float g, float b)
{
  Light l;
  l.direction[0] = x, l.direction[1] = y, l.direction[2] = z;
  l.diffuse[0] = l.specular[0] = r;
  l.diffuse[1] = l.specular[1] = g;
  l.diffuse[2] = l.specular[2] = b;
  return l;
}

// A headlight, a coloured key light from the upper right and a dim one from
// below: what a vtkLightKit gives, in eye coordinates.
cellproj::Shading lightKit()
{
  cellproj::Shading s;
  s.enabled = true;
  s.ambient = 0.15f;
  s.diffuse = 0.7f;
  s.specular = 0.4f;
  s.specularPower = 20.0f;
  s.lights = {directional(0, 0, 1, 1, 1, 1), directional(0.6, 0.5, 0.6, 0.9f, 0.8f, 0.6f),
    directional(-0.2, -1, 0.3, 0.2f, 0.25f, 0.3f)};
  return s;
}

class ShadingTest : public BackendTest
{
public:
  Image render(const cellproj::RenderOptions& o, const cellproj::View& v,
    const scenes::OwnedMesh& m = mesh(), cellproj::RenderStats* statsOut = nullptr)
  {
    Image img;
    cellproj::RenderStats stats;
    std::string error;
    EXPECT_TRUE(Backend->render(m.view(), shadeColorMap(), v, o, img, stats, error)) << error;
    if (statsOut)
      *statsOut = stats;
    return img;
  }
};

const double Eye[3] = {1.4, 0.9, 3.2}, Target[3] = {0, 0, 0};

cellproj::View view(bool perspective, int w = 40, int h = 36)
{
  return scenes::makeView(w, h, Eye, Target, perspective, perspective ? 45.0 : 1.3, 0.5, 10.0);
}

void expectMatchesReference(const Image& img, const cellproj::RenderOptions& o,
  const cellproj::View& v, double maxLimit, const std::string& what, int steps = 100)
{
  const Image ref = reference::renderShaded(mesh().view(), shadeColorMap(), v, o, steps);
  const Diff d = compare(img, ref);
  std::cout << what << ": max " << d.max << " mean " << d.mean << "\n";
  EXPECT_GT(alphaSum(ref), 30.0) << what;
  EXPECT_LT(d.max, maxLimit) << what;
  EXPECT_LT(d.mean, maxLimit / 10) << what;
}

TEST_P(ShadingTest, CompositeAndIsosurfaceMatchTheReference)
{
  for (const bool perspective : {true, false})
    for (const cellproj::Gradient gradient : {cellproj::Gradient::Cell, cellproj::Gradient::Smooth})
    {
      const bool cell = gradient == cellproj::Gradient::Cell;
      const cellproj::View v = view(perspective);
      cellproj::RenderOptions o;
      o.shading = lightKit();
      o.shading.gradient = gradient;
      const Image shaded = render(o, v);
      // Shading changes the picture (a model that did nothing would agree
      // with an unshaded reference only).
      EXPECT_GT(compare(shaded, render(cellproj::RenderOptions(), v)).max, 0.05);
      // Cell: A and S are constant on a segment, so the closed form is
      // exact; the float error budget of the records (issue 16: 1e-4).
      // Measured: 2.4e-6 at most (composite), 6e-8 (isosurface). Smooth:
      // the engine lights a segment with its midpoint's normal, the
      // reference each point with its own, which differ by the second
      // order of the segment's length against the gradient's turning.
      // Measured: max 2.5e-3, mean 7e-5. An isosurface is lit at its
      // crossing, exactly: as Cell. The smooth reference takes 24 RK4
      // steps a piece (the integrand is smooth; time).
      const double limit = cell ? 1e-4 : 1e-2;
      const std::string what = "[" + GetParam() + "] " +
        (perspective ? "perspective " : "parallel ") + (cell ? "cell " : "smooth ");
      expectMatchesReference(shaded, o, v, limit, what + "composite", cell ? 100 : 24);
      o.blend = BlendMode::Isosurface;
      o.isoValues = {1.05, 0.62, 0.3};
      expectMatchesReference(render(o, v), o, v, 1e-4, what + "isosurface");
    }
}

// A positional spot light: the engine takes its direction and attenuation
// at each segment's midpoint, the reference at every point.
TEST_P(ShadingTest, PositionalLightsAtTheSegmentMidpoint)
{
  cellproj::RenderOptions o;
  o.shading = lightKit();
  o.shading.gradient = cellproj::Gradient::Cell; // the light's share of the error alone
  Light spot = directional(0.2, -0.1, -1, 1.0f, 0.9f, 0.7f);
  spot.positional = true;
  spot.position[0] = -0.5, spot.position[1] = 0.3, spot.position[2] = -1.0; // eye coordinates
  spot.attenuation[1] = 0.2;
  spot.coneAngle = 40.0;
  spot.exponent = 2.0;
  o.shading.lights.push_back(spot);
  const cellproj::View v = view(true, 28, 24);
  // The lighting is not constant along a segment: the midpoint's value is
  // off by the second order of the segment's length against the light's
  // distance (a tetrahedron is a fifth of it here), and where the cone's
  // edge crosses a segment the engine takes all of it or none. Measured:
  // max 7.5e-4, mean 4.5e-5. The reference evaluates the
  // lighting at each of its 4 x 40 RK4 points per piece here (speed).
  expectMatchesReference(render(o, v), o, v, 2e-3, "[" + GetParam() + "] spot light", 40);
}

TEST_P(ShadingTest, LimitsOfTheModel)
{
  const cellproj::View v = view(true);
  cellproj::RenderOptions plain;
  // Ambient 1 and nothing else: the unshaded picture.
  cellproj::RenderOptions flat;
  flat.shading = lightKit();
  flat.shading.ambient = 1.0f;
  flat.shading.diffuse = flat.shading.specular = 0.0f;
  EXPECT_LT(compare(render(flat, v), render(plain, v)).max, 1e-6);
  // Lights of zero intensity, or none: ambient only, no NaN.
  cellproj::RenderOptions dark;
  dark.shading = lightKit();
  for (Light& l : dark.shading.lights)
    for (int i = 0; i < 3; ++i)
      l.diffuse[i] = l.specular[i] = 0.0f;
  cellproj::RenderOptions none = dark;
  none.shading.lights.clear();
  const Image ambient = render(none, v);
  EXPECT_EQ(compare(render(dark, v), ambient).max, 0.0);
  for (float x : ambient.rgba)
    ASSERT_TRUE(std::isfinite(x));
  // Ambient only is the plain picture times ambient, alpha unchanged.
  const Image p = render(plain, v);
  double worst = 0;
  for (size_t i = 0; i < p.rgba.size(); ++i)
    worst = std::max<double>(
      worst, std::fabs(ambient.rgba[i] - (i % 4 == 3 ? 1.0f : none.shading.ambient) * p.rgba[i]));
  EXPECT_LT(worst, 1e-6);
  // Cell scalars are constant in each tetrahedron: no gradient, ambient
  // only, even with lights on.
  scenes::OwnedMesh cells = mesh();
  scenes::addRandomCellScalars(cells, 3, 0.0f, 1.2f);
  cellproj::RenderOptions lit;
  lit.shading = lightKit();
  cellproj::RenderOptions ambientOnly = none;
  EXPECT_LT(compare(render(lit, v, cells), render(ambientOnly, v, cells)).max, 1e-7);
}

TEST_P(ShadingTest, LayoutsGiveTheSameImage)
{
  const cellproj::View v = view(true, 64, 56);
  cellproj::RenderOptions o;
  o.shading = lightKit();
  const Image whole = render(o, v);
  cellproj::RenderOptions blocks = o;
  blocks.hashBlocks = 16;
  cellproj::RenderOptions small = o;
  small.memoryBudget = 200 * 1000; // the image (57 kB), the normals and a little more
  cellproj::RenderStats stats;
  EXPECT_EQ(compare(render(blocks, v), whole).max, 0.0);
  EXPECT_LT(compare(render(small, v, mesh(), &stats), whole).max, 1e-6);
  EXPECT_GT(stats.hashBlocks * stats.passes, 1) << "the budget split nothing";
}

TEST_P(ShadingTest, BadSettingsAreErrors)
{
  const cellproj::View v = view(true, 24, 20);
  Image img;
  cellproj::RenderStats stats;
  std::string error;
  cellproj::RenderOptions o;
  o.shading = lightKit();
  o.shading.lights.assign(cellproj::MaxLights + 1, directional(0, 0, 1, 1, 1, 1));
  EXPECT_FALSE(Backend->render(mesh().view(), shadeColorMap(), v, o, img, stats, error));
  EXPECT_NE(error.find("lights"), std::string::npos) << error;
  o.shading = lightKit();
  o.shading.ambient = NAN;
  error.clear();
  EXPECT_FALSE(Backend->render(mesh().view(), shadeColorMap(), v, o, img, stats, error));
  EXPECT_NE(error.find("not finite"), std::string::npos) << error;
  // Shading settings are not read when shading is off.
  o.shading.enabled = false;
  EXPECT_GT(alphaSum(render(o, v)), 10.0);
}

INSTANTIATE_TEST_SUITE_P(Backends, ShadingTest,
  ::testing::Values("serial", "openmp", "host", "cuda"),
  [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });
} // namespace
