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

// Sends chunk c of a streamed mesh's tetrahedra and clips it: st.mv and
// st.ids then hold that chunk alone.
template <class Exec>
void FramePipeline<Exec>::loadChunk(FrameState& st, uint64_t c)
{
  const Mesh& mesh = *st.mesh;
  const uint64_t begin = c * Residency.chunkTetrahedra;
  const uint64_t n = std::min<uint64_t>(
    Residency.chunkTetrahedra, static_cast<uint64_t>(mesh.numTetrahedra) - begin);
  Ex.begin(Stage::Transfer);
  Ex.upload(Tets.data(), mesh.tetrahedra + begin, n * sizeof(Tetrahedron));
  if (mesh.cellScalars)
    Ex.upload(CellScalars.data(), mesh.cellScalars + begin, n * sizeof(float));
  Ex.end(Stage::Transfer);
  st.uploaded += n * (sizeof(Tetrahedron) + (mesh.cellScalars ? sizeof(float) : 0));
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
// chunks that have any, front to back.
template <class Exec>
void FramePipeline<Exec>::planStreamed(FrameState& st)
{
  const uint64_t nt = static_cast<uint64_t>(st.mesh->numTetrahedra);
  const uint64_t chunks = (nt + Residency.chunkTetrahedra - 1) / Residency.chunkTetrahedra;
  st.sweeps = 1;
  for (uint64_t c = 0; c < chunks; ++c)
  {
    loadChunk(st, c);
    typename FrameState::ChunkAt at = {c, 0u};
    if (planIds(st, &at.front))
      st.chunks.push_back(at);
  }
  std::stable_sort(st.chunks.begin(), st.chunks.end(),
    [](const typename FrameState::ChunkAt& a, const typename FrameState::ChunkAt& b) {
      return a.front < b.front;
    });
}

// One pass of a streamed mesh: each chunk with records is sent again,
// counted in r, ordered and emitted after the chunks before it. False, with
// the records so far, as soon as they pass the capacity.
template <class Exec>
bool FramePipeline<Exec>::sweepPass(FrameState& st, const Region& r, bool maxDepth, uint64_t& total)
{
  // The whole image's records bound every pass's.
  reserveRecords(std::min<uint64_t>(st.capacity, st.plan.a), 1.0, st.capacity, false);
  ++st.sweeps;
  total = 0;
  for (const auto& chunk : st.chunks)
  {
    loadChunk(st, chunk.index);
    Ex.begin(Stage::Extract);
    Ex.zero(Tallies.data() + TallyPass, sizeof(Tally));
    countIds(st, r, nullptr, TallyPass);
    const uint64_t n = readTally(TallyPass).a;
    Ex.end(Stage::Extract);
    if (n == 0)
      continue;
    total += n;
    if (total > st.capacity)
      return false;
    Ex.begin(Stage::Sort);
    orderLive(st);
    Ex.end(Stage::Sort);
    emitRecords(st, r, static_cast<uint32_t>(total - n), maxDepth);
  }
  return true;
}

} // namespace gpu
} // namespace cellproj
