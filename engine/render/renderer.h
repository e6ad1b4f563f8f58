// The one OpenGL 3.3 core renderer of Tactile, shared by the viewer (a GLFW window) and the
// offscreen path (OSMesa, offscreen.h). It knows nothing about windows: the caller makes a context
// current, constructs a Renderer with that context's GetProcAddress, uploads characters, and
// calls render(scene) each frame into whatever framebuffer is bound.
//
//   Renderer r(glfwGetProcAddress);        // or OffscreenContext::get_proc()
//   int id = r.upload(character);           // bind mesh + skin, once
//   Scene s = ...;                          // compose.h, or built by hand (scene.h)
//   r.render(s, fb_width, fb_height);
//
// Skinning runs on the GPU, in the vertex shader of the lit and the shadow passes
// (shaders/skinned.vert): per frame only the joint matrices (and the overlay colours and the
// penetrating triangles' indices, when any) are uploaded. Per frame and view, front to back
// (llvmpipe's early depth test then skips hidden pixels): lit characters (penetrating triangles
// drawn again in red), the opaque ground grid with contact blobs fading into the background colour,
// planar shadows (stencilled so overlaps do not darken twice; drawn with a coarse proxy of each
// mesh over the same vertices, shadow_proxy.h), the background gradient where nothing was drawn,
// lines (contacts, skeleton), labels.
#pragma once

#include "engine/core/model.h"
#include "engine/render/font.h"
#include "engine/render/gl_loader.h"
#include "engine/render/scene.h"

#include <memory>
#include <string>
#include <string_view>

namespace tactile::render {

/// Source text of an embedded shader (e.g. "skinned.vert"), or empty when there is none.
std::string_view embedded_shader(std::string_view name);

class Renderer {
public:
  /// Needs a current OpenGL 3.3+ core context (with a stencil buffer for the shadows). Loads the
  /// GL entry points through get_proc, compiles the shaders and uploads the font atlas.
  /// Throws tactile::Error when the context is too old or a shader fails (with its log).
  explicit Renderer(GetProcFn get_proc, Font font = Font::load_default());
  /// Frees the GL objects: the same context must still be current.
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Uploads a character's bind mesh, normals and skin (up to 8 influences). Returns the id for
  /// Instance::mesh. Throws tactile::Error when there is no mesh, sizes disagree, or a joint
  /// index is out of range. A mesh without skin data is bound rigidly to joint 0.
  int upload(const Character& c);
  /// Frees an uploaded mesh (unknown ids are ignored).
  void release(int mesh);
  int vertex_count(int mesh) const;
  int triangle_count(int mesh) const;
  int joint_count(int mesh) const;

  /// Draws the scene into the currently bound draw framebuffer (fb_width x fb_height pixels).
  /// Throws tactile::Error for an unknown mesh id, a skinning palette whose size differs from the
  /// mesh's joints, or overlay arrays of the wrong size.
  void render(const Scene& scene, int fb_width, int fb_height);

  const Font& font() const;
  /// The GL version and renderer strings of the context.
  std::string gl_description() const;
  const Gl& gl() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

} // namespace tactile::render
