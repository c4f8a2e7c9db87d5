# SPDX-License-Identifier: BSD-3-Clause
# The GPU benchmark (engine only; see bench_gpu.cxx and RESULTS.md).
add_executable(bench_gpu bench_gpu.cxx)
target_link_libraries(bench_gpu PRIVATE CellProjection::EngineTesting) # the engine, and Scenes.h's camera
