// Serial and OpenMP backends: one code path; the serial one runs it on one
// thread and is the reference the others are checked against.
//
// The image is cut into tiles. Tetrahedra are binned to the tiles their
// bounding boxes touch (count, prefix sum, fill: no locks, no per-pixel
// lists shared between threads). Each tile then extracts its intersection
// records, groups them by pixel with a counting sort, and composites each
// pixel front to back.
#include "CpuBackend.h"

#include "cellproj/Frame.h"
#include "cellproj/HashBlocks.h"
#include "cellproj/Integration.h"
#include "cellproj/NearClip.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <limits>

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

// Sort key of an intersection effect: entry depth (a non-negative float,
// whose bits order like the number) above the record's index in the pixel's
// list; tile lists are in tetrahedron-id order, so ties go by id and every
// run composites in the same order.
inline uint64_t effectKey(float dIn, uint32_t index)
{
  uint32_t bits;
  const float d = dIn > 0.0f ? dIn : 0.0f;
  std::memcpy(&bits, &d, sizeof bits);
  return (static_cast<uint64_t>(bits) << 32) | index;
}

// Per-thread working memory, kept across tiles and frames.
struct Scratch
{
  std::vector<TetSetup> setups;
  std::vector<uint32_t> setupIds;
  std::vector<uint32_t> recPixel, recTet; // intersection records of the tile
  std::vector<uint32_t> counts, lists;
  std::vector<Segment> segments;
  std::vector<uint64_t> keys;
  uint64_t records = 0, composited = 0;
  int64_t degenerate = 0;
  size_t bytes() const
  {
    return setups.capacity() * sizeof(TetSetup) + setupIds.capacity() * 4 +
      (recPixel.capacity() + recTet.capacity() + counts.capacity() + lists.capacity()) * 4 +
      segments.capacity() * sizeof(Segment) + keys.capacity() * 8;
  }
};

struct TileRect
{
  int x0, y0, x1, y1; // inclusive pixel bounds; x1 < x0 when empty
};

TileRect pixelBounds(const ProjectedVertex v[4], int width, int height)
{
  float xl = v[0].x, xh = v[0].x, yl = v[0].y, yh = v[0].y;
  for (int i = 1; i < 4; ++i)
  {
    xl = std::min(xl, v[i].x);
    xh = std::max(xh, v[i].x);
    yl = std::min(yl, v[i].y);
    yh = std::max(yh, v[i].y);
  }
  TileRect r;
  pixelSpan(xl, xh, width, r.x0, r.x1);
  pixelSpan(yl, yh, height, r.y0, r.y1);
  return r;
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
  struct FrameData;
  bool gather(const FrameData& fd, uint32_t id, ProjectedVertex v[4], float& cell) const;
  void projectVertices(FrameData& fd, int threads);
  void clipNearTetrahedra(FrameData& fd);
  void binTetrahedra(FrameData& fd, int threads);
  void extractRecords(const FrameData& fd, int tile, const TileRect& rect, const BlockOffset& block,
    Scratch& s) const;
  void compositeTile(const FrameData& fd, const TileRect& rect, const BlockOffset& block, Scratch& s,
    Image& image) const;
  void chooseLayout(FrameData& fd, const RenderOptions& options, int threads, RenderStats& stats) const;

  bool Parallel;
  std::unique_ptr<FrameData> Data;
  std::vector<Scratch> Scratches;
};

struct CpuBackend::FrameData
{
  const Mesh* mesh;
  ColorMapView cm;
  Frame frame;
  const View* view;
  RenderOptions options;
  int tileSize, tilesX, tilesY;
  std::vector<ProjectedVertex> projected;
  std::vector<uint8_t> inFront;       // vertex beyond the near plane (perspective)
  std::vector<ProjectedVertex> extra; // near-clipped pieces, 4 vertices each
  std::vector<float> extraScalar;
  std::vector<uint32_t> tileStart, tileTets;
  double bboxPixels = 0; // sum of the tetrahedra's bounding-box areas
  int blockSide = 1;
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

void CpuBackend::projectVertices(FrameData& fd, int threads)
{
  const Mesh& m = *fd.mesh;
  fd.projected.resize(m.numVertices);
  fd.inFront.resize(m.numVertices);
  const Frame& f = fd.frame;
#pragma omp parallel for num_threads(threads) schedule(static)
  for (int64_t i = 0; i < m.numVertices; ++i)
  {
    double e[3];
    toEye(f, m.vertices[i], e);
    const bool ok = projectEye(f, e, m.vertices[i].s, fd.projected[i]);
    fd.inFront[i] = static_cast<uint8_t>(ok && (!f.perspective || -e[2] > f.nearDepth));
  }
}

// Tetrahedra with a vertex at or behind the near plane: clip them (rare; only
// when the camera is inside or next to the mesh).
void CpuBackend::clipNearTetrahedra(FrameData& fd)
{
  fd.extra.clear();
  fd.extraScalar.clear();
  const Mesh& m = *fd.mesh;
  if (!fd.frame.perspective)
    return;
  for (int64_t t = 0; t < m.numTetrahedra; ++t)
  {
    const Tetrahedron& tet = m.tetrahedra[t];
    bool inRange = true, allFront = true;
    for (int i = 0; i < 4; ++i)
    {
      inRange = inRange && tet.v[i] >= 0 && tet.v[i] < m.numVertices;
      allFront = allFront && inRange && fd.inFront[tet.v[i]];
    }
    if (!inRange || allFront)
      continue;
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
    }
  }
}

// Bin every tetrahedron to the tiles its bounding box touches.
void CpuBackend::binTetrahedra(FrameData& fd, int threads)
{
  const int nTiles = fd.tilesX * fd.tilesY;
  const uint32_t total =
    static_cast<uint32_t>(fd.mesh->numTetrahedra + fd.extraScalar.size());
  std::vector<std::atomic<uint32_t>> count(nTiles + 1);
  for (auto& c : count)
    c.store(0, std::memory_order_relaxed);
  auto tiles = [&](uint32_t id, int& tx0, int& ty0, int& tx1, int& ty1, TileRect& r) {
    ProjectedVertex v[4];
    float cell;
    if (!gather(fd, id, v, cell))
      return false;
    r = pixelBounds(v, fd.frame.width, fd.frame.height);
    if (r.x1 < r.x0 || r.y1 < r.y0)
      return false;
    tx0 = r.x0 / fd.tileSize;
    tx1 = r.x1 / fd.tileSize;
    ty0 = r.y0 / fd.tileSize;
    ty1 = r.y1 / fd.tileSize;
    return true;
  };
  double area = 0;
#pragma omp parallel for num_threads(threads) schedule(static) reduction(+ : area)
  for (int64_t id = 0; id < static_cast<int64_t>(total); ++id)
  {
    int tx0, ty0, tx1, ty1;
    TileRect r;
    if (tiles(static_cast<uint32_t>(id), tx0, ty0, tx1, ty1, r))
    {
      area += (r.x1 - r.x0 + 1.0) * (r.y1 - r.y0 + 1.0);
      for (int ty = ty0; ty <= ty1; ++ty)
        for (int tx = tx0; tx <= tx1; ++tx)
          count[ty * fd.tilesX + tx].fetch_add(1, std::memory_order_relaxed);
    }
  }
  fd.bboxPixels = area;
  fd.tileStart.assign(nTiles + 1, 0);
  for (int i = 0; i < nTiles; ++i)
    fd.tileStart[i + 1] = fd.tileStart[i] + count[i].load(std::memory_order_relaxed);
  for (int i = 0; i < nTiles; ++i)
    count[i].store(fd.tileStart[i], std::memory_order_relaxed);
  fd.tileTets.resize(fd.tileStart[nTiles]);
#pragma omp parallel for num_threads(threads) schedule(static)
  for (int64_t id = 0; id < static_cast<int64_t>(total); ++id)
  {
    int tx0, ty0, tx1, ty1;
    TileRect r;
    if (tiles(static_cast<uint32_t>(id), tx0, ty0, tx1, ty1, r))
      for (int ty = ty0; ty <= ty1; ++ty)
        for (int tx = tx0; tx <= tx1; ++tx)
          fd.tileTets[count[ty * fd.tilesX + tx].fetch_add(1, std::memory_order_relaxed)] =
            static_cast<uint32_t>(id);
  }
  // The parallel fill leaves each list in any order; id order makes the
  // composite order (and so the image) the same on every run.
#pragma omp parallel for num_threads(threads) schedule(dynamic, 4)
  for (int t = 0; t < nTiles; ++t)
    std::sort(fd.tileTets.begin() + fd.tileStart[t], fd.tileTets.begin() + fd.tileStart[t + 1]);
}

// Extract the tile's intersection records: the pixels whose centres lie in a
// coverage face of each tetrahedron.
// First coordinate >= lo that is congruent to offset modulo side.
int firstInBlock(int lo, int offset, int side)
{
  return lo + ((offset - lo) % side + side) % side;
}

void CpuBackend::extractRecords(const FrameData& fd, int tile, const TileRect& rect,
  const BlockOffset& block, Scratch& s) const
{
  const int S = fd.blockSide;
  s.setups.clear();
  s.setupIds.clear();
  s.recPixel.clear();
  s.recTet.clear();
  const int tw = rect.x1 - rect.x0 + 1;
  for (uint32_t k = fd.tileStart[tile]; k < fd.tileStart[tile + 1]; ++k)
  {
    const uint32_t id = fd.tileTets[k];
    ProjectedVertex v[4];
    float cell;
    gather(fd, id, v, cell);
    TetSetup t;
    const bool constant = fd.mesh->cellScalars != nullptr;
    if (setupTetrahedron(v, fd.frame.perspective, constant, cell, t) != SetupOk)
    {
      // Count each degenerate tetrahedron once: in the tile of its first pixel.
      const TileRect r = pixelBounds(v, fd.frame.width, fd.frame.height);
      s.degenerate += (r.x0 >= rect.x0 && r.x0 <= rect.x1 && r.y0 >= rect.y0 && r.y0 <= rect.y1);
      continue;
    }
    const uint32_t local = static_cast<uint32_t>(s.setups.size());
    bool any = false;
    for (int f = 0; f < 4; ++f)
    {
      if (!(t.cover & (1u << f)))
        continue;
      int fv[3];
      faceVertices(f, fv);
      const ProjectedVertex& a = v[fv[0]];
      const ProjectedVertex& b = v[fv[1]];
      const ProjectedVertex& c = v[fv[2]];
      const TriangleTest tri = makeTriangleTest(a, b, c);
      int x0, x1, y0, y1;
      pixelSpan(std::min({a.x, b.x, c.x}), std::max({a.x, b.x, c.x}), fd.frame.width, x0, x1);
      pixelSpan(std::min({a.y, b.y, c.y}), std::max({a.y, b.y, c.y}), fd.frame.height, y0, y1);
      x0 = std::max(x0, rect.x0);
      x1 = std::min(x1, rect.x1);
      y0 = std::max(y0, rect.y0);
      y1 = std::min(y1, rect.y1);
      for (int y = firstInBlock(y0, block.y, S); y <= y1; y += S)
        for (int x = firstInBlock(x0, block.x, S); x <= x1; x += S)
          if (triangleContains(tri, x + 0.5, y + 0.5))
          {
            s.recPixel.push_back(static_cast<uint32_t>((y - rect.y0) * tw + (x - rect.x0)));
            s.recTet.push_back(local);
            any = true;
          }
    }
    if (any)
    {
      s.setups.push_back(t);
      s.setupIds.push_back(id);
    }
  }
  s.records += s.recPixel.size();
}

// Group records by pixel, then per pixel: effects, sort, composite.
void CpuBackend::compositeTile(const FrameData& fd, const TileRect& rect, const BlockOffset& block,
  Scratch& s, Image& image) const
{
  const int S = fd.blockSide;
  const int tw = rect.x1 - rect.x0 + 1, th = rect.y1 - rect.y0 + 1;
  const int np = tw * th;
  s.counts.assign(np + 1, 0);
  for (uint32_t p : s.recPixel)
    ++s.counts[p + 1];
  for (int i = 0; i < np; ++i)
    s.counts[i + 1] += s.counts[i];
  s.lists.resize(s.recPixel.size());
  {
    // counts[p] becomes the fill cursor of pixel p, then its end.
    for (size_t r = 0; r < s.recPixel.size(); ++r)
      s.lists[s.counts[s.recPixel[r]]++] = s.recTet[r];
  }
  const Frame& f = fd.frame;
  const bool exact = fd.options.integration == Integration::Exact;
  const int samples = std::max(1, fd.options.samplesPerCell);
  const float opaque = fd.options.terminationAlpha;
  uint32_t begin = 0;
  for (int p = 0; p < np; ++p)
  {
    const uint32_t end = s.counts[p];
    const int x = rect.x0 + p % tw, y = rect.y0 + p / tw;
    if ((x - block.x) % S != 0 || (y - block.y) % S != 0)
      continue; // another block's pixel (it has no records here)
    const size_t pix = static_cast<size_t>(y) * f.width + x;
    Rgba acc = {0.0f, 0.0f, 0.0f, 0.0f};
    if (end > begin)
    {
      const double px = x + 0.5, py = y + 0.5;
      const double farDepth =
        fd.view->maxDepth ? fd.view->maxDepth[pix] : std::numeric_limits<double>::infinity();
      s.segments.clear();
      s.keys.clear();
      for (uint32_t r = begin; r < end; ++r)
      {
        Segment seg = evaluateRecord(s.setups[s.lists[r]], f.perspective, px, py);
        if (clipSegment(seg, f.nearDepth, farDepth) > 0.0)
        {
          // lists[r] grows with r (records were grouped stably), and with
          // the tetrahedron id: the segment index breaks depth ties by id.
          s.keys.push_back(effectKey(seg.dIn, static_cast<uint32_t>(s.segments.size())));
          s.segments.push_back(seg);
        }
      }
      std::sort(s.keys.begin(), s.keys.end());
      const double scale = rayScale(f, px, py);
      for (const uint64_t key : s.keys)
      {
        const Segment& e = s.segments[static_cast<uint32_t>(key)];
        const double len = e.length * scale;
        if (exact)
          integrateExact(fd.cm, e.sIn, e.sOut, len, opaque, acc);
        else
          integrateSampled(fd.cm, e.sIn, e.sOut, len, samples, opaque, acc);
        ++s.composited;
        if (acc.a >= opaque)
          break;
      }
    }
    float* out = &image.rgba[4 * pix];
    out[0] = acc.r;
    out[1] = acc.g;
    out[2] = acc.b;
    out[3] = acc.a;
    begin = end;
  }
}

// Tile size and hash blocks from the memory budget: the fixed part (projected
// vertices, tile lists, the image) plus one tile's records, set-ups and
// effects per thread. Records per pixel are estimated from the tetrahedra's
// bounding boxes (half their area is covered on average).
void CpuBackend::chooseLayout(
  FrameData& fd, const RenderOptions& options, int threads, RenderStats& stats) const
{
  const uint64_t budget = options.memoryBudget ? options.memoryBudget : (uint64_t(1) << 30);
  const double pixels = static_cast<double>(fd.frame.width) * fd.frame.height;
  const double depth = std::max(1.0, 0.5 * fd.bboxPixels / pixels);
  const double fixed = fd.projected.size() * (sizeof(ProjectedVertex) + 1.0) +
    fd.tileTets.size() * 4.0 + fd.tileStart.size() * 4.0 + pixels * 16.0;
  const double perThread = (static_cast<double>(budget) - fixed) / threads;
  // Bytes a record costs while its tile is processed: the record, its list
  // entry, its effect and key, and a share of a set-up.
  const double perRecord = 8 + 4 + sizeof(Segment) + 8 + sizeof(TetSetup) / 8.0;
  int side = options.hashBlocks > 0 ? hashBlockSide(options.hashBlocks) : 1;
  int tile = std::max(8, options.tileSize);
  auto fits = [&] { return tile * tile * depth / (side * side) * perRecord + tile * tile * 4.0 <= perThread; };
  while (!fits() && (tile > 16 || (options.hashBlocks == 0 && side < 8)))
  {
    if (tile > 16)
      tile /= 2;
    else
      side *= 2;
  }
  stats.budgetExceeded = !fits();
  fd.blockSide = side;
  fd.scratchBudget = perThread > 0 ? static_cast<size_t>(perThread) : 0;
  if (tile != fd.tileSize)
  {
    // Re-bin with the smaller tiles.
    fd.tileSize = tile;
    fd.tilesX = (fd.frame.width + tile - 1) / tile;
    fd.tilesY = (fd.frame.height + tile - 1) / tile;
    fd.rebin = true;
  }
}

bool CpuBackend::render(const Mesh& mesh, const ColorMap& colorMap, const View& view,
  const RenderOptions& options, Image& image, RenderStats& stats, std::string& error)
{
  const auto t0 = Clock::now();
  stats = RenderStats();
  if (view.width <= 0 || view.height <= 0)
  {
    error = "empty view";
    return false;
  }
  image.width = view.width;
  image.height = view.height;
  image.rgba.assign(static_cast<size_t>(view.width) * view.height * 4, 0.0f);
  if (mesh.numTetrahedra == 0 || colorMap.nodes.empty())
    return true;
  if (mesh.numTetrahedra >= (int64_t(1) << 31))
  {
    error = "more than 2^31 tetrahedra";
    return false;
  }
  const int threads = threadCount(Parallel, options.numThreads);

  FrameData& fd = *(Data ? Data : (Data = std::make_unique<FrameData>()));
  fd.mesh = &mesh;
  fd.cm = {colorMap.nodes.data(), static_cast<int>(colorMap.nodes.size()),
    colorMap.clampBelow ? 1 : 0, colorMap.clampAbove ? 1 : 0};
  fd.frame = makeFrame(view);
  fd.view = &view;
  fd.options = options;
  fd.tileSize = std::max(8, options.tileSize);
  fd.tilesX = (view.width + fd.tileSize - 1) / fd.tileSize;
  fd.tilesY = (view.height + fd.tileSize - 1) / fd.tileSize;

  projectVertices(fd, threads);
  clipNearTetrahedra(fd);
  stats.projectSeconds = since(t0);
  const auto t1 = Clock::now();
  binTetrahedra(fd, threads);
  fd.rebin = false;
  chooseLayout(fd, options, threads, stats);
  if (fd.rebin)
    binTetrahedra(fd, threads);
  stats.binSeconds = since(t1);

  const auto t2 = Clock::now();
  if (static_cast<int>(Scratches.size()) < threads)
    Scratches.resize(threads);
  for (auto& sc : Scratches)
  {
    // Memory kept from an earlier, larger frame counts against this budget.
    if (sc.bytes() > fd.scratchBudget)
      sc = Scratch();
    sc.records = sc.composited = 0, sc.degenerate = 0;
  }
  const int nTiles = fd.tilesX * fd.tilesY;
  const int S = fd.blockSide;
  const std::vector<BlockOffset> order = hashBlockOrder(S);
  const int blocks = S * S;
  const int todo = options.blocksToRender < 0 ? blocks : std::max(1, std::min(blocks, options.blocksToRender));
  int done = 0;
  for (; done < todo; ++done)
  {
    const BlockOffset block = order[done];
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
    for (int tile = 0; tile < nTiles; ++tile)
    {
      Scratch& s = Scratches[threadId()];
      const int tx = tile % fd.tilesX, ty = tile / fd.tilesX;
      TileRect rect;
      rect.x0 = tx * fd.tileSize;
      rect.y0 = ty * fd.tileSize;
      rect.x1 = std::min(rect.x0 + fd.tileSize, view.width) - 1;
      rect.y1 = std::min(rect.y0 + fd.tileSize, view.height) - 1;
      extractRecords(fd, tile, rect, block, s);
      compositeTile(fd, rect, block, s, image);
    }
    if (options.onBlock && !options.onBlock(done + 1, blocks, image))
    {
      ++done;
      break;
    }
  }
  fillFromRenderedBlocks(image.rgba.data(), view.width, view.height, S, done);
  stats.tileSeconds = since(t2);
  stats.hashBlocks = blocks;
  stats.blocksRendered = done;

  size_t work = fd.projected.capacity() * sizeof(ProjectedVertex) + fd.inFront.capacity() +
    fd.tileTets.capacity() * 4 + fd.tileStart.capacity() * 4 + image.rgba.capacity() * 4;
  for (const auto& sc : Scratches)
  {
    stats.records += sc.records;
    stats.recordsComposited += sc.composited;
    stats.skippedTetrahedra += sc.degenerate;
    work += sc.bytes();
  }
  stats.peakWorkBytes = work;
  stats.seconds = since(t0);
  (void)error;
  return true;
}

std::unique_ptr<Backend> makeCpuBackend(bool parallel)
{
  return std::make_unique<CpuBackend>(parallel);
}

} // namespace cellproj
