// SPDX-License-Identifier: BSD-3-Clause
#include "CellProjectionReferenceBaseline.h"

#include "Reference.h"
#include "vtkCellProjectionView.h"

#include "vtkAbstractMapper.h"
#include "vtkCellType.h"
#include "vtkColorTransferFunction.h"
#include "vtkDataArray.h"
#include "vtkIdList.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPointData.h"
#include "vtkRenderer.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnstructuredGrid.h"
#include "vtkUnstructuredGridVolumeMapper.h"
#include "vtkVolume.h"
#include "vtkVolumeProperty.h"

#include <algorithm>
#include <cmath>
#include <set>

namespace CellProjectionScenes
{

vtkSmartPointer<vtkImageData> RenderReference(
  vtkRenderer* ren, vtkVolume* volume, int width, int height)
{
  auto* mapper = vtkUnstructuredGridVolumeMapper::SafeDownCast(volume->GetMapper());
  mapper->GetInputAlgorithm()->UpdateWholeExtent();
  auto* ug = vtkUnstructuredGrid::SafeDownCast(mapper->GetInputDataObject(0, 0));
  int cellFlag = 0;
  vtkDataArray* s = vtkAbstractMapper::GetScalars(ug, mapper->GetScalarMode(),
    mapper->GetArrayAccessMode(), mapper->GetArrayId(), mapper->GetArrayName(), cellFlag);

  std::vector<cellproj::Vertex> vertices(ug->GetNumberOfPoints());
  for (vtkIdType i = 0; i < ug->GetNumberOfPoints(); ++i)
  {
    double p[3];
    ug->GetPoint(i, p);
    vertices[i] = {static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2]),
      cellFlag ? 0.0f : static_cast<float>(s->GetComponent(i, 0))};
  }
  std::vector<cellproj::Tetrahedron> tets;
  std::vector<float> cellScalars;
  vtkNew<vtkIdList> ids;
  for (vtkIdType c = 0; c < ug->GetNumberOfCells(); ++c)
  {
    if (ug->GetCellType(c) != VTK_TETRA)
      continue;
    ug->GetCellPoints(c, ids);
    tets.push_back({{static_cast<int32_t>(ids->GetId(0)), static_cast<int32_t>(ids->GetId(1)),
      static_cast<int32_t>(ids->GetId(2)), static_cast<int32_t>(ids->GetId(3))}});
    if (cellFlag)
      cellScalars.push_back(static_cast<float>(s->GetComponent(c, 0)));
  }
  const cellproj::Mesh mesh = cellproj::meshView(vertices, tets, cellScalars);

  // The scenes' transfer functions are piecewise linear in RGB.
  vtkVolumeProperty* prop = volume->GetProperty();
  vtkColorTransferFunction* ctf = prop->GetRGBTransferFunction(0);
  vtkPiecewiseFunction* otf = prop->GetScalarOpacity(0);
  std::set<double> xs;
  double n[6];
  for (int i = 0; i < ctf->GetSize(); ++i)
    ctf->GetNodeValue(i, n), xs.insert(n[0]);
  for (int i = 0; i < otf->GetSize(); ++i)
    otf->GetNodeValue(i, n), xs.insert(n[0]);
  cellproj::ColorMap cm;
  for (double x : xs)
  {
    double rgb[3];
    ctf->GetColor(x, rgb);
    cm.nodes.push_back(
      {x, static_cast<float>(rgb[0]), static_cast<float>(rgb[1]), static_cast<float>(rgb[2]),
        static_cast<float>(otf->GetValue(x) / prop->GetScalarOpacityUnitDistance(0))});
  }

  // The camera as the mapper reads it (vtkCellProjectionView.cxx).
  cellproj::View view;
  vtkCellProjection::MakeView(ren, volume, width, height, view);

  const cellproj::Image img = reference::render(mesh, cm, view, 40);

  // Premultiplied colour over the background, to 8 bits.
  double bg[3];
  ren->GetBackground(bg);
  auto out = vtkSmartPointer<vtkImageData>::New();
  out->SetDimensions(width, height, 1);
  out->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  auto* px = static_cast<unsigned char*>(out->GetScalarPointer());
  for (size_t p = 0; p < static_cast<size_t>(width) * height; ++p)
    for (int k = 0; k < 3; ++k)
    {
      const double v = img.rgba[4 * p + k] + (1.0 - img.rgba[4 * p + 3]) * bg[k];
      px[3 * p + k] = static_cast<unsigned char>(std::min(255.0, std::max(0.0, v * 255.0 + 0.5)));
    }
  return out;
}

} // namespace CellProjectionScenes
