// The GPU's record count and emit (CountItem, EmitItem), a warp at a time.
//
// One thread per tetrahedron loops over its whole pixel box: threads of a
// warp wait for the largest tetrahedron, and their stores scatter. Here each
// lane sets up one tetrahedron into shared memory and lists its work (the
// pixel boxes of its coverage faces, from faceBox); the warp then walks the
// concatenated work 32 pixels at a time, each lane testing one pixel of
// whichever tetrahedron owns it (the CPU's test, triangleContains). Hits of
// one tetrahedron in a step get consecutive slots (ballot, match), so
// stores coalesce. The set of records is the per-thread functors' exactly;
// only their order inside a tetrahedron differs, which the stable sort
// cannot see (one tetrahedron has one record per pixel).
#pragma once

#include "WarpWork.cuh"

#include <cub/cub.cuh>
#include <cuda/functional>

namespace cellproj
{
namespace gpu
{

constexpr int RasterWarps = 4; // warps per block

// Sum (a, b) and max over the block into tally, one atomic per field.
__device__ inline void reduceTally(const Tally& t, Tally* tally)
{
  using Reduce = cub::BlockReduce<unsigned long long, RasterWarps * 32>;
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
};

// The warp's walk over its lanes' work. Emit: write each hit's record;
// count: tally hits per tetrahedron (sh.cursor).
template <bool Emit>
__device__ inline void walkWork(const Frame& f, const Region& r, uint32_t total, RasterShared& sh,
  const EmitTarget& out)
{
  const unsigned lane = threadIdx.x & 31u;
  for (uint32_t base = 0; base < total; base += 32)
  {
    const uint32_t item = base + lane;
    bool hit = false;
    int owner = 0, x = 0, y = 0;
    uint32_t pixel = 0;
    if (item < total)
      hit = locateItem(sh, r, item, owner, x, y, pixel);
    const unsigned hits = __ballot_sync(0xffffffffu, hit);
    if (hit)
    {
      const unsigned peers = __match_any_sync(hits, owner);
      const uint32_t c = sh.cursor[owner];
      __syncwarp(hits);
      if (static_cast<int>(lane) == __ffs(peers) - 1)
        sh.cursor[owner] = c + static_cast<uint32_t>(__popc(peers));
      if constexpr (Emit)
      {
        const uint32_t slot = c + static_cast<uint32_t>(__popc(peers & ((1u << lane) - 1u)));
        if (slot < sh.end[owner])
          emitRecord(sh.tet[owner].t, f.perspective, f.width, f.nearDepth, out.maxDepth, x, y, pixel,
            slot, out.keys, out.values, out.segments);
      }
    }
    __syncwarp();
  }
}

// Where each lane's work starts in the warp's concatenated list (an
// exclusive scan over the lanes, into sh.start); returns the warp's total.
__device__ inline uint32_t listWork(uint32_t work, unsigned lane, RasterShared& sh)
{
  uint32_t incl = work;
  for (int o = 1; o < 32; o <<= 1)
  {
    const uint32_t v = __shfl_up_sync(0xffffffffu, incl, o);
    if (static_cast<int>(lane) >= o)
      incl += v;
  }
  sh.start[lane] = incl - work;
  return __shfl_sync(0xffffffffu, incl, 31);
}

__global__ void __launch_bounds__(RasterWarps * 32) countKernel(const CountItem c, uint32_t n, Tally* tally)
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
  walkWork<false>(c.f, c.r, total, sh, EmitTarget{});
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
    reduceTally(t, tally);
}

__global__ void __launch_bounds__(RasterWarps * 32) emitKernel(const EmitItem e, uint32_t n)
{
  __shared__ RasterShared shared[RasterWarps];
  const unsigned lane = threadIdx.x & 31u, warp = threadIdx.x >> 5;
  RasterShared& sh = shared[warp];
  const uint32_t id = (blockIdx.x * RasterWarps + warp) * 32u + lane; // position in e.order
  uint32_t begin = 0, end = 0, work = 0;
  if (id < n)
  {
    begin = e.offsets[id];
    end = e.offsets[id + 1];
    PixelBox pbox;
    bool degenerate = false;
    if (end > begin)
      work = prepareLane(e.f, e.m, e.r, e.constant, tetAt(e.order, id), sh.tet[lane], pbox, degenerate);
  }
  const uint32_t total = listWork(work, lane, sh);
  sh.cursor[lane] = begin;
  sh.end[lane] = end;
  __syncwarp();
  walkWork<true>(e.f, e.r, total, sh, EmitTarget{e.maxDepth, e.keys, e.values, e.segments});
  for (uint32_t s = sh.cursor[lane]; s < end; ++s)
    padRecord(s, e.keys, e.values);
}

} // namespace gpu
} // namespace cellproj
