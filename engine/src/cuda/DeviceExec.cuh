// SPDX-License-Identifier: BSD-3-Clause
// The executor FramePipeline runs on in the CUDA backend: device arrays with
// byte accounting, one generic kernel per item functor (with per-block
// reduction of its tally), CUB scan and radix sort, copies on the kernels'
// stream or, sent beside them, on a stream of their own, and cudaEvent
// timers per stage. Every CUDA error becomes a CudaError.
#pragma once

#include "FramePipeline.cuh"
#include "WarpRaster.cuh"

#include "ParallelCopy.h"
#include "cellproj/Plan.h"

#include <cub/cub.cuh>
#include <cuda_runtime.h>

#include <algorithm>
#include <cstdint>
#include <future>
#include <stdexcept>
#include <string>
#include <vector>

namespace cellproj
{
namespace gpu
{

class CudaError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

inline void check(cudaError_t e, const char* what)
{
  if (e == cudaSuccess)
    return;
  (void)cudaGetLastError(); // clear it if it is not sticky
  throw CudaError(
    std::string(what) + ": " + cudaGetErrorName(e) + " (" + cudaGetErrorString(e) + ")");
}

constexpr int ThreadsPerBlock = 256;

// What DeviceExec::probe launches: one item that counts itself.
struct ProbeItem
{
  CP_HD void operator()(uint32_t, Tally& t) const { t.a += 1; }
};

// Blocks per multiprocessor a generic kernel must fit (caps its registers):
// the per-thread emit (only built with CELLPROJ_PER_THREAD_RASTER, the
// reference the warp kernels are timed against) would take 152 registers.
template <class F>
struct MinBlocks
{
  static constexpr int value = 1;
};
// Threads per block of a generic kernel.
template <class F>
struct BlockThreads
{
  static constexpr int value = ThreadsPerBlock;
};
template <>
struct MinBlocks<EmitItem>
{
  static constexpr int value = 2;
};
template <CompositeKind K>
struct MinBlocks<CompositeItem<K>>
{
  static constexpr int value =
    CompositePolicy::MinBlocksPerSM * ThreadsPerBlock / CompositePolicy::ThreadsPerBlock;
};
template <CompositeKind K>
struct BlockThreads<CompositeItem<K>>
{
  static constexpr int value = CompositePolicy::ThreadsPerBlock;
};

template <class F>
__global__ void __launch_bounds__(BlockThreads<F>::value, MinBlocks<F>::value)
  forEachKernel(const F f, uint32_t n, Tally* tally)
{
  constexpr int Threads = BlockThreads<F>::value;
  const uint32_t i = blockIdx.x * Threads + threadIdx.x;
  Tally t;
  if (i < n)
    f(i, t);
  if (tally)
    reduceTally<Threads>(t, tally);
}

class DeviceExec
{
public:
  template <class T>
  class Array
  {
  public:
    T* data() const { return Ptr; }
    size_t capacity() const { return Cap; }

  private:
    friend class DeviceExec;
    T* Ptr = nullptr;
    size_t Cap = 0;
  };

  explicit DeviceExec(int device = 0) { open(device); }

  ~DeviceExec() { close(); }

  int device() const { return Device; }

  // Makes this executor's device current on the calling thread (CUDA's
  // current device is per thread, and callers may render from several).
  void makeCurrent() { check(cudaSetDevice(Device), "cudaSetDevice"); }

  // Moves to another device. The caller has released its arrays (they
  // belong to the old one).
  void moveTo(int device)
  {
    if (device == Device)
      return;
    close();
    open(device);
    DefaultBudget = 0;
  }

  DeviceExec(const DeviceExec&) = delete;
  DeviceExec& operator=(const DeviceExec&) = delete;

  // A launch and a sync, so a device this build has no code for fails here
  // (makeCudaBackend) rather than in the first frame.
  void probe()
  {
    Array<Tally> t;
    reserve(t, 1);
    zero(t.data(), sizeof(Tally));
    forEach(ProbeItem{}, 1, t.data());
    Tally h;
    download(&h, t.data(), sizeof(Tally));
    release(t);
    if (h.a != 1)
      throw CudaError("probe kernel did not run");
  }

  // Grows (never shrinks) to at least n elements; contents are not kept.
  template <class T>
  void reserve(Array<T>& a, size_t n, double slack = 1.0, size_t maxN = SIZE_MAX)
  {
    if (n <= a.Cap)
      return;
    size_t m = static_cast<size_t>(static_cast<double>(n) * slack);
    m = std::max(n, std::min(m, maxN));
    release(a);
    void* p = nullptr;
    const size_t bytes = m * sizeof(T);
    const cudaError_t e = cudaMalloc(&p, bytes);
    if (e != cudaSuccess)
      check(e,
        ("cudaMalloc of " + std::to_string(bytes) + " bytes (" + std::to_string(InUse) +
          " already held)")
          .c_str());
    a.Ptr = static_cast<T*>(p);
    a.Cap = m;
    InUse += bytes;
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
    if (a.Ptr)
    {
      cudaFree(a.Ptr);
      InUse -= a.Cap * sizeof(T);
    }
    a.Ptr = nullptr;
    a.Cap = 0;
  }

  template <class T>
  size_t bytes(const Array<T>& a) const
  {
    return a.Cap * sizeof(T);
  }
  size_t bytesInUse() const { return InUse; }
  // MemoryBudget 0: a quarter of the card (half of what is free, if less),
  // at least 1 GiB. A fixed 1 GiB cut a 1.3M-tetrahedron frame at 1024² into
  // passes on an 80 GB card, each counting every tetrahedron again.
  uint64_t defaultBudget()
  {
    if (!DefaultBudget)
    {
      size_t free = 0, total = 0;
      check(cudaMemGetInfo(&free, &total), "cudaMemGetInfo");
      DefaultBudget = cudaDefaultBudget(free, total);
    }
    return DefaultBudget;
  }
  // What the card has free now (the mesh budget's default is planned from it).
  uint64_t freeBytes()
  {
    size_t free = 0, total = 0;
    check(cudaMemGetInfo(&free, &total), "cudaMemGetInfo");
    return free;
  }
  size_t peakBytes() const { return Peak; }
  size_t scratchBytes() const { return bytes(Temp); }

  // One thread an item.
  template <class F>
  void forEach(const F& f, uint64_t n, Tally* tally)
  {
    forEachThread(f, n, tally);
  }
  template <class F>
  void forEachThread(const F& f, uint64_t n, Tally* tally)
  {
    if (n == 0)
      return;
    if (n > 0xffffffffull)
      throw CudaError("launch over more than 2^32 items");
    constexpr int Threads = BlockThreads<F>::value;
    const unsigned blocks = static_cast<unsigned>((n + Threads - 1) / Threads);
    forEachKernel<F><<<blocks, Threads, 0, Stream>>>(f, static_cast<uint32_t>(n), tally);
    check(cudaGetLastError(), "kernel launch");
  }

  // Records are counted and emitted a warp at a time (WarpRaster.cuh),
  // unless RasterPolicy asks for the per-thread functors.
  void forEach(const CountItem& c, uint64_t n, Tally* tally)
  {
    if (!RasterPolicy::WarpKernels)
      return forEachThread(c, n, tally);
    if (n == 0)
      return;
    const unsigned blocks = static_cast<unsigned>((n + RasterWarps * 32 - 1) / (RasterWarps * 32));
    countKernel<<<blocks, RasterWarps * 32, 0, Stream>>>(c, static_cast<uint32_t>(n), tally);
    check(cudaGetLastError(), "count kernel launch");
  }
  void forEach(const EmitItem& e, uint64_t n, Tally* tally)
  {
    if (!RasterPolicy::WarpKernels)
      return forEachThread(e, n, tally);
    if (n == 0)
      return;
    const unsigned blocks = static_cast<unsigned>((n + RasterWarps * 32 - 1) / (RasterWarps * 32));
    emitKernel<<<blocks, RasterWarps * 32, 0, Stream>>>(e, static_cast<uint32_t>(n));
    check(cudaGetLastError(), "emit kernel launch");
  }

  void exclusiveScan(uint32_t* data, size_t n)
  {
    size_t need = 0;
    check(cub::DeviceScan::ExclusiveSum(nullptr, need, data, data, static_cast<int64_t>(n), Stream),
      "cub::DeviceScan::ExclusiveSum");
    reserve(Temp, need);
    check(
      cub::DeviceScan::ExclusiveSum(Temp.data(), need, data, data, static_cast<int64_t>(n), Stream),
      "cub::DeviceScan::ExclusiveSum");
  }

  size_t sortTempBytes(uint64_t n)
  {
    cub::DoubleBuffer<uint32_t> k(nullptr, nullptr);
    cub::DoubleBuffer<uint32_t> v(nullptr, nullptr);
    size_t need = 0;
    check(
      cub::DeviceRadixSort::SortPairs(nullptr, need, k, v, static_cast<uint32_t>(n), 0, 32, Stream),
      "cub::DeviceRadixSort::SortPairs");
    return need;
  }

  // Stable sort on key bits [0, endBit); the result ends in keys[current].
  void sortPairs(uint32_t* keys[2], uint32_t* values[2], uint32_t n, int endBit, int& current)
  {
    cub::DoubleBuffer<uint32_t> k(keys[0], keys[1]);
    cub::DoubleBuffer<uint32_t> v(values[0], values[1]);
    size_t need = 0;
    check(cub::DeviceRadixSort::SortPairs(nullptr, need, k, v, n, 0, endBit, Stream),
      "cub::DeviceRadixSort::SortPairs");
    reserve(Temp, need);
    check(cub::DeviceRadixSort::SortPairs(Temp.data(), need, k, v, n, 0, endBit, Stream),
      "cub::DeviceRadixSort::SortPairs");
    keys[0] = k.Current();
    values[0] = v.Current();
    current = 0;
  }

  void zero(void* p, size_t bytes)
  {
    if (bytes)
      check(cudaMemsetAsync(p, 0, bytes, Stream), "cudaMemsetAsync");
  }
  // Host to device; src may change as soon as this returns. Large copies
  // go through the pinned buffers (StagingPolicy), each filled while the
  // one before is being sent, and not waited for here: the stream orders
  // them before what follows.
  void upload(void* dst, const void* src, size_t bytes)
  {
    if (bytes >= StagingPolicy::MinBytes)
      awaitSend(); // the pinned buffers are one sender's at a time
    copyIn(dst, src, bytes, Stream);
  }
  // Host to device on a stream of their own, from a host thread of its own
  // (which fills the pinned buffers), so that the kernels queued meanwhile
  // run beside the copies: a streamed mesh's next chunk (StreamedMesh.cuh).
  // The copies wait for the work queued before this call, which may still
  // read their destinations; awaitSend makes the work queued after it wait
  // for them. One send at a time; the sources must stay until awaitSend.
  void sendInBackground(const Send* sends, int n)
  {
    awaitSend();
    check(cudaEventRecord(SendAfter, Stream), "cudaEventRecord");
    if (NextSendTimer == static_cast<int>(SendTimers.size()))
    {
      Timer t;
      check(cudaEventCreate(&t.from), "cudaEventCreate");
      check(cudaEventCreate(&t.to), "cudaEventCreate");
      SendTimers.push_back(t);
    }
    const Timer t = SendTimers[NextSendTimer++];
    SendDone = t.to;
    Sending = std::async(std::launch::async, [this, t, list = std::vector<Send>(sends, sends + n)] {
      check(cudaSetDevice(Device), "cudaSetDevice");
      check(cudaStreamWaitEvent(CopyStream, SendAfter, 0), "cudaStreamWaitEvent");
      check(cudaEventRecord(t.from, CopyStream), "cudaEventRecord");
      for (const Send& c : list)
        copyIn(c.dst, c.src, c.bytes, CopyStream);
      check(cudaEventRecord(t.to, CopyStream), "cudaEventRecord");
    });
  }
  // Rethrows the sender's error.
  void awaitSend()
  {
    if (!Sending.valid())
      return;
    std::future<void> f = std::move(Sending);
    f.get();
    check(cudaStreamWaitEvent(Stream, SendDone, 0), "cudaStreamWaitEvent");
  }
  // Synchronous: kernel errors of the frame so far surface here. While a
  // send's thread fills the pinned buffers on every core, this thread
  // sleeps rather than spins until the copy is done (a spinning thread cost
  // the send a quarter of its rate).
  void download(void* dst, const void* src, size_t bytes)
  {
    if (bytes)
      check(cudaMemcpyAsync(dst, src, bytes, cudaMemcpyDeviceToHost, Stream), "download");
    if (!Sending.valid())
    {
      check(cudaStreamSynchronize(Stream), "frame");
      return;
    }
    check(cudaEventRecord(Drained, Stream), "cudaEventRecord");
    check(cudaEventSynchronize(Drained), "frame");
  }

  void beginFrame()
  {
    Marks.clear();
    NextEvent = 0;
    NextSendTimer = 0;
    Peak = InUse;
  }
  // A stage's time runs from its begin to its end (end names it).
  void begin(Stage) { OpenEvent = record(); }
  void end(Stage s) { Marks.push_back({s, OpenEvent, record()}); }
  void endFrame(RenderStats& stats)
  {
    check(cudaStreamSynchronize(Stream), "frame");
    check(cudaStreamSynchronize(CopyStream), "frame's sends");
    for (int i = 0; i < NextSendTimer; ++i)
    {
      float ms = 0.0f;
      check(
        cudaEventElapsedTime(&ms, SendTimers[i].from, SendTimers[i].to), "cudaEventElapsedTime");
      stats.sendSeconds += 1e-3 * ms;
    }
    for (const Mark& m : Marks)
    {
      float ms = 0.0f;
      check(cudaEventElapsedTime(&ms, Events[m.from], Events[m.to]), "cudaEventElapsedTime");
      const double s = 1e-3 * ms;
      switch (m.stage)
      {
        case Stage::Transfer:
          stats.transferSeconds += s;
          break;
        case Stage::Project:
          stats.projectSeconds += s;
          break;
        case Stage::Extract:
          stats.extractSeconds += s;
          break;
        case Stage::Effect:
          stats.effectSeconds += s;
          break;
        case Stage::Sort:
          stats.sortSeconds += s;
          break;
        case Stage::Composite:
          stats.compositeSeconds += s;
          break;
      }
    }
  }
  // After a failed frame: let the streams drain and drop a non-sticky error.
  void recover()
  {
    drainSend();
    cudaStreamSynchronize(Stream);
    (void)cudaGetLastError();
  }

private:
  // Through the pinned buffers when large (StagingPolicy), each filled while
  // the one before is being sent, and not waited for here: the stream
  // orders them before what follows on it.
  void copyIn(void* dst, const void* src, size_t bytes, cudaStream_t stream)
  {
    if (!bytes)
      return;
    if (bytes < StagingPolicy::MinBytes || !stagingReady())
    {
      check(cudaMemcpyAsync(dst, src, bytes, cudaMemcpyHostToDevice, stream), "upload");
      return;
    }
    auto* d = static_cast<unsigned char*>(dst);
    const auto* s = static_cast<const unsigned char*>(src);
    for (size_t at = 0; at < bytes; at += StagingPolicy::BufferBytes)
    {
      const size_t n = std::min(StagingPolicy::BufferBytes, bytes - at);
      StagingBuffer& b = Staging[NextStaging];
      NextStaging = (NextStaging + 1) % StagingPolicy::Buffers;
      check(cudaEventSynchronize(b.sent), "staging buffer"); // its last copy has left
      parallelCopy(b.host, s + at, n);
      check(cudaMemcpyAsync(d + at, b.host, n, cudaMemcpyHostToDevice, stream), "upload");
      check(cudaEventRecord(b.sent, stream), "cudaEventRecord");
    }
  }
  // A send that failed or that nobody awaits (a frame thrown out): waited
  // for, its error dropped.
  void drainSend()
  {
    if (Sending.valid())
    {
      try
      {
        Sending.get();
      }
      catch (const std::exception&)
      {
      }
    }
    if (CopyStream)
      cudaStreamSynchronize(CopyStream);
  }
  void open(int device)
  {
    Device = device;
    check(cudaSetDevice(device), "cudaSetDevice");
    check(cudaStreamCreateWithFlags(&Stream, cudaStreamNonBlocking), "cudaStreamCreate");
    check(cudaStreamCreateWithFlags(&CopyStream, cudaStreamNonBlocking), "cudaStreamCreate");
    check(cudaEventCreateWithFlags(&SendAfter, cudaEventDisableTiming), "cudaEventCreate");
    check(cudaEventCreateWithFlags(&Drained, cudaEventDisableTiming | cudaEventBlockingSync),
      "cudaEventCreate");
  }
  // The pinned buffers, made at the first large upload. False (pageable
  // copies then) where the host will not pin that much.
  bool stagingReady()
  {
    if (StagingFailed)
      return false;
    for (StagingBuffer& b : Staging)
    {
      if (b.host)
        continue;
      if (cudaMallocHost(&b.host, StagingPolicy::BufferBytes) != cudaSuccess ||
        cudaEventCreateWithFlags(&b.sent, cudaEventDisableTiming) != cudaSuccess)
      {
        (void)cudaGetLastError();
        releaseStaging();
        StagingFailed = true;
        return false;
      }
    }
    return true;
  }
  void releaseStaging()
  {
    for (StagingBuffer& b : Staging)
    {
      if (b.sent)
      {
        cudaEventSynchronize(b.sent);
        cudaEventDestroy(b.sent);
      }
      if (b.host)
        cudaFreeHost(b.host);
      b = StagingBuffer();
    }
    NextStaging = 0;
  }
  void close()
  {
    if (Device >= 0)
      cudaSetDevice(Device);
    drainSend();
    releaseStaging();
    StagingFailed = false;
    release(Temp);
    for (cudaEvent_t e : Events)
      cudaEventDestroy(e);
    Events.clear();
    NextEvent = 0;
    for (const Timer& t : SendTimers)
    {
      cudaEventDestroy(t.from);
      cudaEventDestroy(t.to);
    }
    SendTimers.clear();
    NextSendTimer = 0;
    if (SendAfter)
      cudaEventDestroy(SendAfter);
    if (Drained)
      cudaEventDestroy(Drained);
    SendAfter = Drained = nullptr;
    if (CopyStream)
      cudaStreamDestroy(CopyStream);
    CopyStream = nullptr;
    if (Stream)
      cudaStreamDestroy(Stream);
    Stream = nullptr;
  }

  struct Mark
  {
    Stage stage;
    int from, to;
  };
  int record()
  {
    if (NextEvent == static_cast<int>(Events.size()))
    {
      cudaEvent_t e;
      check(cudaEventCreate(&e), "cudaEventCreate");
      Events.push_back(e);
    }
    check(cudaEventRecord(Events[NextEvent], Stream), "cudaEventRecord");
    return NextEvent++;
  }

  struct StagingBuffer
  {
    void* host = nullptr;
    cudaEvent_t sent = nullptr; // after its last copy
  };
  StagingBuffer Staging[StagingPolicy::Buffers];
  int NextStaging = 0;
  bool StagingFailed = false;
  int Device = -1;
  cudaStream_t Stream = nullptr;
  // sendInBackground's: the copies' stream, the event they wait for, the
  // host thread that fills the pinned buffers, and a timer a send;
  // download's event to sleep on meanwhile.
  cudaStream_t CopyStream = nullptr;
  cudaEvent_t SendAfter = nullptr, SendDone = nullptr, Drained = nullptr;
  std::future<void> Sending;
  struct Timer
  {
    cudaEvent_t from, to;
  };
  std::vector<Timer> SendTimers;
  int NextSendTimer = 0;
  Array<unsigned char> Temp;
  size_t InUse = 0, Peak = 0;
  uint64_t DefaultBudget = 0;
  std::vector<cudaEvent_t> Events;
  std::vector<Mark> Marks;
  int NextEvent = 0;
  int OpenEvent = 0;
};

} // namespace gpu
} // namespace cellproj
