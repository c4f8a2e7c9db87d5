// SPDX-License-Identifier: BSD-3-Clause
// One frame of the CUDA backend, written once over an executor: DeviceExec
// (kernels, CUB, device memory) in the backend, HostExec (loops,
// std::stable_sort) in the tests, so the orchestration below is checked
// against the CPU backend also where there is no GPU.
//
// Per frame: upload what changed (mesh, colour map) and the view's depth
// buffer; project vertices; clip the tetrahedra the near plane cuts;
// count every tetrahedron's records once for the whole image (the total and
// a per-row estimate plan the passes); keep those with records and sort
// them front to back (the order records are extracted in: by the power
// distance to their circumspheres or by mean depth, OrderChoice.h). Per
// pass: count the pass's records per kept tetrahedron, exclusive scan, emit
// (key = pixel in pass; value = slot; clipped segment beside), one stable
// radix sort on the pixel bits, per-pixel segment bounds, and a composite
// with one thread per pixel that puts the nearly sorted records of its
// pixel in depth order. The host only
// orchestrates; what it reads back are a few counters and the image.
//
// A mesh too large for the device (MeshResidency, Plan.h) keeps only its
// vertices there: its tetrahedra are sent in chunks (StreamedMesh.cuh), each
// chunk counted, ordered and emitted as above into the same pass, once to
// plan the passes and once per pass. A pixel's records then come in one
// depth-ordered run per chunk, chunks front to back; the composite repairs
// what that leaves.
#pragma once

#include "Items.cuh"
#include "OrderChoice.h"
#include "PassPlan.cuh"

#include "cellproj/Backend.h"
#include "cellproj/Frame.h"
#include "cellproj/HashBlocks.h"
#include "cellproj/Plan.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <deque>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace cellproj
{
namespace gpu
{

enum class Stage
{
  Transfer,
  Project,
  Extract,
  Effect,
  Sort,
  Composite
};

// A copy from the host that an executor may make while the frame goes on
// (sendInBackground, awaitSend).
struct Send
{
  void* dst;
  const void* src;
  size_t bytes;
};

// Which mesh is resident: re-upload when any of it changes.
struct MeshKey
{
  const void* vertices = nullptr;
  const void* tetrahedra = nullptr;
  const void* cellScalars = nullptr;
  int64_t numVertices = -1, numTetrahedra = -1;
  uint64_t version = 0;
  bool operator==(const MeshKey& o) const
  {
    return vertices == o.vertices && tetrahedra == o.tetrahedra && cellScalars == o.cellScalars &&
      numVertices == o.numVertices && numTetrahedra == o.numTetrahedra && version == o.version;
  }
};

template <class Exec>
class FramePipeline
{
  template <class T>
  using Array = typename Exec::template Array<T>;

public:
  explicit FramePipeline(Exec& ex)
    : Ex(ex)
  {
  }

  // Frees every device array (after an error; the next frame re-uploads).
  void release()
  {
    Ex.release(Vertices);
    Ex.release(Tets);
    Ex.release(CellScalars);
    Ex.release(SpareTets);
    Ex.release(SpareCellScalars);
    Ex.release(Nodes);
    Ex.release(VertexGrads);
    GradsOf = MeshKey();
    releaseWork();
    Resident = MeshKey();
    Residency = MeshResidency();
    NodesHost.clear();
    NodesValid = false;
  }

  // Throws (the executor's errors) instead of returning false; the backend
  // catches.
  void render(const Mesh& mesh, const ColorMap& colorMap, const View& view,
    const RenderOptions& options, Image& image, RenderStats& stats);

  // The last frame's float image, which render() left on the device when
  // asked for bytes only; false when it holds none.
  bool readFloatImage(std::vector<float>& rgba)
  {
    if (!FloatHeld)
      return false;
    rgba.resize(FloatPixels * 4);
    Ex.download(rgba.data(), ImageBuf.data(), FloatPixels * sizeof(Pixel4));
    return true;
  }

private:
  void releaseWork()
  {
    Ex.release(Projected);
    Ex.release(Counts);
    Ex.release(Candidates);
    Ex.release(PieceCounts);
    Ex.release(Pieces);
    Ex.release(PieceScalar);
    Ex.release(PieceParent);
    Ex.release(Normals);
    Ex.release(RecordTets);
    for (int i = 0; i < 2; ++i)
    {
      Ex.release(Keys[i]);
      Ex.release(Values[i]);
      Ex.release(OrderKeys[i]);
      Ex.release(Order[i]);
    }
    Ex.release(Segments);
    Ex.release(First);
    Ex.release(Last);
    Ex.release(ImageBuf);
    Ex.release(ImageBytes);
    FloatHeld = false;
    Ex.release(MaxDepth);
    Ex.release(RowRecords);
    Ex.release(Tallies);
    Ex.release(ChunkRows);
  }
  size_t residentBytes() const
  {
    return Ex.bytes(Vertices) + Ex.bytes(Tets) + Ex.bytes(CellScalars) + Ex.bytes(SpareTets) +
      Ex.bytes(SpareCellScalars) + Ex.bytes(Nodes) + Ex.bytes(VertexGrads);
  }
  // What a frame keeps for each tetrahedron and vertex (count, order keys,
  // order, projection): charged to the mesh budget (planMeshResidency,
  // deviceBytesPerTetrahedron), so not to the working memory the records
  // take. At a billion tetrahedra they are 23 GB.
  size_t meshFrameBytes() const
  {
    return Ex.bytes(Projected) + Ex.bytes(Counts) + Ex.bytes(OrderKeys[0]) +
      Ex.bytes(OrderKeys[1]) + Ex.bytes(Order[0]) + Ex.bytes(Order[1]);
  }
  void uploadMesh(const Mesh& mesh, uint64_t meshBudget, uint64_t workBudget, RenderStats& stats);
  void uploadColorMap(const ColorMap& colorMap);
  uint32_t clipNear(const Frame& f, MeshView& mv);

  // render()'s steps, over one frame's state.
  struct FrameState;
  void countIds(FrameState& st, const Region& r, unsigned long long* rowRecords, int slot);
  void orderLive(FrameState& st, uint32_t* front = nullptr);
  bool planIds(FrameState& st, uint32_t* front);
  void reserveRecords(uint64_t n, double slack, uint64_t capacity, bool shading);
  void emitRecords(const FrameState& st, const Region& r, uint32_t base);
  void compositePass(const FrameState& st, const Region& r, uint32_t n);
  // A streamed mesh's chunk buffers: slot 0 Tets and CellScalars, 1 the
  // spares.
  Tetrahedron* chunkTets(int slot) const { return (slot ? SpareTets : Tets).data(); }
  float* chunkScalars(int slot) const { return (slot ? SpareCellScalars : CellScalars).data(); }
  void sendChunk(FrameState& st, uint64_t chunk, int slot);
  void loadChunk(FrameState& st, uint64_t chunk, int64_t next);
  uint64_t countPass(FrameState& st, const Region& r);
  void planStreamed(FrameState& st);
  bool sweepPass(FrameState& st, const Region& r, uint64_t& total);
  std::vector<uint64_t> chunksReaching(const FrameState& st, const Region& r);
  void sendAhead(FrameState& st, const Region& r);
  void prepareFrame(const Mesh& mesh, const ColorMap& colorMap, const View& view,
    const FramePlan& layout, uint64_t meshBudget, FrameState& st, RenderStats& stats);
  uint64_t passCapacity(uint64_t budget, size_t pixels, uint64_t records, bool shading);
  void prepareNormals(const Mesh& mesh, Gradient gradient, FrameState& st);
  void runPasses(FrameState& st, const View& view, const RenderOptions& options,
    std::deque<Region> queue, bool merge, Image& image);
  void finishImage(const FrameState& st, const RenderOptions& options, bool merge, bool bytesOnly,
    Image& image, RenderStats& stats);
  Tally readTally(int slot)
  {
    Tally t;
    Ex.download(&t, Tallies.data() + slot, sizeof(Tally));
    return t;
  }

  Exec& Ex;
  // Resident across frames.
  Array<Vertex> Vertices;
  Array<Tetrahedron> Tets;
  Array<float> CellScalars;
  // Streamed: a second chunk's buffers (slot 1; Tets and CellScalars are
  // slot 0), which the next chunk is sent into while one is drawn.
  Array<Tetrahedron> SpareTets;
  Array<float> SpareCellScalars;
  Array<ColorMapNode> Nodes;
  MeshKey Resident;
  OrderChoice<MeshKey> Emission;              // the order its frames are emitted in
  MeshResidency Residency;                    // of the resident mesh
  uint64_t ResidentMeshBudget = 0;            // RenderOptions::meshBudget it was planned with
  MeshBounds Bounds = {{0, 0, 0}, {0, 0, 0}}; // of the resident mesh
  uint64_t StreamedRecords = 0;               // the last streamed frame's: the next one's room
  int StreamedFirstRows = 0;                  // and the rows its first pass took (0: none)
  std::vector<ColorMapNode> NodesHost;
  uint64_t NodesVersion = 0;
  bool NodesValid = false;
  // Working set, kept (grown) across frames.
  Array<ProjectedVertex> Projected;
  Array<uint32_t> Counts, Candidates, PieceCounts;
  Array<ProjectedVertex> Pieces;
  Array<float> PieceScalar;
  Array<uint32_t> PieceParent;
  Array<float> Normals;     // Cell shading: 3 an id
  Array<float> VertexGrads; // Smooth shading: 3 a vertex, of GradsOf
  MeshKey GradsOf;
  Array<uint32_t> RecordTets; // shading: each record's id
  Array<uint32_t> Keys[2];
  Array<uint32_t> Values[2];
  Array<uint32_t> OrderKeys[2], Order[2];
  Array<Seg4> Segments;
  Array<uint32_t> First, Last;
  Array<Pixel4> ImageBuf;
  Array<uint32_t> ImageBytes;
  bool FloatHeld = false; // ImageBuf is the last frame's, not downloaded
  size_t FloatPixels = 0;
  Array<float> MaxDepth;
  Array<unsigned long long> RowRecords;
  Array<Tally> Tallies;
  Array<uint32_t> ChunkRows; // RowSpanItem's, of a streamed chunk
};

// Tally slots.
enum
{
  TallyProject,
  TallyPlan,
  TallyPass,
  TallyComposite,
  TallyCount
};

template <class Exec>
void FramePipeline<Exec>::uploadMesh(
  const Mesh& mesh, uint64_t meshBudget, uint64_t workBudget, RenderStats& stats)
{
  MeshKey key;
  key.vertices = mesh.vertices;
  key.tetrahedra = mesh.tetrahedra;
  key.cellScalars = mesh.cellScalars;
  key.numVertices = mesh.numVertices;
  key.numTetrahedra = mesh.numTetrahedra;
  key.version = mesh.version;
  if (key == Resident && meshBudget == ResidentMeshBudget)
    return;
  Resident = MeshKey();
  StreamedRecords = 0;
  StreamedFirstRows = 0;
  // The old mesh's arrays go first, so that what is free counts them.
  Ex.release(Tets);
  Ex.release(CellScalars);
  Ex.release(SpareTets);
  Ex.release(SpareCellScalars);
  Ex.release(Vertices);
  const uint64_t budget =
    meshBudget ? meshBudget : cudaDefaultMeshBudget(Ex.freeBytes(), Ex.bytesInUse(), workBudget);
  Residency = planMeshResidency(
    mesh.numVertices, mesh.numTetrahedra, mesh.cellScalars != nullptr, budget, workBudget);
  if (!Residency.problem.empty())
    throw std::runtime_error(Residency.problem);
  const size_t nv = static_cast<size_t>(mesh.numVertices);
  // Streamed, the tetrahedra arrays hold one chunk (loadChunk fills them).
  const size_t nt = Residency.streamed ? static_cast<size_t>(Residency.chunkTetrahedra)
                                       : static_cast<size_t>(mesh.numTetrahedra);
  Ex.reserveExact(Vertices, nv);
  Ex.reserveExact(Tets, nt);
  Ex.reserveExact(CellScalars, mesh.cellScalars ? nt : 0);
  if (Residency.streamed)
  {
    Ex.reserveExact(SpareTets, nt);
    Ex.reserveExact(SpareCellScalars, mesh.cellScalars ? nt : 0);
  }
  Ex.upload(Vertices.data(), mesh.vertices, nv * sizeof(Vertex));
  stats.meshUploadBytes = nv * sizeof(Vertex);
  if (!Residency.streamed)
  {
    Ex.upload(Tets.data(), mesh.tetrahedra, nt * sizeof(Tetrahedron));
    if (mesh.cellScalars)
      Ex.upload(CellScalars.data(), mesh.cellScalars, nt * sizeof(float));
    stats.meshUploadBytes += nt * sizeof(Tetrahedron) + (mesh.cellScalars ? nt * sizeof(float) : 0);
  }
  // With the upload, not every frame: without Mesh::bounds it reads every vertex.
  Bounds = meshBounds(mesh);
  Resident = key;
  ResidentMeshBudget = meshBudget;
}

template <class Exec>
void FramePipeline<Exec>::uploadColorMap(const ColorMap& colorMap)
{
  const size_t n = colorMap.nodes.size();
  // Compared by value too: callers that never bump the version still get
  // their new map (a few dozen bytes).
  if (NodesValid && colorMap.version == NodesVersion && NodesHost.size() == n &&
    std::memcmp(NodesHost.data(), colorMap.nodes.data(), n * sizeof(ColorMapNode)) == 0)
    return;
  NodesValid = false;
  Ex.reserve(Nodes, n);
  Ex.upload(Nodes.data(), colorMap.nodes.data(), n * sizeof(ColorMapNode));
  NodesHost = colorMap.nodes;
  NodesVersion = colorMap.version;
  NodesValid = true;
}

// Writes the near-clipped pieces; returns how many.
template <class Exec>
uint32_t FramePipeline<Exec>::clipNear(const Frame& f, MeshView& mv)
{
  const uint32_t nt = static_cast<uint32_t>(mv.numTetrahedra);
  Ex.reserve(Counts, size_t(nt) + 1, 1.0);
  Ex.zero(Counts.data() + nt, sizeof(uint32_t));
  Ex.forEach(ClipFlagItem{f, mv, Counts.data()}, nt, nullptr);
  Ex.exclusiveScan(Counts.data(), size_t(nt) + 1);
  uint32_t candidates = 0;
  Ex.download(&candidates, Counts.data() + nt, sizeof(uint32_t));
  if (candidates == 0)
    return 0;
  Ex.reserve(Candidates, candidates);
  Ex.forEach(CompactItem{Counts.data(), Candidates.data()}, nt, nullptr);
  Ex.reserve(PieceCounts, size_t(candidates) + 1);
  Ex.zero(PieceCounts.data() + candidates, sizeof(uint32_t));
  ClipPiecesItem item{
    f, mv, Candidates.data(), PieceCounts.data(), nullptr, nullptr, nullptr, nullptr, 0};
  Ex.forEach(item, candidates, nullptr);
  Ex.exclusiveScan(PieceCounts.data(), size_t(candidates) + 1);
  uint32_t pieces = 0;
  Ex.download(&pieces, PieceCounts.data() + candidates, sizeof(uint32_t));
  if (pieces == 0)
    return 0;
  Ex.reserve(Pieces, size_t(pieces) * 4);
  Ex.reserve(PieceScalar, pieces);
  Ex.reserve(PieceParent, pieces);
  item.offsets = PieceCounts.data();
  item.counts = nullptr;
  item.pieces = Pieces.data();
  item.pieceScalar = PieceScalar.data();
  item.pieceParent = PieceParent.data();
  item.write = 1;
  Ex.forEach(item, candidates, nullptr);
  mv.pieces = Pieces.data();
  mv.pieceScalar = PieceScalar.data();
  mv.pieceParent = PieceParent.data();
  return pieces;
}

// What render()'s steps share: the frame, the device's view of the mesh,
// the extraction order, the whole image's record counts and the pass plan.
template <class Exec>
struct FramePipeline<Exec>::FrameState
{
  Frame f;
  ColorMapView cm;
  BlendParams blend;
  MeshView mv;
  uint32_t ids = 0;                // tetrahedra and clipped pieces
  const uint32_t* order = nullptr; // those with records (live of them), by depth
  uint32_t* counts = nullptr;      // records by position in order (live + 1 entries)
  uint32_t live = 0;
  int constant = 0;
  bool power = false; // emitted in power-distance order (OrderChoice)
  // A streamed mesh (MeshResidency): its chunks with records in the whole
  // image, front to back, and what the frame sent and swept.
  const Mesh* mesh = nullptr;
  bool clip = false;
  int slot = 0;         // the chunk buffers st.mv reads (chunkTets)
  int64_t sending = -1; // the chunk being sent into the other slot
  int64_t loaded = -1;  // the chunk in slot
  // Whether the frame's passes are screen strips (one, the whole image, if
  // its records fit), and so may have the first one's records emitted by the
  // planning sweep (planStreamed): then planEmitted, the pass planRegion and
  // how many that sweep emitted. Whether the view has a depth buffer.
  bool onePass = false;
  bool maxDepth = false;
  uint64_t budget = 0;
  bool planEmitted = false;
  Region planRegion = {0, 0, 1, 0, 0, 0};
  uint64_t emittedInPlan = 0;

  struct ChunkAt
  {
    uint64_t index;
    uint32_t front;     // depth key of its nearest tetrahedron with records
    int y0 = 0, y1 = 0; // the image rows of those tetrahedra's pixel boxes
  };
  std::vector<ChunkAt> chunks;
  uint64_t liveTotal = 0, uploaded = 0;
  int sweeps = 0, coldSends = 0;
  NormalSource normals;     // shading
  Tally plan;               // a: records of the whole image; b: degenerate tetrahedra
  int side = 1, blocks = 1; // the hash window
  int planned = 1;          // blocks to render, in progressive order
  uint64_t capacity = 0;    // records a pass may hold
  // Filled by runPasses.
  uint64_t records = 0;
  int passes = 0, done = 0;
};

// Counts[id] = the records of each of st.ids in region r, added to tally
// `slot` (and to rowRecords by middle row, when given).
template <class Exec>
void FramePipeline<Exec>::countIds(
  FrameState& st, const Region& r, unsigned long long* rowRecords, int slot)
{
  Ex.reserve(Counts, size_t(st.ids) + 1, 1.0);
  Ex.forEach(
    CountItem{st.f, st.mv, r, st.constant, rowRecords ? 1 : 0, nullptr, Counts.data(), rowRecords},
    st.ids, Tallies.data() + slot);
}

// Keeps the tetrahedra (and clipped pieces) that Counts gives records,
// sorted by mean vertex depth (DepthOrderItem), in st.order, and their
// counts by position in st.counts; front, when given, gets the first's
// depth key.
template <class Exec>
void FramePipeline<Exec>::orderLive(FrameState& st, uint32_t* front)
{
  const uint32_t ids = st.ids;
  for (int i = 0; i < 2; ++i)
  {
    Ex.reserve(OrderKeys[i], size_t(ids) + 1, 1.0);
    Ex.reserve(Order[i], size_t(ids) + 1, 1.0);
  }
  uint32_t* flags = OrderKeys[0].data();
  Ex.forEach(LiveFlagItem{Counts.data(), flags}, ids, nullptr);
  Ex.zero(flags + ids, sizeof(uint32_t));
  Ex.exclusiveScan(flags, size_t(ids) + 1);
  uint32_t live = 0;
  Ex.download(&live, flags + ids, sizeof(uint32_t));
  Ex.forEach(CompactItem{flags, Order[0].data()}, ids, nullptr);
  Ex.forEach(DepthOrderItem{st.f, st.mv, Order[0].data(), OrderKeys[0].data(), Order[0].data()},
    live, nullptr);
  uint32_t* keys[2] = {OrderKeys[0].data(), OrderKeys[1].data()};
  uint32_t* values[2] = {Order[0].data(), Order[1].data()};
  int current = 0;
  if (live > 1)
    Ex.sortPairs(keys, values, live, 32, current);
  if (live > 1 && st.power)
  {
    // Again, stably, from the mean-depth order (each sort reads its first
    // buffer; the result is in one of the two, so the other is free).
    auto other = [](auto& pair, uint32_t* p) {
      return p == pair[0].data() ? pair[1].data() : pair[0].data();
    };
    uint32_t* k2[2] = {keys[current], other(OrderKeys, keys[current])};
    uint32_t* v2[2] = {values[current], other(Order, values[current])};
    Ex.forEach(PowerOrderItem{st.f, st.mv, v2[0], k2[0]}, live, nullptr);
    Ex.sortPairs(k2, v2, live, 32, current);
    keys[current] = k2[current];
    values[current] = v2[current];
  }
  st.order = values[current];
  if (front && live)
    Ex.download(front, keys[current], sizeof(uint32_t));
  // The other half of the double buffer is free now.
  st.counts = st.order == Order[0].data() ? Order[1].data() : Order[0].data();
  Ex.forEach(GatherItem{Counts.data(), st.order, st.counts}, live, nullptr);
  st.live = live;
}

// The planning count of st.ids (the mesh, or a streamed chunk) over the
// whole image, added to st.plan and the row estimate; those with records
// are then ordered (orderLive). False when they have none.
template <class Exec>
bool FramePipeline<Exec>::planIds(FrameState& st, uint32_t* front)
{
  const uint64_t before = st.plan.a;
  Ex.begin(Stage::Extract);
  countIds(st, fullImageRegion(st.f.width, st.f.height), RowRecords.data(), TallyPlan);
  st.plan = readTally(TallyPlan);
  Ex.end(Stage::Extract);
  if (st.plan.a == before)
    return false;
  Ex.begin(Stage::Sort);
  orderLive(st, front);
  Ex.end(Stage::Sort);
  st.liveTotal += st.live;
  return true;
}

// Room for n records (a pass holds at most capacity).
template <class Exec>
void FramePipeline<Exec>::reserveRecords(uint64_t n, double slack, uint64_t capacity, bool shading)
{
  for (int i = 0; i < 2; ++i)
  {
    Ex.reserve(Keys[i], n, slack, capacity);
    Ex.reserve(Values[i], n, slack, capacity);
  }
  Ex.reserve(Segments, n, slack, capacity);
  if (shading)
    Ex.reserve(RecordTets, n, slack, capacity);
}

// Scan and emit: the records of st.order's tetrahedra in region r, at slots
// from base on.
template <class Exec>
void FramePipeline<Exec>::emitRecords(const FrameState& st, const Region& r, uint32_t base)
{
  Ex.begin(Stage::Extract);
  Ex.zero(st.counts + st.live, sizeof(uint32_t));
  Ex.exclusiveScan(st.counts, size_t(st.live) + 1);
  Ex.end(Stage::Extract);
  Ex.begin(Stage::Effect);
  Ex.forEach(EmitItem{st.f, st.mv, r, st.constant, st.order, st.counts, base,
               st.maxDepth ? MaxDepth.data() : nullptr, Keys[0].data(), Values[0].data(),
               Segments.data(), st.blend.shade.on ? RecordTets.data() : nullptr},
    st.live, nullptr);
  Ex.end(Stage::Effect);
}

// One pass's n emitted records: sort, bounds, composite.
template <class Exec>
void FramePipeline<Exec>::compositePass(const FrameState& st, const Region& r, uint32_t n)
{
  const Frame& f = st.f;
  const NormalSource* normals = st.blend.shade.on ? &st.normals : nullptr;
  uint32_t* recordTets = normals ? RecordTets.data() : nullptr;

  Ex.begin(Stage::Sort);
  const uint32_t pixels = r.pixels();
  // Pixel bits from `pixels` itself, not pixels - 1: padding keys (all
  // ones) then sort after every real one.
  const int endBit = bitWidth(pixels);
  uint32_t* keys[2] = {Keys[0].data(), Keys[1].data()};
  uint32_t* values[2] = {Values[0].data(), Values[1].data()};
  int current = 0;
  Ex.sortPairs(keys, values, n, endBit, current);
  Ex.end(Stage::Sort);

  Ex.begin(Stage::Composite);
  Ex.reserve(First, pixels);
  Ex.reserve(Last, pixels);
  Ex.zero(First.data(), size_t(pixels) * sizeof(uint32_t));
  Ex.zero(Last.data(), size_t(pixels) * sizeof(uint32_t));
  Ex.forEach(BoundaryItem{keys[current], n, pixels, First.data(), Last.data()}, n, nullptr);
  auto composite = [&](auto kind) {
    using Item = CompositeItem<decltype(kind)::value>;
    Ex.forEach(
      Item{f, r, st.cm, st.blend, keys[current], values[current], Segments.data(), recordTets,
        normals ? *normals : NormalSource(), First.data(), Last.data(), ImageBuf.data()},
      Item::items(r), Tallies.data() + TallyComposite);
  };
  switch (compositeKind(st.blend))
  {
    case CompositeKind::Exact:
      composite(std::integral_constant<CompositeKind, CompositeKind::Exact>());
      break;
    case CompositeKind::Sampled:
      composite(std::integral_constant<CompositeKind, CompositeKind::Sampled>());
      break;
    case CompositeKind::Unshaded:
      composite(std::integral_constant<CompositeKind, CompositeKind::Unshaded>());
      break;
    case CompositeKind::Shaded:
      composite(std::integral_constant<CompositeKind, CompositeKind::Shaded>());
      break;
  }
  Ex.end(Stage::Composite);
}

// Uploads what changed, projects and clips, counts the whole image's records
// (which plan the passes) and orders the tetrahedra that have any by depth.
// st.blend is set: a shaded frame needs the mesh resident.
template <class Exec>
void FramePipeline<Exec>::prepareFrame(const Mesh& mesh, const ColorMap& colorMap, const View& view,
  const FramePlan& layout, uint64_t meshBudget, FrameState& st, RenderStats& stats)
{
  const int W = view.width, H = view.height;
  const size_t npix = static_cast<size_t>(W) * H;
  // If the budget shrank below what earlier frames kept, start over.
  if (Ex.bytesInUse() > residentBytes() + meshFrameBytes() + layout.budget)
    releaseWork();

  Ex.begin(Stage::Transfer);
  uploadMesh(mesh, meshBudget, layout.budget, stats);
  uploadColorMap(colorMap);
  if (view.maxDepth)
  {
    Ex.reserve(MaxDepth, npix);
    Ex.upload(MaxDepth.data(), view.maxDepth, npix * sizeof(float));
  }
  Ex.end(Stage::Transfer);
  // Before the planning sweep, which would send a streamed mesh in vain.
  if (st.blend.shade.on && Residency.streamed)
    throw std::runtime_error("shading needs the whole mesh on the device, and it does not fit (" +
      std::to_string(mesh.numTetrahedra) + " tetrahedra streamed in chunks of " +
      std::to_string(Residency.chunkTetrahedra) + "; see RenderOptions::meshBudget)");

  // Bounds given with the mesh are read every frame (the origin is too).
  st.f = makeFrame(view, mesh.origin, mesh.bounds[0] <= mesh.bounds[1] ? meshBounds(mesh) : Bounds);
  st.cm = {Nodes.data(), static_cast<int>(colorMap.nodes.size()), colorMap.clampBelow ? 1 : 0,
    colorMap.clampAbove ? 1 : 0};
  st.constant = mesh.cellScalars ? 1 : 0;
  st.power = Emission.power(Resident);
  const uint32_t nv = static_cast<uint32_t>(mesh.numVertices);
  const uint32_t nt = static_cast<uint32_t>(mesh.numTetrahedra);

  Ex.reserve(Tallies, TallyCount);
  Ex.zero(Tallies.data(), TallyCount * sizeof(Tally));
  Ex.reserve(ImageBuf, npix);
  Ex.zero(ImageBuf.data(), npix * sizeof(Pixel4));

  // Projection and near clipping.
  Ex.begin(Stage::Project);
  Ex.reserve(Projected, nv);
  Ex.forEach(
    ProjectItem{st.f, Vertices.data(), Projected.data()}, nv, Tallies.data() + TallyProject);
  st.mv = {Vertices.data(), Tets.data(), mesh.cellScalars ? CellScalars.data() : nullptr,
    mesh.numVertices, mesh.numTetrahedra, Projected.data(), nullptr, nullptr, 0, nullptr};
  const Tally projected = readTally(TallyProject);
  st.clip = st.f.perspective && projected.a > 0;
  st.mesh = &mesh;
  if (st.clip && !Residency.streamed)
    st.mv.numPieces = clipNear(st.f, st.mv);
  Ex.end(Stage::Project);
  st.ids = nt + st.mv.numPieces;

  // Counts for the whole image, by id: the total plans the passes.
  Ex.reserve(RowRecords, static_cast<size_t>(H));
  Ex.zero(RowRecords.data(), static_cast<size_t>(H) * sizeof(unsigned long long));
  if (Residency.streamed)
    planStreamed(st);
  else
    planIds(st, nullptr);
  stats.skippedTetrahedra = static_cast<int64_t>(st.plan.b);
}

// The normals of a shaded frame (NormalSource): per id for Cell, from the
// vertices' gradients for Smooth (found on the host, the serial sum the CPU
// backends use, and kept on the device with the mesh).
template <class Exec>
void FramePipeline<Exec>::prepareNormals(const Mesh& mesh, Gradient gradient, FrameState& st)
{
  Ex.begin(Stage::Project);
  NormalSource& ns = st.normals;
  ns = NormalSource();
  if (gradient == Gradient::Cell)
  {
    Ex.reserve(Normals, size_t(st.ids) * 3);
    Ex.forEach(NormalItem{st.f, st.mv, Normals.data()}, st.ids, nullptr);
    ns.cellNormals = Normals.data();
  }
  else
  {
    if (!(GradsOf == Resident))
    {
      std::vector<float> grads;
      vertexGradients(mesh, grads);
      Ex.reserveExact(VertexGrads, grads.size());
      Ex.upload(VertexGrads.data(), grads.data(), grads.size() * sizeof(float));
      GradsOf = Resident;
    }
    ns.vertexGradients = VertexGrads.data();
    ns.vertices = Vertices.data();
    ns.tetrahedra = Tets.data();
    ns.numTetrahedra = mesh.numTetrahedra;
    ns.pieceParent = st.mv.numPieces ? PieceParent.data() : nullptr;
    gradientToEye(st.f, ns.toEye);
  }
  Ex.end(Stage::Project);
}

// Records a pass may hold: the budget less the frame's fixed arrays (not
// those of the mesh's tetrahedra and vertices, meshFrameBytes), at 32
// bytes a record (keys and values double-buffered, segment; 36 shaded, with
// its tetrahedron), plus the pass's pixel bounds (8 bytes a pixel; a pass's
// share of the pixels is about its share of the records) and the sort's
// scratch.
template <class Exec>
uint64_t FramePipeline<Exec>::passCapacity(
  uint64_t budget, size_t pixels, uint64_t records, bool shading)
{
  const uint64_t fixedBytes = Ex.bytesInUse() - residentBytes() - meshFrameBytes() -
    Ex.scratchBytes() -
    (Ex.bytes(Keys[0]) + Ex.bytes(Keys[1]) + Ex.bytes(Values[0]) + Ex.bytes(Values[1]) +
      Ex.bytes(Segments) + Ex.bytes(RecordTets) + Ex.bytes(First) + Ex.bytes(Last));
  const double perRecord = 2 * sizeof(uint32_t) + 2 * sizeof(uint32_t) + sizeof(Seg4) +
    (shading ? sizeof(uint32_t) : 0) +
    2 * sizeof(uint32_t) *
      std::min(1.0, static_cast<double>(pixels) / std::max<uint64_t>(1, records));
  const uint64_t avail = budget > fixedBytes ? budget - fixedBytes : 0;
  uint64_t capacity = static_cast<uint64_t>(avail / perRecord);
  const uint64_t sortScratch = Ex.sortTempBytes(std::min<uint64_t>(capacity, 1u << 31));
  capacity = static_cast<uint64_t>((avail - std::min(avail, sortScratch)) / perRecord);
  return std::min<uint64_t>(std::max<uint64_t>(capacity, 1u << 12), uint64_t(1) << 31);
}

// Renders the planned passes, splitting any that holds more records than
// a pass may; per block (not merged) the image goes to onBlock.
template <class Exec>
void FramePipeline<Exec>::runPasses(FrameState& st, const View& view, const RenderOptions& options,
  std::deque<Region> queue, bool merge, Image& image)
{
  const int H = view.height;
  const size_t npix = static_cast<size_t>(view.width) * H;
  bool countsValid = queue.size() == 1 && queue.front().side == 1 && queue.front().ly0 == 0 &&
    queue.front().ly1 == H;
  while (!queue.empty())
  {
    const Region r = queue.front();
    queue.pop_front();
    uint64_t total = st.plan.a;
    bool fits = true;
    if (r.pixels() == 0)
      total = 0;
    else if (Residency.streamed && st.planEmitted && sameRegion(r, st.planRegion))
    {
      // The planning sweep emitted them (planStreamed).
      total = st.emittedInPlan;
      fits = total <= st.capacity;
    }
    else if (Residency.streamed)
      fits = sweepPass(st, r, total);
    else
    {
      if (!countsValid)
      {
        Ex.begin(Stage::Extract);
        Ex.zero(Tallies.data() + TallyPass, sizeof(Tally));
        Ex.forEach(CountItem{st.f, st.mv, r, st.constant, 0, st.order, st.counts, nullptr}, st.live,
          Tallies.data() + TallyPass);
        total = readTally(TallyPass).a;
        Ex.end(Stage::Extract);
      }
      fits = total <= st.capacity;
      if (fits && total > 0)
      {
        reserveRecords(total, 1.25, st.capacity, st.blend.shade.on != 0);
        emitRecords(st, r, 0);
      }
    }
    countsValid = false;
    st.planEmitted = false;
    if (!fits)
    {
      Region a, b;
      if (!splitRegion(r, a, b))
        throw std::runtime_error("memory budget too small: one image row of a pass has " +
          std::to_string(total) + " records, room for " + std::to_string(st.capacity));
      queue.push_front(b);
      queue.push_front(a);
      continue;
    }
    if (Residency.streamed && st.onePass && st.passes == 0)
      StreamedFirstRows = r.ly1; // the next frame's planning sweep emits these rows
    ++st.passes;
    st.records += total;
    if (Residency.streamed && !queue.empty())
      sendAhead(st, queue.front());
    if (total > 0)
      compositePass(st, r, static_cast<uint32_t>(total));

    // A block is done when the next pass belongs to another one.
    const bool blockDone = queue.empty() || queue.front().bx != r.bx || queue.front().by != r.by;
    if (!merge && blockDone)
    {
      ++st.done;
      Ex.begin(Stage::Transfer);
      Ex.download(image.rgba.data(), ImageBuf.data(), npix * sizeof(Pixel4));
      Ex.end(Stage::Transfer);
      if (!options.onBlock(st.done, st.blocks, image))
        break;
    }
  }
}

// Brings the image back (bytes alone where that is all the host needs),
// fills blocks not rendered and reports the frame.
template <class Exec>
void FramePipeline<Exec>::finishImage(const FrameState& st, const RenderOptions& options,
  bool merge, bool bytesOnly, Image& image, RenderStats& stats)
{
  const size_t npix = static_cast<size_t>(image.width) * image.height;
  const int rendered = merge ? st.planned : st.done;
  Ex.awaitSend(); // a streamed chunk sent for a pass that did not need it
  if (merge)
  {
    Ex.begin(Stage::Transfer);
    if (bytesOnly)
    {
      Ex.reserve(ImageBytes, npix);
      Ex.forEach(BytesItem{ImageBuf.data(), ImageBytes.data()}, npix, nullptr);
      image.rgba8.resize(npix * 4);
      Ex.download(image.rgba8.data(), ImageBytes.data(), npix * sizeof(uint32_t));
      FloatHeld = true;
      FloatPixels = npix;
    }
    else
      Ex.download(image.rgba.data(), ImageBuf.data(), npix * sizeof(Pixel4));
    Ex.end(Stage::Transfer);
    if (options.onBlock) // one block: the CPU backends call it once too
      options.onBlock(1, 1, image);
  }
  const Tally composited = readTally(TallyComposite);
  if (rendered < st.blocks)
    fillFromRenderedBlocks(image.rgba.data(), image.width, image.height, st.side, rendered);
  if (options.bytes && !bytesOnly)
    fillImageBytes(image);

  stats.records = st.records;
  stats.recordsComposited = composited.a;
  stats.pixelsResorted = composited.b;
  Emission.measured(composited.b);
  stats.tetrahedraWithRecords = st.liveTotal;
  stats.meshSweeps = st.sweeps;
  stats.coldChunkSends = st.coldSends;
  stats.meshUploadBytes += st.uploaded;
  stats.passes = st.passes;
  stats.hashBlocks = st.blocks;
  stats.blocksRendered = rendered;
  Ex.endFrame(stats);
  stats.deviceBytes = Ex.peakBytes();
  stats.peakWorkBytes = stats.deviceBytes - std::min<uint64_t>(stats.deviceBytes, residentBytes());
}

template <class Exec>
void FramePipeline<Exec>::render(const Mesh& mesh, const ColorMap& colorMap, const View& view,
  const RenderOptions& options, Image& image, RenderStats& stats)
{
  const int W = view.width, H = view.height;
  const size_t npix = static_cast<size_t>(W) * H;
  Ex.beginFrame();
  FloatHeld = false;
  BackendCaps caps;
  caps.defaultBudget = Ex.defaultBudget();
  const FramePlan layout = planFrame(options, caps);
  if (!layout.problem.empty())
    throw std::invalid_argument(layout.problem);

  FrameState st;
  st.blend = makeBlendParams(options, colorMap);
  // Hash blocks as planned; where the budget is short, the passes are cut
  // into screen strips (see PassPlan.cuh), not into more blocks.
  st.side = layout.hashSide;
  st.blocks = st.side * st.side;
  const int rendered = layout.blocksToRender;
  st.planned = rendered;
  // All blocks at once when nobody watches them one by one: then strips
  // (side 1) touch fewer tetrahedra per pass than hash blocks would.
  const bool merge = !options.onBlock || st.blocks == 1;
  st.onePass = merge && rendered == st.blocks;
  st.maxDepth = view.maxDepth != nullptr;
  st.budget = layout.budget;
  prepareFrame(mesh, colorMap, view, layout, options.meshBudget, st, stats);
  if (st.blend.shade.on)
    prepareNormals(mesh, options.shading.gradient, st);
  st.capacity = passCapacity(layout.budget, npix, st.plan.a, st.blend.shade.on != 0);

  const int planSide = st.onePass ? 1 : st.side;
  const int planBlocks = planSide == 1 ? 1 : rendered;
  std::vector<unsigned long long> rows;
  if (!(planSide == 1 && st.plan.a <= st.capacity))
  {
    rows.resize(static_cast<size_t>(H));
    Ex.download(rows.data(), RowRecords.data(), rows.size() * sizeof(unsigned long long));
  }

  image.width = W;
  image.height = H;
  // Bytes alone come from the device, the floats then staying there, unless
  // the host needs the floats (per block, or to fill blocks not rendered).
  const bool bytesOnly = st.onePass && options.bytes;
  if (bytesOnly)
    image.rgba.clear();
  else
    image.rgba.resize(npix * 4);
  std::deque<Region> passes;
  if (st.planEmitted && st.planRegion.ly1 < H && st.plan.a > st.capacity &&
    st.emittedInPlan <= st.capacity)
  {
    // The planning sweep emitted the first strip's records: it stays one pass.
    passes = planPasses(W, H, 1, 1, st.plan.a, rows, st.capacity, st.planRegion.ly1);
    passes.push_front(st.planRegion);
  }
  else
    passes = planPasses(W, H, planSide, planBlocks, st.plan.a, rows, st.capacity);
  runPasses(st, view, options, passes, merge, image);
  finishImage(st, options, merge, bytesOnly, image, stats);
}

} // namespace gpu
} // namespace cellproj

#include "StreamedMesh.cuh"
