// SPDX-License-Identifier: BSD-3-Clause
// The GPU's record count and emit (CountItem, EmitItem), a warp at a time.
//
// One thread per tetrahedron loops over its whole pixel box: threads of a
// warp wait for the largest tetrahedron, and their stores scatter. Here each
// lane sets up one tetrahedron into shared memory and lists its work (the
// rows of its coverage faces, from faceBox); the warp then walks the
// concatenated rows 32 at a time, each lane finding the run of one row that
// its face covers (coverRow, the CPU's), and the emit spreads the runs'
// pixels over the lanes. The records, and their order inside a
// tetrahedron, are the per-thread functors' exactly.
#pragma once

#include "WarpWork.cuh"

#include <cub/cub.cuh>

namespace cellproj
{
namespace gpu
{

constexpr int RasterWarps = 4; // warps per block

// Sum (a, b) over a block of Threads into tally, one atomic per field.
template <int Threads>
__device__ inline void reduceTally(const Tally& t, Tally* tally)
{
  using Reduce = cub::BlockReduce<unsigned long long, Threads>;
  __shared__ typename Reduce::TempStorage scratch;
  const unsigned long long a = Reduce(scratch).Sum(t.a);
  __syncthreads();
  const unsigned long long b = Reduce(scratch).Sum(t.b);
  if (threadIdx.x == 0)
  {
    if (a)
      atomicAdd(&tally->a, a);
    if (b)
      atomicAdd(&tally->b, b);
  }
}

// Where emitted records go (a few registers, not the whole EmitItem).
struct EmitTarget
{
  const float* maxDepth;
  uint32_t* keys;
  uint32_t* values;
  Seg4* segments;
  uint32_t* recordTets;
};

// An exclusive scan of v over the warp's lanes; total: the sum.
__device__ inline uint32_t laneScan(uint32_t v, unsigned lane, uint32_t& total)
{
  uint32_t incl = v;
  for (int o = 1; o < 32; o <<= 1)
  {
    const uint32_t u = __shfl_up_sync(0xffffffffu, incl, o);
    if (static_cast<int>(lane) >= o)
      incl += u;
  }
  total = __shfl_sync(0xffffffffu, incl, 31);
  return incl - v;
}

// Each lane holds a range [start, start + n) of a list the warp walks 32
// items at a time, the ranges ascending in lane order; an item belongs to
// the last range with items that starts at or before it (lastStartingBy's
// answer, without its search, which was the emit's most executed code:
// nearly a tenth of its instructions). rankRanges lists the lanes with items
// in lane order; rangeOf then gives, for item base + lane, the lane whose
// range holds it: the ranges starting in [base, base + 32) as bits (one
// warp reduction), those up to the item counted, plus the ranges that
// started before base (`before`, which it advances). All 32 lanes call both.
__device__ inline void rankRanges(uint32_t n, unsigned lane, uint32_t* lanes)
{
  const unsigned has = __ballot_sync(0xffffffffu, n > 0);
  if (n > 0)
    lanes[__popc(has & ((1u << lane) - 1u))] = lane;
  __syncwarp();
}

// The OR of v over the warp's lanes (one instruction from sm_80 on).
__device__ inline unsigned warpOr(unsigned v)
{
#if defined(__CUDA_ARCH__) && __CUDA_ARCH__ >= 800
  return __reduce_or_sync(0xffffffffu, v);
#else
  for (int o = 16; o > 0; o >>= 1)
    v |= __shfl_xor_sync(0xffffffffu, v, o);
  return v;
#endif
}

__device__ inline int rangeOf(
  uint32_t start, uint32_t n, uint32_t base, unsigned lane, const uint32_t* lanes, uint32_t& before)
{
  const bool here = n > 0 && start >= base && start - base < 32u;
  const unsigned starts = warpOr(here ? 1u << (start - base) : 0u);
  const int k = static_cast<int>(before + __popc(starts & ((2u << lane) - 1u))) - 1;
  before += static_cast<uint32_t>(__popc(starts));
  return k >= 0 ? static_cast<int>(lanes[k]) : 0;
}

// The warp's walk over its lanes' work (each lane's `work` rows from
// sh.start[lane]), 32 face rows at a time, each lane finding one row's run
// (ownedRow). Count: add the runs to their tetrahedra (sh.cursor). Emit:
// spread the step's runs over the lanes, 32 pixels at a time; pixels of
// one tetrahedron in a step get consecutive slots (ballot, match), so
// stores coalesce, in the order coverPixels visits them.
template <bool Emit>
__device__ inline void walkWork(const Frame& f, const Region& r, uint32_t total, uint32_t work,
  RasterShared& sh, const EmitTarget& out)
{
  const unsigned lane = threadIdx.x & 31u;
  const uint32_t workStart = sh.start[lane];
  uint32_t rowsBefore = 0;
  for (uint32_t base = 0; base < total; base += 32)
  {
    const uint32_t item = base + lane;
    RowRun run = {0, 0u};
    int ly = 0;
    const int owner = rangeOf(workStart, work, base, lane, sh.workLanes, rowsBefore);
    if (item < total)
      run = ownedRow(sh, r, item, owner, ly);
    if constexpr (!Emit)
    {
      if (run.n)
        atomicAdd(&sh.cursor[owner], run.n);
      continue;
    }
    else
    {
      uint32_t pixels = 0;
      const uint32_t runStart = laneScan(run.n, lane, pixels);
      rankRanges(run.n, lane, sh.runLanes);
      uint32_t runsBefore = 0;
      for (uint32_t pb = 0; pb < pixels; pb += 32)
      {
        const uint32_t p = pb + lane;
        const bool active = p < pixels;
        // The run holding pixel p, from the lane that found it.
        const int j = rangeOf(runStart, run.n, pb, lane, sh.runLanes, runsBefore);
        const uint32_t jStart = __shfl_sync(0xffffffffu, runStart, j);
        const int lx = __shfl_sync(0xffffffffu, run.lx0, j) + static_cast<int>(p - jStart);
        const int jly = __shfl_sync(0xffffffffu, ly, j);
        const int o = __shfl_sync(0xffffffffu, owner, j);
        const int x = r.x(lx), y = r.y(jly);
        const uint32_t pixel = r.index(lx, jly);
        const unsigned live = __ballot_sync(0xffffffffu, active);
        if (active)
        {
          const unsigned peers = __match_any_sync(live, o);
          const uint32_t c = sh.cursor[o];
          __syncwarp(live);
          if (static_cast<int>(lane) == __ffs(peers) - 1)
            sh.cursor[o] = c + static_cast<uint32_t>(__popc(peers));
          const uint32_t slot = c + static_cast<uint32_t>(__popc(peers & ((1u << lane) - 1u)));
          if (slot < sh.end[o])
            emitRecord(laneRecord(sh.tet[o], f.dm, x + 0.5, y + 0.5), sh.tet[o].id, f, out.maxDepth,
              x, y, pixel, slot, out.keys, out.values, out.segments, out.recordTets);
        }
        __syncwarp();
      }
    }
  }
  __syncwarp();
}

// Where each lane's work starts in the warp's concatenated list (an
// exclusive scan over the lanes, into sh.start) and which lanes have any;
// returns the warp's total.
__device__ inline uint32_t listWork(uint32_t work, unsigned lane, RasterShared& sh)
{
  uint32_t total = 0;
  sh.start[lane] = laneScan(work, lane, total);
  rankRanges(work, lane, sh.workLanes);
  return total;
}

__global__ void __launch_bounds__(RasterWarps * 32, RasterPolicy::MinBlocksPerSM)
  countKernel(const CountItem c, uint32_t n, Tally* tally)
{
  __shared__ RasterShared shared[RasterWarps];
  const unsigned lane = threadIdx.x & 31u, warp = threadIdx.x >> 5;
  RasterShared& sh = shared[warp];
  const uint32_t id = (blockIdx.x * RasterWarps + warp) * 32u + lane; // position in c.order
  PixelBox pbox = {0, -1, 0, -1};
  bool degenerate = false;
  const uint32_t work = id < n
    ? prepareLane(c.f, c.m, c.r, c.constant, tetAt(c.order, id), sh.tet[lane], pbox, degenerate)
    : 0;
  const uint32_t total = listWork(work, lane, sh);
  sh.cursor[lane] = 0;
  __syncwarp();
  walkWork<false>(c.f, c.r, total, work, sh, EmitTarget{});
  Tally t;
  if (id < n)
  {
    const uint32_t hitsHere = sh.cursor[lane];
    c.counts[id] = hitsHere;
    t.a = hitsHere;
    t.b = (degenerate && c.countDegenerate) ? 1 : 0;
    if (c.rowRecords && hitsHere)
      atomicAdd(&c.rowRecords[(pbox.y0 + pbox.y1) / 2], static_cast<unsigned long long>(hitsHere));
  }
  if (tally)
    reduceTally<RasterWarps * 32>(t, tally);
}

__global__ void __launch_bounds__(RasterWarps * 32, RasterPolicy::MinBlocksPerSM)
  emitKernel(const EmitItem e, uint32_t n)
{
  __shared__ RasterShared shared[RasterWarps];
  const unsigned lane = threadIdx.x & 31u, warp = threadIdx.x >> 5;
  RasterShared& sh = shared[warp];
  const uint32_t id = (blockIdx.x * RasterWarps + warp) * 32u + lane; // position in e.order
  uint32_t begin = 0, end = 0, work = 0;
  if (id < n)
  {
    begin = e.base + e.offsets[id];
    end = e.base + e.offsets[id + 1];
    PixelBox pbox;
    bool degenerate = false;
    if (end > begin)
      work =
        prepareLane(e.f, e.m, e.r, e.constant, tetAt(e.order, id), sh.tet[lane], pbox, degenerate);
  }
  const uint32_t total = listWork(work, lane, sh);
  sh.cursor[lane] = begin;
  sh.end[lane] = end;
  __syncwarp();
  walkWork<true>(
    e.f, e.r, total, work, sh, EmitTarget{e.maxDepth, e.keys, e.values, e.segments, e.recordTets});
  for (uint32_t s = sh.cursor[lane]; s < end; ++s)
    padRecord(s, e.keys, e.values);
}

} // namespace gpu
} // namespace cellproj
