// SPDX-License-Identifier: BSD-3-Clause
// The colour map the mapper reads from a vtkVolumeProperty: nodes of linear
// functions taken as they are; functions that are not linear between their
// nodes (HSV, Lab, Diverging, Step, midpoints and sharpness) followed within
// NonLinearTolerance by few nodes, so that a dense preset (256 nodes in
// Diverging space) costs the integration about what its own nodes do.
#include "Scenes.h"
#include "vtkCellProjectionColorMap.h"

#include "vtkColorTransferFunction.h"
#include "vtkNew.h"
#include "vtkPiecewiseFunction.h"
#include "vtkVolumeProperty.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>

namespace
{
using vtkCellProjection::NonLinearTolerance;

// The engine's map at s (linear between nodes; at a jump, the side above).
void MapAt(const cellproj::ColorMap& m, double unit, double s, double v[4])
{
  const auto& n = m.nodes;
  size_t k = 0;
  while (k < n.size() && n[k].s <= s)
    ++k;
  if (k == 0 || k == n.size())
  {
    const auto& e = n[k == 0 ? 0 : n.size() - 1];
    v[0] = e.r, v[1] = e.g, v[2] = e.b, v[3] = e.tau * unit;
    return;
  }
  const auto &a = n[k - 1], &b = n[k];
  const double w = (s - a.s) / (b.s - a.s);
  v[0] = a.r + w * (b.r - a.r);
  v[1] = a.g + w * (b.g - a.g);
  v[2] = a.b + w * (b.b - a.b);
  v[3] = (a.tau + w * (b.tau - a.tau)) * unit;
}

// The largest difference between the map and VTK's functions over 40000
// scalars in [lo, hi] (none on a node).
double MaxError(const cellproj::ColorMap& m, vtkColorTransferFunction* ctf,
  vtkPiecewiseFunction* otf, double lo, double hi)
{
  double worst = 0;
  const int count = 40000;
  for (int i = 0; i < count; ++i)
  {
    const double s = lo + (hi - lo) * (i + 0.37) / count;
    double want[4], got[4];
    ctf->GetColor(s, want);
    want[3] = otf->GetValue(s);
    MapAt(m, 1.0, s, got);
    for (int c = 0; c < 4; ++c)
      worst = std::max(worst, std::fabs(got[c] - want[c]));
  }
  return worst;
}

// Matplotlib's Viridis at n nodes.
void Viridis(vtkColorTransferFunction* ctf, int n, double lo, double hi)
{
  for (int i = 0; i < n; ++i)
  {
    const double t = static_cast<double>(i) / (n - 1);
    double rgb[3];
    scenes::viridis(t, rgb);
    ctf->AddRGBPoint(lo + (hi - lo) * t, rgb[0], rgb[1], rgb[2]);
  }
}

struct Case
{
  vtkNew<vtkVolumeProperty> prop;
  vtkNew<vtkColorTransferFunction> ctf;
  vtkNew<vtkPiecewiseFunction> otf;
  vtkCellProjection::ColorMapCache cache;

  Case()
  {
    prop->SetColor(ctf);
    prop->SetScalarOpacity(otf);
  }
  bool Read() { return vtkCellProjection::UpdateColorMap(prop, prop, cache); }
  size_t Nodes() const { return cache.map.nodes.size(); }
  double Error(double lo, double hi) { return MaxError(cache.map, ctf, otf, lo, hi); }
};
}

int TestCellProjectionColorMap(int, char*[])
{
  int failures = 0;
  auto check = [&failures](bool ok, const std::string& what) {
    std::cout << (ok ? "ok: " : "FAILED: ") << what << "\n";
    failures += !ok;
  };
  // Between NonLinearSamples samples the functions bend a little more than
  // at them: a quarter of the tolerance covers the maps below.
  const double bound = 1.25 * NonLinearTolerance;

  {
    Case c;
    c.ctf->AddRGBPoint(0, 0.1, 0.2, 0.9);
    c.ctf->AddRGBPoint(2, 0.9, 0.9, 0.2);
    c.ctf->AddRGBPoint(5, 0.8, 0.1, 0.1);
    c.otf->AddPoint(0, 0);
    c.otf->AddPoint(3, 0.4);
    check(c.Read() && c.Nodes() == 4, "linear RGB functions: their 4 distinct nodes, no more");
    check(c.Error(-1, 6) < 1e-6, "linear RGB functions: the map is them");
  }
  {
    // ParaView's default, Cool to Warm, in Diverging space.
    Case c;
    c.ctf->SetColorSpaceToDiverging();
    c.ctf->AddRGBPoint(0, 0.230, 0.299, 0.754);
    c.ctf->AddRGBPoint(0.5, 0.865, 0.865, 0.865);
    c.ctf->AddRGBPoint(1, 0.706, 0.016, 0.150);
    c.otf->AddPoint(0, 0);
    c.otf->AddPoint(1, 0.5);
    const bool read = c.Read();
    const double e = c.Error(0, 1);
    std::cout << "  Cool to Warm: " << c.Nodes() << " nodes, max error " << e << "\n";
    check(read && e <= bound, "Diverging Cool to Warm within the tolerance");
    // A 32-fold subdivision of each interval took 65 nodes and was 0.008
    // (two 8-bit steps) off.
    check(c.Nodes() <= 80, "Diverging Cool to Warm: 80 nodes at most");
  }
  {
    Case c;
    c.ctf->SetColorSpaceToDiverging();
    Viridis(c.ctf, 256, 37, 277);
    c.otf->AddPoint(37, 0);
    c.otf->AddPoint(277, 0.2);
    const bool read = c.Read();
    const double e = c.Error(37, 277);
    std::cout << "  Viridis: " << c.Nodes() << " nodes, max error " << e << "\n";
    check(read && e <= bound, "256-node Diverging Viridis within the tolerance");
    // Most intervals stay one piece; a few of the greyer ones swing round in
    // hue (VTK's Diverging interpolation does) and take more; then the map
    // is thinned. A 32-fold subdivision took 8161 nodes.
    check(c.Nodes() <= 256, "256-node Diverging Viridis: 256 nodes at most");
  }
  {
    // The same 256 nodes in RGB: linear between its nodes, thinned (more
    // than DenseColorMapNodes) to the nodes a chord cannot replace.
    Case c;
    Viridis(c.ctf, 256, 37, 277);
    c.otf->AddPoint(37, 0);
    c.otf->AddPoint(277, 0.2);
    const bool read = c.Read();
    const double e = c.Error(37, 277);
    std::cout << "  Viridis, RGB: " << c.Nodes() << " nodes, max error " << e << "\n";
    check(
      read && e <= NonLinearTolerance * (1 + 1e-6), "256-node RGB Viridis within the tolerance");
    check(c.Nodes() <= 64, "256-node RGB Viridis thinned to 64 nodes at most");
  }
  {
    // Few nodes are kept as they are, even where a chord would do.
    Case c;
    c.ctf->AddRGBPoint(0, 0, 0, 0);
    c.ctf->AddRGBPoint(1, 0.5, 0.5, 0.5);
    c.ctf->AddRGBPoint(2, 1, 1, 1);
    c.otf->AddPoint(0, 0);
    c.otf->AddPoint(2, 1);
    check(c.Read() && c.Nodes() == 3, "a 3-node map keeps its collinear middle node");
  }
  for (const char* space : {"HSV", "Lab"})
  {
    Case c;
    if (std::string(space) == "HSV")
    {
      c.ctf->SetColorSpaceToHSV();
      c.ctf->HSVWrapOn();
    }
    else
      c.ctf->SetColorSpaceToLab();
    c.ctf->AddRGBPoint(-3, 1, 0, 0);
    c.ctf->AddRGBPoint(0, 0, 0, 1);
    c.ctf->AddRGBPoint(4, 0, 1, 0.2);
    c.otf->AddPoint(-3, 0.1);
    c.otf->AddPoint(4, 0.9, 0.3, 0.8); // a midpoint and sharpness: not linear either
    const bool read = c.Read();
    const double e = c.Error(-3, 4);
    std::cout << "  " << space << ": " << c.Nodes() << " nodes, max error " << e << "\n";
    check(read && e <= bound, std::string(space) + " colour, sharp opacity within the tolerance");
  }
  {
    // Step: each interval takes its upper node's colour; the jumps stay
    // jumps (two nodes at one scalar).
    Case c;
    c.ctf->SetColorSpaceToStep();
    c.ctf->AddRGBPoint(0, 1, 0, 0);
    c.ctf->AddRGBPoint(1, 0, 1, 0);
    c.ctf->AddRGBPoint(2, 0, 0, 1);
    c.otf->AddPoint(0, 0.2);
    c.otf->AddPoint(2, 0.6);
    const bool read = c.Read();
    const double e = c.Error(-0.5, 2.5);
    std::cout << "  Step: " << c.Nodes() << " nodes, max error " << e << "\n";
    check(read && e < 1e-5, "Step colour: exact, jumps included");
    check(c.Nodes() == 5, "Step colour over 2 intervals: 5 nodes (2 jumps)");
  }
  return failures ? EXIT_FAILURE : EXIT_SUCCESS;
}
