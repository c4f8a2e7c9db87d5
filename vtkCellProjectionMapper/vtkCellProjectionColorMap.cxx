// SPDX-License-Identifier: BSD-3-Clause
#include "vtkCellProjectionColorMap.h"

#include "vtkColorTransferFunction.h"
#include "vtkObject.h"
#include "vtkPiecewiseFunction.h"
#include "vtkSmartPointer.h"
#include "vtkVolumeProperty.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace vtkCellProjection
{
namespace
{

bool LinearNodes(vtkPiecewiseFunction* f)
{
  for (int i = 0; f && i < f->GetSize(); ++i)
  {
    double n[4];
    f->GetNodeValue(i, n);
    if (n[2] != 0.5 || n[3] != 0.0)
      return false;
  }
  return true;
}

bool LinearNodes(vtkColorTransferFunction* f)
{
  if (f->GetColorSpace() != VTK_CTF_RGB)
    return false;
  for (int i = 0; i < f->GetSize(); ++i)
  {
    double n[6];
    f->GetNodeValue(i, n);
    if (n[4] != 0.5 || n[5] != 0.0)
      return false;
  }
  return true;
}

// A copy of f without its nodes that hold a NaN or infinite number (which
// would turn the whole function's values into NaN), or f itself when it
// has none; dropped counts them.
vtkSmartPointer<vtkPiecewiseFunction> FiniteNodes(vtkPiecewiseFunction* f, int& dropped)
{
  dropped = 0;
  auto clean = vtkSmartPointer<vtkPiecewiseFunction>::New();
  for (int i = 0; f && i < f->GetSize(); ++i)
  {
    double n[4];
    f->GetNodeValue(i, n);
    if (std::isfinite(n[0]) && std::isfinite(n[1]) && std::isfinite(n[2]) && std::isfinite(n[3]))
      clean->AddPoint(n[0], n[1], n[2], n[3]);
    else
      ++dropped;
  }
  if (!dropped)
    return f;
  clean->SetClamping(f->GetClamping());
  return clean;
}

vtkSmartPointer<vtkColorTransferFunction> FiniteNodes(vtkColorTransferFunction* f, int& dropped)
{
  dropped = 0;
  auto clean = vtkSmartPointer<vtkColorTransferFunction>::New();
  for (int i = 0; f && i < f->GetSize(); ++i)
  {
    double n[6];
    f->GetNodeValue(i, n);
    if (std::all_of(n, n + 6, [](double v) { return std::isfinite(v); }))
      clean->AddRGBPoint(n[0], n[1], n[2], n[3], n[4], n[5]);
    else
      ++dropped;
  }
  if (!dropped)
    return f;
  clean->SetColorSpace(f->GetColorSpace());
  clean->SetHSVWrap(f->GetHSVWrap());
  clean->SetClamping(f->GetClamping());
  return clean;
}

// The property's functions as the colour map reads them: colour (or grey)
// and opacity at a scalar.
struct Sample
{
  double x;
  double v[4]; // r, g, b, opacity
};

struct TransferFunctions
{
  vtkColorTransferFunction* ctf;
  vtkPiecewiseFunction* gtf;
  vtkPiecewiseFunction* otf;

  Sample At(double x) const
  {
    Sample p{x, {0, 0, 0, 0}};
    if (ctf)
      ctf->GetColor(x, p.v);
    else
      p.v[0] = p.v[1] = p.v[2] = gtf->GetValue(x);
    p.v[3] = std::min(1.0, std::max(0.0, otf->GetValue(x)));
    return p;
  }
};

// Whether the chord from p to q stays within NonLinearTolerance of the
// functions at NonLinearChecks points between x0 and x1 (its part from p to
// q when not given).
bool ChordFits(const TransferFunctions& tf, const Sample& p, const Sample& q, double x0, double x1)
{
  for (int k = 1; k <= NonLinearChecks; ++k)
  {
    const double x = x0 + (x1 - x0) * k / (NonLinearChecks + 1);
    const double w = (x - p.x) / (q.x - p.x);
    const Sample m = tf.At(x);
    for (int c = 0; c < 4; ++c)
      if (std::fabs(p.v[c] + w * (q.v[c] - p.v[c]) - m.v[c]) > NonLinearTolerance)
        return false;
  }
  return true;
}

bool ChordFits(const TransferFunctions& tf, const Sample& p, const Sample& q)
{
  return ChordFits(tf, p, q, p.x, q.x);
}

// The nodes after p up to q: the chord if it fits, else both halves'
// (at most NonLinearDepth halvings).
void Bisect(const TransferFunctions& tf, const Sample& p, const Sample& q, int depth,
  std::vector<Sample>& out)
{
  if (depth < NonLinearDepth && !ChordFits(tf, p, q))
  {
    const Sample m = tf.At(0.5 * (p.x + q.x));
    Bisect(tf, p, m, depth + 1, out);
    Bisect(tf, m, q, depth + 1, out);
    return;
  }
  out.push_back(q);
}

bool SameValues(const Sample& a, const Sample& b)
{
  for (int c = 0; c < 4; ++c)
    if (std::fabs(a.v[c] - b.v[c]) > 1e-6)
      return false;
  return true;
}

// Whether the chord from nodes[p] to nodes[q] stays within
// NonLinearTolerance of the nodes between them (the map's kinks) and of the
// functions between those.
bool ChordFitsNodes(
  const TransferFunctions& tf, const std::vector<Sample>& nodes, size_t p, size_t q)
{
  const Sample &a = nodes[p], &b = nodes[q];
  if (!(b.x > a.x))
    return false;
  for (size_t k = p + 1; k < q; ++k)
  {
    const double w = (nodes[k].x - a.x) / (b.x - a.x);
    for (int c = 0; c < 4; ++c)
      if (std::fabs(a.v[c] + w * (b.v[c] - a.v[c]) - nodes[k].v[c]) > NonLinearTolerance)
        return false;
  }
  for (size_t k = p; k < q; ++k)
    if (!ChordFits(tf, a, b, nodes[k].x, nodes[k + 1].x))
      return false;
  return true;
}

// Keeps only the nodes that a chord within NonLinearTolerance cannot
// replace, greedily from the first, at most DenseChordNodes nodes a chord.
void Thin(const TransferFunctions& tf, std::vector<Sample>& nodes)
{
  std::vector<Sample> kept{nodes.front()};
  size_t p = 0;
  while (p + 1 < nodes.size())
  {
    size_t q = p + 1;
    while (
      q + 1 < nodes.size() && q + 1 - p <= DenseChordNodes && ChordFitsNodes(tf, nodes, p, q + 1))
      ++q;
    kept.push_back(nodes[q]);
    p = q;
  }
  nodes.swap(kept);
}

// Nodes for functions that are not linear between their nodes xs (HSV, Lab,
// Diverging or Step colour, midpoints, sharpness): each interval halved
// until every chord is within NonLinearTolerance of the functions. An
// interval's ends take the functions' limits from inside it, so a jump at a
// node (Step) becomes two nodes at the same scalar, which the engine
// integrates as the jump it is.
void FitNonLinear(
  const TransferFunctions& tf, const std::vector<double>& xs, std::vector<Sample>& out)
{
  std::vector<Sample> kept;
  for (size_t i = 0; i + 1 < xs.size(); ++i)
  {
    const double a = xs[i], b = xs[i + 1];
    // Far inside the interval for the fit, so the ends are the one-sided
    // limits at the nodes.
    const double inside = (b - a) * 1e-9;
    Sample p = tf.At(a + inside), q = tf.At(b - inside);
    p.x = a;
    q.x = b;
    kept.assign(1, p);
    Bisect(tf, p, q, 0, kept);
    // Halving places nodes on a grid; chords over several of its pieces
    // often fit too.
    Thin(tf, kept);
    // A node where the function is continuous is one node, with its value
    // at the node itself; the first node also holds what lies below it.
    if (out.empty())
      out.push_back(tf.At(a));
    if (SameValues(out.back(), kept.front()))
      out.back() = tf.At(a);
    else
      out.push_back(kept.front());
    out.insert(out.end(), kept.begin() + 1, kept.end());
  }
  const Sample last = tf.At(xs.back());
  if (SameValues(out.back(), last))
    out.back() = last;
  else
    out.push_back(last);
}

template <class F>
vtkSmartPointer<F> Finite(vtkObject* self, F* f, const char* what)
{
  int dropped = 0;
  vtkSmartPointer<F> clean = FiniteNodes(f, dropped);
  if (dropped)
  {
    vtkWarningWithObjectMacro(self,
      "The " << what << " has " << dropped
             << " node(s) with NaN or infinite values; they are "
                "ignored.");
  }
  return clean;
}

} // namespace

bool UpdateColorMap(vtkObject* self, vtkVolumeProperty* property, ColorMapCache& cache)
{
  if (!property)
  {
    vtkErrorWithObjectMacro(self, "The volume has no vtkVolumeProperty.");
    return false;
  }
  const bool gray = property->GetColorChannels(0) == 1;
  vtkColorTransferFunction* userCtf = gray ? nullptr : property->GetRGBTransferFunction(0);
  vtkPiecewiseFunction* userGtf = gray ? property->GetGrayTransferFunction(0) : nullptr;
  vtkPiecewiseFunction* userOtf = property->GetScalarOpacity(0);
  vtkMTimeType key = property->GetMTime();
  for (vtkObject* o : {static_cast<vtkObject*>(userCtf), static_cast<vtkObject*>(userGtf),
         static_cast<vtkObject*>(userOtf)})
    if (o)
      key = std::max(key, o->GetMTime());
  if (key == cache.key && cache.property == property)
    return !cache.map.nodes.empty();
  cache.key = key;
  cache.property = property;
  cache.map.nodes.clear();
  ++cache.map.version;

  const auto ctfHeld = userCtf ? Finite(self, userCtf, "colour transfer function") : nullptr;
  const auto gtfHeld = userGtf ? Finite(self, userGtf, "grey transfer function") : nullptr;
  const auto otfHeld = userOtf ? Finite(self, userOtf, "scalar opacity function") : nullptr;
  vtkColorTransferFunction* ctf = ctfHeld;
  vtkPiecewiseFunction* gtf = gtfHeld;
  vtkPiecewiseFunction* otf = otfHeld;

  if ((!ctf || ctf->GetSize() == 0) && (!gtf || gtf->GetSize() == 0))
  {
    vtkErrorWithObjectMacro(self, "The volume property's colour transfer function has no nodes.");
    return false;
  }
  if (!otf || otf->GetSize() == 0)
  {
    vtkErrorWithObjectMacro(self, "The volume property's scalar opacity function has no nodes.");
    return false;
  }
  double unit = property->GetScalarOpacityUnitDistance(0);
  if (!(unit > 0.0) || !std::isfinite(unit))
  {
    vtkWarningWithObjectMacro(
      self, "ScalarOpacityUnitDistance " << unit << " is not a positive number; using 1.");
    unit = 1.0;
  }

  // The colour map's control points: every node of either function, and
  // where a function is not linear between its nodes, as many more as keep
  // the map within NonLinearTolerance of it.
  std::vector<double> xs;
  double n[6];
  for (int i = 0; ctf && i < ctf->GetSize(); ++i)
    ctf->GetNodeValue(i, n), xs.push_back(n[0]);
  for (int i = 0; gtf && i < gtf->GetSize(); ++i)
    gtf->GetNodeValue(i, n), xs.push_back(n[0]);
  for (int i = 0; i < otf->GetSize(); ++i)
    otf->GetNodeValue(i, n), xs.push_back(n[0]);
  std::sort(xs.begin(), xs.end());
  xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
  const bool linear = (ctf ? LinearNodes(ctf) : LinearNodes(gtf)) && LinearNodes(otf);
  const TransferFunctions tf{ctf, gtf, otf};
  std::vector<Sample> nodes;
  if (linear || xs.size() < 2)
    for (double x : xs)
      nodes.push_back(tf.At(x));
  else
    FitNonLinear(tf, xs, nodes);
  // A dense map (a sampled preset) keeps only the nodes it needs: the cost
  // of exact integration grows with the nodes a segment crosses.
  if (nodes.size() > DenseColorMapNodes)
    Thin(tf, nodes);
  for (const Sample& p : nodes)
    cache.map.nodes.push_back({p.x, static_cast<float>(p.v[0]), static_cast<float>(p.v[1]),
      static_cast<float>(p.v[2]), static_cast<float>(p.v[3] / unit)});
  cache.map.clampBelow = cache.map.clampAbove = otf->GetClamping() != 0;
  cache.map.unitDistance = unit;
  return true;
}

} // namespace vtkCellProjection
