// SPDX-License-Identifier: BSD-3-Clause
#include "vtkCellProjectionDisplay.h"

#include "vtkOpenGLError.h" // the OpenGL API (glew before VTK 9.4, glad after)
#include "vtkOpenGLQuadHelper.h"
#include "vtkOpenGLRenderWindow.h"
#include "vtkOpenGLShaderCache.h"
#include "vtkOpenGLState.h"
#include "vtkRenderer.h"
#include "vtkShaderProgram.h"
#include "vtkTextureObject.h"

namespace vtkCellProjection
{

namespace
{
// The quad helper's vertex shader spans the viewport with texCoord from 0
// to 1, so at the centre of pixel i texCoord * size is i + 0.5: texelFetch
// of its floor reads texel i, whatever the viewport's place in the window.
const char* const ImageFS = R"(//VTK::System::Dec
in vec2 texCoord;
uniform sampler2D image;
uniform vec2 size;
uniform float depth;
//VTK::Output::Dec
void main()
{
  gl_FragData[0] = texelFetch(image, ivec2(texCoord * size), 0);
  gl_FragDepth = depth;
}
)";
} // namespace

PixelExactDisplay::PixelExactDisplay() = default;
PixelExactDisplay::~PixelExactDisplay() = default;

bool PixelExactDisplay::Draw(
  vtkRenderer* ren, const unsigned char* rgba, int width, int height, float depth)
{
  auto* win = vtkOpenGLRenderWindow::SafeDownCast(ren->GetRenderWindow());
  if (!win)
    return false;
  this->Texture->SetContext(win);
  this->Texture->SetMinificationFilter(vtkTextureObject::Nearest);
  this->Texture->SetMagnificationFilter(vtkTextureObject::Nearest);
  this->Texture->SetWrapS(vtkTextureObject::ClampToEdge);
  this->Texture->SetWrapT(vtkTextureObject::ClampToEdge);
  if (!this->Texture->Create2DFromRaw(
        width, height, 4, VTK_UNSIGNED_CHAR, const_cast<unsigned char*>(rgba)) ||
    !this->Texture->GetHandle())
    return false;
  if (!this->Quad)
    this->Quad.reset(new vtkOpenGLQuadHelper(win, nullptr, ImageFS, nullptr));
  if (!this->Quad->Program)
    return false;
  win->GetShaderCache()->ReadyShaderProgram(this->Quad->Program);

  vtkOpenGLState* state = win->GetState();
  vtkOpenGLState::ScopedglEnableDisable blend(state, GL_BLEND);
  vtkOpenGLState::ScopedglBlendFuncSeparate blendFunc(state);
  vtkOpenGLState::ScopedglDepthMask depthMask(state);
  state->vtkglEnable(GL_BLEND);
  // Premultiplied colour over what is drawn.
  state->vtkglBlendFuncSeparate(GL_ONE, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  state->vtkglDepthMask(GL_FALSE);

  this->Texture->Activate();
  if (this->Texture->GetTextureUnit() < 0)
    return false;
  this->Quad->Program->SetUniformi("image", this->Texture->GetTextureUnit());
  const float size[2] = {static_cast<float>(width), static_cast<float>(height)};
  this->Quad->Program->SetUniform2f("size", size);
  this->Quad->Program->SetUniformf("depth", depth);
  this->Quad->Render();
  this->Texture->Deactivate();
  return true;
}

void PixelExactDisplay::ReleaseGraphicsResources(vtkWindow* win)
{
  this->Texture->ReleaseGraphicsResources(win);
  // The quad helper's program and vertex array belong to the context.
  this->Quad.reset();
}

} // namespace vtkCellProjection
