// SPDX-License-Identifier: BSD-3-Clause
// The CUDA backend's tuning, in one place, as CUB keeps its policies: each a
// struct of compile-time values. The defaults are the fastest measured on
// the cards we test (the runs that chose them: bench/gpu/ARCHIVE.md). A
// tuning build picks other values for a policy here and nowhere else
// (scripts/device/prepare_variants.sh makes such builds):
//   -DCELLPROJ_COMPOSITE_WINDOW= _MIN_BLOCKS= _THREADS= _TILE=
//   -DCELLPROJ_PER_THREAD_RASTER  (the per-thread count and emit)
//   -DCELLPROJ_RASTER_MIN_BLOCKS=
//   -DCELLPROJ_ORDER_POWER=0  (emit in mean-depth order alone)
// Host code includes this too (the GPU pipeline's host stand-in).
#pragma once

#include <cstddef>
#include <cstdint>

namespace cellproj
{
namespace gpu
{

// The composite: Window records held back to restore each pixel's depth
// order (the fewest registers that order every pixel of the benchmark's
// frames without a re-sort); Threads a block (fewer warps wait at the
// block's end for its slowest pixel) and MinBlocks blocks of 256 threads
// that must fit a multiprocessor, which caps registers (it waits on
// gathers: warps in flight matter, but not at any price in registers); a
// warp takes a Tile x (32 / Tile) tile of pixels (0: 32 pixels of a row), so
// its lanes have more alike record counts and share more tetrahedra.
template <int Window, int MinBlocks, int Threads, int Tile>
struct CompositePolicyValues
{
  static constexpr int WindowSize = Window;
  static constexpr int MinBlocksPerSM = MinBlocks;
  static constexpr int ThreadsPerBlock = Threads;
  static constexpr int TileWidth = Tile;
};
#ifndef CELLPROJ_COMPOSITE_WINDOW
#define CELLPROJ_COMPOSITE_WINDOW 2
#endif
#ifndef CELLPROJ_COMPOSITE_MIN_BLOCKS
#define CELLPROJ_COMPOSITE_MIN_BLOCKS 3
#endif
#ifndef CELLPROJ_COMPOSITE_THREADS
#define CELLPROJ_COMPOSITE_THREADS 128
#endif
#ifndef CELLPROJ_COMPOSITE_TILE
#define CELLPROJ_COMPOSITE_TILE 8
#endif
using CompositePolicy = CompositePolicyValues<CELLPROJ_COMPOSITE_WINDOW,
  CELLPROJ_COMPOSITE_MIN_BLOCKS, CELLPROJ_COMPOSITE_THREADS, CELLPROJ_COMPOSITE_TILE>;

// The order the tetrahedra with records are emitted in, which the composite
// restores per pixel with its window: by the power distance from the eye to
// their circumspheres (PowerOrderItem), ties by mean vertex depth, or by the
// mean depth alone, chosen frame by frame (OrderChoice.h): the other is
// tried after a frame that re-sorted more than TryOtherAbove pixels (with
// both measured: more than Hysteresis times the other's latest, and
// TryOtherAbove). CELLPROJ_ORDER_POWER=0: the mean depth always.
#ifndef CELLPROJ_ORDER_POWER
#define CELLPROJ_ORDER_POWER 1
#endif
struct OrderPolicy
{
  static constexpr bool PowerDistance = CELLPROJ_ORDER_POWER != 0;
  static constexpr uint64_t TryOtherAbove = 16;
  static constexpr double Hysteresis = 2.0;
};

// Counting and emitting records: a warp walks a tetrahedron's face rows
// (WarpRaster.cuh), or, as the reference the warp kernels are timed
// against, one thread a tetrahedron (the functors the host stand-in also
// runs). MinBlocks: blocks of the warp kernels that must fit a
// multiprocessor, which caps their registers (7: 72; with 1 the compiler
// took so many that the emit was a third slower).
#ifndef CELLPROJ_RASTER_MIN_BLOCKS
#define CELLPROJ_RASTER_MIN_BLOCKS 7
#endif
struct RasterPolicy
{
#ifdef CELLPROJ_PER_THREAD_RASTER
  static constexpr bool WarpKernels = false;
#else
  static constexpr bool WarpKernels = true;
#endif
  static constexpr int MinBlocksPerSM = CELLPROJ_RASTER_MIN_BLOCKS;
};

// Uploads from the caller's host memory, which is pageable, of at least
// MinBytes go through Buffers pinned buffers of BufferBytes: the host's
// threads fill one (ParallelCopy.h) while another is being sent. Pageable
// memory goes through the driver's own staging a small piece at a time
// (6.3-7.3 GB/s for the streamed mesh on an H100 host, bench/gpu/RESULTS.md).
struct StagingPolicy
{
  static constexpr size_t MinBytes = size_t(8) << 20;
  static constexpr size_t BufferBytes = size_t(64) << 20;
  static constexpr int Buffers = 2;
};

} // namespace gpu
} // namespace cellproj
