// SPDX-License-Identifier: BSD-3-Clause
// A seeded random driver of the mesh adapter and the engine's input checks:
// grids with bad point ids, VTK_TETRA cells of the wrong size, other cell
// types, short and long scalar arrays, NaN and infinite values, and
// coordinates from 1e-20 to 1e30 (below that VTK's renderer culls the
// volume before the mapper sees it), rendered one after another by one mapper
// in one window. No crash, no sanitizer report (scripts/test_sanitizers.sh
// runs this too), and every frame either draws tetrahedra or says why not.
//   TestCellProjectionFuzz [seed] [seconds]
#include "CellProjectionSceneTest.h"
#include "CellProjectionTestUtilities.h"

#include "vtkCamera.h"
#include "vtkCellData.h"
#include "vtkCellProjectionMapper.h"
#include "vtkCellType.h"
#include "vtkDoubleArray.h"
#include "vtkFloatArray.h"
#include "vtkIntArray.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkTestErrorObserver.h"
#include "vtkUnstructuredGrid.h"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <random>

namespace
{
using Rng = std::mt19937_64;

double Pick(Rng& rng, std::initializer_list<double> values)
{
  std::uniform_int_distribution<size_t> u(0, values.size() - 1);
  return *(values.begin() + u(rng));
}

// A grid of random points and cells; most of it well formed so that
// frames are drawn, the rest spoiled in one or more ways at random.
vtkSmartPointer<vtkUnstructuredGrid> RandomGrid(Rng& rng, std::string& what)
{
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto chance = [&](double p) { return u(rng) < p; };
  const double scale = Pick(rng, {1e-20, 1e-6, 1.0, 1e3, 1e8, 1e30});
  const double offset = chance(0.3) ? Pick(rng, {1e7, -4e6, 1e15}) : 0.0;
  const int n = 2 + static_cast<int>(u(rng) * 5); // n^3 lattice points
  auto ug = vtkSmartPointer<vtkUnstructuredGrid>::New();
  vtkNew<vtkPoints> pts;
  pts->SetDataType(chance(0.5) ? VTK_DOUBLE : VTK_FLOAT);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        pts->InsertNextPoint(offset + scale * (i + 0.3 * u(rng)),
          offset + scale * (j + 0.3 * u(rng)), offset + scale * (k + 0.3 * u(rng)));
  const vtkIdType np = pts->GetNumberOfPoints();
  what = "scale " + std::to_string(scale) + " offset " + std::to_string(offset);
  if (chance(0.2))
  {
    const double bad = Pick(rng,
      {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
        -std::numeric_limits<double>::infinity(), 1e300});
    pts->SetPoint(static_cast<vtkIdType>(u(rng) * np), bad, 0.0, 0.0);
    what += ", a non-finite or huge point";
  }
  ug->SetPoints(pts);
  auto id = [n](int i, int j, int k) { return static_cast<vtkIdType>((k * n + j) * n + i); };
  const bool spoilIds = chance(0.2), spoilSizes = chance(0.2), otherTypes = chance(0.2);
  for (int k = 0; k + 1 < n; ++k)
    for (int j = 0; j + 1 < n; ++j)
      for (int i = 0; i + 1 < n; ++i)
      {
        vtkIdType c[8] = {id(i, j, k), id(i + 1, j, k), id(i + 1, j + 1, k), id(i, j + 1, k),
          id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1), id(i, j + 1, k + 1)};
        if (spoilIds && chance(0.1))
          c[static_cast<int>(u(rng) * 8)] =
            chance(0.5) ? -1 - static_cast<vtkIdType>(u(rng) * 9) : np + 3;
        if (otherTypes && chance(0.3))
        {
          const int type =
            static_cast<int>(Pick(rng, {VTK_HEXAHEDRON, VTK_TRIANGLE, VTK_WEDGE, VTK_LINE}));
          const int size = type == VTK_HEXAHEDRON ? 8
            : type == VTK_WEDGE                   ? 6
            : type == VTK_TRIANGLE                ? 3
                                                  : 2;
          ug->InsertNextCell(type, size, c);
          continue;
        }
        // Five tetrahedra of the cube.
        const int tets[5][4] = {
          {0, 1, 3, 4}, {1, 2, 3, 6}, {1, 4, 5, 6}, {3, 4, 6, 7}, {1, 3, 4, 6}};
        for (const auto& t : tets)
        {
          vtkIdType ids[5] = {c[t[0]], c[t[1]], c[t[2]], c[t[3]], c[0]};
          const int size = spoilSizes && chance(0.1) ? (chance(0.5) ? 3 : 5) : 4;
          ug->InsertNextCell(VTK_TETRA, size, ids);
        }
      }
  what += spoilIds ? ", bad ids" : "";
  what += spoilSizes ? ", tetrahedra of 3 or 5 ids" : "";
  what += otherTypes ? ", other cell types" : "";

  // Scalars: point or cell data, float, double or int, sometimes short,
  // long, non-finite or several components.
  const bool cells = chance(0.3);
  const vtkIdType need = cells ? ug->GetNumberOfCells() : np;
  vtkSmartPointer<vtkDataArray> s;
  const int kind = static_cast<int>(u(rng) * 3);
  if (kind == 0)
    s = vtkSmartPointer<vtkFloatArray>::New();
  else if (kind == 1)
    s = vtkSmartPointer<vtkDoubleArray>::New();
  else
    s = vtkSmartPointer<vtkIntArray>::New();
  s->SetName("s");
  s->SetNumberOfComponents(chance(0.1) ? 3 : 1);
  vtkIdType tuples = need;
  if (chance(0.15))
    tuples = static_cast<vtkIdType>(u(rng) * need), what += ", short scalars";
  else if (chance(0.1))
    tuples = need + 7, what += ", long scalars";
  s->SetNumberOfTuples(tuples);
  for (vtkIdType t = 0; t < tuples; ++t)
    for (int c = 0; c < s->GetNumberOfComponents(); ++c)
      s->SetComponent(t, c, 10.0 * u(rng));
  if (chance(0.15) && tuples > 0)
  {
    s->SetComponent(0, 0, std::numeric_limits<double>::quiet_NaN());
    what += ", a NaN scalar";
  }
  (cells ? static_cast<vtkFieldData*>(ug->GetCellData()) : ug->GetPointData())->AddArray(s);
  what += cells ? " (cell scalars)" : " (point scalars)";
  return ug;
}
} // namespace

int TestCellProjectionFuzz(int argc, char* argv[])
{
  const unsigned long long seed = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 1;
  const double seconds = argc > 2 ? std::atof(argv[2]) : 20.0;
  Rng rng(seed);
  vtkNew<vtkCellProjectionMapper> mapper;
  CellProjectionScenes::ApplyTestBackend(mapper);
  vtkNew<vtkTest::ErrorObserver> observer;
  mapper->AddObserver(vtkCommand::ErrorEvent, observer);
  mapper->AddObserver(vtkCommand::WarningEvent, observer);
  CellProjectionTest::VolumeScene scene(
    mapper, 64, {{0, 0.2, 0.4, 1.0, 0.3}, {10, 1.0, 0.8, 0.2, 0.8}});
  const auto start = std::chrono::steady_clock::now();
  int frames = 0, drawn = 0, said = 0, silentEmpty = 0;
  while (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() < seconds)
  {
    std::string what;
    auto grid = RandomGrid(rng, what);
    mapper->SetInputData(grid);
    if (grid->GetCellData()->GetArray("s"))
      mapper->SetScalarModeToUseCellFieldData();
    else
      mapper->SetScalarModeToUsePointFieldData();
    mapper->SelectScalarArray("s");
    scene.prop->SetScalarOpacityUnitDistance(
      grid->GetLength() > 0 && std::isfinite(grid->GetLength()) ? grid->GetLength() / 10 : 1.0);
    // A new camera each frame: ResetCamera on bounds of 1e-30 can leave a
    // camera that no later ResetCamera repairs.
    vtkNew<vtkCamera> camera;
    scene.ren->SetActiveCamera(camera);
    scene.ren->ResetCamera();
    observer->Clear();
    scene.win->Render();
    ++frames;
    const bool message = observer->GetError() || observer->GetWarning();
    const bool tetrahedra = mapper->GetNumberOfIntersectionRecords() > 0;
    drawn += tetrahedra;
    said += message;
    if (!message && !tetrahedra)
    {
      ++silentEmpty;
      std::cerr << "frame " << frames << " (" << what << "): nothing drawn and nothing said\n";
    }
  }
  std::cout << frames << " frames from seed " << seed << ": " << drawn << " drew records, " << said
            << " reported bad input, " << silentEmpty << " silent and empty\n";
  const bool ok = silentEmpty == 0 && frames > 10 && drawn > frames / 10 && said > frames / 10;
  std::cout << (ok ? "PASSED" : "FAILED") << "\n";
  return ok ? EXIT_SUCCESS : EXIT_FAILURE;
}
