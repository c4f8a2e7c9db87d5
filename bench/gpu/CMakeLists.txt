# SPDX-License-Identifier: BSD-3-Clause
# The GPU benchmark (engine only; see bench_gpu.cxx and RESULTS.md).
add_executable(bench_gpu bench_gpu.cxx)
target_link_libraries(bench_gpu PRIVATE CellProjection::EngineTesting) # the engine, and Scenes.h's camera
# --cpu-target: the engine's choice of vector target (cpu/RecordColors.h).
target_include_directories(bench_gpu PRIVATE "${CELLPROJ_REPO_ROOT}/engine/src"
  "${CELLPROJ_REPO_ROOT}/engine/internal")
