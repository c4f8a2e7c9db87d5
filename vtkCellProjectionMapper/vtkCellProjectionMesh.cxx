#include "vtkCellProjectionMesh.h"

#include "vtkAbstractMapper.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkCellType.h"
#include "vtkDataArray.h"
#include "vtkDataSetTriangleFilter.h"
#include "vtkIdList.h"
#include "vtkMath.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkSmartPointer.h"
#include "vtkUnstructuredGrid.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnstructuredGridVolumeMapper.h"

#include <cmath>

namespace vtkCellProjection
{

cellproj::Mesh MeshCache::view() const
{
  return cellproj::meshView(vertices, tetrahedra, cellScalars, version);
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

// Calls f(cell, type, npts, pts) for every cell; straight from the cell
// array for unstructured grids (no per-cell copies), else through the
// generic interface.
template <class F>
void ForEachCell(vtkDataSet* ds, F&& f)
{
  auto* ug = vtkUnstructuredGrid::SafeDownCast(ds);
  if (ug && ug->GetCells() && ug->GetCellTypesArray())
  {
    vtkCellArray* cells = ug->GetCells();
    vtkUnsignedCharArray* types = ug->GetCellTypesArray();
    for (vtkIdType i = 0; i < cells->GetNumberOfCells(); ++i)
    {
      vtkIdType n;
      const vtkIdType* pts;
      cells->GetCellAtId(i, n, pts);
      f(i, static_cast<int>(types->GetValue(i)), n, pts);
    }
    return;
  }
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
    vtkWarningWithObjectMacro(self, << c.badIds
                                    << " cell(s) reference point ids outside [0, "
                                    << input->GetNumberOfPoints() << "); they are ignored.");
    ds = DropBadCells(input);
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

double SignedVolume6(const cellproj::Vertex* v, const cellproj::Tetrahedron& t)
{
  const cellproj::Vertex& a = v[t.v[0]];
  double e[3][3];
  for (int i = 0; i < 3; ++i)
  {
    const cellproj::Vertex& b = v[t.v[i + 1]];
    e[i][0] = static_cast<double>(b.x) - a.x;
    e[i][1] = static_cast<double>(b.y) - a.y;
    e[i][2] = static_cast<double>(b.z) - a.z;
  }
  return vtkMath::Determinant3x3(e[0], e[1], e[2]);
}

double LongestEdge(const cellproj::Vertex* v, const cellproj::Tetrahedron& t)
{
  double m = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j)
    {
      const double dx = v[t.v[i]].x - v[t.v[j]].x, dy = v[t.v[i]].y - v[t.v[j]].y,
                   dz = v[t.v[i]].z - v[t.v[j]].z;
      m = std::max(m, dx * dx + dy * dy + dz * dz);
    }
  return std::sqrt(m);
}

} // namespace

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
    vtkWarningWithObjectMacro(mapper, "Scalars '" << (inScalars->GetName() ? inScalars->GetName() : "")
                                                  << "' have " << inScalars->GetNumberOfComponents()
                                                  << " components; rendering component 0.");
  }

  vtkSmartPointer<vtkDataSet> ds = UsableGrid(mapper, input);
  vtkDataArray* scalars = vtkAbstractMapper::GetScalars(ds, mapper->GetScalarMode(),
    mapper->GetArrayAccessMode(), mapper->GetArrayId(), mapper->GetArrayName(), cellFlag);
  if (!scalars)
  {
    vtkErrorWithObjectMacro(mapper, "The scalars were lost while tetrahedralizing the input.");
    return false;
  }

  const vtkIdType np = ds->GetNumberOfPoints();
  cache.vertices.resize(np);
  for (vtkIdType i = 0; i < np; ++i)
  {
    double p[3];
    ds->GetPoint(i, p);
    const float s = cellFlag ? 0.0f : static_cast<float>(scalars->GetComponent(i, 0));
    cache.vertices[i] = {static_cast<float>(p[0]), static_cast<float>(p[1]),
      static_cast<float>(p[2]), s};
  }

  vtkIdType nonFinite = 0, degenerate = 0, inverted = 0;
  double range[2] = {VTK_DOUBLE_MAX, -VTK_DOUBLE_MAX};
  cache.tetrahedra.reserve(ds->GetNumberOfCells());
  ForEachCell(ds, [&](vtkIdType c, int type, vtkIdType n, const vtkIdType* ids) {
    if (type != VTK_TETRA || n != 4)
      return;
    cellproj::Tetrahedron t;
    for (int k = 0; k < 4; ++k)
      t.v[k] = static_cast<int32_t>(ids[k]);
    bool finite = true;
    float cs = 0.0f;
    if (cellFlag)
    {
      cs = static_cast<float>(scalars->GetComponent(c, 0));
      finite = std::isfinite(cs);
    }
    else
    {
      for (int k = 0; k < 4; ++k)
        finite = finite && std::isfinite(cache.vertices[t.v[k]].s);
    }
    if (!finite)
    {
      ++nonFinite;
      return;
    }
    const double v6 = SignedVolume6(cache.vertices.data(), t);
    const double l = LongestEdge(cache.vertices.data(), t);
    if (!(std::fabs(v6) > 1e-12 * l * l * l))
    {
      ++degenerate;
      return;
    }
    inverted += v6 < 0;
    cache.tetrahedra.push_back(t);
    if (cellFlag)
    {
      cache.cellScalars.push_back(cs);
      range[0] = std::min(range[0], static_cast<double>(cs));
      range[1] = std::max(range[1], static_cast<double>(cs));
    }
    else
      for (int k = 0; k < 4; ++k)
      {
        range[0] = std::min(range[0], static_cast<double>(cache.vertices[t.v[k]].s));
        range[1] = std::max(range[1], static_cast<double>(cache.vertices[t.v[k]].s));
      }
  });
  cache.scalarRange[0] = range[0];
  cache.scalarRange[1] = range[1];
  if (nonFinite)
  {
    vtkWarningWithObjectMacro(mapper, << nonFinite
                                      << " tetrahedra have NaN or infinite scalars; they are "
                                         "not rendered.");
  }
  if (degenerate)
  {
    vtkWarningWithObjectMacro(mapper, << degenerate
                                      << " degenerate (zero-volume) tetrahedra are ignored.");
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
