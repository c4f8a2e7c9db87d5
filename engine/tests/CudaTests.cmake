# SPDX-License-Identifier: BSD-3-Clause
# The CUDA backend's tests. They build without CUDA too: the "host" cases run
# the GPU pipeline on the CPU, the "cuda" cases skip without a device.
target_sources(CellProjectionEngineTests PRIVATE "${CMAKE_CURRENT_LIST_DIR}/TestCudaBackend.cxx")
