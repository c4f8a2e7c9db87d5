// SPDX-License-Identifier: BSD-3-Clause
// What a machine's cores give with threads when nothing of the renderer is in
// the way: the ceiling that OpenMP scaling (run_cpu_scaling.sh) is read
// against. Three loops, each a fixed total split evenly over the threads:
//   scalar  independent FP64 multiply-add chains in registers (turbo, SMT);
//   avx2    the same on 4-wide double vectors (AVX2);
//   avx512  and on 8-wide ones where the CPU has AVX-512 (the frequency
//           such code runs at on every core at once);
//   memory  a triad over arrays far larger than the caches (bandwidth).
// Efficiency at t threads is time(1) / (t * time(t)).
//
//   cpu_ceiling [--threads "1 8 16"] [--scale 1.0]
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

namespace
{
using Clock = std::chrono::steady_clock;

constexpr int Chains = 8;

// Iterations of Chains dependent chains: latency-bound per chain, so eight
// of them keep a core's FP pipes about as busy as the renderer's set-ups do.
double scalarChains(long iterations)
{
  double x[Chains];
  for (int c = 0; c < Chains; ++c)
    x[c] = 1.0 + c * 1e-3;
  for (long i = 0; i < iterations; ++i)
    for (int c = 0; c < Chains; ++c)
      x[c] = x[c] * 0.999999 + 1e-6;
  double s = 0;
  for (double v : x)
    s += v;
  return s;
}

// The same chains on L-wide double vectors (GCC's vector extension), built
// for the instruction set of the function it is inlined into.
typedef double Vec4 __attribute__((vector_size(32)));
typedef double Vec8 __attribute__((vector_size(64)));

template <class V, int L>
__attribute__((always_inline)) inline double laneChains(long iterations)
{
  V x[Chains], m, a;
  for (int l = 0; l < L; ++l)
  {
    m[l] = 0.999999, a[l] = 1e-6;
    for (int c = 0; c < Chains; ++c)
      x[c][l] = 1.0 + c * 1e-3 + l * 1e-4;
  }
  for (long i = 0; i < iterations; ++i)
    for (int c = 0; c < Chains; ++c)
      x[c] = x[c] * m + a;
  double s = 0;
  for (int c = 0; c < Chains; ++c)
    for (int l = 0; l < L; ++l)
      s += x[c][l];
  return s;
}

__attribute__((target("avx2,fma"))) double halfVectorChains(long iterations)
{
  return laneChains<Vec4, 4>(iterations);
}

__attribute__((target("avx512f"))) double vectorChains(long iterations)
{
  return laneChains<Vec8, 8>(iterations);
}

// Seconds for `total` iterations of f split over t threads (each thread's
// share timed from a common start, so the slowest one sets the time).
template <class F>
double timeSplit(int t, long total, F f, double& sink)
{
  double sum = 0;
  const auto t0 = Clock::now();
#pragma omp parallel num_threads(t) reduction(+ : sum)
  {
    const int id = omp_get_thread_num();
    const long begin = total * id / t, end = total * (id + 1) / t;
    sum += f(end - begin);
  }
  sink += sum;
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double triad(int t, std::vector<double>& a, const std::vector<double>& b,
  const std::vector<double>& c, int rounds)
{
  const long n = static_cast<long>(a.size());
  const auto t0 = Clock::now();
  for (int r = 0; r < rounds; ++r)
  {
#pragma omp parallel for num_threads(t) schedule(static)
    for (long i = 0; i < n; ++i)
      a[i] = b[i] + 0.5 * c[i];
  }
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

template <class F>
double best(int reps, F f)
{
  double b = 1e30;
  for (int i = 0; i < reps; ++i)
    b = std::min(b, f());
  return b;
}
} // namespace

int main(int argc, char** argv)
{
  std::string threadList = "1 8 16";
  double scale = 1.0;
  for (int i = 1; i + 1 < argc; i += 2)
  {
    if (!std::strcmp(argv[i], "--threads"))
      threadList = argv[i + 1];
    else if (!std::strcmp(argv[i], "--scale"))
      scale = std::atof(argv[i + 1]);
    else
    {
      std::fprintf(stderr, "usage: cpu_ceiling [--threads \"1 8 16\"] [--scale 1.0]\n");
      return 2;
    }
  }
  std::vector<int> threads;
  std::istringstream in(threadList);
  for (int t; in >> t;)
    if (t > 0)
      threads.push_back(t);
  if (threads.empty() || threads[0] != 1)
    threads.insert(threads.begin(), 1);
  const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  const bool avx512 = __builtin_cpu_supports("avx512f");
  // About half a second a loop on one thread of a 3 GHz core.
  const long scalarIters = static_cast<long>(4e8 * scale);
  const long vectorIters = static_cast<long>(2e8 * scale);
  // Three arrays of 64 Mi doubles: 1.5 GiB, past any cache.
  const long n = 64l << 20;
  std::vector<double> a(n), b(n), c(n);
  const int maxThreads = threads.back();
#pragma omp parallel for num_threads(maxThreads) schedule(static)
  for (long i = 0; i < n; ++i)
    a[i] = 0, b[i] = 1, c[i] = 2; // pages placed by the threads that use them
  double sink = 0;
  std::printf("| threads | scalar ms | scalar efficiency | avx2 ms | avx2 efficiency | avx512 ms | "
              "avx512 efficiency | triad GB/s | triad efficiency |\n"
              "|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  double s1 = 0, h1 = 0, v1 = 0, m1 = 0;
  for (int t : threads)
  {
    const double s = best(3, [&] { return timeSplit(t, scalarIters, scalarChains, sink); });
    const double h =
      avx2 ? best(3, [&] { return timeSplit(t, vectorIters, halfVectorChains, sink); }) : 0;
    const double v =
      avx512 ? best(3, [&] { return timeSplit(t, vectorIters, vectorChains, sink); }) : 0;
    const int rounds = 4;
    const double m = best(3, [&] { return triad(t, a, b, c, rounds); });
    const double gbs = 3.0 * 8 * n * rounds / m / 1e9;
    if (t == 1)
      s1 = s, h1 = h, v1 = v, m1 = m;
    char hcol[64] = "- | -", vcol[64] = "- | -";
    if (avx2)
      std::snprintf(hcol, sizeof hcol, "%.0f | %.0f%%", 1e3 * h, 100 * h1 / (t * h));
    if (avx512)
      std::snprintf(vcol, sizeof vcol, "%.0f | %.0f%%", 1e3 * v, 100 * v1 / (t * v));
    std::printf("| %d | %.0f | %.0f%% | %s | %s | %.1f | %.0f%% |\n", t, 1e3 * s,
      100 * s1 / (t * s), hcol, vcol, gbs, 100 * m1 / (t * m));
  }
  std::fprintf(stderr, "(checksum %g)\n", sink);
  return 0;
}
