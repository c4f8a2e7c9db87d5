// SPDX-License-Identifier: BSD-3-Clause
// A 4096x4096 frame stays within the memory budget: the process's peak
// resident set grows by no more than the budget while rendering. Its own
// executable, so the peak (VmHWM) is this render's.
#include "Scenes.h"
#include "cellproj/Backend.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

namespace
{
// AddressSanitizer's quarantine keeps freed blocks resident on purpose (up
// to 256 MB by default), so the resident set there says nothing of the
// renderer's peak; the regular build checks it.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool residentMeaningful = false;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool residentMeaningful = false;
#else
constexpr bool residentMeaningful = true;
#endif
#else
constexpr bool residentMeaningful = true;
#endif

// A field of /proc/self/status in bytes.
uint64_t status(const char* key)
{
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key, 0) == 0)
      return std::stoull(line.substr(std::string(key).size())) * 1024;
  return 0;
}
} // namespace

TEST(MemoryBudget, Render4096WithinBudget)
{
  const auto m = scenes::smoothGrid(16, 0.2);
  // The mesh fills about a third of the frame: records stay in the tens of
  // millions, so the test is quick; the image is the full 4096 x 4096.
  const double eye[3] = {2.0, 1.4, 5.0}, target[3] = {0, 0, 0};
  const auto view = scenes::makeView(4096, 4096, eye, target, true, 45.0);
  const auto cm = scenes::rampColorMap(-0.5, 1.6, 3.0f);
  std::string why, error;
  auto backend = cellproj::createBackend(cellproj::BackendKind::OpenMP, why);
  cellproj::RenderOptions opt;
  // The float image alone is 268 MB.
  opt.memoryBudget = uint64_t(400) << 20;
  cellproj::Image img;
  cellproj::RenderStats stats;
  const uint64_t before = status("VmRSS:");
  ASSERT_TRUE(backend->render(m.view(), cm, view, opt, img, stats, error)) << error;
  const uint64_t peak = status("VmHWM:");
  std::cout << m.tetrahedra.size() << " tetrahedra at 4096x4096: " << stats.records << " records, "
            << stats.hashBlocks << " hash blocks, work " << (stats.peakWorkBytes >> 20)
            << " MiB, resident growth " << ((peak - before) >> 20) << " MiB, budget "
            << (opt.memoryBudget >> 20) << " MiB, " << stats.seconds << " s\n";
  EXPECT_FALSE(stats.budgetExceeded);
  EXPECT_LE(stats.peakWorkBytes, opt.memoryBudget);
  if (residentMeaningful)
    EXPECT_LE(peak - before, opt.memoryBudget);
  else
    std::cout << "AddressSanitizer: resident growth not checked (its quarantine)\n";
  double alpha = 0;
  for (size_t i = 3; i < img.rgba.size(); i += 4 * 97)
    alpha += img.rgba[i];
  EXPECT_GT(alpha, 100.0);
}
