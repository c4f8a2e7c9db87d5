// SPDX-License-Identifier: BSD-3-Clause
// Draws the engine's image into the renderer's viewport, one texel in
// exactly one pixel: no stretch, no filtering, no halo at the silhouette.
// vtkRayCastImageDisplayHelper maps the first and last texel centres to the
// viewport's edges and filters bilinearly, which stretches an N-pixel image
// by N/(N-1) and spreads each silhouette pixel into its neighbour; it stays
// in use for images smaller than the viewport (ImageSampleDistance > 1).
#ifndef vtkCellProjectionDisplay_h
#define vtkCellProjectionDisplay_h

#include "vtkNew.h"

#include <memory>

class vtkOpenGLQuadHelper;
class vtkRenderer;
class vtkTextureObject;
class vtkWindow;

namespace vtkCellProjection
{

class PixelExactDisplay
{
public:
  PixelExactDisplay();
  ~PixelExactDisplay();

  // Blends the premultiplied RGBA8 image (width x height, the viewport's
  // size, rows bottom-up) over the framebuffer at window depth `depth`
  // (in (0, 1]; the depth test as the renderer left it, no depth writes).
  // False, with nothing drawn, when the window cannot make the texture.
  bool Draw(vtkRenderer* ren, const unsigned char* rgba, int width, int height, float depth);

  void ReleaseGraphicsResources(vtkWindow* win);

private:
  vtkNew<vtkTextureObject> Texture;
  std::unique_ptr<vtkOpenGLQuadHelper> Quad;
};

} // namespace vtkCellProjection

#endif
