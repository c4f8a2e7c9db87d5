// SPDX-License-Identifier: BSD-3-Clause
// Host/device qualifiers so the per-record math is written once and compiled
// into every backend (serial, OpenMP, CUDA), the way pbrt-v4 shares code.
#pragma once

#if defined(__CUDACC__)
#define CP_HD __host__ __device__
#else
#define CP_HD
#endif
#define CP_INLINE CP_HD inline
