// SPDX-License-Identifier: BSD-3-Clause
// A host stand-in for the CUDA backend's DeviceExec: the same interface,
// with loops for launches and std::stable_sort for the radix sort. The tests
// run FramePipeline on it, so the GPU orchestration (passes, hash blocks,
// keys, clipping) is checked against the CPU backend on machines without a
// GPU. New arrays are poisoned, so a read of memory nothing wrote shows up.
// Records are counted and emitted as the GPU's warp kernels do
// (WarpWork.cuh, 32 tetrahedra at a time), or with WarpRaster = false as the
// per-thread functors do.
#pragma once

#include "FramePipeline.cuh"
#include "WarpWork.cuh"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

namespace hostexec
{
using cellproj::gpu::Stage;
using cellproj::gpu::Tally;

class HostExec
{
public:
  template <class T>
  class Array
  {
  public:
    T* data() const { return Ptr.get(); }
    size_t capacity() const { return Cap; }

  private:
    friend class HostExec;
    std::unique_ptr<T[]> Ptr;
    size_t Cap = 0;
  };

  template <class T>
  void reserve(Array<T>& a, size_t n, double slack = 1.0, size_t maxN = SIZE_MAX)
  {
    if (n <= a.Cap)
      return;
    size_t m = static_cast<size_t>(static_cast<double>(n) * slack);
    m = std::max(n, std::min(m, maxN));
    release(a);
    a.Ptr.reset(new T[m]);
    std::memset(static_cast<void*>(a.Ptr.get()), 0xA5, m * sizeof(T));
    a.Cap = m;
    InUse += m * sizeof(T);
    Peak = std::max(Peak, InUse);
  }
  template <class T>
  void reserveExact(Array<T>& a, size_t n)
  {
    if (n != a.Cap)
      release(a);
    reserve(a, n);
  }
  template <class T>
  void release(Array<T>& a)
  {
    InUse -= a.Cap * sizeof(T);
    a.Ptr.reset();
    a.Cap = 0;
  }
  template <class T>
  size_t bytes(const Array<T>& a) const
  {
    return a.Cap * sizeof(T);
  }
  size_t bytesInUse() const { return InUse; }
  uint64_t defaultBudget() const { return uint64_t(1) << 30; }
  // A host stand-in has no card to fill: meshes stay resident unless a
  // test's RenderOptions::meshBudget says otherwise.
  uint64_t freeBytes() const { return uint64_t(1) << 40; }
  size_t peakBytes() const { return Peak; }
  size_t scratchBytes() const { return 0; }

  template <class F>
  void forEach(const F& f, uint64_t n, Tally* tally)
  {
    Tally t;
    for (uint64_t i = 0; i < n; ++i)
      f(static_cast<uint32_t>(i), t);
    if (tally)
    {
      tally->a += t.a;
      tally->b += t.b;
    }
  }
  // The warp kernels of WarpRaster.cuh, one warp after another: lane by
  // lane for the set-up, item by item for the walk. A tetrahedron's hits take
  // its slots in item order, as on the GPU.
  void forEach(const cellproj::gpu::CountItem& c, uint64_t n, Tally* tally)
  {
    if (!WarpRaster)
      return forEach<cellproj::gpu::CountItem>(c, n, tally);
    using namespace cellproj::gpu;
    for (uint64_t base = 0; base < n; base += 32)
    {
      PixelBox pbox[32];
      bool degenerate[32] = {};
      const uint32_t total =
        prepareWarp(c.f, c.m, c.r, c.constant, c.order, base, n, pbox, degenerate);
      for (int lane = 0; lane < 32; ++lane)
        Warp->cursor[lane] = 0;
      walk(c.r, total,
        [&](int owner, int, const cellproj::RowRun& run) { Warp->cursor[owner] += run.n; });
      for (int lane = 0; lane < 32 && base + lane < n; ++lane)
      {
        const uint32_t hits = Warp->cursor[lane];
        c.counts[base + lane] = hits;
        if (tally)
        {
          tally->a += hits;
          tally->b += (degenerate[lane] && c.countDegenerate) ? 1 : 0;
        }
        if (c.rowRecords && hits)
          c.rowRecords[(pbox[lane].y0 + pbox[lane].y1) / 2] += hits;
      }
    }
  }
  void forEach(const cellproj::gpu::EmitItem& e, uint64_t n, Tally* tally)
  {
    if (!WarpRaster)
      return forEach<cellproj::gpu::EmitItem>(e, n, tally);
    using namespace cellproj::gpu;
    for (uint64_t base = 0; base < n; base += 32)
    {
      PixelBox pbox[32];
      bool degenerate[32] = {};
      uint32_t begin[32] = {}, end[32] = {};
      for (int lane = 0; lane < 32 && base + lane < n; ++lane)
      {
        begin[lane] = e.base + e.offsets[base + lane];
        end[lane] = e.base + e.offsets[base + lane + 1];
      }
      const uint32_t total =
        prepareWarp(e.f, e.m, e.r, e.constant, e.order, base, n, pbox, degenerate, begin, end);
      for (int lane = 0; lane < 32; ++lane)
      {
        Warp->cursor[lane] = begin[lane];
        Warp->end[lane] = end[lane];
      }
      walk(e.r, total, [&](int owner, int ly, const cellproj::RowRun& run) {
        for (uint32_t i = 0; i < run.n; ++i)
        {
          const int lx = run.lx0 + static_cast<int>(i);
          const uint32_t slot = Warp->cursor[owner]++;
          if (slot < Warp->end[owner])
            emitRecord(
              cellproj::gpu::laneRecord(Warp->tet[owner], e.f.dm, e.r.x(lx) + 0.5, e.r.y(ly) + 0.5),
              Warp->tet[owner].id, e.f, e.maxDepth, e.r.x(lx), e.r.y(ly), e.r.index(lx, ly), slot,
              e.keys, e.values, e.segments, e.recordTets);
        }
      });
      for (int lane = 0; lane < 32; ++lane)
        for (uint32_t s = Warp->cursor[lane]; s < end[lane]; ++s)
          padRecord(s, e.keys, e.values);
    }
  }

  void exclusiveScan(uint32_t* data, size_t n)
  {
    uint32_t sum = 0;
    for (size_t i = 0; i < n; ++i)
    {
      const uint32_t v = data[i];
      data[i] = sum;
      sum += v;
    }
  }
  size_t sortTempBytes(uint64_t) { return 0; }
  // Like CUB's double buffer: the result lands in the other half.
  void sortPairs(uint32_t* keys[2], uint32_t* values[2], uint32_t n, int endBit, int& current)
  {
    const uint32_t mask = endBit >= 32 ? ~0u : (1u << endBit) - 1;
    std::vector<uint32_t> order(n);
    std::iota(order.begin(), order.end(), 0u);
    const uint32_t* k = keys[0];
    std::stable_sort(order.begin(), order.end(),
      [&](uint32_t a, uint32_t b) { return (k[a] & mask) < (k[b] & mask); });
    for (uint32_t i = 0; i < n; ++i)
    {
      keys[1][i] = keys[0][order[i]];
      values[1][i] = values[0][order[i]];
    }
    current = 1;
  }
  void zero(void* p, size_t bytes)
  {
    if (bytes)
      std::memset(p, 0, bytes);
  }
  void upload(void* dst, const void* src, size_t bytes)
  {
    if (bytes)
      std::memcpy(dst, src, bytes);
  }
  void download(void* dst, const void* src, size_t bytes)
  {
    if (bytes)
      std::memcpy(dst, src, bytes);
  }
  // DeviceExec sends these while the frame goes on. Here the destinations
  // are poisoned at once and filled only by awaitSend, so a frame that sends
  // into an array it still reads, or reads one before awaiting it, draws
  // the wrong image against Serial.
  void sendInBackground(const cellproj::gpu::Send* sends, int n)
  {
    awaitSend();
    Pending.assign(sends, sends + n);
    for (const auto& c : Pending)
      std::memset(c.dst, 0xA5, c.bytes);
  }
  void awaitSend()
  {
    for (const auto& c : Pending)
      upload(c.dst, c.src, c.bytes);
    Pending.clear();
  }
  void beginFrame() { Peak = InUse; }
  void begin(Stage) {}
  void end(Stage) {}
  void endFrame(cellproj::RenderStats&) {}
  void recover() { Pending.clear(); }

  bool WarpRaster = true;

private:
  // Lanes' set-up and work prefix; emit passes the lanes' slot ranges (a
  // lane with none does no work, as in emitKernel).
  uint32_t prepareWarp(const cellproj::Frame& f, const cellproj::gpu::MeshView& m,
    const cellproj::gpu::Region& r, int constant, const uint32_t* order, uint64_t base, uint64_t n,
    cellproj::gpu::PixelBox* pbox, bool* degenerate, const uint32_t* begin = nullptr,
    const uint32_t* end = nullptr)
  {
    if (!Warp)
      Warp.reset(new cellproj::gpu::RasterShared);
    std::memset(static_cast<void*>(Warp.get()), 0xA5, sizeof(*Warp));
    uint32_t total = 0;
    for (int lane = 0; lane < 32; ++lane)
    {
      const uint64_t id = base + lane;
      uint32_t work = 0;
      pbox[lane] = cellproj::gpu::PixelBox{0, -1, 0, -1};
      if (id < n && (!begin || end[lane] > begin[lane]))
        work = cellproj::gpu::prepareLane(f, m, r, constant,
          cellproj::gpu::tetAt(order, static_cast<uint32_t>(id)), Warp->tet[lane], pbox[lane],
          degenerate[lane]);
      Warp->start[lane] = total;
      total += work;
    }
    return total;
  }
  // Row by row, each run's pixels in order: the order the GPU's steps give.
  template <class F>
  void walk(const cellproj::gpu::Region& r, uint32_t total, F&& onRun)
  {
    for (uint32_t item = 0; item < total; ++item)
    {
      int owner, ly;
      const cellproj::RowRun run = cellproj::gpu::locateRow(*Warp, r, item, owner, ly);
      if (run.n)
        onRun(owner, ly, run);
    }
  }
  std::unique_ptr<cellproj::gpu::RasterShared> Warp;

  size_t InUse = 0, Peak = 0;
  std::vector<cellproj::gpu::Send> Pending;
};

// FramePipeline<HostExec> behind the Backend interface, so tests can run the
// same scenes through it as through the real CUDA backend.
class HostPipelineBackend final : public cellproj::Backend
{
public:
  HostPipelineBackend()
    : Pipeline(Exec)
  {
  }
  const char* name() const override { return "CUDA pipeline on the host"; }
  bool render(const cellproj::Mesh& mesh, const cellproj::ColorMap& colorMap,
    const cellproj::View& view, const cellproj::RenderOptions& options, cellproj::Image& image,
    cellproj::RenderStats& stats, std::string& error) override
  {
    stats = cellproj::RenderStats();
    bool ok = false;
    if (cellproj::answerTrivialFrame(mesh, colorMap, view, options, image, error, ok))
      return ok;
    try
    {
      Pipeline.render(mesh, colorMap, view, options, image, stats);
    }
    catch (const std::exception& e)
    {
      error = e.what();
      Pipeline.release();
      return false;
    }
    return true;
  }
  bool readFloatImage(std::vector<float>& rgba) override { return Pipeline.readFloatImage(rgba); }
  HostExec Exec;

private:
  cellproj::gpu::FramePipeline<HostExec> Pipeline;
};

// The backend a parameterized test names: "serial", "openmp", "host" (the
// CUDA pipeline on this host, warp raster on) or "cuda"; nullptr, with why,
// when this machine has none (no device).
inline std::unique_ptr<cellproj::Backend> testBackend(const std::string& name, std::string& why)
{
  if (name == "host")
  {
    auto host = std::make_unique<HostPipelineBackend>();
    host->Exec.WarpRaster = true;
    return host;
  }
  if (name == "cuda" && !cellproj::cudaDeviceAvailable(&why))
    return nullptr;
  const cellproj::BackendKind kind = name == "serial" ? cellproj::BackendKind::Serial
    : name == "openmp"                                ? cellproj::BackendKind::OpenMP
                                                      : cellproj::BackendKind::Cuda;
  return cellproj::createBackend(kind, why);
}

} // namespace hostexec
