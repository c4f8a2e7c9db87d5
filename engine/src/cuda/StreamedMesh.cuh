// SPDX-License-Identifier: BSD-3-Clause
// FramePipeline's sweeps of a streamed mesh (MeshResidency, Plan.h): the
// members that send the tetrahedra through the device in chunks, the
// vertices staying. Included by FramePipeline.cuh, after the class.
#pragma once

#include "FramePipeline.cuh"

#include <algorithm>
#include <cstdint>

namespace cellproj
{
namespace gpu
{

// The records of the loaded chunk's tetrahedra in region r (in Counts).
template <class Exec>
uint64_t FramePipeline<Exec>::countPass(FrameState& st, const Region& r)
{
  Ex.begin(Stage::Extract);
  Ex.zero(Tallies.data() + TallyPass, sizeof(Tally));
  countIds(st, r, nullptr, TallyPass);
  const uint64_t n = readTally(TallyPass).a;
  Ex.end(Stage::Extract);
  return n;
}

// Tetrahedra of chunk c.
inline uint64_t chunkSize(const MeshResidency& residency, const Mesh& mesh, uint64_t c)
{
  const uint64_t begin = c * residency.chunkTetrahedra;
  return std::min<uint64_t>(
    residency.chunkTetrahedra, static_cast<uint64_t>(mesh.numTetrahedra) - begin);
}

// Starts sending chunk c into the chunk buffers of `slot`, after the work
// queued so far (which may still read them) and beside what follows.
template <class Exec>
void FramePipeline<Exec>::sendChunk(FrameState& st, uint64_t c, int slot)
{
  const Mesh& mesh = *st.mesh;
  const uint64_t begin = c * Residency.chunkTetrahedra, n = chunkSize(Residency, mesh, c);
  Send sends[2] = {{chunkTets(slot), mesh.tetrahedra + begin, n * sizeof(Tetrahedron)}, {}};
  if (mesh.cellScalars)
    sends[1] = {chunkScalars(slot), mesh.cellScalars + begin, n * sizeof(float)};
  Ex.sendInBackground(sends, mesh.cellScalars ? 2 : 1);
  st.uploaded += n * (sizeof(Tetrahedron) + (mesh.cellScalars ? sizeof(float) : 0));
  st.sending = static_cast<int64_t>(c);
}

// Makes chunk c of a streamed mesh's tetrahedra the one drawn (sent now
// unless it was sent beside the chunk before, or is drawn already), starts
// sending chunk `next` (-1: none) into the other buffers, and clips chunk c:
// st.mv and st.ids then hold that chunk alone.
template <class Exec>
void FramePipeline<Exec>::loadChunk(FrameState& st, uint64_t c, int64_t next)
{
  const Mesh& mesh = *st.mesh;
  const uint64_t n = chunkSize(Residency, mesh, c);
  if (st.loaded != static_cast<int64_t>(c))
  {
    if (st.sending != static_cast<int64_t>(c))
    {
      sendChunk(st, c, 1 - st.slot);
      ++st.coldSends;
    }
    // What the kernels wait for: the part of the send they did not hide.
    Ex.begin(Stage::Transfer);
    Ex.awaitSend();
    Ex.end(Stage::Transfer);
    st.slot = 1 - st.slot;
    st.sending = -1;
    st.loaded = static_cast<int64_t>(c);
  }
  st.mv.tetrahedra = chunkTets(st.slot);
  st.mv.cellScalars = mesh.cellScalars ? chunkScalars(st.slot) : nullptr;
  if (next >= 0)
    sendChunk(st, static_cast<uint64_t>(next), 1 - st.slot);
  st.mv.numTetrahedra = static_cast<int64_t>(n);
  st.mv.numPieces = 0;
  if (st.clip)
  {
    Ex.begin(Stage::Project);
    st.mv.numPieces = clipNear(st.f, st.mv);
    Ex.end(Stage::Project);
  }
  st.ids = static_cast<uint32_t>(n) + st.mv.numPieces;
}

// The planning sweep of a streamed mesh: every chunk's records over the
// whole image (the total and rows plan the passes, as resident), and the
// chunks that have any, front to back. A frame whose passes are screen
// strips has the first one's records emitted here too, so that the mesh is
// sent once less: the whole image's while they fit a quarter more than the
// last streamed frame's records, or, where that frame took several strips,
// those of its first strip while they fit a pass (the mesh's first frame, or
// one with more, sweeps again for them). This sweep's chunks go in mesh
// order, not front to back, so more of a pixel's records are out of depth
// order; the composite puts them in order, so the image is the same.
template <class Exec>
void FramePipeline<Exec>::planStreamed(FrameState& st)
{
  const uint64_t nt = static_cast<uint64_t>(st.mesh->numTetrahedra);
  const uint64_t chunks = (nt + Residency.chunkTetrahedra - 1) / Residency.chunkTetrahedra;
  Region region = fullImageRegion(st.f.width, st.f.height);
  const bool strip = StreamedFirstRows > 0 && StreamedFirstRows < region.ly1;
  if (strip)
    region.ly1 = StreamedFirstRows;
  uint64_t room = 0;
  if (st.onePass && StreamedRecords > 0)
  {
    const size_t pixels = region.pixels();
    const uint64_t capacity = passCapacity(st.budget, pixels, pixels, false);
    // A quarter more than the last frame's, for the next frames of a turn.
    reserveRecords(strip ? capacity : std::min(StreamedRecords + StreamedRecords / 4, capacity),
      1.0, capacity, false);
    room = std::min<uint64_t>(capacity, Segments.capacity());
  }
  bool emitting = room > 0;
  // Each chunk's rows (RowSpanItem), read back once after the sweep.
  Ex.reserve(ChunkRows, 2 * chunks);
  Ex.zero(ChunkRows.data(), 2 * chunks * sizeof(uint32_t));
  st.sweeps = 1;
  for (uint64_t c = 0; c < chunks; ++c)
  {
    loadChunk(st, c, c + 1 < chunks ? static_cast<int64_t>(c + 1) : -1);
    typename FrameState::ChunkAt at = {c, 0u};
    const uint64_t before = st.plan.a;
    if (!planIds(st, &at.front))
      continue;
    Ex.begin(Stage::Extract);
    Ex.forEach(RowSpanItem{st.mv, st.order, st.f.width, st.f.height, ChunkRows.data() + 2 * c},
      st.live, nullptr);
    Ex.end(Stage::Extract);
    st.chunks.push_back(at);
    if (!emitting)
      continue;
    // A strip's own count, ordered below as a pass's (sweepPass).
    const uint64_t n = strip ? countPass(st, region) : st.plan.a - before;
    emitting = st.emittedInPlan + n <= room;
    if (!emitting || n == 0)
      continue;
    if (strip)
    {
      Ex.begin(Stage::Sort);
      orderLive(st);
      Ex.end(Stage::Sort);
    }
    emitRecords(st, region, static_cast<uint32_t>(st.emittedInPlan));
    st.emittedInPlan += n;
  }
  st.planEmitted = emitting;
  st.planRegion = region;
  if (!emitting)
    st.emittedInPlan = 0; // the passes sweep for them
  StreamedRecords = st.plan.a;
  std::vector<uint32_t> rows(2 * chunks);
  Ex.download(rows.data(), ChunkRows.data(), rows.size() * sizeof(uint32_t));
  for (auto& at : st.chunks)
  {
    at.y0 = st.f.height - 1 - static_cast<int>(rows[2 * at.index]);
    at.y1 = static_cast<int>(rows[2 * at.index + 1]);
  }
  std::stable_sort(st.chunks.begin(), st.chunks.end(),
    [](const typename FrameState::ChunkAt& a, const typename FrameState::ChunkAt& b) {
      return a.front < b.front;
    });
  // The first pass starts with it: sent while the passes are planned.
  if (!st.chunks.empty() && !emitting && static_cast<int64_t>(st.chunks.front().index) != st.loaded)
    sendChunk(st, st.chunks.front().index, 1 - st.slot);
}

// The chunks with records in r's rows, front to back.
template <class Exec>
std::vector<uint64_t> FramePipeline<Exec>::chunksReaching(const FrameState& st, const Region& r)
{
  std::vector<uint64_t> reach;
  for (const auto& chunk : st.chunks)
    if (boxMeetsRows(PixelBox{0, 0, chunk.y0, chunk.y1}, r))
      reach.push_back(chunk.index);
  return reach;
}

// Starts sending the first chunk that the pass over r sweeps, so that it
// travels beside the composite of the pass before instead of after it.
template <class Exec>
void FramePipeline<Exec>::sendAhead(FrameState& st, const Region& r)
{
  if (st.sending >= 0 || r.pixels() == 0)
    return;
  const std::vector<uint64_t> reach = chunksReaching(st, r);
  if (!reach.empty() && static_cast<int64_t>(reach.front()) != st.loaded)
    sendChunk(st, reach.front(), 1 - st.slot);
}

// One pass of a streamed mesh: each chunk with records in r's rows is sent
// again, counted in r, ordered and emitted after the chunks before it (a
// pass of a screen strip sends only the chunks that reach it). False, with
// the records so far, as soon as they pass the capacity.
template <class Exec>
bool FramePipeline<Exec>::sweepPass(FrameState& st, const Region& r, uint64_t& total)
{
  // The whole image's records bound every pass's.
  reserveRecords(std::min<uint64_t>(st.capacity, st.plan.a), 1.0, st.capacity, false);
  ++st.sweeps;
  total = 0;
  const std::vector<uint64_t> reach = chunksReaching(st, r);
  for (size_t k = 0; k < reach.size(); ++k)
  {
    loadChunk(st, reach[k], k + 1 < reach.size() ? static_cast<int64_t>(reach[k + 1]) : -1);
    const uint64_t n = countPass(st, r);
    if (n == 0)
      continue;
    total += n;
    if (total > st.capacity)
    {
      Ex.awaitSend(); // the next chunk's send: its source is the caller's
      st.sending = -1;
      return false;
    }
    Ex.begin(Stage::Sort);
    orderLive(st);
    Ex.end(Stage::Sort);
    emitRecords(st, r, static_cast<uint32_t>(total - n));
  }
  return true;
}

} // namespace gpu
} // namespace cellproj
