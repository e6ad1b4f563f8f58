// The OpenGL 3.3 core functions the renderer calls, loaded through the current context's
// GetProcAddress (OSMesaGetProcAddress offscreen, glfwGetProcAddress in the viewer).
//
// Why a table and not direct calls: the tactile binary links both libOpenGL (GLFW) and libOSMesa;
// direct gl* calls resolve to whichever library comes first and silently do nothing under the
// other context (docs/TOOLCHAIN pitfall 2). Every GL call in engine/render goes through a Gl
// table loaded from the context that is current when the table is loaded.
#pragma once

#include <GL/glcorearb.h>

#include <string>

namespace tactile::render {

/// A GL entry point as returned by GetProcAddress (same type as GLFWglproc and OSMESAproc).
using GlProc = void (*)();
/// glfwGetProcAddress and OSMesaGetProcAddress both have this type.
using GetProcFn = GlProc (*)(const char* name);

// X(type, name): every function is loaded as "gl" #name into the member `name`.
#define TACTILE_GL_FUNCTIONS(X)                                                                    \
  X(PFNGLGETERRORPROC, GetError)                                                                   \
  X(PFNGLGETSTRINGPROC, GetString)                                                                 \
  X(PFNGLGETINTEGERVPROC, GetIntegerv)                                                             \
  X(PFNGLVIEWPORTPROC, Viewport)                                                                   \
  X(PFNGLSCISSORPROC, Scissor)                                                                     \
  X(PFNGLENABLEPROC, Enable)                                                                       \
  X(PFNGLDISABLEPROC, Disable)                                                                     \
  X(PFNGLCULLFACEPROC, CullFace)                                                                   \
  X(PFNGLCLEARCOLORPROC, ClearColor)                                                               \
  X(PFNGLCLEARDEPTHPROC, ClearDepth)                                                               \
  X(PFNGLCLEARSTENCILPROC, ClearStencil)                                                           \
  X(PFNGLCLEARPROC, Clear)                                                                         \
  X(PFNGLDEPTHMASKPROC, DepthMask)                                                                 \
  X(PFNGLDEPTHFUNCPROC, DepthFunc)                                                                 \
  X(PFNGLCOLORMASKPROC, ColorMask)                                                                 \
  X(PFNGLBLENDFUNCSEPARATEPROC, BlendFuncSeparate)                                                 \
  X(PFNGLSTENCILFUNCPROC, StencilFunc)                                                             \
  X(PFNGLSTENCILOPPROC, StencilOp)                                                                 \
  X(PFNGLSTENCILMASKPROC, StencilMask)                                                             \
  X(PFNGLPOLYGONOFFSETPROC, PolygonOffset)                                                         \
  X(PFNGLFINISHPROC, Finish)                                                                       \
  X(PFNGLPIXELSTOREIPROC, PixelStorei)                                                             \
  X(PFNGLREADPIXELSPROC, ReadPixels)                                                               \
  X(PFNGLREADBUFFERPROC, ReadBuffer)                                                               \
  X(PFNGLCREATESHADERPROC, CreateShader)                                                           \
  X(PFNGLSHADERSOURCEPROC, ShaderSource)                                                           \
  X(PFNGLCOMPILESHADERPROC, CompileShader)                                                         \
  X(PFNGLGETSHADERIVPROC, GetShaderiv)                                                             \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                                                   \
  X(PFNGLDELETESHADERPROC, DeleteShader)                                                           \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram)                                                         \
  X(PFNGLATTACHSHADERPROC, AttachShader)                                                           \
  X(PFNGLLINKPROGRAMPROC, LinkProgram)                                                             \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                                                           \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                                                 \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                                                         \
  X(PFNGLUSEPROGRAMPROC, UseProgram)                                                               \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                                               \
  X(PFNGLUNIFORM1IPROC, Uniform1i)                                                                 \
  X(PFNGLUNIFORM1FPROC, Uniform1f)                                                                 \
  X(PFNGLUNIFORM2FPROC, Uniform2f)                                                                 \
  X(PFNGLUNIFORM3FPROC, Uniform3f)                                                                 \
  X(PFNGLUNIFORM4FPROC, Uniform4f)                                                                 \
  X(PFNGLUNIFORM4FVPROC, Uniform4fv)                                                               \
  X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)                                                   \
  X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                                                     \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                                                     \
  X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                                               \
  X(PFNGLGENBUFFERSPROC, GenBuffers)                                                               \
  X(PFNGLBINDBUFFERPROC, BindBuffer)                                                               \
  X(PFNGLBUFFERDATAPROC, BufferData)                                                               \
  X(PFNGLBUFFERSUBDATAPROC, BufferSubData)                                                         \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                                                         \
  X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)                                             \
  X(PFNGLVERTEXATTRIBIPOINTERPROC, VertexAttribIPointer)                                           \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)                                     \
  X(PFNGLDRAWARRAYSPROC, DrawArrays)                                                               \
  X(PFNGLDRAWELEMENTSPROC, DrawElements)                                                           \
  X(PFNGLGENTEXTURESPROC, GenTextures)                                                             \
  X(PFNGLBINDTEXTUREPROC, BindTexture)                                                             \
  X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                                                         \
  X(PFNGLTEXIMAGE2DPROC, TexImage2D)                                                               \
  X(PFNGLTEXPARAMETERIPROC, TexParameteri)                                                         \
  X(PFNGLTEXBUFFERPROC, TexBuffer)                                                                 \
  X(PFNGLGENERATEMIPMAPPROC, GenerateMipmap)                                                       \
  X(PFNGLDELETETEXTURESPROC, DeleteTextures)                                                       \
  X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)                                                     \
  X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                                                     \
  X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer)                                     \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)                                       \
  X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)                                               \
  X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers)                                                   \
  X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer)                                                   \
  X(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage)                                             \
  X(PFNGLRENDERBUFFERSTORAGEMULTISAMPLEPROC, RenderbufferStorageMultisample)                       \
  X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)                                             \
  X(PFNGLBLITFRAMEBUFFERPROC, BlitFramebuffer)                                                     \
  X(PFNGLTRANSFORMFEEDBACKVARYINGSPROC, TransformFeedbackVaryings)                                 \
  X(PFNGLBEGINTRANSFORMFEEDBACKPROC, BeginTransformFeedback)                                       \
  X(PFNGLENDTRANSFORMFEEDBACKPROC, EndTransformFeedback)                                           \
  X(PFNGLBINDBUFFERRANGEPROC, BindBufferRange)

/// The loaded entry points. Call as gl.Viewport(...). Valid only while the context that was
/// current at load() time is current.
struct Gl {
#define TACTILE_GL_MEMBER(type, name) type name = nullptr;
  TACTILE_GL_FUNCTIONS(TACTILE_GL_MEMBER)
#undef TACTILE_GL_MEMBER

  /// Loads every entry point through get_proc from the current context and checks that the
  /// context is OpenGL 3.3 or newer. Throws tactile::Error naming the missing functions (or the
  /// too-old version) when it cannot.
  void load(GetProcFn get_proc);
  /// "4.5 (Core Profile) Mesa 22.3.6, llvmpipe (LLVM ...)" style description of the context.
  std::string describe() const;
  /// Throws tactile::Error("OpenGL error 0x... during WHAT") when glGetError reports one.
  void check(const char* what) const;
};

} // namespace tactile::render
