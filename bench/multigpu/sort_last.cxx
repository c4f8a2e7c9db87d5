// SPDX-License-Identifier: BSD-3-Clause
// Sort-last rendering over several devices, engine only: the mesh is cut
// into N slabs of whole grid cells (planes x = const, so every ray crosses
// them in order), each "rank" (a thread here; an MPI rank under ParaView)
// renders its slab on its own device -- local rank modulo the visible
// devices, the rule vtkCellProjectionMapper uses -- and the premultiplied
// images are composited front to back with "over", as IceT does.
//
// It checks the composite against a single render of the whole mesh
// (max |difference| per channel) and reports per-rank render time,
// compositing time and scaling.
//
//   sort_last [--ranks N] [--cells C] [--size S] [--backend cuda|openmp|serial]
//             [--frames F] [--check]
#include "Scenes.h"
#include "cellproj/Backend.h"
#include "vtkCellProjectionDevice.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

namespace
{
using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b)
{
  return std::chrono::duration<double>(b - a).count();
}

struct Args
{
  int ranks = 2, cells = 48, size = 512, frames = 3;
  std::string backend = "auto";
  bool check = false;
};

Args parse(int argc, char** argv)
{
  Args a;
  for (int i = 1; i < argc; ++i)
  {
    const std::string s = argv[i];
    auto next = [&] { return i + 1 < argc ? argv[++i] : ""; };
    if (s == "--ranks")
      a.ranks = std::atoi(next());
    else if (s == "--cells")
      a.cells = std::atoi(next());
    else if (s == "--size")
      a.size = std::atoi(next());
    else if (s == "--frames")
      a.frames = std::atoi(next());
    else if (s == "--backend")
      a.backend = next();
    else if (s == "--check")
      a.check = true;
  }
  return a;
}

cellproj::BackendKind kindOf(const std::string& b)
{
  if (b == "cuda")
    return cellproj::BackendKind::Cuda;
  if (b == "openmp")
    return cellproj::BackendKind::OpenMP;
  if (b == "serial")
    return cellproj::BackendKind::Serial;
  return cellproj::BackendKind::Auto;
}
} // namespace

int main(int argc, char** argv)
{
  const Args args = parse(argc, argv);
  const int n = args.cells;
  const double origin[3] = {-1, -1, -1};
  auto whole = scenes::grid(n, 2.0 / n, origin, 0.0, [](double x, double y, double z) {
    return 0.5 + 0.4 * x + 0.3 * y * y - 0.2 * z + 0.15 * std::sin(6 * x) * std::cos(5 * y);
  });
  // Kuhn tetrahedra come six per cube, cubes in x-fastest order: cube i of a
  // row is tetrahedra [6 i, 6 i + 6). Slab r takes cubes with x index in
  // [r n / N, (r + 1) n / N).
  std::vector<scenes::OwnedMesh> slabs(args.ranks);
  for (auto& s : slabs)
    s.vertices = whole.vertices;
  for (size_t t = 0; t < whole.tetrahedra.size(); ++t)
  {
    const int ci = static_cast<int>((t / 6) % n);
    const int r = std::min(args.ranks - 1, ci * args.ranks / n);
    slabs[r].tetrahedra.push_back(whole.tetrahedra[t]);
  }
  const double eye[3] = {2.6, 1.2, 2.2}, target[3] = {0, 0, 0};
  const auto view = scenes::makeView(args.size, args.size, eye, target, true, 40.0);
  const auto cm = scenes::rampColorMap(-0.6, 1.7, 2.0f);
  cellproj::RenderOptions opt;
  opt.terminationAlpha = 2.0f; // no early termination: slabs composite exactly
  const int devices = cellproj::cudaDeviceCount();
  std::printf("%zu tetrahedra, %d ranks, %d visible CUDA devices, %dx%d, backend %s\n",
    whole.tetrahedra.size(), args.ranks, devices, args.size, args.size, args.backend.c_str());

  // Each rank's backend, on its device.
  std::vector<std::unique_ptr<cellproj::Backend>> backends(args.ranks);
  std::vector<int> device(args.ranks);
  for (int r = 0; r < args.ranks; ++r)
  {
    std::string why;
    backends[r] = cellproj::createBackend(kindOf(args.backend), why);
    if (!backends[r])
    {
      std::fprintf(stderr, "rank %d: %s\n", r, why.c_str());
      return 1;
    }
    device[r] = vtkCellProjection::SelectDevice(-1, r, devices);
    std::printf("rank %d: backend %s, device %d\n", r, backends[r]->name(), device[r]);
  }
  // Slabs front to back: by distance of their centre plane from the eye's x.
  std::vector<int> order(args.ranks);
  for (int r = 0; r < args.ranks; ++r)
    order[r] = r;
  auto centre = [&](int r) { return -1.0 + 2.0 * (r + 0.5) / args.ranks; };
  std::sort(order.begin(), order.end(),
    [&](int a, int b) { return std::fabs(centre(a) - eye[0]) < std::fabs(centre(b) - eye[0]); });

  std::vector<cellproj::Image> images(args.ranks);
  cellproj::Image composite;
  std::vector<double> rankTimes(args.ranks, 0);
  double best = 1e30, compositeTime = 0;
  for (int f = 0; f < args.frames; ++f)
  {
    const auto t0 = Clock::now();
    std::vector<std::thread> threads;
    std::vector<int> failed(args.ranks, 0);
    for (int r = 0; r < args.ranks; ++r)
      threads.emplace_back([&, r] {
        cellproj::RenderOptions o = opt;
        o.device = device[r];
        o.numThreads =
          std::max(1, static_cast<int>(std::thread::hardware_concurrency()) / args.ranks);
        cellproj::RenderStats st;
        std::string err;
        const auto a = Clock::now();
        failed[r] = !backends[r]->render(slabs[r].view(), cm, view, o, images[r], st, err);
        rankTimes[r] = seconds(a, Clock::now());
        if (failed[r])
          std::fprintf(stderr, "rank %d failed: %s\n", r, err.c_str());
      });
    for (auto& t : threads)
      t.join();
    for (int x : failed)
      if (x)
        return 1;
    const auto t1 = Clock::now();
    composite.width = view.width;
    composite.height = view.height;
    composite.rgba.assign(images[0].rgba.size(), 0.0f);
    for (int r : order)
    {
      const std::vector<float>& src = images[r].rgba;
      for (size_t p = 0; p < src.size(); p += 4)
      {
        const float t = 1.0f - composite.rgba[p + 3];
        for (int c = 0; c < 4; ++c)
          composite.rgba[p + c] += t * src[p + c];
      }
    }
    compositeTime = seconds(t1, Clock::now());
    best = std::min(best, seconds(t0, Clock::now()));
    std::printf("frame %d: total %.4f s, composite %.4f s, ranks:", f, seconds(t0, Clock::now()),
      compositeTime);
    for (double t : rankTimes)
      std::printf(" %.4f", t);
    std::printf("\n");
  }

  if (args.check)
  {
    std::string why, err;
    auto one = cellproj::createBackend(kindOf(args.backend), why);
    cellproj::Image full;
    cellproj::RenderStats st;
    const auto a = Clock::now();
    one->render(whole.view(), cm, view, opt, full, st, err);
    const double single = seconds(a, Clock::now());
    double worst = 0, covered = 0;
    for (size_t p = 0; p < full.rgba.size(); ++p)
      worst = std::max(worst, static_cast<double>(std::fabs(full.rgba[p] - composite.rgba[p])));
    for (size_t p = 3; p < full.rgba.size(); p += 4)
      covered += full.rgba[p];
    std::printf(
      "single render %.4f s; best %d-rank frame %.4f s (speed-up %.2f, efficiency %.0f%%)\n",
      single, args.ranks, best, single / best, 100.0 * single / best / args.ranks);
    std::printf("composite vs single: max |difference| %.3g (limit 1/255)\n", worst);
    if (!(worst <= 1.0 / 255) || covered < 100)
    {
      std::printf("FAILED\n");
      return 1;
    }
    std::printf("PASSED\n");
  }
  return 0;
}
