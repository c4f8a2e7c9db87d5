// SPDX-License-Identifier: BSD-3-Clause
#include "cellproj/Plan.h"

#include "cellproj/HashBlocks.h"

#include <algorithm>

namespace cellproj
{

uint64_t cudaDefaultBudget(uint64_t freeBytes, uint64_t totalBytes)
{
  return std::max<uint64_t>(uint64_t(1) << 30, std::min<uint64_t>(totalBytes / 4, freeBytes / 2));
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
