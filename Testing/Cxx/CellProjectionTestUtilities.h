// SPDX-License-Identifier: BSD-3-Clause
// Small helpers for the non-baseline VTK tests.
#ifndef CellProjectionTestUtilities_h
#define CellProjectionTestUtilities_h

#include "vtkAbstractVolumeMapper.h"
#include "vtkColorTransferFunction.h"
#include "vtkDataSetTriangleFilter.h"
#include "vtkImageData.h"
#include "vtkPiecewiseFunction.h"
#include "vtkRenderer.h"
#include "vtkVolume.h"
#include "vtkVolumeProperty.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkRenderWindow.h"
#include "vtkSmartPointer.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnstructuredGrid.h"
#include "vtkWindowToImageFilter.h"

#include <algorithm>
#include <array>
#include <initializer_list>
#include <cstdlib>

namespace CellProjectionTest
{
// A tetrahedra-only copy of the data set (vtkDataSetTriangleFilter).
inline vtkSmartPointer<vtkUnstructuredGrid> Tetrahedralize(vtkDataSet* input)
{
  vtkNew<vtkDataSetTriangleFilter> tet;
  tet->SetInputData(input);
  tet->TetrahedraOnlyOn();
  tet->Update();
  auto out = vtkSmartPointer<vtkUnstructuredGrid>::New();
  out->DeepCopy(tet->GetOutput());
  return out;
}

// A size x size window with one volume rendered by mapper. Transfer-function
// nodes are (scalar, r, g, b, opacity): opacity nodes sit at colour nodes,
// as the ray-cast comparisons need. The camera is reset on the volume.
struct VolumeScene
{
  vtkNew<vtkColorTransferFunction> ctf;
  vtkNew<vtkPiecewiseFunction> otf;
  vtkNew<vtkVolumeProperty> prop;
  vtkNew<vtkVolume> vol;
  vtkNew<vtkRenderer> ren;
  vtkNew<vtkRenderWindow> win;

  VolumeScene(
    vtkAbstractVolumeMapper* mapper, int size, std::initializer_list<std::array<double, 5>> nodes)
  {
    for (const auto& n : nodes)
    {
      ctf->AddRGBPoint(n[0], n[1], n[2], n[3]);
      otf->AddPoint(n[0], n[4]);
    }
    prop->SetColor(ctf);
    prop->SetScalarOpacity(otf);
    vol->SetMapper(mapper);
    vol->SetProperty(prop);
    ren->AddVolume(vol);
    win->SetSize(size, size);
    win->SetMultiSamples(0);
    win->AddRenderer(ren);
    ren->ResetCamera();
  }
};

// The window's pixels (RGB, bottom row first).
inline vtkSmartPointer<vtkImageData> Grab(vtkRenderWindow* win)
{
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(win);
  grab->ReadFrontBufferOff();
  grab->SetInputBufferTypeToRGB();
  grab->Update();
  auto img = vtkSmartPointer<vtkImageData>::New();
  img->DeepCopy(grab->GetOutput());
  return img;
}

inline const unsigned char* Pixel(vtkImageData* img, int i, int j)
{
  return static_cast<unsigned char*>(img->GetScalarPointer(i, j, 0));
}

inline int MaxDifference(vtkImageData* a, vtkImageData* b)
{
  auto* pa = vtkUnsignedCharArray::SafeDownCast(a->GetPointData()->GetScalars());
  auto* pb = vtkUnsignedCharArray::SafeDownCast(b->GetPointData()->GetScalars());
  int m = 0;
  for (vtkIdType i = 0; i < pa->GetNumberOfValues() && i < pb->GetNumberOfValues(); ++i)
    m = std::max(m, std::abs(int(pa->GetValue(i)) - int(pb->GetValue(i))));
  return m;
}

// Pixels that differ from the background colour of the renderer.
inline int CountNonBackground(vtkImageData* img, const unsigned char bg[3])
{
  int dims[3];
  img->GetDimensions(dims);
  int n = 0;
  for (int j = 0; j < dims[1]; ++j)
    for (int i = 0; i < dims[0]; ++i)
    {
      const unsigned char* p = Pixel(img, i, j);
      n += std::abs(p[0] - bg[0]) + std::abs(p[1] - bg[1]) + std::abs(p[2] - bg[2]) > 3;
    }
  return n;
}
}

#endif
