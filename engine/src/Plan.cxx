// SPDX-License-Identifier: BSD-3-Clause
#include "cellproj/Plan.h"

#include "cellproj/HashBlocks.h"

#include <algorithm>
#include <string>

namespace cellproj
{

uint64_t cudaDefaultBudget(uint64_t freeBytes, uint64_t totalBytes)
{
  return std::max<uint64_t>(uint64_t(1) << 30, std::min<uint64_t>(totalBytes / 4, freeBytes / 2));
}

uint64_t deviceBytesPerTetrahedron(bool cellScalars)
{
  return 16 + (cellScalars ? 4 : 0) + 4 + 2 * 4 + 2 * 4;
}

uint64_t streamedBytesPerTetrahedron(bool cellScalars)
{
  return deviceBytesPerTetrahedron(cellScalars) + 16 + (cellScalars ? 4 : 0);
}

MeshResidency planMeshResidency(int64_t numVertices, int64_t numTetrahedra, bool cellScalars,
  uint64_t meshBudget, uint64_t workBudget)
{
  MeshResidency plan;
  const uint64_t nv = static_cast<uint64_t>(std::max<int64_t>(0, numVertices));
  const uint64_t nt = static_cast<uint64_t>(std::max<int64_t>(0, numTetrahedra));
  const uint64_t perTet = deviceBytesPerTetrahedron(cellScalars);
  const uint64_t vertexBytes = nv * DeviceBytesPerVertex;
  if (nt <= MaxResidentTetrahedra && vertexBytes + nt * perTet <= meshBudget)
    return plan;
  plan.streamed = true;
  const uint64_t perChunkTet = streamedBytesPerTetrahedron(cellScalars);
  const uint64_t least = vertexBytes + std::min(nt, MinChunkTetrahedra) * perChunkTet;
  if (meshBudget < least)
  {
    plan.problem = "the mesh's " + std::to_string(nv) +
      " vertices and a chunk of its tetrahedra need " + std::to_string(least) +
      " bytes of device memory; the mesh budget is " + std::to_string(meshBudget);
    return plan;
  }
  const uint64_t byWork =
    std::max(MinChunkTetrahedra, workBudget / ChunkShareOfWorkBudget / FrameBytesPerTetrahedron);
  plan.chunkTetrahedra = std::min(
    std::min(nt, MaxChunkTetrahedra), std::min((meshBudget - vertexBytes) / perChunkTet, byWork));
  return plan;
}

uint64_t cudaDefaultMeshBudget(uint64_t freeBytes, uint64_t heldBytes, uint64_t workBudget)
{
  const uint64_t usable = freeBytes + heldBytes;
  return usable > workBudget ? (usable - workBudget) / 10 * 9 : 0;
}

bool validHashBlocks(int blocks)
{
  return blocks == 0 || blocks == 1 || blocks == 4 || blocks == 16 || blocks == 64;
}

int plannedHashBlocks(int hashBlocks, int blocksToRender)
{
  if (hashBlocks > 0)
    return hashBlocks;
  return blocksToRender > 0 ? ProgressiveHashBlocks : 1;
}

FramePlan planFrame(const RenderOptions& options, const BackendCaps& caps)
{
  FramePlan plan;
  if (!validHashBlocks(options.hashBlocks))
  {
    plan.problem = "hashBlocks " + std::to_string(options.hashBlocks) +
      " is not one of 0 (automatic), 1, 4, 16 or 64";
    return plan;
  }
  plan.budget = options.memoryBudget ? options.memoryBudget : caps.defaultBudget;
  const int blocks = plannedHashBlocks(options.hashBlocks, options.blocksToRender);
  plan.hashSide = hashBlockSide(blocks);
  // Only a frame that renders every block may change their number.
  plan.sideMayGrow =
    options.hashBlocks == 0 && options.blocksToRender < 0 && caps.budgetPicksBlocks;
  plan.blocksToRender = options.blocksToRender < 0 || options.blocksToRender >= blocks
    ? blocks
    : std::max(1, options.blocksToRender);
  return plan;
}

} // namespace cellproj
