// SPDX-License-Identifier: BSD-3-Clause
// The frame's layout policy, decided in one place for every backend and
// the mapper: what RenderOptions::hashBlocks, blocksToRender and
// memoryBudget mean, and what a backend may still choose itself.
#pragma once

#include "Types.h"

#include <cstdint>
#include <string>

namespace cellproj
{

// What the plan needs to know of a backend.
struct BackendCaps
{
  // Working memory when RenderOptions::memoryBudget is 0.
  uint64_t defaultBudget = 0;
  // Whether, with hashBlocks 0, the backend may enlarge the hash window to
  // fit the budget (the CPU: its tiles' working sets shrink with the
  // blocks). The GPU cuts its passes into screen strips instead.
  bool budgetPicksBlocks = false;
};

// Hash blocks while interacting when the user left the choice (hashBlocks
// 0): a 4x4 window, so a sixteenth of the pixels is the coarsest frame.
constexpr int ProgressiveHashBlocks = 16;

// The working memory on the CPU when none is given: enough for 4096^2
// frames of the benchmark meshes in one pass.
constexpr uint64_t CpuDefaultBudget = uint64_t(1) << 30;

// The working memory with CUDA when none is given: a quarter of the card,
// at least 1 GiB, at most half of what is free now.
uint64_t cudaDefaultBudget(uint64_t freeBytes, uint64_t totalBytes);

// Where a device keeps the mesh (the CUDA backend). Resident: uploaded once
// and kept between frames. Streamed, when the mesh and the arrays a frame
// keeps for each tetrahedron do not fit the mesh budget: the vertices stay
// (the tetrahedra of every region reach any of them), and the tetrahedra go
// through the device in chunks, once to plan the passes and once in each
// pass (the paper's passes, applied to the mesh as well as the image).
struct MeshResidency
{
  bool streamed = false;
  uint64_t chunkTetrahedra = 0; // streamed: tetrahedra a chunk holds
  std::string problem;          // non-empty: even the vertices do not fit
};

// Device bytes of a resident mesh per vertex (the vertex and its
// projection) and per tetrahedron (its indices, a cell scalar, and the
// frame's count, depth keys and order, double-buffered).
constexpr uint64_t DeviceBytesPerVertex = 32;
uint64_t deviceBytesPerTetrahedron(bool cellScalars);
// A streamed chunk's bytes per tetrahedron: as resident, and its indices and
// cell scalar a second time, since the next chunk is sent into a second
// buffer while this one is drawn.
uint64_t streamedBytesPerTetrahedron(bool cellScalars);

// The smallest chunk worth a sweep's launches.
constexpr uint64_t MinChunkTetrahedra = uint64_t(1) << 10;
// The device names tetrahedra, and the near plane's pieces after them (up
// to three a tetrahedron), with 32 bits: a resident mesh has fewer than
// 2^31 tetrahedra, a larger one streams in chunks of at most 2^29.
constexpr uint64_t MaxResidentTetrahedra = (uint64_t(1) << 31) - 1;
constexpr uint64_t MaxChunkTetrahedra = uint64_t(1) << 29;
// A chunk's frame arrays (count, depth keys and order: 20 B a tetrahedron)
// are working memory too, beside the pass's records: they take at most this
// share of the working budget, so a chunk never costs the passes their room
// (more passes would each send the whole mesh again; more chunks only cost
// launches).
constexpr uint64_t FrameBytesPerTetrahedron = 20;
constexpr int ChunkShareOfWorkBudget = 4; // a quarter

// workBudget: FramePlan::budget of the frame.
MeshResidency planMeshResidency(int64_t numVertices, int64_t numTetrahedra, bool cellScalars,
  uint64_t meshBudget, uint64_t workBudget);

// The mesh budget with CUDA when none is given: what is free on the card
// with what this renderer holds already (it is reused), less the working
// budget, less a tenth for the driver and other users.
uint64_t cudaDefaultMeshBudget(uint64_t freeBytes, uint64_t heldBytes, uint64_t workBudget);

struct FramePlan
{
  uint64_t budget = 0;      // working memory for the frame
  int hashSide = 1;         // S: S x S hash blocks (paper section 4)
  bool sideMayGrow = false; // the backend may enlarge S to fit the budget
  int blocksToRender = 1;   // of the S x S, in progressive order
  std::string problem;      // non-empty: the options cannot be planned
};

// True for the hashBlocks values RenderOptions documents: 0, 1, 4, 16, 64.
bool validHashBlocks(int blocks);

// The hash blocks a frame with these options has: as asked, or
// ProgressiveHashBlocks when it renders only some of them and the choice was
// left open, or 1 (until a backend that may enlarges it).
int plannedHashBlocks(int hashBlocks, int blocksToRender);

FramePlan planFrame(const RenderOptions& options, const BackendCaps& caps);

} // namespace cellproj
