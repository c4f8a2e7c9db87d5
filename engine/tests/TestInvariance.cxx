// SPDX-License-Identifier: BSD-3-Clause
// The same picture at every scale: a scene scaled by 1e-6 to 1e6 and moved
// by up to 1e7 (geographic coordinates), with the camera and the unit
// distance transformed alike, gives the image of the untransformed scene;
// extreme zoom (a pixel a tiny fraction of a tetrahedron) and telephoto views
// (the mesh a million of its sizes away) give the long-double reference's
// image. On every backend: Serial, OpenMP, the GPU pipeline on the host, and
// CUDA where there is a device.
#include "BackendTest.h"
#include "Reference.h"
#include "Scenes.h"
#include "cellproj/Backend.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

namespace
{
using cellproj::Image;

using scenes::alphaSum;
using scenes::compare;
using scenes::Diff;

// A scene given by its camera; transformed() applies x -> scale x + shift to
// the mesh, the camera and the unit distance.
struct Camera
{
  double eye[3], target[3];
  bool perspective;
  double fovOrHalfHeight, nearDepth, farDepth;
};

cellproj::View viewOf(const Camera& c, int w, int h)
{
  return scenes::makeView(
    w, h, c.eye, c.target, c.perspective, c.fovOrHalfHeight, c.nearDepth, c.farDepth);
}

scenes::OwnedMesh transformed(const scenes::OwnedMesh& m, double scale, const double shift[3])
{
  scenes::OwnedMesh out = m;
  std::vector<double> xyz(3 * m.vertices.size());
  for (size_t i = 0; i < m.vertices.size(); ++i)
  {
    xyz[3 * i] = scale * m.vertices[i].x + shift[0];
    xyz[3 * i + 1] = scale * m.vertices[i].y + shift[1];
    xyz[3 * i + 2] = scale * m.vertices[i].z + shift[2];
  }
  out.placement =
    cellproj::placeVertices(xyz.data(), static_cast<int64_t>(xyz.size() / 3), out.vertices.data());
  return out;
}

Camera transformed(const Camera& c, double scale, const double shift[3])
{
  Camera t = c;
  for (int k = 0; k < 3; ++k)
  {
    t.eye[k] = scale * c.eye[k] + shift[k];
    t.target[k] = scale * c.target[k] + shift[k];
  }
  if (!c.perspective)
    t.fovOrHalfHeight *= scale;
  t.nearDepth *= scale;
  t.farDepth *= scale;
  return t;
}

cellproj::ColorMap transformed(cellproj::ColorMap cm, double scale)
{
  for (auto& n : cm.nodes)
    n.tau = static_cast<float>(n.tau / scale);
  return cm;
}

class InvarianceTest : public BackendTest
{
public:
  Image render(const scenes::OwnedMesh& m, const cellproj::ColorMap& cm, const cellproj::View& v)
  {
    cellproj::RenderOptions o;
    o.terminationAlpha = 2.0f; // no early termination, like the reference
    o.tileSize = 16;
    Image img;
    cellproj::RenderStats stats;
    std::string error;
    // A new version each time: the scenes differ in their positions only,
    // and may reuse the last one's memory.
    cellproj::Mesh mesh = m.view();
    mesh.version = ++Version;
    EXPECT_TRUE(Backend->render(mesh, cm, v, o, img, stats, error)) << error;
    EXPECT_EQ(stats.skippedTetrahedra, 0) << "tetrahedra rejected as degenerate";
    return img;
  }

  uint64_t Version = 0;
};

const scenes::OwnedMesh& baseMesh()
{
  static const scenes::OwnedMesh m = scenes::smoothGrid(4, 0.25);
  return m;
}

const Camera PerspectiveCamera = {{1.4, 0.9, 3.2}, {0, 0, 0}, true, 45.0, 0.5, 10.0};
const Camera ParallelCamera = {{1.4, 0.9, 3.2}, {0, 0, 0}, false, 1.3, 0.5, 10.0};

// Scales and shifts: millimetres to kilometres, UTM eastings and northings,
// geocentric offsets.
struct Placement
{
  double scale, shift[3];
};
const Placement Placements[] = {{1e-6, {0, 0, 0}}, {1e-3, {0, 0, 0}}, {1e3, {0, 0, 0}},
  {1e6, {0, 0, 0}}, {1.0, {1e7, 1e7, 1e7}}, {1e3, {5e5, 4e6, 0}}, {1e5, {-1e7, 3e6, 2e6}},
  {1e-3, {1e4, 0, -1e4}}};

void expectInvariant(InvarianceTest& test, const Camera& camera)
{
  const auto cm = scenes::rampColorMap(-0.5, 1.6, 3.0f);
  const Image base = test.render(baseMesh(), cm, viewOf(camera, 48, 40));
  ASSERT_GT(alphaSum(base), 50.0);
  for (const Placement& p : Placements)
  {
    const Image img = test.render(transformed(baseMesh(), p.scale, p.shift),
      transformed(cm, p.scale), viewOf(transformed(camera, p.scale, p.shift), 48, 40));
    const Diff d = compare(img, base);
    std::cout << "[" << test.GetParam() << "] scale " << p.scale << " shift " << p.shift[0] << ","
              << p.shift[1] << "," << p.shift[2] << ": max " << d.max << " mean " << d.mean << "\n";
    // The transformed positions round to other floats (relative steps of
    // 6e-8 of the mesh), which moves entry and exit depths by as much
    // relative to a tetrahedron; 1e-4 is a hundred times what that changes
    // in an opacity.
    EXPECT_LT(d.max, 1e-4) << "scale " << p.scale;
    EXPECT_LT(d.mean, 1e-5) << "scale " << p.scale;
  }
}

// Against the long-double reference, with the thresholds of the engine's
// other reference comparisons (TestRender: its 60-step integration).
void expectMatchesReference(
  InvarianceTest& test, const scenes::OwnedMesh& m, const Camera& camera, const char* what)
{
  const auto cm = scenes::rampColorMap(-0.5, 1.6, 3.0f);
  const cellproj::View view = viewOf(camera, 40, 36);
  const Image ref = reference::render(m.view(), cm, view, 60);
  const Image img = test.render(m, cm, view);
  const Diff d = compare(img, ref);
  std::cout << "[" << test.GetParam() << "] " << what << ": max " << d.max << " mean " << d.mean
            << " coverage " << alphaSum(ref) << "\n";
  EXPECT_GT(alphaSum(ref), 10.0) << what;
  EXPECT_LT(d.max, 2e-3) << what;
  EXPECT_LT(d.mean, 1e-4) << what;
}
} // namespace

TEST_P(InvarianceTest, PerspectiveSceneAtEveryScaleAndOffset)
{
  expectInvariant(*this, PerspectiveCamera);
}

TEST_P(InvarianceTest, ParallelSceneAtEveryScaleAndOffset)
{
  expectInvariant(*this, ParallelCamera);
}

// A pixel a hundred-thousandth and a millionth of the mesh, at an edge of
// the grid's tetrahedra so that several of them share the view.
TEST_P(InvarianceTest, ExtremeZoom)
{
  const double spot[3] = {0.5, 0.0, 0.25}; // on grid lines: tetrahedra meet there
  for (double zoom : {1e-5, 1e-6})
  {
    Camera parallel = {{spot[0] + 1.4, spot[1] + 0.9, spot[2] + 3.2}, {spot[0], spot[1], spot[2]},
      false, zoom, 0.5, 10.0};
    expectMatchesReference(
      *this, baseMesh(), parallel, zoom == 1e-5 ? "parallel 1e-5" : "parallel 1e-6");
    // The perspective view angle that shows as little: 0.003 and 0.0003 degrees.
    Camera perspective = parallel;
    perspective.perspective = true;
    perspective.fovOrHalfHeight = 2.0 * std::atan(zoom / 3.58) * 180.0 / M_PI * 1.0;
    expectMatchesReference(
      *this, baseMesh(), perspective, zoom == 1e-5 ? "perspective 1e-5" : "perspective 1e-6");
  }
}

// The mesh 300, 1e4 and 1e6 of its sizes away, the view angle narrowed to
// keep it in the frame, the clipping range tight around it (as VTK's
// ResetCameraClippingRange makes it).
TEST_P(InvarianceTest, TelephotoViews)
{
  const double dir[3] = {0.4, 0.25, 0.88};
  for (double distance : {300.0, 1e4, 1e6})
  {
    Camera c;
    for (int k = 0; k < 3; ++k)
    {
      c.eye[k] = distance * dir[k];
      c.target[k] = 0.0;
    }
    c.perspective = true;
    c.fovOrHalfHeight = 2.0 * std::atan(1.3 / distance) * 180.0 / M_PI;
    const double d = std::sqrt(c.eye[0] * c.eye[0] + c.eye[1] * c.eye[1] + c.eye[2] * c.eye[2]);
    c.nearDepth = d - 2.0;
    c.farDepth = d + 2.0;
    expectMatchesReference(*this, baseMesh(), c, ("telephoto " + std::to_string(distance)).c_str());
  }
}

// Clipping planes (View::clipPlanes, eye space): each ray keeps the part
// inside every plane. Against the reference, which cuts its rays in data
// space; one plane, a slab, and six planes around the middle of the mesh.
class ClipPlaneTest : public InvarianceTest
{
};

// Eye-space plane a x + b y + c z + d >= 0 through the eye-space point p.
void addPlane(cellproj::View& v, double a, double b, double c, const double p[3])
{
  const double n = std::sqrt(a * a + b * b + c * c);
  double* q = v.clipPlanes[v.numClipPlanes++];
  q[0] = a / n, q[1] = b / n, q[2] = c / n;
  q[3] = -(q[0] * p[0] + q[1] * p[1] + q[2] * p[2]);
}

TEST_P(ClipPlaneTest, PlanesCutTheVolumeExactly)
{
  const auto cm = scenes::rampColorMap(-0.5, 1.6, 3.0f);
  for (const Camera& camera : {PerspectiveCamera, ParallelCamera})
  {
    const cellproj::View whole = viewOf(camera, 40, 36);
    // The mesh's middle in eye space: where the eye-space planes go through.
    double mid[3];
    for (int r = 0; r < 3; ++r)
      mid[r] = whole.dataToEye[4 * r + 3];
    const double full = alphaSum(reference::render(baseMesh().view(), cm, whole, 60));
    struct Case
    {
      const char* name;
      std::vector<std::array<double, 3>> normals;
    };
    const Case cases[] = {{"one oblique plane", {{0.6, -0.3, 0.5}}},
      {"a slab", {{1, 0.2, 0}, {-1, -0.2, 0}}},
      {"six planes", {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}}}};
    for (const Case& c : cases)
    {
      cellproj::View view = whole;
      for (const auto& n : c.normals)
      {
        // Each plane 0.15 units past the middle along its normal's opposite,
        // so opposite planes keep a slab 0.3 thick.
        const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        const double p[3] = {
          mid[0] - 0.15 * n[0] / len, mid[1] - 0.15 * n[1] / len, mid[2] - 0.15 * n[2] / len};
        addPlane(view, n[0], n[1], n[2], p);
      }
      const Image ref = reference::render(baseMesh().view(), cm, view, 60);
      const Image img = render(baseMesh(), cm, view);
      const Diff d = compare(img, ref);
      std::cout << "[" << GetParam() << "] " << (camera.perspective ? "perspective " : "parallel ")
                << c.name << ": max " << d.max << " mean " << d.mean << ", coverage "
                << alphaSum(ref) << " of " << full << "\n";
      EXPECT_GT(alphaSum(ref), 1.0) << c.name;
      EXPECT_LT(alphaSum(ref), 0.9 * full) << c.name;
      EXPECT_LT(d.max, 2e-3) << c.name;
      EXPECT_LT(d.mean, 1e-4) << c.name;
    }
    // A plane with everything on its removed side: an empty image.
    cellproj::View none = whole;
    const double far[3] = {mid[0], mid[1], mid[2] - 100.0};
    addPlane(none, 0, 0, -1, far);
    EXPECT_EQ(alphaSum(render(baseMesh(), cm, none)), 0.0);
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, ClipPlaneTest,
  ::testing::Values("serial", "openmp", "host", "cuda"),
  [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });

INSTANTIATE_TEST_SUITE_P(Backends, InvarianceTest,
  ::testing::Values("serial", "openmp", "host", "cuda"),
  [](const ::testing::TestParamInfo<std::string>& i) { return i.param; });
