// SPDX-License-Identifier: BSD-3-Clause
// One CTest test per kind of bad input: the mapper reports it (error or
// warning, checked by its text) and renders the rest of the frame.
//   empty nontetra missing nonnumeric nan degenerate inverted badids nogpu
//   shortscalars shortcellscalars badtetra nonfinitepoints nanopacity
//   hashblocks cellstorage lifecycle blendmodes
#include "CellProjectionSceneTest.h"
#include "CellProjectionTestUtilities.h"

#include "vtkAppendFilter.h"
#include "vtkCamera.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkCellType.h"
#include "vtkContourValues.h"
#include "vtkCellProjectionMapper.h"
#include "vtkDataSetTriangleFilter.h"
#include "vtkFloatArray.h"
#include "vtkIdTypeArray.h"
#include "vtkImageData.h"
#include "vtkLight.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkStringArray.h"
#include "vtkTypeInt16Array.h"
#include "vtkTypeInt32Array.h"
#include "vtkTestErrorObserver.h"
#include "vtkUnsignedCharArray.h"
#include "vtkVersionMacros.h"
#include "vtkUnstructuredGrid.h"

#include <cmath>
#include <iostream>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace
{
// A 6x6x6 box of voxels with a smooth scalar "s", as an unstructured grid.
vtkSmartPointer<vtkUnstructuredGrid> Box()
{
  auto img = vtkSmartPointer<vtkImageData>::New();
  img->SetDimensions(7, 7, 7);
  vtkNew<vtkFloatArray> s;
  s->SetName("s");
  for (int k = 0; k < 7; ++k)
    for (int j = 0; j < 7; ++j)
      for (int i = 0; i < 7; ++i)
        s->InsertNextValue(static_cast<float>(i + 0.5 * j + 0.25 * k));
  img->GetPointData()->SetScalars(s);
  vtkNew<vtkAppendFilter> toGrid;
  toGrid->AddInputData(img);
  toGrid->Update();
  auto ug = vtkSmartPointer<vtkUnstructuredGrid>::New();
  ug->DeepCopy(toGrid->GetOutput());
  return ug;
}

vtkSmartPointer<vtkUnstructuredGrid> TetBox()
{
  vtkNew<vtkDataSetTriangleFilter> tet;
  tet->SetInputData(Box());
  tet->Update();
  auto ug = vtkSmartPointer<vtkUnstructuredGrid>::New();
  ug->DeepCopy(tet->GetOutput());
  return ug;
}

struct Result
{
  int nonBackground = 0;
  bool errors = false, warnings = false;
  std::string messages;
};

// isovalues, when given, replace the property's (one at 0 by default).
Result Render(vtkDataSet* grid, vtkCellProjectionMapper* mapper,
  const std::vector<double>* isovalues = nullptr, int shadeLights = -1)
{
  vtkNew<vtkTest::ErrorObserver> observer;
  mapper->AddObserver(vtkCommand::ErrorEvent, observer);
  mapper->AddObserver(vtkCommand::WarningEvent, observer);
  mapper->SetInputData(grid);
  CellProjectionTest::VolumeScene scene(
    mapper, 120, {{0, 0.2, 0.4, 1.0, 0.2}, {10, 1.0, 0.8, 0.2, 0.6}});
  // shadeLights >= 0: shaded, with that many scene lights (and no light
  // the renderer would make).
  scene.prop->SetShade(shadeLights >= 0 ? 1 : 0);
  if (shadeLights >= 0)
    scene.ren->AutomaticLightCreationOff();
  for (int i = 0; i < shadeLights; ++i)
  {
    vtkNew<vtkLight> light;
    light->SetPosition(i, 1, 10);
    scene.ren->AddLight(light);
  }
  if (isovalues)
  {
    scene.prop->GetIsoSurfaceValues()->SetNumberOfContours(static_cast<int>(isovalues->size()));
    for (size_t i = 0; i < isovalues->size(); ++i)
      scene.prop->GetIsoSurfaceValues()->SetValue(static_cast<int>(i), (*isovalues)[i]);
  }
  vtkRenderWindow* win = scene.win;
  scene.ren->GetActiveCamera()->SetPosition(3, 3, 20);
  scene.ren->GetActiveCamera()->SetFocalPoint(3, 3, 3);
  scene.ren->GetActiveCamera()->SetViewUp(0, 1, 0);
  scene.ren->ResetCameraClippingRange();
  win->Render();
  Result r;
  const unsigned char black[3] = {0, 0, 0};
  r.nonBackground = CellProjectionTest::CountNonBackground(CellProjectionTest::Grab(win), black);
  r.errors = observer->GetError();
  r.warnings = observer->GetWarning();
  r.messages = observer->GetErrorMessage() + observer->GetWarningMessage();
  std::cout << "messages: " << r.messages << "\nnon-background pixels: " << r.nonBackground << "\n";
  return r;
}

bool Says(const Result& r, const char* text)
{
  const bool ok = r.messages.find(text) != std::string::npos;
  if (!ok)
    std::cerr << "expected a message containing '" << text << "'\n";
  return ok;
}

// Replaces the point ids of cell c.
void SetCell(vtkUnstructuredGrid* ug, vtkIdType c, std::initializer_list<vtkIdType> ids)
{
  vtkNew<vtkIdList> l;
  for (vtkIdType id : ids)
    l->InsertNextId(id);
  ug->GetCells()->ReplaceCellAtId(c, l);
}
} // namespace

int TestCellProjectionBadInput(int argc, char* argv[])
{
  const std::string c = argc > 1 ? argv[1] : "";
  vtkNew<vtkCellProjectionMapper> mapper;
  CellProjectionScenes::ApplyTestBackend(mapper);
  bool ok = false;
  if (c == "empty")
  {
    vtkNew<vtkUnstructuredGrid> ug;
    const Result r = Render(ug, mapper);
    ok = r.warnings && Says(r, "empty") && r.nonBackground == 0;
  }
  else if (c == "nontetra")
  {
    // Voxels: tetrahedralized, said once, rendered like the tetrahedra.
    const Result r = Render(Box(), mapper);
    vtkNew<vtkCellProjectionMapper> clean;
    CellProjectionScenes::ApplyTestBackend(clean);
    const Result t = Render(TetBox(), clean);
    ok = r.warnings && Says(r, "not tetrahedra") && r.nonBackground > 1000 &&
      std::abs(r.nonBackground - t.nonBackground) < 5 && !t.warnings;
  }
  else if (c == "missing")
  {
    mapper->SetScalarModeToUsePointFieldData();
    mapper->SelectScalarArray("no-such-array");
    const Result r = Render(TetBox(), mapper);
    ok = r.errors && Says(r, "missing or not numeric") && r.nonBackground == 0;
  }
  else if (c == "nonnumeric")
  {
    auto ug = TetBox();
    vtkNew<vtkStringArray> names;
    names->SetName("names");
    names->SetNumberOfValues(ug->GetNumberOfPoints());
    ug->GetPointData()->AddArray(names);
    mapper->SetScalarModeToUsePointFieldData();
    mapper->SelectScalarArray("names");
    const Result r = Render(ug, mapper);
    ok = r.errors && Says(r, "missing or not numeric");
  }
  else if (c == "nan")
  {
    auto ug = TetBox();
    auto* s = vtkFloatArray::SafeDownCast(ug->GetPointData()->GetScalars());
    s->SetValue(10, std::numeric_limits<float>::quiet_NaN());
    s->SetValue(11, std::numeric_limits<float>::infinity());
    const Result r = Render(ug, mapper);
    ok = r.warnings && Says(r, "NaN or infinite") && r.nonBackground > 1000;
  }
  else if (c == "degenerate")
  {
    auto ug = TetBox();
    // Points 0, 1, 2 lie on one grid line: a zero-volume tetrahedron.
    SetCell(ug, 0, {0, 1, 2, 3});
    const Result r = Render(ug, mapper);
    ok = r.warnings && Says(r, "degenerate (zero-volume)") && r.nonBackground > 1000;
  }
  else if (c == "inverted")
  {
    auto ug = TetBox();
    vtkNew<vtkCellProjectionMapper> clean;
    CellProjectionScenes::ApplyTestBackend(clean);
    const Result t = Render(TetBox(), clean);
    for (vtkIdType i = 0; i < ug->GetNumberOfCells(); i += 2)
    {
      vtkNew<vtkIdList> ids;
      ug->GetCellPoints(i, ids);
      SetCell(ug, i, {ids->GetId(1), ids->GetId(0), ids->GetId(2), ids->GetId(3)});
    }
    const Result r = Render(ug, mapper);
    ok = r.warnings && Says(r, "inverted") && r.nonBackground == t.nonBackground;
  }
  else if (c == "badids")
  {
    auto ug = TetBox();
    SetCell(ug, 3, {0, 1, 100000, 2});
    SetCell(ug, 4, {-7, 1, 2, 3});
    const Result r = Render(ug, mapper);
    ok = r.warnings && Says(r, "point ids outside") && r.nonBackground > 1000;
  }
  else if (c == "shortscalars" || c == "shortcellscalars")
  {
    // An array shorter than the points (or cells) it describes, as
    // SetNumberOfTuples leaves it: an error and no volume, never a read past
    // its end (the sanitizer build checks that too).
    auto ug = TetBox();
    vtkNew<vtkFloatArray> s;
    s->SetName("short");
    const bool cells = c == "shortcellscalars";
    s->SetNumberOfTuples((cells ? ug->GetNumberOfCells() : ug->GetNumberOfPoints()) / 2);
    s->Fill(5.0);
    if (cells)
    {
      ug->GetCellData()->AddArray(s);
      mapper->SetScalarModeToUseCellFieldData();
    }
    else
    {
      ug->GetPointData()->AddArray(s);
      mapper->SetScalarModeToUsePointFieldData();
    }
    mapper->SelectScalarArray("short");
    const Result r = Render(ug, mapper);
    ok = r.errors && Says(r, "tuples for") && r.nonBackground == 0;
  }
  else if (c == "badtetra")
  {
    // VTK_TETRA cells with 3 and 5 point ids: said, dropped, the rest drawn.
    auto ug = TetBox();
    const vtkIdType three[3] = {0, 1, 7}, five[5] = {0, 1, 7, 8, 49};
    ug->InsertNextCell(VTK_TETRA, 3, three);
    ug->InsertNextCell(VTK_TETRA, 5, five);
    const Result r = Render(ug, mapper);
    ok = r.warnings && Says(r, "2 VTK_TETRA cell(s) have a number of point ids other than 4") &&
      r.nonBackground > 1000;
  }
  else if (c == "nonfinitepoints")
  {
    // A NaN and an infinite coordinate: reported as such (not as
    // degenerate), those tetrahedra dropped, the rest drawn.
    auto ug = TetBox();
    double p[3];
    ug->GetPoint(10, p);
    ug->GetPoints()->SetPoint(10, std::numeric_limits<double>::quiet_NaN(), p[1], p[2]);
    ug->GetPoint(20, p);
    ug->GetPoints()->SetPoint(20, p[0], std::numeric_limits<double>::infinity(), p[2]);
    const Result r = Render(ug, mapper);
    ok = r.warnings && Says(r, "NaN or infinite point coordinate") &&
      r.messages.find("degenerate") == std::string::npos && r.nonBackground > 1000;
  }
  else if (c == "nanopacity")
  {
    // A NaN opacity node (and a NaN colour node): said, ignored, the volume
    // drawn from the other nodes instead of a black frame.
    vtkNew<vtkTest::ErrorObserver> observer;
    mapper->AddObserver(vtkCommand::WarningEvent, observer);
    mapper->SetInputData(TetBox());
    CellProjectionTest::VolumeScene scene(
      mapper, 120, {{0, 0.2, 0.4, 1.0, 0.2}, {10, 1.0, 0.8, 0.2, 0.6}});
    scene.otf->AddPoint(5, std::numeric_limits<double>::quiet_NaN());
    scene.otf->AddPoint(std::numeric_limits<double>::quiet_NaN(), 0.5);
    scene.ctf->AddRGBPoint(6, std::numeric_limits<double>::quiet_NaN(), 0, 0);
    scene.ren->GetActiveCamera()->SetPosition(3, 3, 20);
    scene.ren->GetActiveCamera()->SetFocalPoint(3, 3, 3);
    scene.ren->ResetCameraClippingRange();
    scene.win->Render();
    const unsigned char black[3] = {0, 0, 0};
    const int lit =
      CellProjectionTest::CountNonBackground(CellProjectionTest::Grab(scene.win), black);
    Result r;
    r.warnings = observer->GetWarning();
    r.messages = observer->GetWarningMessage();
    std::cout << "messages: " << r.messages << "\nnon-background pixels: " << lit << "\n";
    vtkNew<vtkCellProjectionMapper> clean;
    CellProjectionScenes::ApplyTestBackend(clean);
    const Result t = Render(TetBox(), clean);
    ok = r.warnings && Says(r, "scalar opacity function has 2 node(s) with NaN") &&
      Says(r, "colour transfer function has 1 node(s) with NaN") && lit == t.nonBackground;
  }
  else if (c == "hashblocks")
  {
    // Only the documented values; others keep the old one, with a warning.
    vtkNew<vtkTest::ErrorObserver> observer;
    mapper->AddObserver(vtkCommand::WarningEvent, observer);
    mapper->SetNumberOfHashBlocks(16);
    bool valid = mapper->GetNumberOfHashBlocks() == 16 && !observer->GetWarning();
    for (int bad : {3, 5, -1, 65, 1000})
    {
      observer->Clear();
      mapper->SetNumberOfHashBlocks(bad);
      valid = valid && observer->GetWarning() && mapper->GetNumberOfHashBlocks() == 16;
    }
    for (int good : {0, 1, 4, 64})
    {
      observer->Clear();
      mapper->SetNumberOfHashBlocks(good);
      valid = valid && !observer->GetWarning() && mapper->GetNumberOfHashBlocks() == good;
    }
    std::cout << "last warning: " << observer->GetWarningMessage() << "\n";
    ok = valid;
  }
  else if (c == "blendmodes")
  {
    // Settings the blend modes cannot take: a warning, and the frame.
    vtkNew<vtkCellProjectionMapper> plain;
    CellProjectionScenes::ApplyTestBackend(plain);
    const Result composite = Render(TetBox(), plain);
    mapper->SetBlendMode(6); // vtkVolumeMapper::SLICE_BLEND
    const Result slice = Render(TetBox(), mapper);
    mapper->SetBlendModeToIsoSurface();
    const std::vector<double> empty;
    const Result none = Render(TetBox(), mapper, &empty);
    std::vector<double> many(18, 1.5);
    many[3] = std::numeric_limits<double>::quiet_NaN();
    const Result most = Render(TetBox(), mapper, &many);
    mapper->SetBlendModeToAverageIntensity();
    mapper->SetAverageIPScalarRange(5.0, 1.0);
    const Result average = Render(TetBox(), mapper);
    // Shading with no light (ambient only), with more lights than the
    // engine takes (the first ones), and as it should be (no warning).
    Result shade[3];
    const int lights[3] = {0, 10, 2};
    for (int k = 0; k < 3; ++k)
    {
      vtkNew<vtkCellProjectionMapper> shaded;
      CellProjectionScenes::ApplyTestBackend(shaded);
      shade[k] = Render(TetBox(), shaded, nullptr, lights[k]);
    }
    // (Ambient only is dark: some of its faint pixels round to black.)
    ok = Says(shade[0], "no light switched on: ambient only") &&
      shade[0].nonBackground > composite.nonBackground / 2 &&
      Says(shade[1], "10 lights are on; the first 8 are used") &&
      shade[1].nonBackground == composite.nonBackground && !shade[2].warnings &&
      shade[2].nonBackground == composite.nonBackground && slice.warnings &&
      Says(slice, "Blend mode 6 is not supported") &&
      slice.nonBackground == composite.nonBackground && none.warnings &&
      Says(none, "no isovalues") && none.nonBackground == 0 && most.warnings &&
      Says(most, "2 of 18 isovalues left out") && most.nonBackground > 300 && average.warnings &&
      Says(average, "is empty; averaging over every scalar") && average.nonBackground > 1000;
  }
  else if (c == "cellstorage")
  {
    // The same tetrahedra in every cell-array storage this VTK offers: 32-
    // and 64-bit ids; on 9.6 also fixed-size cells (affine offsets, as IOSS
    // and contour filters make them) and generic storage (16-bit ids here),
    // which has no 32/64-bit arrays to read. Each must draw the same image.
    vtkNew<vtkCellProjectionMapper> reference;
    CellProjectionScenes::ApplyTestBackend(reference);
    const Result plain = Render(TetBox(), reference);
    const vtkIdType records = reference->GetNumberOfIntersectionRecords();
    std::vector<std::pair<std::string, vtkSmartPointer<vtkUnstructuredGrid>>> grids;
    for (int bits : {32, 64})
    {
      auto ug = TetBox();
      if (bits == 32)
        ug->GetCells()->ConvertTo32BitStorage();
      else
        ug->GetCells()->ConvertTo64BitStorage();
      grids.emplace_back(std::to_string(bits) + "-bit", ug);
    }
#if VTK_VERSION_NUMBER >= VTK_VERSION_CHECK(9, 6, 0)
    {
      ok = true;
      for (int bits : {32, 64})
      {
        auto ug = TetBox();
        vtkCellArray* cells = ug->GetCells();
        ok = ok &&
          (bits == 32 ? cells->ConvertToFixedSize32BitStorage()
                      : cells->ConvertToFixedSize64BitStorage()) &&
          cells->IsStorageFixedSize();
        grids.emplace_back("fixed-size " + std::to_string(bits) + "-bit", ug);
      }
      auto generic = TetBox();
      vtkCellArray* cells = generic->GetCells();
      vtkNew<vtkTypeInt32Array> offsets;
      vtkNew<vtkTypeInt16Array> ids;
      offsets->SetNumberOfValues(cells->GetNumberOfCells() + 1);
      ids->SetNumberOfValues(cells->GetNumberOfConnectivityIds());
      vtkNew<vtkIdList> pts;
      for (vtkIdType i = 0, k = 0; i < cells->GetNumberOfCells(); ++i)
      {
        offsets->SetValue(i, static_cast<int>(k));
        cells->GetCellAtId(i, pts);
        for (vtkIdType j = 0; j < pts->GetNumberOfIds(); ++j)
          ids->SetValue(k++, static_cast<short>(pts->GetId(j)));
        offsets->SetValue(i + 1, static_cast<int>(k));
      }
      vtkNew<vtkCellArray> replaced;
      replaced->SetData(offsets, ids);
      ok = ok && replaced->IsStorageGeneric();
      generic->SetCells(VTK_TETRA, replaced);
      grids.emplace_back("generic", generic);
    }
#else
    ok = true;
#endif
    for (auto& [name, grid] : grids)
    {
      vtkNew<vtkCellProjectionMapper> m;
      CellProjectionScenes::ApplyTestBackend(m);
      const Result r = Render(grid, m);
      std::cout << name << ": " << r.nonBackground << " pixels, "
                << m->GetNumberOfIntersectionRecords() << " records (plain: " << plain.nonBackground
                << ", " << records << ")\n";
      ok = ok && !r.errors && !r.warnings && r.nonBackground == plain.nonBackground &&
        m->GetNumberOfIntersectionRecords() == records && records > 0;
    }
  }
  else if (c == "lifecycle")
  {
    // The window's graphics resources released (or the window finalized),
    // then rendered again: the volume is drawn again, no crash.
    mapper->SetInputData(TetBox());
    CellProjectionTest::VolumeScene scene(
      mapper, 120, {{0, 0.2, 0.4, 1.0, 0.2}, {10, 1.0, 0.8, 0.2, 0.6}});
    scene.ren->GetActiveCamera()->SetPosition(3, 3, 20);
    scene.ren->GetActiveCamera()->SetFocalPoint(3, 3, 3);
    scene.ren->ResetCameraClippingRange();
    const unsigned char black[3] = {0, 0, 0};
    scene.win->Render();
    const vtkIdType firstRecords = mapper->GetNumberOfIntersectionRecords();
    const int first =
      CellProjectionTest::CountNonBackground(CellProjectionTest::Grab(scene.win), black);
    scene.win->ReleaseGraphicsResources(scene.win);
    scene.win->Render();
    const vtkIdType records = mapper->GetNumberOfIntersectionRecords();
    const int released =
      CellProjectionTest::CountNonBackground(CellProjectionTest::Grab(scene.win), black);
    scene.win->Finalize();
    scene.win->Render();
    const int finalized =
      CellProjectionTest::CountNonBackground(CellProjectionTest::Grab(scene.win), black);
    std::cout << "lit pixels: " << first << ", after release " << released << ", after finalize "
              << finalized << "\n";
    // The window's release leaves it without texture units (VTK 9.1 to
    // 9.6). The mapper gives them back before it draws, but the window's own
    // framebuffer textures were made, and failed, earlier in that frame, so
    // its pixels are garbage for any mapper (vtkProjectedTetrahedraMapper's
    // too) and are not checked: that frame must not abort (it did on 9.6,
    // in the display helper) and renders the same records. After Finalize
    // the window is made anew: on 9.1 the frame must be the first again; on
    // 9.6 vtkProjectedTetrahedraMapper's frames differ there too (4355 lit
    // pixels, then 9703 after Finalize, offscreen), so only records count.
    ok = first > 1000 && records == firstRecords;
#if VTK_VERSION_NUMBER < VTK_VERSION_CHECK(9, 2, 0)
    ok = ok && finalized == first;
#endif
  }
  else if (c == "nogpu")
  {
    // CUDA asked for where this build or machine has none: a warning, and the
    // frame is rendered on the CPU.
    mapper->SetBackendToCUDA();
    const Result r = Render(TetBox(), mapper);
    const std::string used = mapper->GetLastBackendUsed();
    std::cout << "backend used: " << used << "\n";
    if (used == "CUDA")
    {
      std::cout << "a CUDA device is present: nothing to fall back from\n";
      ok = r.nonBackground > 1000;
    }
    else
      ok = r.warnings && Says(r, "CUDA") && r.nonBackground > 1000 && used == "OpenMP";
  }
  else
  {
    std::cerr << "unknown case '" << c << "'\n";
  }
  // Cases that draw a frame must have drawn it with the backend asked for.
  if (c == "nontetra" || c == "nan" || c == "degenerate" || c == "inverted" || c == "badids" ||
    c == "badtetra" || c == "nonfinitepoints")
    ok = CellProjectionScenes::UsedTestBackend(mapper) && ok;
  std::cout << (ok ? "PASSED " : "FAILED ") << c << "\n";
  return ok ? EXIT_SUCCESS : EXIT_FAILURE;
}
