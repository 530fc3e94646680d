#pragma once
// The OpenGL entry points the renderer uses, looked up through OSMesaGetProcAddress rather than
// linked by name: in a process that also loads libGL (a windowed tool, say), the global gl*
// symbols may belong to that library's dispatcher and not reach the OSMesa context. The
// prototypes from the Mesa headers give each pointer its exact type.

#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>  // includes GL/gl.h and GL/glext.h

#include <stdexcept>
#include <string>

namespace largesteps::engine::render {

// clang-format off
#define LARGESTEPS_GL_FUNCTIONS(X)                                                          \
  X(ActiveTexture) X(AttachShader) X(BindBuffer) X(BindFramebuffer) X(BindRenderbuffer)     \
  X(BindTexture) X(BindVertexArray) X(BlitFramebuffer) X(BufferData)                        \
  X(CheckFramebufferStatus) X(Clear) X(ClearColor) X(CompileShader) X(CreateProgram)        \
  X(CreateShader) X(DeleteBuffers) X(DeleteFramebuffers) X(DeleteProgram)                   \
  X(DeleteRenderbuffers) X(DeleteShader) X(DeleteTextures) X(DeleteVertexArrays)            \
  X(DepthFunc) X(Disable) X(DrawArrays) X(DrawBuffer) X(Enable) X(EnableVertexAttribArray)  \
  X(FramebufferRenderbuffer) X(FramebufferTexture2D) X(GenBuffers) X(GenFramebuffers)       \
  X(GenRenderbuffers) X(GenTextures) X(GenVertexArrays) X(GetError) X(GetIntegerv)          \
  X(GetProgramInfoLog) X(GetProgramiv) X(GetShaderInfoLog) X(GetShaderiv) X(GetString)      \
  X(GetUniformLocation) X(LinkProgram) X(PixelStorei) X(PolygonOffset) X(ReadBuffer)        \
  X(ReadPixels) X(RenderbufferStorage) X(RenderbufferStorageMultisample) X(ShaderSource)    \
  X(TexImage2D) X(TexParameterfv) X(TexParameteri) X(Uniform1f) X(Uniform1i) X(Uniform3f)   \
  X(UniformMatrix4fv) X(UseProgram) X(VertexAttribPointer) X(Viewport)
// clang-format on

// gl.Name(...) calls glName of the current OSMesa context.
struct GlFunctions {
#define LARGESTEPS_GL_DECLARE(name) decltype(&::gl##name) name = nullptr;
  LARGESTEPS_GL_FUNCTIONS(LARGESTEPS_GL_DECLARE)
#undef LARGESTEPS_GL_DECLARE

  // Needs a current context. Throws std::runtime_error naming the first missing function.
  void load() {
#define LARGESTEPS_GL_LOAD(name)                                             \
  name = reinterpret_cast<decltype(name)>(OSMesaGetProcAddress("gl" #name)); \
  if (name == nullptr)                                                       \
    throw std::runtime_error("OSMesa has no OpenGL function gl" #name);
    LARGESTEPS_GL_FUNCTIONS(LARGESTEPS_GL_LOAD)
#undef LARGESTEPS_GL_LOAD
  }
};

}  // namespace largesteps::engine::render
