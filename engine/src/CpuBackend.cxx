// SPDX-License-Identifier: BSD-3-Clause
// Serial and OpenMP backends: one code path; the serial one runs it on one
// thread and is the reference the others are checked against.
//
// The image is cut into tiles. Tetrahedra are binned to the tiles their
// bounding boxes touch (count, prefix sum, fill: no locks, no per-pixel
// lists shared between threads). Each tile then extracts its intersection
// records, groups them by pixel with a counting sort, and composites each
// pixel front to back.
#include "CpuBackend.h"
#include "cpu/NarrowCover.h"
#include "cpu/RecordColors.h"
#include "cpu/SortKeys.h"
#include "cpu/TetRecords.h"

#include "cellproj/Coverage.h"
#include "cellproj/Frame.h"
#include "cellproj/HashBlocks.h"
#include "cellproj/ImageBytes.h"
#include "cellproj/Integration.h"
#include "cellproj/NearClip.h"
#include "cellproj/Plan.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <new>
#include <string>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace cellproj
{
namespace
{
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0)
{
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

inline void prefetch(const void* p)
{
#if defined(__GNUC__) || defined(__clang__)
  __builtin_prefetch(p);
#else
  (void)p;
#endif
}

// The index of m's lowest set bit (m != 0).
inline int lowestBit(uint64_t m)
{
#if defined(__GNUC__) || defined(__clang__)
  return __builtin_ctzll(m);
#else
  int b = 0;
  while (!((m >> b) & 1))
    ++b;
  return b;
#endif
}

// Sort key of an intersection effect: entry depth above the effect's index
// in the tile, which follows the tetrahedra's deterministic front-to-back
// order: every run composites in the same order.
inline uint64_t effectKey(float dIn, uint32_t index)
{
  return (static_cast<uint64_t>(orderedBits(dIn)) << 32) | index;
}

// The least float f with f >= b, so that a float d is >= b exactly where
// d >= f; zero as -0 (which orders below +0 in orderedBits).
inline float floatAtOrAbove(double b)
{
  constexpr float inf = std::numeric_limits<float>::infinity();
  constexpr float most = std::numeric_limits<float>::max();
  if (b > most)
    return inf;
  if (b <= -most)
    return b == -static_cast<double>(inf) ? -inf : -most;
  float f = static_cast<float>(b);
  if (static_cast<double>(f) < b)
    f = std::nextafter(f, inf);
  return f == 0.0f ? -0.0f : f;
}

// An intersection effect waiting in a tile: its pixel and segment.
struct Item
{
  uint32_t pixel;
  uint32_t tet; // the tetrahedron (or piece) id: its normal when shading
  Segment seg;
};

// Per-thread working memory, kept across tiles and frames.
struct Scratch
{
  // The tile's tetrahedra (ids, nearest vertex depths, and where
  // FrameData::copyVertices says so their projected vertices and cell
  // scalars) and their front-to-back order; set up a chunk at a time.
  std::vector<uint32_t> ids;
  std::vector<ProjectedVertex> verts; // 4 per tetrahedron
  std::vector<float> cells;
  std::vector<float> nearest;
  std::vector<uint32_t> order;
  std::vector<TetSetup> setups; // the chunk's, in order
  std::vector<PixelBox> boxes;  // and their pixel boxes
  std::vector<uint32_t> setupIds;
  std::vector<Item> items, carry; // effects of the current chunk, and left for the next
  // counts: per tile pixel, zero between chunks; touched: a bit a pixel,
  // set where the chunk has items.
  std::vector<uint32_t> counts;
  std::vector<uint64_t> touched;
  std::vector<uint64_t> keys;
  std::vector<Rgba> acc; // each pixel's colour so far
  // The vector path (FrameData::vectorRecords): each item's own colour,
  // beside items and carry, and the batch that computes them; each tile
  // pixel's ray scale.
  std::vector<Rgba> own, carryOwn;
  RecordBatch batch;
  std::vector<float> scale;
  TetPixels pixels;          // FrameData::vectorGeometry: a tetrahedron's pixels and records
  NarrowBatch narrow;        // and narrow tetrahedra waiting to be covered together
  std::vector<uint8_t> done; // opaque, or not in this block
  uint64_t records = 0, composited = 0;
  int64_t degenerate = 0;
  size_t bytes() const
  {
    return setups.capacity() * sizeof(TetSetup) + boxes.capacity() * sizeof(PixelBox) +
      verts.capacity() * sizeof(ProjectedVertex) +
      (ids.capacity() + cells.capacity() + order.capacity() + nearest.capacity() +
        setupIds.capacity() + counts.capacity()) *
      4 +
      touched.capacity() * 8 + (items.capacity() + carry.capacity()) * sizeof(Item) +
      keys.capacity() * 8 + (acc.capacity() + own.capacity() + carryOwn.capacity()) * sizeof(Rgba) +
      done.capacity() + batch.bytes() + scale.capacity() * 4 + pixels.bytes();
  }
};

// A tile's inclusive pixel bounds.
using TileRect = PixelBox;

// The first id of range r of `ranges` equal ranges of [0, total): each
// thread takes one, so that what it finds follows the ids.
uint64_t rangeBegin(uint64_t total, int r, int ranges)
{
  return total * static_cast<uint64_t>(r) / static_cast<uint64_t>(ranges);
}

// Binning cuts the ids into this many ranges a thread, taken as threads come
// free: with one range a thread, one late thread (a busy core, a shared
// host) held every other one at the stage's end. Each range keeps its own
// tile counts, so the lists stay in id order whoever bins it.
constexpr int BinRangesPerThread = 8;
// ...but never ranges so small that their tile counts (one per tile, summed
// serially) cost more than a quarter of binning their tetrahedra.
constexpr uint64_t BinMinRangeTetrahedra = uint64_t(1) << 14;
constexpr uint64_t BinTetrahedraPerTileCount = 4;

// Each range's tile counts, a cache line apart from the next range's: the
// counts of `tiles` tiles take this many slots a range.
size_t binCountStride(size_t tiles)
{
  return (tiles + 15) / 16 * 16;
}

int binRanges(uint64_t total, int threads, uint64_t tiles)
{
  if (threads <= 1)
    return 1;
  const uint64_t least = std::max(BinMinRangeTetrahedra, BinTetrahedraPerTileCount * tiles);
  const uint64_t bySize = std::max<uint64_t>(1, total / least);
  return static_cast<int>(std::max<uint64_t>(static_cast<uint64_t>(threads),
    std::min<uint64_t>(bySize, static_cast<uint64_t>(threads) * BinRangesPerThread)));
}

int threadCount(bool parallel, int requested)
{
#ifdef _OPENMP
  if (parallel)
    return requested > 0 ? requested : omp_get_max_threads();
#endif
  (void)parallel;
  (void)requested;
  return 1;
}

int threadId()
{
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}

} // namespace

class CpuBackend final : public Backend
{
public:
  explicit CpuBackend(bool parallel);
  ~CpuBackend() override;
  const char* name() const override;
  bool render(const Mesh& mesh, const ColorMap& colorMap, const View& view,
    const RenderOptions& options, Image& image, RenderStats& stats, std::string& error) override;

private:
  bool renderFrame(const Mesh& mesh, const ColorMap& colorMap, const View& view,
    const RenderOptions& options, Image& image, RenderStats& stats, std::string& error);
  struct FrameData;
  bool gather(const FrameData& fd, uint32_t id, ProjectedVertex v[4], float& cell) const;
  bool transparent(const FrameData& fd, uint32_t id, const ProjectedVertex v[4], float cell) const;
  void projectVertices(FrameData& fd, int threads);
  void clipNearTetrahedra(FrameData& fd, int threads);
  void clipNearTetrahedron(FrameData& fd, uint32_t t);
  void computeNormals(FrameData& fd, int threads);
  void prepareNormals(FrameData& fd, Gradient gradient, int threads);
  void binTetrahedra(FrameData& fd, int threads);
  void orderTile(const FrameData& fd, int tile, const TileRect& rect, Scratch& s) const;
  void setupChunk(const FrameData& fd, const TileRect& rect, size_t begin, size_t end,
    bool someOpaque, Scratch& s) const;
  void extractChunk(
    const FrameData& fd, const TileRect& rect, const BlockOffset& block, Scratch& s) const;
  int compositeChunk(const FrameData& fd, const TileRect& rect, double boundary, Scratch& s) const;
  void processTile(const FrameData& fd, int tile, const TileRect& rect, const BlockOffset& block,
    Scratch& s, Image& image) const;
  int chooseLayout(FrameData& fd, const RenderOptions& options, const FramePlan& plan, int threads,
    RenderStats& stats) const;

  bool Parallel;
  std::unique_ptr<FrameData> Data;
  std::vector<Scratch> Scratches;
};

struct CpuBackend::FrameData
{
  const Mesh* mesh;
  ColorMapView cm;
  BlendParams blend;
  // What recordColors takes: 0 for exact integration, else the samples.
  int recordSamples() const { return blend.exact ? 0 : blend.samples; }
  Frame frame;
  const View* view;
  RenderOptions options;
  int tileSize, tilesX, tilesY;
  std::vector<ProjectedVertex> projected;
  std::vector<uint8_t> inFront; // vertex beyond the near plane (perspective)
  // Each vertex's colour-map interval (colorMapInterval of its scalar; -1
  // for NaN), where binning asks which tetrahedra are transparent: once a
  // vertex instead of twice a tetrahedron.
  std::vector<int32_t> vertexInterval;
  std::vector<ProjectedVertex> extra; // near-clipped pieces, 4 vertices each
  std::vector<float> extraScalar;
  std::vector<uint32_t> extraParent;
  std::vector<float> normals; // Cell shading: 3 per id (tetrahedra, then pieces)
  // Smooth shading: the vertices' gradients, kept while the mesh is the
  // same (gradientsOf says which).
  std::vector<float> vertexGrads;
  struct
  {
    const Vertex* vertices = nullptr;
    const Tetrahedron* tetrahedra = nullptr;
    int64_t nv = -1, nt = -1;
    uint64_t version = 0;
  } gradientsOf;
  NormalSource normalSource;
  std::vector<uint32_t> tileStart, tileTets;
  std::vector<uint64_t> tileRange; // per id: its tiles (binTetrahedra), kept between its passes
  ColorMapIndex cmIndex;
  // Composite records take recordColors (OpenMP, CpuRecords::Vector).
  bool vectorRecords = false;
  IntervalTable intervals;
  // Records evaluated a tetrahedron's pixels at a time, on vectors (tetRecords:
  // the scalar ones bit for bit; OpenMP, CpuRecords::Vector).
  bool vectorGeometry = false;
  double bboxPixels = 0;   // sum of the binned tetrahedra's bounding-box areas
  uint64_t binned = 0;     // tetrahedra with a pixel centre in their box, not transparent
  int64_t transparent = 0; // tetrahedra skipped: zero extinction over their scalars
  int blockSide = 1;
  // A tile keeps a copy of its tetrahedra's vertices (64 bytes each), which
  // its set-ups then read in depth order; without it they gather them again
  // from the mesh. The copy is faster on some CPUs (one line a tetrahedron
  // instead of five), but of tetrahedra smaller than a pixel it is most of a
  // tile's working set: chooseLayout drops it before the budget would shrink
  // the layout.
  bool copyVertices = true;
  bool rebin = false;
  size_t scratchBudget = 0; // bytes of per-thread working memory allowed
};

CpuBackend::CpuBackend(bool parallel)
  : Parallel(parallel)
{
}

CpuBackend::~CpuBackend() = default;

const char* CpuBackend::name() const
{
  return Parallel ? "OpenMP" : "Serial";
}

// The four projected vertices of tetrahedron (or clipped piece) id.
bool CpuBackend::gather(const FrameData& fd, uint32_t id, ProjectedVertex v[4], float& cell) const
{
  const Mesh& m = *fd.mesh;
  if (id >= m.numTetrahedra)
  {
    const size_t k = id - static_cast<size_t>(m.numTetrahedra);
    for (int i = 0; i < 4; ++i)
      v[i] = fd.extra[4 * k + i];
    cell = fd.extraScalar[k];
    return true;
  }
  const Tetrahedron& t = m.tetrahedra[id];
  for (int i = 0; i < 4; ++i)
  {
    if (t.v[i] < 0 || t.v[i] >= m.numVertices || !fd.inFront[t.v[i]])
      return false;
    v[i] = fd.projected[t.v[i]];
  }
  cell = m.cellScalars ? m.cellScalars[id] : 0.0f;
  return true;
}

bool CpuBackend::transparent(
  const FrameData& fd, uint32_t id, const ProjectedVertex v[4], float cell) const
{
  if (fd.mesh->cellScalars)
    return transparentBetween(fd.cm, cell, cell);
  if (!fd.cm.visibleBefore)
    return false;
  if (id < fd.mesh->numTetrahedra && !fd.vertexInterval.empty())
  {
    // transparentBetween of the scalars' range, from the intervals of its
    // ends: colorMapInterval does not decrease with the scalar.
    const int32_t* vi = fd.mesh->tetrahedra[id].v;
    const int32_t k0 = fd.vertexInterval[vi[0]], k1 = fd.vertexInterval[vi[1]];
    const int32_t k2 = fd.vertexInterval[vi[2]], k3 = fd.vertexInterval[vi[3]];
    const int32_t a = std::min(std::min(k0, k1), std::min(k2, k3));
    const int32_t b = std::max(std::max(k0, k1), std::max(k2, k3));
    if (a >= 0) // no NaN among them
      return fd.cm.visibleBefore[b + 1] == fd.cm.visibleBefore[a];
  }
  const float lo = std::min(std::min(v[0].s, v[1].s), std::min(v[2].s, v[3].s));
  const float hi = std::max(std::max(v[0].s, v[1].s), std::max(v[2].s, v[3].s));
  return transparentBetween(fd.cm, lo, hi);
}

void CpuBackend::projectVertices(FrameData& fd, int threads)
{
  const Mesh& m = *fd.mesh;
  fd.projected.resize(m.numVertices);
  fd.inFront.resize(m.numVertices);
  const bool intervals = fd.cm.visibleBefore && !m.cellScalars;
  fd.vertexInterval.resize(intervals ? m.numVertices : 0);
  const Frame& f = fd.frame;
#pragma omp parallel for num_threads(threads) schedule(static)
  for (int64_t i = 0; i < m.numVertices; ++i)
  {
    double e[3];
    toEye(f, m.vertices[i], e);
    const bool ok = projectEye(f, e, m.vertices[i].s, fd.projected[i]);
    fd.inFront[i] = static_cast<uint8_t>(ok && (!f.perspective || -e[2] > f.nearDepth));
    if (intervals)
    {
      const float sv = fd.projected[i].s;
      fd.vertexInterval[i] = sv == sv ? colorMapInterval(fd.cm, sv) : -1;
    }
  }
}

// Tetrahedra with a vertex at or behind the near plane: clip them (rare; only
// when the camera is inside or next to the mesh). Found in parallel, each
// thread over one range of ids, so that the pieces follow the ids.
void CpuBackend::clipNearTetrahedra(FrameData& fd, int threads)
{
  fd.extra.clear();
  fd.extraScalar.clear();
  fd.extraParent.clear();
  const Mesh& m = *fd.mesh;
  if (!fd.frame.perspective)
    return;
  const int ranges = std::max(1, threads);
  std::vector<std::vector<uint32_t>> found(static_cast<size_t>(ranges));
#pragma omp parallel for num_threads(threads) schedule(static, 1)
  for (int r = 0; r < ranges; ++r)
  {
    const uint64_t n = static_cast<uint64_t>(m.numTetrahedra);
    std::vector<uint32_t>& mine = found[static_cast<size_t>(r)];
    for (uint64_t t = rangeBegin(n, r, ranges); t < rangeBegin(n, r + 1, ranges); ++t)
    {
      const Tetrahedron& tet = m.tetrahedra[t];
      bool inRange = true, allFront = true;
      for (int i = 0; i < 4; ++i)
      {
        inRange = inRange && tet.v[i] >= 0 && tet.v[i] < m.numVertices;
        allFront = allFront && inRange && fd.inFront[tet.v[i]];
      }
      if (inRange && !allFront)
        mine.push_back(static_cast<uint32_t>(t));
    }
  }
  for (const std::vector<uint32_t>& ids : found)
    for (const uint32_t t : ids)
      clipNearTetrahedron(fd, t);
}

// Tetrahedron t's pieces in front of the near plane.
void CpuBackend::clipNearTetrahedron(FrameData& fd, uint32_t t)
{
  const Mesh& m = *fd.mesh;
  const Tetrahedron& tet = m.tetrahedra[t];
  double eye[4][3];
  float s[4];
  for (int i = 0; i < 4; ++i)
  {
    toEye(fd.frame, m.vertices[tet.v[i]], eye[i]);
    s[i] = m.cellScalars ? m.cellScalars[t] : m.vertices[tet.v[i]].s;
  }
  ProjectedVertex out[3][4];
  const int n = clipTetrahedronNear(fd.frame, eye, s, out);
  for (int k = 0; k < n; ++k)
  {
    fd.extra.insert(fd.extra.end(), out[k], out[k] + 4);
    fd.extraScalar.push_back(m.cellScalars ? m.cellScalars[t] : 0.0f);
    fd.extraParent.push_back(t);
  }
}

// Each tetrahedron's eye-space normal (a piece has its parent's).
void CpuBackend::computeNormals(FrameData& fd, int threads)
{
  const Mesh& m = *fd.mesh;
  const int64_t nt = m.numTetrahedra;
  const int64_t total = nt + static_cast<int64_t>(fd.extraParent.size());
  fd.normals.resize(3 * static_cast<size_t>(total));
#pragma omp parallel for num_threads(threads) schedule(static)
  for (int64_t id = 0; id < total; ++id)
  {
    const int64_t t = id < nt ? id : fd.extraParent[id - nt];
    float* n = &fd.normals[3 * id];
    n[0] = n[1] = n[2] = 0.0f;
    if (!m.cellScalars) // cell scalars are constant in a tetrahedron: no gradient
      meshTetNormal(fd.frame, m.vertices, m.numVertices, m.tetrahedra[t], n);
  }
}

// The normals a shaded frame reads (NormalSource), for its gradient mode.
void CpuBackend::prepareNormals(FrameData& fd, Gradient gradient, int threads)
{
  const Mesh& m = *fd.mesh;
  fd.normalSource = NormalSource();
  const bool cell = fd.blend.shade.on && gradient == Gradient::Cell;
  const bool smooth = fd.blend.shade.on && gradient == Gradient::Smooth;
  if (cell)
  {
    computeNormals(fd, threads);
    fd.normalSource.cellNormals = fd.normals.data();
  }
  else
    fd.normals = std::vector<float>();
  if (!smooth)
    return;
  auto& of = fd.gradientsOf;
  if (of.vertices != m.vertices || of.tetrahedra != m.tetrahedra || of.nv != m.numVertices ||
    of.nt != m.numTetrahedra || of.version != m.version || fd.vertexGrads.empty())
  {
    vertexGradients(m, fd.vertexGrads);
    of.vertices = m.vertices, of.tetrahedra = m.tetrahedra;
    of.nv = m.numVertices, of.nt = m.numTetrahedra, of.version = m.version;
  }
  NormalSource& ns = fd.normalSource;
  ns.vertexGradients = fd.vertexGrads.data();
  ns.vertices = m.vertices;
  ns.tetrahedra = m.tetrahedra;
  ns.numTetrahedra = m.numTetrahedra;
  ns.pieceParent = fd.extraParent.data();
  gradientToEye(fd.frame, ns.toEye);
}

// Bin every tetrahedron to the tiles its bounding box touches. The ids are
// cut into one contiguous range per thread; a range's entries go to each
// tile after those of the ranges before it, so every tile's list is in id
// order (which makes the composite order, and so the image, the same on
// every run) with no locks and no sort.
void CpuBackend::binTetrahedra(FrameData& fd, int threads)
{
  const int nTiles = fd.tilesX * fd.tilesY;
  const uint32_t total = static_cast<uint32_t>(fd.mesh->numTetrahedra + fd.extraScalar.size());
  const int ranges = binRanges(total, threads, static_cast<uint64_t>(nTiles));
  auto firstId = [&](int r) { return static_cast<uint32_t>(rangeBegin(total, r, ranges)); };
  // A tetrahedron's tiles, packed (16 bits for each of tx0, ty0, tx1, ty1);
  // NotDrawn and Transparent otherwise.
  constexpr uint64_t NotDrawn = ~uint64_t(0), Transparent = ~uint64_t(0) - 1;
  fd.tileRange.resize(total);
  const size_t stride = binCountStride(static_cast<size_t>(nTiles));
  std::vector<uint32_t> count(static_cast<size_t>(ranges) * stride, 0);
  // Summed in range order afterwards: the layout reads the total, and it
  // must not depend on which thread took which range.
  std::vector<double> rangeArea(static_cast<size_t>(ranges), 0.0);
  std::vector<uint64_t> rangeBoxes(static_cast<size_t>(ranges), 0);
  int64_t transparentCount = 0;
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1) reduction(+ : transparentCount)
  for (int r = 0; r < ranges; ++r)
  {
    uint32_t* c = &count[static_cast<size_t>(r) * stride];
    double area = 0; // kept local: neighbouring ranges' sums share cache lines
    uint64_t boxes = 0;
    for (uint32_t id = firstId(r); id < firstId(r + 1); ++id)
    {
      uint64_t& range = fd.tileRange[id];
      range = NotDrawn;
      ProjectedVertex v[4];
      float cell;
      if (!gather(fd, id, v, cell))
        continue;
      if (transparent(fd, id, v, cell))
      {
        range = Transparent;
        ++transparentCount;
        continue;
      }
      const TileRect b = pixelBox(v, fd.frame.width, fd.frame.height);
      if (b.x1 < b.x0 || b.y1 < b.y0)
        continue;
      area += (b.x1 - b.x0 + 1.0) * (b.y1 - b.y0 + 1.0);
      ++boxes;
      const uint64_t tx0 = b.x0 / fd.tileSize, tx1 = b.x1 / fd.tileSize;
      const uint64_t ty0 = b.y0 / fd.tileSize, ty1 = b.y1 / fd.tileSize;
      range = tx0 | ty0 << 16 | tx1 << 32 | ty1 << 48;
      for (uint64_t ty = ty0; ty <= ty1; ++ty)
        for (uint64_t tx = tx0; tx <= tx1; ++tx)
          ++c[ty * fd.tilesX + tx];
    }
    rangeArea[static_cast<size_t>(r)] = area;
    rangeBoxes[static_cast<size_t>(r)] = boxes;
  }
  double area = 0;
  for (double a : rangeArea)
    area += a;
  fd.bboxPixels = area;
  fd.binned = 0;
  for (uint64_t b : rangeBoxes)
    fd.binned += b;
  fd.transparent = transparentCount;
  // Each range's first slot in each tile.
  fd.tileStart.assign(nTiles + 1, 0);
  uint32_t next = 0;
  for (int t = 0; t < nTiles; ++t)
  {
    fd.tileStart[t] = next;
    for (int r = 0; r < ranges; ++r)
    {
      const uint32_t n = count[static_cast<size_t>(r) * stride + t];
      count[static_cast<size_t>(r) * stride + t] = next;
      next += n;
    }
  }
  fd.tileStart[nTiles] = next;
  fd.tileTets.resize(next);
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
  for (int r = 0; r < ranges; ++r)
  {
    uint32_t* c = &count[static_cast<size_t>(r) * stride];
    for (uint32_t id = firstId(r); id < firstId(r + 1); ++id)
    {
      const uint64_t range = fd.tileRange[id];
      if (range >= Transparent)
        continue;
      const uint64_t tx0 = range & 0xffff, ty0 = range >> 16 & 0xffff;
      const uint64_t tx1 = range >> 32 & 0xffff, ty1 = range >> 48;
      for (uint64_t ty = ty0; ty <= ty1; ++ty)
        for (uint64_t tx = tx0; tx <= tx1; ++tx)
          fd.tileTets[c[ty * fd.tilesX + tx]++] = id;
    }
  }
}

// Count each degenerate tetrahedron once: in the tile of its first pixel.
void countDegenerate(const Frame& f, const TileRect& rect, const ProjectedVertex v[4], Scratch& s)
{
  const TileRect r = pixelBox(v, f.width, f.height);
  s.degenerate += (r.x0 >= rect.x0 && r.x0 <= rect.x1 && r.y0 >= rect.y0 && r.y0 <= rect.y1);
}

// Order the tile's tetrahedra front to back by their nearest vertex (ties by
// id, so every run is the same). They are set up later, a chunk at a time
// (setupChunk), so that the set-ups the extraction reads are still in cache
// however many tetrahedra the tile holds.
void CpuBackend::orderTile(const FrameData& fd, int tile, const TileRect& rect, Scratch& s) const
{
  const bool copy = fd.copyVertices, constant = fd.mesh->cellScalars != nullptr;
  const size_t n = fd.tileStart[tile + 1] - fd.tileStart[tile];
  s.ids.clear();
  s.nearest.clear();
  s.verts.resize(copy ? 4 * n : 0);
  s.cells.resize(copy && constant ? n : 0);
  if (!copy) // dropped to fit the budget: its memory too
  {
    s.verts.shrink_to_fit();
    s.cells.shrink_to_fit();
  }
  for (uint32_t k = fd.tileStart[tile]; k < fd.tileStart[tile + 1]; ++k)
  {
    const uint32_t id = fd.tileTets[k];
    ProjectedVertex local[4];
    ProjectedVertex* v = copy ? &s.verts[4 * s.ids.size()] : local;
    float cell;
    gather(fd, id, v, cell);
    const double nearest = nearestRelativeDepth(v, fd.frame.dm);
    if (!std::isfinite(nearest))
    {
      // Not finite: degenerate (setupTetrahedron says so too).
      countDegenerate(fd.frame, rect, v, s);
      continue;
    }
    if (copy && constant)
      s.cells[s.ids.size()] = cell;
    s.ids.push_back(id);
    s.nearest.push_back(static_cast<float>(nearest));
  }
  // Sorted as 64-bit keys (depth bits above the index, which follows the
  // ids: the tile's list is in id order), not through a comparator that
  // reads two arrays.
  s.keys.resize(s.ids.size());
  for (uint32_t i = 0; i < s.keys.size(); ++i)
    s.keys[i] = (static_cast<uint64_t>(orderedBits(s.nearest[i])) << 32) | i;
  sortKeys(s.keys.data(), s.keys.size());
  s.order.resize(s.ids.size());
  for (uint32_t i = 0; i < s.order.size(); ++i)
    s.order[i] = static_cast<uint32_t>(s.keys[i]);
}

// Whether every pixel of the tile that box b reaches is done (opaque, or not
// in this hash block): the tetrahedron adds nothing there, so its coverage
// is not worked out. In a deep view with opaque parts, about half the pixels
// the tetrahedra cover are behind opaque ones.
bool boxDone(const PixelBox& b, const TileRect& rect, const std::vector<uint8_t>& done)
{
  const int x0 = std::max(b.x0, rect.x0), x1 = std::min(b.x1, rect.x1);
  const int y0 = std::max(b.y0, rect.y0), y1 = std::min(b.y1, rect.y1);
  const int tw = rect.x1 - rect.x0 + 1;
  for (int y = y0; y <= y1; ++y)
  {
    const uint8_t* row = &done[static_cast<size_t>(y - rect.y0) * tw];
    for (int x = x0; x <= x1; ++x)
      if (!row[x - rect.x0])
        return false;
  }
  return true;
}

// Set up tetrahedra order[begin, end) of the tile, in that order, as far as
// coverage needs: the planes follow with a tetrahedron's first record (most
// tetrahedra of a far view have none). Where some pixels are done, those
// whose box holds only done pixels are left out before their set-up. On
// vectors (FrameData::vectorGeometry), those with a narrow box are only
// copied: extractChunk sets them up with their records (narrowCover).
constexpr size_t SetupPrefetch = 16;
void CpuBackend::setupChunk(const FrameData& fd, const TileRect& rect, size_t begin, size_t end,
  bool someOpaque, Scratch& s) const
{
  const Mesh& m = *fd.mesh;
  const bool constant = m.cellScalars != nullptr, copy = fd.copyVertices;
  s.setups.resize(end - begin);
  s.boxes.resize(end - begin);
  s.setupIds.clear();
  size_t n = 0;
  for (size_t k = begin; k < end; ++k)
  {
    // The tetrahedra are read in depth order, all over the tile's list: ask
    // for their vertices ahead, so that the misses overlap (without the
    // copy, for a tetrahedron's vertex ids first, and for its vertices when
    // half way there: the ids have come by then).
    if (copy && k + SetupPrefetch < end)
    {
      const ProjectedVertex* ahead = &s.verts[4 * static_cast<size_t>(s.order[k + SetupPrefetch])];
      prefetch(ahead);
      prefetch(ahead + 3);
    }
    if (!copy && k + SetupPrefetch < end)
    {
      const uint32_t ahead = s.ids[s.order[k + SetupPrefetch]];
      if (ahead < m.numTetrahedra)
        prefetch(&m.tetrahedra[ahead]);
    }
    if (!copy && k + SetupPrefetch / 2 < end)
    {
      const uint32_t ahead = s.ids[s.order[k + SetupPrefetch / 2]];
      if (ahead < m.numTetrahedra)
        for (const int32_t vi : m.tetrahedra[ahead].v)
          if (vi >= 0 && vi < m.numVertices)
            prefetch(&fd.projected[vi]);
    }
    const uint32_t i = s.order[k], id = s.ids[i];
    ProjectedVertex local[4];
    const ProjectedVertex* v = copy ? &s.verts[4 * static_cast<size_t>(i)] : local;
    float cell = copy && constant ? s.cells[i] : 0.0f;
    if (!copy)
      gather(fd, id, local, cell);
    const PixelBox box = pixelBox(v, fd.frame.width, fd.frame.height);
    if (someOpaque && boxDone(box, rect, s.done))
      continue;
    if (fd.vectorGeometry && narrowBox(box))
    {
      // Set up with its records, a vector of them at once (extractChunk).
      TetSetup& t = s.setups[n];
      for (int j = 0; j < 4; ++j)
        t.v[j] = v[j];
      t.constant = static_cast<uint8_t>(constant);
      t.cellScalar = cell;
      s.boxes[n] = box;
      s.setupIds.push_back(id);
      ++n;
      continue;
    }
    if (setupCoverage(v, fd.frame.dm, constant, cell, s.setups[n]) != SetupOk)
    {
      countDegenerate(fd.frame, rect, v, s);
      continue;
    }
    s.boxes[n] = box;
    s.setupIds.push_back(id);
    ++n;
  }
  s.setups.resize(n);
  s.boxes.resize(n);
}

// The relative depth (as Segment::dIn) at or past which a segment of the
// frame is kept whole, where the view has neither a depth buffer nor
// clipping planes (most frames); NaN where each pixel has its own depths.
inline double plainNearDepth(const Frame& f, const View& view)
{
  return !view.maxDepth && f.numClipPlanes == 0 ? f.nearDepth - f.dm.ref
                                                : std::numeric_limits<double>::quiet_NaN();
}

// Record seg of tetrahedron id in image pixel (x, y), tile pixel p, cut to
// the view's depths and the clipping planes: an item, unless nothing of it
// is left. plainNear: plainNearDepth; a segment that starts there or later
// is what clipSegmentToView would leave of it.
inline void keepRecord(const Frame& f, const View& view, double plainNear, int x, int y, uint32_t p,
  uint32_t id, const Segment& seg, Scratch& s)
{
  // Written in place (a copy from the stack stalls on store forwarding).
  Item& item = s.items.emplace_back();
  item.pixel = p;
  item.tet = id;
  item.seg = seg;
  if (seg.dIn >= plainNear && seg.length > 0.0f)
    return;
  double nearDepth = f.nearDepth;
  double farDepth = view.maxDepth ? view.maxDepth[static_cast<size_t>(y) * f.width + x]
                                  : std::numeric_limits<double>::infinity();
  clipRayToPlanes(f, x + 0.5, y + 0.5, nearDepth, farDepth);
  if (!(clipSegmentToView(item.seg, f.dm, nearDepth, farDepth) > 0.0))
    s.items.pop_back();
}

// The intersection records of the chunk's set-ups in the tile's block pixels
// that are not yet opaque, evaluated into effects.
void CpuBackend::extractChunk(
  const FrameData& fd, const TileRect& rect, const BlockOffset& block, Scratch& s) const
{
  const int S = fd.blockSide;
  const int tw = rect.x1 - rect.x0 + 1;
  const Frame& f = fd.frame;
  const size_t before = s.items.size();
  // The tile's pixels of this hash block, as a lattice.
  Region region;
  region.bx = block.x;
  region.by = block.y;
  region.side = S;
  region.lw = latticeFloor(f.width - 1, block.x, S) + 1;
  region.lx0 = latticeCeil(rect.x0, block.x, S);
  region.lx1 = latticeFloor(rect.x1, block.x, S) + 1;
  region.ly0 = latticeCeil(rect.y0, block.y, S);
  region.ly1 = latticeFloor(rect.y1, block.y, S) + 1;
  const TileMask tile = {s.done.data(), rect.x0, rect.y0, tw};
  const double plainNear = plainNearDepth(f, *fd.view);
  // Pixel (x, y)'s record of tetrahedron id, unless the pixel is done; the
  // planes are set up with the first.
  auto emit = [&](TetSetup& t, uint32_t id, bool& planes, int x, int y) {
    const uint32_t p = tile.index(x, y);
    if (s.done[p])
      return;
    if (!planes)
      setupPlanes(t), planes = true;
    keepRecord(f, *fd.view, plainNear, x, y, p, id, evaluateRecord(t, f.dm, x + 0.5, y + 0.5), s);
  };
  // Narrow tetrahedra wait in s.narrow until a vector of them is covered,
  // and their records evaluated, at once (narrowCover); the batch is emptied
  // before any other tetrahedron's records, so the records keep the
  // set-ups' order.
  NarrowBatch& narrow = s.narrow;
  narrow.n = 0;
  auto flushNarrow = [&] {
    if (!narrow.n)
      return;
    narrowCover(region, f.dm, narrow);
    for (int i = 0; i < narrow.n; ++i)
    {
      if (narrow.degenerate[i])
      {
        countDegenerate(f, rect, narrow.tet[i]->v, s);
        continue;
      }
      const NarrowLattice& l = narrow.box[i];
      for (int slot = 0; slot < 4; ++slot)
        for (int c = 0; c < narrow.hits[i][slot]; ++c)
        {
          const int x = region.x(l.lx0 + slot % 2), y = region.y(l.ly0 + slot / 2);
          const uint32_t p = tile.index(x, y);
          if (!s.done[p])
            keepRecord(
              f, *fd.view, plainNear, x, y, p, s.setupIds[narrow.item[i]], narrow.seg[i][slot], s);
        }
    }
    narrow.n = 0;
  };
  for (size_t k = 0; k < s.setups.size(); ++k)
  {
    TetSetup& t = s.setups[k];
    const PixelBox box = s.boxes[k];
    const uint32_t id = s.setupIds[k];
    if (box.empty())
      continue; // most tetrahedra of a far view cover no pixel centre
    if (narrowBox(box))
    {
      const NarrowLattice l = narrowLattice(box, region);
      if (fd.vectorGeometry)
      {
        // Added with no pixels in this block too: the set-up says whether
        // it is degenerate.
        narrow.add(t, l, static_cast<uint32_t>(k));
        if (narrow.full())
          flushNarrow();
        continue;
      }
      if (!l.nx || !l.ny)
        continue; // none of its pixels is in this block
      bool planes = false;
      auto at = [&](int x, int y, uint32_t) { emit(t, id, planes, x, y); };
      coverNarrowBox(t, l, region, at);
      continue;
    }
    flushNarrow();
    // The box holds about area / S^2 pixels of this block.
    const int area = (box.x1 - box.x0 + 1) * (box.y1 - box.y0 + 1);
    if (fd.vectorGeometry && area >= VectorCoverage::MinBoxPixels * S * S)
    {
      // The pixels first, then their records, a vector at a time (bit for
      // bit coverPixels' and evaluateRecord's).
      tetPixels(t, f.width, f.height, region, tile, s.pixels);
      if (!s.pixels.n)
        continue;
      setupPlanes(t);
      tetRecords(t, f.dm, s.pixels);
      for (size_t i = 0; i < s.pixels.n; ++i)
        keepRecord(f, *fd.view, plainNear, static_cast<int>(s.pixels.x[i]),
          static_cast<int>(s.pixels.y[i]), s.pixels.pixel[i], id, s.pixels.segment(i), s);
      continue;
    }
    bool planes = false;
    auto at = [&](int x, int y, uint32_t) { emit(t, id, planes, x, y); };
    coverPixels(t, f.width, f.height, region, at);
  }
  flushNarrow();
  s.records += s.items.size() - before;
  if (!fd.vectorRecords)
    return;
  s.batch.resize(s.items.size() - before);
  for (size_t i = before; i < s.items.size(); ++i)
  {
    const Item& it = s.items[i];
    s.batch.sIn[i - before] = it.seg.sIn;
    s.batch.sOut[i - before] = it.seg.sOut;
    s.batch.length[i - before] = it.seg.length * s.scale[it.pixel];
  }
  recordColors(fd.intervals, s.batch, fd.recordSamples());
  s.own.resize(s.items.size());
  for (size_t i = before; i < s.items.size(); ++i)
    s.own[i] = s.batch.color(i - before);
}

// Composite, per pixel and in depth order, the effects that start before
// `boundary` (no later tetrahedron has a record that starts closer); keep
// the rest for the next chunk. Returns the pixels that became opaque.
int CpuBackend::compositeChunk(
  const FrameData& fd, const TileRect& rect, double boundary, Scratch& s) const
{
  const int tw = rect.x1 - rect.x0 + 1;
  // counts and touched are zero between calls (each call clears what it
  // set), so they only ever grow.
  const size_t np = static_cast<size_t>(tw) * (rect.y1 - rect.y0 + 1);
  const size_t words = (np + 63) / 64;
  if (s.counts.size() < np)
  {
    s.counts.resize(np, 0);
    s.touched.resize(words, 0);
  }
  // The pixels that have items, not the whole tile, where the items are
  // fewer than its pixels (a tile takes up to 32 chunks, and most of its
  // pixels have none in each); else marking them would cost more than
  // taking every pixel. In pixel order either way, so the carried items
  // keep the order of a whole tile's.
  for (const Item& it : s.items)
    ++s.counts[it.pixel];
  if (s.items.size() < np)
    for (const Item& it : s.items)
      s.touched[it.pixel >> 6] |= uint64_t(1) << (it.pixel & 63); // no branch to mispredict
  else
  {
    std::fill(s.touched.begin(), s.touched.begin() + np / 64, ~uint64_t(0));
    if (np % 64)
      s.touched[np / 64] = (uint64_t(1) << (np % 64)) - 1;
  }
  uint32_t at = 0;
  for (size_t w = 0; w < words; ++w)
    for (uint64_t m = s.touched[w]; m; m &= m - 1)
    {
      const uint32_t p = static_cast<uint32_t>(64 * w + lowestBit(m));
      const uint32_t n = s.counts[p];
      s.counts[p] = at;
      at += n;
    }
  // Each item's sort key in its pixel's range, read here in item order
  // (not gathered pixel by pixel later).
  s.keys.resize(s.items.size());
  for (uint32_t r = 0; r < s.items.size(); ++r)
    s.keys[s.counts[s.items[r].pixel]++] =
      effectKey(s.items[r].seg.dIn, r); // counts[p] ends as pixel p's end
  const Frame& f = fd.frame;
  const float opaque = fd.blend.opaque;
  // An item starts at or past the boundary where its key is at least this:
  // the key alone says so, and the items themselves are read only where the
  // records need more than their own colour.
  const uint64_t stopKey = static_cast<uint64_t>(orderedBits(floatAtOrAbove(boundary))) << 32;
  const bool readItems = !fd.vectorRecords || fd.blend.shade.on;
  s.carry.clear();
  s.carryOwn.clear();
  int finished = 0;
  uint32_t begin = 0;
  // Plain loops, not a lambda per pixel: GCC would not inline it here.
  for (size_t w = 0; w < words; ++w)
    for (uint64_t m = s.touched[w]; m; m &= m - 1)
    {
      const uint32_t p = static_cast<uint32_t>(64 * w + lowestBit(m));
      const uint32_t end = s.counts[p];
      s.counts[p] = 0;
      if (end == begin)
        continue;
      uint64_t* keys = s.keys.data() + begin;
      const size_t nk = end - begin;
      begin = end;
      sortKeys(keys, nk);
      // The pixel's centre and ray scale, where the records need them (the
      // vector path has its lengths scaled already).
      const bool scalar = !fd.vectorRecords;
      double px = 0.0, py = 0.0, scale = 1.0;
      if (scalar || fd.blend.shade.on)
      {
        px = rect.x0 + p % tw + 0.5, py = rect.y0 + p / tw + 0.5;
        scale = scalar ? rayScale(f, px, py) : 1.0;
      }
      Rgba& acc = s.acc[p];
      size_t k = 0;
      for (; k < nk && keys[k] < stopKey; ++k)
      {
        const uint32_t r = static_cast<uint32_t>(keys[k]);
        if (!readItems)
        {
          const Rgba& c = s.own[r];
          compositeUnder(acc, c.r, c.g, c.b, c.a);
        }
        else
        {
          const Item& it = s.items[r];
          const Segment& e = it.seg;
          const RecordShading rs = {&f, &fd.normalSource, px, py, it.tet, e.dIn, e.length};
          if (!scalar)
          {
            // As accumulateRecord's Composite case: the own colour, lit at
            // the segment's midpoint, goes under acc as one piece.
            const Rgba c = shadeContribution(termsAt(fd.blend, rs, 0.5), s.own[r]);
            compositeUnder(acc, c.r, c.g, c.b, c.a);
          }
          else
            accumulateRecord(fd.blend, fd.cm, e.sIn, e.sOut, e.length * scale,
              fd.blend.shade.on ? &rs : nullptr, acc);
        }
        ++s.composited;
        if (acc.a >= opaque)
        {
          s.done[p] = 1;
          ++finished;
          break;
        }
      }
      if (!s.done[p])
        for (; k < nk; ++k)
        {
          const uint32_t r = static_cast<uint32_t>(keys[k]);
          s.carry.push_back(s.items[r]);
          if (fd.vectorRecords)
            s.carryOwn.push_back(s.own[r]);
        }
    }
  std::fill(s.touched.begin(), s.touched.begin() + words, uint64_t(0));
  s.items.swap(s.carry);
  s.own.swap(s.carryOwn);
  return finished;
}

// One tile, one hash block: tetrahedra in chunks from front to back, so a
// pixel that turns opaque gets no more records and a tile whose pixels are
// all opaque stops (early ray termination that saves the work).
void CpuBackend::processTile(const FrameData& fd, int tile, const TileRect& rect,
  const BlockOffset& block, Scratch& s, Image& image) const
{
  orderTile(fd, tile, rect, s);
  const int S = fd.blockSide;
  const int tw = rect.x1 - rect.x0 + 1;
  const int np = tw * (rect.y1 - rect.y0 + 1);
  s.acc.assign(np, Rgba{0.0f, 0.0f, 0.0f, 0.0f});
  s.done.assign(np, 1);
  int live = 0;
  for (int p = 0; p < np; ++p)
  {
    const int x = rect.x0 + p % tw, y = rect.y0 + p / tw;
    if ((x - block.x) % S == 0 && (y - block.y) % S == 0)
      s.done[p] = 0, ++live;
  }
  const int blockPixels = live;
  s.items.clear();
  s.own.clear();
  if (fd.vectorRecords)
  {
    s.scale.resize(np);
    for (int p = 0; p < np; ++p)
      s.scale[p] =
        static_cast<float>(rayScale(fd.frame, rect.x0 + p % tw + 0.5, rect.y0 + p / tw + 0.5));
  }
  const size_t n = s.order.size();
  const size_t chunk = std::max<size_t>(128, (n + 31) / 32);
  size_t c = 0;
  for (; c < n && live > 0; c += chunk)
  {
    const size_t end = std::min(n, c + chunk);
    const double boundary =
      end < n ? s.nearest[s.order[end]] : std::numeric_limits<double>::infinity();
    setupChunk(fd, rect, c, end, live < blockPixels, s);
    extractChunk(fd, rect, block, s);
    live -= compositeChunk(fd, rect, boundary, s);
  }
  for (int p = 0; p < np; ++p)
  {
    const int x = rect.x0 + p % tw, y = rect.y0 + p / tw;
    if ((x - block.x) % S != 0 || (y - block.y) % S != 0)
      continue;
    float* out = &image.rgba[4 * (static_cast<size_t>(y) * fd.frame.width + x)];
    const Rgba c = resolvePixel(fd.blend, fd.cm, s.acc[p]);
    out[0] = c.r;
    out[1] = c.g;
    out[2] = c.b;
    out[3] = c.a;
  }
}

// Tile size and hash blocks from the memory budget: the fixed part (projected
// vertices, tile lists, the image) plus one tile's records, set-ups and
// effects per thread. Records per pixel are estimated from the tetrahedra's
// bounding boxes (half their area is covered on average).
// Returns the threads to use: fewer than asked when even the smallest layout
// would not fit the budget with one working set per thread.
int CpuBackend::chooseLayout(FrameData& fd, const RenderOptions& options, const FramePlan& plan,
  int threads, RenderStats& stats) const
{
  const uint64_t budget = plan.budget;
  const double pixels = static_cast<double>(fd.frame.width) * fd.frame.height;
  const double depth = std::max(1.0, 0.5 * fd.bboxPixels / pixels);
  // What the frame keeps for each vertex and tetrahedron (meshFrameBytes)
  // grows with the mesh whatever the layout, so it is not charged to the
  // working memory (on the GPU the mesh budget takes it): charged are the
  // image, the growth of the tile lists as tiles shrink (a tetrahedron lands
  // in more of them) and the tiles' working sets. Were it charged, a large
  // mesh would push every frame into the smallest tiles, the most hash
  // blocks and one thread, none of which makes those arrays smaller.
  const double fixedBase = pixels * 16.0;
  // One tile's working set: effects in flight (and their carry, list entry
  // and key), the ids, depths and order of the tetrahedra overlapping it (a
  // tetrahedron of bounding-box area a overlaps about (sqrt(a) + t)^2 / t^2
  // tiles of side t), one chunk's set-ups, and per-pixel state.
  const double perRecord = 2 * sizeof(Item) + 4 + 8 +
    (fd.vectorRecords
        ? 2 * sizeof(Rgba) + RecordBatch::bytesPerRecord(fd.intervals, fd.recordSamples())
        : 0);
  // The tetrahedra in the tile lists (a pixel centre in their box): at a
  // billion tetrahedra most have none.
  const double tets = fd.tileStart.empty() ? 0.0 : static_cast<double>(fd.binned);
  const double meanSide = tets > 0 ? std::sqrt(fd.bboxPixels / tets) : 0;
  int side = plan.hashSide;
  int tile = std::max(8, options.tileSize);
  double perThread = 0, need = 0, recordsNeed = 0;
  auto fits = [&] {
    const double t = tile;
    const double listed = tets * (meanSide + t) * (meanSide + t) / (t * t);
    // The tile starts, and each id range's counts (binTetrahedra).
    const uint64_t tiles = static_cast<uint64_t>((fd.frame.width + tile - 1) / tile) *
      static_cast<uint64_t>((fd.frame.height + tile - 1) / tile);
    const double fixed = fixedBase +
      4.0 * std::max(0.0, std::max(listed, static_cast<double>(fd.tileTets.size())) - tets) +
      4.0 * (tiles + 1) +
      4.0 * binRanges(fd.tileRange.size(), threads, tiles) * binCountStride(tiles);
    perThread = (static_cast<double>(budget) - fixed) / threads;
    const double overlapping = tets * (meanSide + t) * (meanSide + t) / pixels;
    // Twice the estimate: vectors grow by doubling.
    recordsNeed = 2.0 * t * t * depth / (side * side) * perRecord;
    need = recordsNeed +
      2.0 *
        (overlapping * (20.0 + (fd.copyVertices ? 4 * sizeof(ProjectedVertex) + 4 : 0)) +
          (overlapping / 32 + 128) * (sizeof(TetSetup) + sizeof(PixelBox)) + t * t * 25.0);
    return need <= perThread;
  };
  // The tiles' vertex copy goes before any of the layout
  // (FrameData::copyVertices).
  fd.copyVertices = true;
  if (!fits())
    fd.copyVertices = false;
  // Where even that part is above the budget, no layout fits: the frame
  // keeps the asked one and says so (budgetExceeded).
  while (!fits() && perThread > 0)
  {
    if (tile > 16)
      tile /= 2;
    // More hash blocks make only the records in flight fewer, and each block
    // takes every tetrahedron again: worth it where those records are most
    // of the working set (not for a tile's many small tetrahedra).
    else if (plan.sideMayGrow && side < 8 && recordsNeed >= 0.5 * need)
      side *= 2;
    else if (threads > 1)
      threads = (threads + 1) / 2; // fewer working sets at once
    else
      break;
  }
  stats.budgetExceeded = !fits();
  fd.blockSide = side;
  // Where no layout fits, the working sets are kept: dropping them each
  // frame would save nothing.
  fd.scratchBudget = stats.budgetExceeded ? std::numeric_limits<size_t>::max()
    : perThread > 0                       ? static_cast<size_t>(perThread)
                                          : 0;
  if (tile != fd.tileSize)
  {
    // Re-bin with the smaller tiles.
    fd.tileSize = tile;
    fd.tilesX = (fd.frame.width + tile - 1) / tile;
    fd.tilesY = (fd.frame.height + tile - 1) / tile;
    fd.rebin = true;
  }
  return threads;
}

// Backend::render never throws: running out of memory is a failed frame
// that says what the image needed, and the working memory is given back.
bool CpuBackend::render(const Mesh& mesh, const ColorMap& colorMap, const View& view,
  const RenderOptions& options, Image& image, RenderStats& stats, std::string& error)
{
  try
  {
    return renderFrame(mesh, colorMap, view, options, image, stats, error);
  }
  catch (const std::bad_alloc&)
  {
    Data.reset();
    Scratches.clear();
    image = Image();
    error = "out of memory (the " + std::to_string(view.width) + " x " +
      std::to_string(view.height) + " image alone needs " +
      std::to_string(imageBytes(view.width, view.height, options.bytes) >> 20) + " MiB)";
    return false;
  }
}

bool CpuBackend::renderFrame(const Mesh& mesh, const ColorMap& colorMap, const View& view,
  const RenderOptions& options, Image& image, RenderStats& stats, std::string& error)
{
  const auto t0 = Clock::now();
  stats = RenderStats();
  bool ok = false;
  if (answerTrivialFrame(mesh, colorMap, view, options, image, error, ok))
    return ok;
  // The blocks composite into a cleared image; the bytes follow at the end.
  blankImage(image, view.width, view.height, false);
  if (mesh.numTetrahedra >= (int64_t(1) << 31))
  {
    error = "more than 2^31 tetrahedra";
    return false;
  }
  // binTetrahedra packs tile columns and rows in 16 bits, with tiles of at
  // least 8 pixels.
  constexpr int MaxSide = 8 * 0xffff;
  if (view.width > MaxSide || view.height > MaxSide)
  {
    error = "an image side above " + std::to_string(MaxSide) + " pixels";
    return false;
  }
  BackendCaps caps;
  caps.defaultBudget = CpuDefaultBudget;
  caps.budgetPicksBlocks = true;
  const FramePlan plan = planFrame(options, caps);
  if (!plan.problem.empty())
  {
    error = plan.problem;
    return false;
  }
  const int threads = threadCount(Parallel, options.numThreads);

  FrameData& fd = *(Data ? Data : (Data = std::make_unique<FrameData>()));
  fd.mesh = &mesh;
  fd.cm = indexedColorMapView(colorMap, fd.cmIndex);
  fd.blend = makeBlendParams(options, colorMap);
  if (!blendComposites(fd.blend.mode))
    fd.cm.visibleBefore = nullptr;
  fd.vectorRecords = Parallel && options.cpuRecords == CpuRecords::Vector &&
    fd.blend.mode == static_cast<int>(BlendMode::Composite);
  if (fd.vectorRecords)
    fd.intervals.build(fd.cm);
  fd.vectorGeometry = Parallel && options.cpuRecords == CpuRecords::Vector;
  fd.frame = makeFrame(view, mesh);
  fd.view = &view;
  fd.options = options;
  fd.tileSize = std::max(8, options.tileSize);
  fd.tilesX = (view.width + fd.tileSize - 1) / fd.tileSize;
  fd.tilesY = (view.height + fd.tileSize - 1) / fd.tileSize;

  projectVertices(fd, threads);
  clipNearTetrahedra(fd, threads);
  prepareNormals(fd, options.shading.gradient, threads);
  stats.projectSeconds = since(t0);
  const auto t1 = Clock::now();
  binTetrahedra(fd, threads);
  fd.rebin = false;
  const int used = chooseLayout(fd, options, plan, threads, stats);
  if (fd.rebin)
    binTetrahedra(fd, threads);
  stats.binSeconds = since(t1);
  stats.transparentTetrahedra = fd.transparent;

  const auto t2 = Clock::now();
  if (static_cast<int>(Scratches.size()) < threads)
    Scratches.resize(threads);
  for (size_t i = 0; i < Scratches.size(); ++i)
  {
    // Memory kept from an earlier, larger frame counts against this budget,
    // and so do the working sets of threads this frame does not use.
    Scratch& sc = Scratches[i];
    if (sc.bytes() > fd.scratchBudget || static_cast<int>(i) >= used)
      sc = Scratch();
    sc.records = sc.composited = 0, sc.degenerate = 0;
  }
  const int nTiles = fd.tilesX * fd.tilesY;
  const int S = fd.blockSide;
  const std::vector<BlockOffset> order = hashBlockOrder(S);
  const int blocks = S * S;
  const int todo = plan.sideMayGrow ? blocks : plan.blocksToRender;
  // Tiles with the most tetrahedra first, so that no thread is left with a
  // heavy tile when the others have finished (deep tiles of a real dataset
  // take many times the mean).
  std::vector<int> byLoad(static_cast<size_t>(nTiles));
  for (int t = 0; t < nTiles; ++t)
    byLoad[t] = t;
  std::stable_sort(byLoad.begin(), byLoad.end(), [&fd](int a, int b) {
    return fd.tileStart[a + 1] - fd.tileStart[a] > fd.tileStart[b + 1] - fd.tileStart[b];
  });
  int done = 0;
  for (; done < todo; ++done)
  {
    const BlockOffset block = order[done];
#pragma omp parallel for num_threads(used) schedule(dynamic, 1)
    for (int k = 0; k < nTiles; ++k)
    {
      const int tile = byLoad[k];
      Scratch& s = Scratches[threadId()];
      const int tx = tile % fd.tilesX, ty = tile / fd.tilesX;
      TileRect rect;
      rect.x0 = tx * fd.tileSize;
      rect.y0 = ty * fd.tileSize;
      rect.x1 = std::min(rect.x0 + fd.tileSize, view.width) - 1;
      rect.y1 = std::min(rect.y0 + fd.tileSize, view.height) - 1;
      processTile(fd, tile, rect, block, s, image);
    }
    if (options.onBlock && !options.onBlock(done + 1, blocks, image))
    {
      ++done;
      break;
    }
  }
  fillFromRenderedBlocks(image.rgba.data(), view.width, view.height, S, done);
  if (options.bytes)
    fillImageBytes(image);
  stats.tileSeconds = since(t2);
  stats.hashBlocks = blocks;
  stats.tileSize = fd.tileSize;
  stats.threads = used;
  stats.blocksRendered = done;

  // What chooseLayout charges to the budget: not the frame's arrays of each
  // vertex and tetrahedron (meshFrameBytes), nor one tile-list entry for
  // each binned one.
  const size_t tets = static_cast<size_t>(fd.binned);
  size_t work = (fd.tileTets.capacity() - std::min(fd.tileTets.capacity(), tets)) * 4 +
    fd.tileStart.capacity() * 4 + image.rgba.capacity() * 4;
  stats.meshFrameBytes = fd.projected.capacity() * sizeof(ProjectedVertex) + fd.inFront.capacity() +
    fd.vertexInterval.capacity() * 4 + (fd.normals.capacity() + fd.vertexGrads.capacity()) * 4 +
    fd.tileRange.capacity() * 8 + std::min(fd.tileTets.capacity(), tets) * 4;
  for (const auto& sc : Scratches)
  {
    stats.records += sc.records;
    stats.recordsComposited += sc.composited;
    stats.skippedTetrahedra += sc.degenerate;
    work += sc.bytes();
  }
  stats.peakWorkBytes = work;
  stats.seconds = since(t0);
  return true;
}

std::unique_ptr<Backend> makeCpuBackend(bool parallel)
{
  return std::make_unique<CpuBackend>(parallel);
}

} // namespace cellproj
