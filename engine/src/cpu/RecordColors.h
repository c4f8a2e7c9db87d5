// SPDX-License-Identifier: BSD-3-Clause
// Each record's own colour (integrateExact, or integrateSampled, from a
// clear accumulator: its segment's premultiplied colour and alpha), a SIMD
// vector of records at a time, in float. The OpenMP backend composites these in each pixel's depth
// order; compositing is associative, so the pixel is the scalar path's up to
// float rounding (within 1e-4 of the long-double reference). The Serial
// backend keeps the scalar integrateExact and is the reference the kernel
// is tested against (TestRecordColors, on every instruction set).
#pragma once

#include "cellproj/Integration.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

namespace cellproj
{

// The lanes of a vector walk their records' pieces together until the
// longest is done, so records that cross very different numbers of nodes
// leave most lanes idle: on a dense map a vector of 8 records ran 2.5 times
// the pieces they hold. Above `Nodes` nodes (IntervalTable::grouped) a
// batch is therefore evaluated in the order of how many intervals each
// record spans (a counting sort in `Classes` classes) and the colours are
// put back in place. Each colour depends on its own record alone, so they
// are the same in any order. Where the records cross few nodes (a map of
// many nodes over a field that varies little in a cell) the reordering
// costs more than it saves: a batch is grouped only where `Sample` of its
// records, spread over it, span `MinMeanSpan` intervals or more on average.
struct GroupByCrossings
{
  static constexpr int Nodes = 16;
  static constexpr int Classes = 32;
  static constexpr size_t MinRecords = 64;
  static constexpr size_t Sample = 64;
  static constexpr double MinMeanSpan = 1.0;
};

// Sampled integration takes a closed form for a record whose samples all
// lie in one interval of the map, where every sample's tau l is below
// MaxDepth: above it the samples are opaque to float precision anyway, and
// below it the step from one sample's alpha to the next stays moderate.
struct ClosedSamples
{
  static constexpr float MaxDepth = 16.0f;
};

// The colour map as the kernel reads it: per interval k (0 .. count, as
// colorMapInterval numbers them) colour and tau as o + (s - s0) d, and the
// nodes' scalars; float, in arrays the vector lanes gather from.
struct IntervalTable
{
  ColorMapView view = {}; // what it was built from (the scalar fallback reads it)
  int count = 0;
  // Every array has at least `padded` entries: two of the widest vectors.
  static constexpr size_t padded = 32;
  std::vector<float> nodeS;
  std::vector<float> s0, o[4], d[4];
  // o and d of each channel side by side, 8 floats an interval: where the
  // lanes gather (maps of many nodes) one 64-bit gather fetches both, and
  // a gather costs by the element, so the interval's line takes half as long.
  std::vector<float> pairs;
  // Each node's colour and tau (r, g, b, tau): two 64-bit gathers. Where
  // the lanes gather, a piece that ends at a node takes these (as
  // integrateExact does) and the next piece starts from them, so the walk
  // reads one node a piece instead of an interval's line.
  std::vector<float> nodeValues;
  // The node where a ray in interval k leaves the run of intervals with no
  // extinction around k, going up and going down (k and k - 1 where k has
  // extinction; -1 and count are past the map's ends). Such a run adds
  // exactly nothing, so the kernel crosses it as one piece. `runs`: some run
  // is longer than one interval (else the kernel steps node by node). Up
  // and down in one array, so that one gather reads either.
  std::vector<float> exits;
  // Each exit beside its node's scalar (that of the nearest node where there
  // is none), for one 64-bit gather of both, as `pairs`.
  std::vector<float> exitPairs;
  size_t downAt = 0; // where the down half starts
  bool runs = false;
  // The interval of a scalar in one lookup: the range of the nodes'
  // scalars cut into equal buckets (bucketOf, the same float operations in
  // the kernel), so that a node's bucket never exceeds that of a larger
  // scalar. Per bucket two int32: the nodes in lower buckets (bit 30 set
  // where the bucket holds more than one node) and the bits of the float
  // scalar of its first node (+inf if none). The interval of s is then the
  // first plus whether s reaches the second, where the bucket holds at most
  // one node; else a lower bound, walked up from (rare: 8 buckets a node).
  std::vector<int32_t> buckets;
  float bucketFrom = 0.0f, bucketScale = 0.0f;
  static constexpr int32_t SharedBucket = 1 << 30;
  int bucketOf(float s) const
  {
    const float b = (s - bucketFrom) * bucketScale;
    const int last = static_cast<int>(buckets.size() / 2) - 1;
    if (!(b >= 0.0f) || last < 0)
      return 0;
    return static_cast<int>(std::min(b, static_cast<float>(last)));
  }
  // The nodes below s's bucket: its interval, or one a little below it,
  // for ordering the work (grouped maps).
  int roughInterval(float s) const
  {
    return buckets.empty() ? 0 : buckets[2 * bucketOf(s)] & ~SharedBucket;
  }
  // How many intervals, roughly, a record from sIn to sOut crosses.
  int roughSpan(float sIn, float sOut) const
  {
    return std::abs(roughInterval(sOut) - roughInterval(sIn));
  }
  bool grouped() const { return count > GroupByCrossings::Nodes; }
  float exitUp(int k) const { return exits[k]; }
  float exitDown(int k) const { return exits[downAt + k]; }
  void build(const ColorMapView& cm);
};

// Records in, colours out (structure of arrays; padded to whole vectors).
struct RecordBatch
{
  std::vector<float> sIn, sOut, length; // length in the colour map's units
  std::vector<float> out[4];            // r, g, b, a (premultiplied)
  // Where the records of a dense map are evaluated grouped by the intervals
  // they span: each one's group, the order, and the inputs and colours in
  // that order.
  std::vector<uint8_t> group;
  std::vector<uint32_t> order;
  std::vector<float> grouped[7];
  // Sampled: the records that do not take the closed form, evaluated in
  // order through `grouped`.
  std::vector<uint32_t> rest;
  // Bytes a record takes here, for the memory budget: more where the
  // table's records are evaluated grouped, or sampled.
  static size_t bytesPerRecord(const IntervalTable& t, int samples)
  {
    const bool reordered = t.grouped() || samples > 0;
    return 7 * sizeof(float) + (reordered ? 7 * sizeof(float) + sizeof(uint32_t) + 1 : 0) +
      (samples > 0 ? sizeof(uint32_t) : 0);
  }

  size_t size() const { return length.size(); }
  void resize(size_t n) { sIn.resize(n), sOut.resize(n), length.resize(n); }
  void push(float s0, float s1, float l)
  {
    sIn.push_back(s0), sOut.push_back(s1), length.push_back(l);
  }
  Rgba color(size_t i) const { return Rgba{out[0][i], out[1][i], out[2][i], out[3][i]}; }
  size_t bytes() const
  {
    size_t n = sIn.capacity() + sOut.capacity() + length.capacity();
    for (int c = 0; c < 4; ++c)
      n += out[c].capacity();
    for (const auto& g : grouped)
      n += g.capacity();
    return (n + order.capacity() + rest.capacity()) * sizeof(float) + group.capacity();
  }
};

// Fills batch.out, on the widest vectors this CPU has (chosen at run time;
// the scalar functions where Highway is not built in): integrateExact's
// colours, or integrateSampled's with that many samples (samples > 0).
void recordColors(const IntervalTable& table, RecordBatch& batch, int samples = 0);

// The instruction sets recordColors was compiled for and this CPU runs, and
// a way to force one (for the tests; it holds for every Highway kernel of
// the engine, tetRecords too): "" restores the automatic choice.
// False when the name is not one of them.
std::vector<std::string> recordColorTargets();
bool useRecordColorTarget(const std::string& name);

} // namespace cellproj
