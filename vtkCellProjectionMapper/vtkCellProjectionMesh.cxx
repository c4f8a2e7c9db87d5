// SPDX-License-Identifier: BSD-3-Clause
#include "vtkCellProjectionMesh.h"

#include "cellproj/MeshCheck.h"

#include "vtkAbstractMapper.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkCellType.h"
#include "vtkDataArray.h"
#include "vtkDataSetTriangleFilter.h"
#include "vtkDoubleArray.h"
#include "vtkFloatArray.h"
#include "vtkIdList.h"
#include "vtkMath.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPointSet.h"
#include "vtkPoints.h"
#include "vtkSmartPointer.h"
#include "vtkUnstructuredGrid.h"
#include "vtkTypeInt32Array.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnstructuredGridVolumeMapper.h"
#include "vtkVersionMacros.h"

#include <algorithm>
#include <cmath>

namespace vtkCellProjection
{

cellproj::Mesh MeshCache::view() const
{
  cellproj::Mesh m = cellproj::meshView(vertices, tetrahedra, cellScalars, version);
  std::copy_n(placement.origin, 3, m.origin);
  std::copy_n(placement.bounds, 6, m.bounds);
  return m;
}

namespace
{

int CellDimension(int type)
{
  switch (type)
  {
    case VTK_EMPTY_CELL:
    case VTK_VERTEX:
    case VTK_POLY_VERTEX:
      return 0;
    case VTK_LINE:
    case VTK_POLY_LINE:
    case VTK_QUADRATIC_EDGE:
    case VTK_CUBIC_LINE:
    case VTK_LAGRANGE_CURVE:
    case VTK_BEZIER_CURVE:
      return 1;
    case VTK_TRIANGLE:
    case VTK_TRIANGLE_STRIP:
    case VTK_POLYGON:
    case VTK_PIXEL:
    case VTK_QUAD:
    case VTK_QUADRATIC_TRIANGLE:
    case VTK_QUADRATIC_QUAD:
    case VTK_BIQUADRATIC_QUAD:
    case VTK_QUADRATIC_LINEAR_QUAD:
    case VTK_BIQUADRATIC_TRIANGLE:
    case VTK_QUADRATIC_POLYGON:
    case VTK_LAGRANGE_TRIANGLE:
    case VTK_LAGRANGE_QUADRILATERAL:
    case VTK_BEZIER_TRIANGLE:
    case VTK_BEZIER_QUADRILATERAL:
      return 2;
    default:
      return 3;
  }
}

// The per-cell type array. VTK 9.6 may hold it as any vtkDataArray (a
// constant array when all cells share a type) and deprecates the accessor
// that returns it as unsigned chars.
vtkDataArray* CellTypes(vtkUnstructuredGrid* ug)
{
#if VTK_VERSION_NUMBER >= VTK_VERSION_CHECK(9, 6, 0)
  return ug->GetCellTypes();
#else
  return ug->GetCellTypesArray();
#endif
}

// Calls f(cell, type, npts, pts) for every cell, through vtkIdList copies:
// VTK 9.6's cell arrays may use fixed-size or generic storage, which offers
// no pointer into its ids.
template <class F>
void ForEachCell(vtkDataSet* ds, F&& f)
{
  vtkNew<vtkIdList> ids;
  for (vtkIdType i = 0; i < ds->GetNumberOfCells(); ++i)
  {
    ds->GetCellPoints(i, ids);
    f(i, ds->GetCellType(i), ids->GetNumberOfIds(), ids->GetPointer(0));
  }
}

struct CellCensus
{
  vtkIdType badIds = 0, nonTetra3D = 0, lowerDimensional = 0;
  vtkIdType badTetra = 0; // VTK_TETRA with other than 4 point ids
};

// Which cells are unusable as they are.
CellCensus TakeCensus(vtkDataSet* ds)
{
  CellCensus c;
  const vtkIdType np = ds->GetNumberOfPoints();
  ForEachCell(ds, [&](vtkIdType, int type, vtkIdType n, const vtkIdType* ids) {
    bool bad = false;
    for (vtkIdType k = 0; k < n; ++k)
      bad = bad || ids[k] < 0 || ids[k] >= np;
    if (bad)
      ++c.badIds;
    else if (type == VTK_TETRA && n != 4)
      ++c.badTetra;
    else if (type != VTK_TETRA)
    {
      if (CellDimension(type) == 3)
        ++c.nonTetra3D;
      else
        ++c.lowerDimensional;
    }
  });
  return c;
}

// A copy without the cells that name points that do not exist.
vtkSmartPointer<vtkUnstructuredGrid> DropBadCells(vtkDataSet* ds)
{
  auto out = vtkSmartPointer<vtkUnstructuredGrid>::New();
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  pts->SetNumberOfPoints(ds->GetNumberOfPoints());
  for (vtkIdType i = 0; i < ds->GetNumberOfPoints(); ++i)
    pts->SetPoint(i, ds->GetPoint(i));
  out->SetPoints(pts);
  out->GetPointData()->ShallowCopy(ds->GetPointData());
  out->GetCellData()->CopyAllocate(ds->GetCellData(), ds->GetNumberOfCells());
  out->Allocate(ds->GetNumberOfCells());
  const vtkIdType np = ds->GetNumberOfPoints();
  vtkNew<vtkIdList> ids;
  for (vtkIdType i = 0; i < ds->GetNumberOfCells(); ++i)
  {
    ds->GetCellPoints(i, ids);
    bool bad = false;
    for (vtkIdType k = 0; k < ids->GetNumberOfIds(); ++k)
      bad = bad || ids->GetId(k) < 0 || ids->GetId(k) >= np;
    if (bad)
      continue;
    const vtkIdType j = out->InsertNextCell(ds->GetCellType(i), ids);
    out->GetCellData()->CopyData(ds->GetCellData(), i, j);
  }
  return out;
}

// The grid the engine will see: valid ids, tetrahedra only.
vtkSmartPointer<vtkDataSet> UsableGrid(vtkObject* self, vtkDataSet* input)
{
  const CellCensus c = TakeCensus(input);
  vtkSmartPointer<vtkDataSet> ds = input;
  if (c.badIds)
  {
    vtkWarningWithObjectMacro(self, << c.badIds << " cell(s) reference point ids outside [0, "
                                    << input->GetNumberOfPoints() << "); they are ignored.");
    ds = DropBadCells(input);
  }
  if (c.badTetra)
  {
    vtkWarningWithObjectMacro(self, << c.badTetra
                                    << " VTK_TETRA cell(s) have a number of point ids other "
                                       "than 4; they are ignored.");
  }
  if (c.lowerDimensional)
  {
    vtkWarningWithObjectMacro(self, << c.lowerDimensional
                                    << " cell(s) are not 3D (vertices, lines or polygons); "
                                       "they have no volume and are ignored.");
  }
  if (c.nonTetra3D || c.lowerDimensional)
  {
    if (c.nonTetra3D)
    {
      vtkWarningWithObjectMacro(self, << c.nonTetra3D
                                      << " cell(s) are not tetrahedra; tetrahedralizing with "
                                         "vtkDataSetTriangleFilter, as ParaView does.");
    }
    vtkNew<vtkDataSetTriangleFilter> tet;
    tet->SetInputData(ds);
    tet->TetrahedraOnlyOn();
    tet->Update();
    ds = tet->GetOutput();
  }
  return ds;
}

// The name the scalars go by in WithScalarsOnly's copy.
const char* const ScalarsName = "vtkCellProjectionScalars";

// The input's structure with the selected scalars alone (as ScalarsName):
// what the repairs and vtkDataSetTriangleFilter copy, so that another of the
// input's arrays, short or odd, cannot trip them.
vtkSmartPointer<vtkDataSet> WithScalarsOnly(vtkDataSet* input, vtkDataArray* scalars, int cellFlag)
{
  auto copy = vtkSmartPointer<vtkDataSet>::Take(input->NewInstance());
  copy->CopyStructure(input);
  auto named = vtkSmartPointer<vtkDataArray>::Take(scalars->NewInstance());
  named->ShallowCopy(scalars);
  named->SetName(ScalarsName);
  if (cellFlag)
    copy->GetCellData()->AddArray(named);
  else
    copy->GetPointData()->AddArray(named);
  return copy;
}

// The common case read straight from the cell arrays, in parallel: an
// unstructured grid of tetrahedra only, every id valid. False (and out
// untouched) for anything else, which takes the general path.
template <class Ids>
bool CopyTetrahedra(
  const Ids* conn, vtkIdType nc, vtkIdType np, std::vector<cellproj::Tetrahedron>& out)
{
  std::vector<cellproj::Tetrahedron> tets(static_cast<size_t>(nc));
  int bad = 0;
#pragma omp parallel for schedule(static) reduction(| : bad)
  for (vtkIdType i = 0; i < nc; ++i)
  {
    for (int k = 0; k < 4; ++k)
    {
      const Ids id = conn[4 * i + k];
      bad |= id < 0 || id >= np;
      tets[i].v[k] = static_cast<int32_t>(id);
    }
  }
  if (bad)
    return false;
  out.swap(tets);
  return true;
}

// Every cell a tetrahedron of 4 ids, with the ids in one 32- or 64-bit
// array: then cell i's ids are entries 4i..4i+3. Other storage (VTK 9.6's
// generic arrays) takes the general path.
bool FastTetrahedra(vtkDataSet* ds, std::vector<cellproj::Tetrahedron>& out)
{
  auto* ug = vtkUnstructuredGrid::SafeDownCast(ds);
  vtkDataArray* types = ug ? CellTypes(ug) : nullptr;
  vtkCellArray* cells = ug ? ug->GetCells() : nullptr;
  if (!types || !cells || ds->GetNumberOfPoints() >= (1ll << 31))
    return false;
  const vtkIdType nc = ug->GetNumberOfCells();
  double range[2];
  types->GetRange(range, 0);
  if (types->GetNumberOfTuples() != nc || range[0] != VTK_TETRA || range[1] != VTK_TETRA ||
    cells->GetNumberOfCells() != nc || cells->IsHomogeneous() != 4)
    return false;
  vtkDataArray* conn = cells->GetConnectivityArray();
  if (!conn || conn->GetNumberOfValues() != 4 * nc)
    return false;
  const vtkIdType np = ds->GetNumberOfPoints();
  if (auto* c64 = vtkArrayDownCast<vtkTypeInt64Array>(conn))
    return CopyTetrahedra(c64->GetPointer(0), nc, np, out);
  if (auto* c32 = vtkArrayDownCast<vtkTypeInt32Array>(conn))
    return CopyTetrahedra(c32->GetPointer(0), nc, np, out);
  return false;
}

// Component k of an array's tuples: straight from float or double storage,
// else through the generic interface.
struct Component
{
  Component(vtkDataArray* a, int k)
    : Array(a)
    , K(k)
    , Stride(a->GetNumberOfComponents())
  {
    if (auto* f = vtkFloatArray::FastDownCast(a))
      Floats = f->GetPointer(0) + k;
    else if (auto* d = vtkDoubleArray::FastDownCast(a))
      Doubles = d->GetPointer(0) + k;
  }
  double value(vtkIdType i) const
  {
    if (Floats)
      return Floats[i * Stride];
    if (Doubles)
      return Doubles[i * Stride];
    return Array->GetComponent(i, K);
  }
  float operator()(vtkIdType i) const { return static_cast<float>(value(i)); }
  vtkDataArray* Array;
  int K;
  vtkIdType Stride;
  const float* Floats = nullptr;
  const double* Doubles = nullptr;
};

// The points in double, from the point array (Component) where the data set
// has one, else through GetPoint; then as floats relative to the middle of
// their bounds (placeVertices), which keeps meshes far from zero precise.
cellproj::Placement CopyPoints(vtkDataSet* ds, std::vector<cellproj::Vertex>& out)
{
  const vtkIdType np = static_cast<vtkIdType>(out.size());
  std::vector<double> xyz(3 * static_cast<size_t>(np));
  auto* ps = vtkPointSet::SafeDownCast(ds);
  if (vtkDataArray* data = ps && ps->GetPoints() ? ps->GetPoints()->GetData() : nullptr)
  {
    const Component x(data, 0), y(data, 1), z(data, 2);
    for (vtkIdType i = 0; i < np; ++i)
    {
      xyz[3 * i] = x.value(i);
      xyz[3 * i + 1] = y.value(i);
      xyz[3 * i + 2] = z.value(i);
    }
  }
  else
    for (vtkIdType i = 0; i < np; ++i)
      ds->GetPoint(i, &xyz[3 * i]);
  return cellproj::placeVertices(xyz.data(), np, out.data());
}

} // namespace

void FiniteBounds(vtkDataSet* ds, double bounds[6])
{
  vtkMath::UninitializeBounds(bounds);
  bool any = false;
  for (vtkIdType i = 0; i < ds->GetNumberOfPoints(); ++i)
  {
    double p[3];
    ds->GetPoint(i, p);
    if (!(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])))
      continue;
    for (int k = 0; k < 3; ++k)
    {
      bounds[2 * k] = any ? std::min(bounds[2 * k], p[k]) : p[k];
      bounds[2 * k + 1] = any ? std::max(bounds[2 * k + 1], p[k]) : p[k];
    }
    any = true;
  }
}

bool UpdateMesh(vtkUnstructuredGridVolumeMapper* mapper, vtkDataSet* input, MeshCache& cache)
{
  int cellFlag = 0;
  vtkDataArray* inScalars = vtkAbstractMapper::GetScalars(input, mapper->GetScalarMode(),
    mapper->GetArrayAccessMode(), mapper->GetArrayId(), mapper->GetArrayName(), cellFlag);
  const std::string name = mapper->GetArrayName() ? mapper->GetArrayName() : "";
  const vtkMTimeType scalarsMTime = inScalars ? inScalars->GetMTime() : 0;
  if (cache.version != 0 && cache.inputMTime == input->GetMTime() &&
    cache.scalarsArray == inScalars && cache.scalarsMTime == scalarsMTime &&
    cache.scalarMode == mapper->GetScalarMode() &&
    cache.accessMode == mapper->GetArrayAccessMode() && cache.arrayId == mapper->GetArrayId() &&
    cache.arrayName == name)
    return !cache.tetrahedra.empty();
  cache.inputMTime = input->GetMTime();
  cache.scalarsArray = inScalars;
  cache.scalarsMTime = scalarsMTime;
  cache.scalarMode = mapper->GetScalarMode();
  cache.accessMode = mapper->GetArrayAccessMode();
  cache.arrayId = mapper->GetArrayId();
  cache.arrayName = name;
  ++cache.version;
  cache.vertices.clear();
  cache.tetrahedra.clear();
  cache.cellScalars.clear();

  if (input->GetNumberOfPoints() == 0 || input->GetNumberOfCells() == 0)
  {
    vtkWarningWithObjectMacro(mapper, "The input grid is empty; there is nothing to render.");
    return false;
  }
  if (!inScalars)
  {
    vtkErrorWithObjectMacro(mapper,
      "No numeric scalars to render: the selected array is missing or not numeric "
      "(ScalarMode "
        << mapper->GetScalarModeAsString() << ", ArrayName '"
        << (mapper->GetArrayName() ? mapper->GetArrayName() : "") << "').");
    return false;
  }
  if (inScalars->GetNumberOfComponents() > 1)
  {
    vtkWarningWithObjectMacro(mapper,
      "Scalars '" << (inScalars->GetName() ? inScalars->GetName() : "") << "' have "
                  << inScalars->GetNumberOfComponents() << " components; rendering component 0.");
  }

  // Tetrahedra only with valid ids (the usual input) are read directly;
  // anything else is checked, repaired and tetrahedralized first.
  // Checked on the input, before any filter copies the array.
  const vtkIdType need = cellFlag ? input->GetNumberOfCells() : input->GetNumberOfPoints();
  if (inScalars->GetNumberOfTuples() < need)
  {
    vtkErrorWithObjectMacro(mapper,
      "Scalars '" << (inScalars->GetName() ? inScalars->GetName() : "") << "' have "
                  << inScalars->GetNumberOfTuples() << " tuples for " << need
                  << (cellFlag ? " cells" : " points") << "; nothing is rendered.");
    cache.tetrahedra.clear();
    return false;
  }

  const bool direct = FastTetrahedra(input, cache.tetrahedra);
  vtkSmartPointer<vtkDataSet> ds = input;
  vtkDataArray* scalars = inScalars;
  if (!direct)
  {
    ds = UsableGrid(mapper, WithScalarsOnly(input, inScalars, cellFlag));
    vtkDataSetAttributes* data =
      cellFlag ? static_cast<vtkDataSetAttributes*>(ds->GetCellData()) : ds->GetPointData();
    scalars = data->GetArray(ScalarsName);
    if (!scalars)
    {
      vtkErrorWithObjectMacro(mapper, "The scalars were lost while tetrahedralizing the input.");
      return false;
    }
  }

  const vtkIdType np = ds->GetNumberOfPoints();
  cache.vertices.resize(np);
  cache.placement = CopyPoints(ds, cache.vertices);
  const Component scalar(scalars, 0);
  if (!cellFlag)
    for (vtkIdType i = 0; i < np; ++i)
      cache.vertices[i].s = scalar(i);

  if (direct)
  {
    if (cellFlag)
    {
      const vtkIdType nc = static_cast<vtkIdType>(cache.tetrahedra.size());
      cache.cellScalars.resize(cache.tetrahedra.size());
      for (vtkIdType c = 0; c < nc; ++c)
        cache.cellScalars[c] = scalar(c);
    }
  }
  else
  {
    cache.tetrahedra.reserve(ds->GetNumberOfCells());
    if (cellFlag)
      cache.cellScalars.reserve(ds->GetNumberOfCells());
    ForEachCell(ds, [&](vtkIdType c, int type, vtkIdType n, const vtkIdType* ids) {
      if (type != VTK_TETRA || n != 4)
        return;
      cellproj::Tetrahedron t;
      for (int k = 0; k < 4; ++k)
        t.v[k] = static_cast<int32_t>(ids[k]);
      cache.tetrahedra.push_back(t);
      if (cellFlag)
        cache.cellScalars.push_back(scalar(c));
    });
  }
  const cellproj::MeshCheck check =
    cellproj::keepUsableTetrahedra(cache.vertices, cache.tetrahedra, cache.cellScalars);
  const vtkIdType nonFinite = check.nonFinite, degenerate = check.degenerate,
                  inverted = check.inverted, nonFinitePositions = check.nonFinitePositions;
  cache.scalarRange[0] = check.range[0];
  cache.scalarRange[1] = check.range[1];
  if (nonFinitePositions)
  {
    vtkWarningWithObjectMacro(mapper, << nonFinitePositions
                                      << " tetrahedra have a NaN or infinite point coordinate; "
                                         "they are not rendered.");
  }
  if (nonFinite)
  {
    vtkWarningWithObjectMacro(mapper, << nonFinite
                                      << " tetrahedra have NaN or infinite scalars; they are "
                                         "not rendered.");
  }
  if (degenerate)
  {
    vtkWarningWithObjectMacro(
      mapper, << degenerate << " degenerate (zero-volume) tetrahedra are ignored.");
  }
  if (inverted)
  {
    vtkWarningWithObjectMacro(mapper, << inverted
                                      << " tetrahedra are inverted (negative orientation); "
                                         "they are rendered as if ordered positively.");
  }
  if (cache.tetrahedra.empty())
  {
    vtkWarningWithObjectMacro(mapper, "The input has no usable tetrahedra; nothing to render.");
    return false;
  }
  return true;
}

} // namespace vtkCellProjection
