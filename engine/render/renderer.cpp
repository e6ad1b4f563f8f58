#include "engine/render/renderer.h"

#include "engine/render/label_layout.h"

#include "engine/core/error.h"
#include "engine/render/shaders_embedded.h"
#include "engine/render/shadow_proxy.h"

#include <glm/gtc/type_ptr.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <unordered_map>

namespace tactile::render {

std::string_view embedded_shader(std::string_view name) {
  for (const auto& f : embedded::kShaders)
    if (name == f.name) return f.source;
  return {};
}

namespace {

// Texture units.
constexpr int kUnitPalette = 0, kUnitOverlay = 1, kUnitAtlas = 3;

struct MeshVertex {
  float position[3];
  float normal[3];
  uint16_t joints[8];
  float weights[8];
};

struct ScreenVertex {
  float x, y, u, v;
  Rgba color;
};

struct LineVertex {
  float clip[4];
  Rgba color;
};

glm::vec3 rgb(const Rgba& c) {
  return glm::vec3(c.r, c.g, c.b) / 255.0f;
}
// sRGB to the shaders' linear space (gamma 2, matching skinned.frag's output).
glm::vec3 linear(const Rgba& c) {
  glm::vec3 v = rgb(c);
  return v * v;
}
// Solid (untextured) screen quads carry this uv.
constexpr glm::vec2 kSolidUv{-1.0f, -1.0f};

class Program {
public:
  GLuint id = 0;
  GLint loc(const Gl& gl, const char* name) {
    auto it = cache_.find(name);
    if (it != cache_.end()) return it->second;
    GLint l = gl.GetUniformLocation(id, name);
    cache_.emplace(name, l);
    return l;
  }

private:
  std::unordered_map<std::string, GLint> cache_;
};

GLuint compile(const Gl& gl, GLenum type, const char* name) {
  std::string_view src = embedded_shader(name);
  if (src.empty()) throw Error(std::string("shaders/") + name, "not embedded in this build");
  GLuint s = gl.CreateShader(type);
  const char* text = src.data();
  GLint len = GLint(src.size());
  gl.ShaderSource(s, 1, &text, &len);
  gl.CompileShader(s);
  GLint ok = 0;
  gl.GetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096] = {0};
    gl.GetShaderInfoLog(s, sizeof log - 1, nullptr, log);
    gl.DeleteShader(s);
    throw Error(std::string("shaders/") + name, std::string("does not compile: ") + log);
  }
  return s;
}

Program link(const Gl& gl, const char* vert, const char* frag) {
  GLuint vs = compile(gl, GL_VERTEX_SHADER, vert);
  GLuint fs = compile(gl, GL_FRAGMENT_SHADER, frag);
  Program p;
  p.id = gl.CreateProgram();
  gl.AttachShader(p.id, vs);
  gl.AttachShader(p.id, fs);
  gl.LinkProgram(p.id);
  gl.DeleteShader(vs);
  gl.DeleteShader(fs);
  GLint ok = 0;
  gl.GetProgramiv(p.id, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096] = {0};
    gl.GetProgramInfoLog(p.id, sizeof log - 1, nullptr, log);
    gl.DeleteProgram(p.id);
    throw Error(std::string("shaders/") + vert + " + " + frag, std::string("do not link: ") + log);
  }
  return p;
}

// A buffer texture (TBO) whose storage is replaced on every upload.
struct BufferTexture {
  GLuint buffer = 0, texture = 0;
  GLenum format = GL_RGBA32F;
  void create(const Gl& gl, GLenum fmt) {
    format = fmt;
    gl.GenBuffers(1, &buffer);
    gl.GenTextures(1, &texture);
    gl.BindBuffer(GL_TEXTURE_BUFFER, buffer);
    static const float zero[4] = {0, 0, 0, 0};
    gl.BufferData(GL_TEXTURE_BUFFER, sizeof zero, zero, GL_STREAM_DRAW);
    gl.BindTexture(GL_TEXTURE_BUFFER, texture);
    gl.TexBuffer(GL_TEXTURE_BUFFER, format, buffer);
  }
  void upload(const Gl& gl, int unit, const void* data, size_t bytes) {
    gl.BindBuffer(GL_TEXTURE_BUFFER, buffer);
    gl.BufferData(GL_TEXTURE_BUFFER, GLsizeiptr(bytes), data, GL_STREAM_DRAW);
    gl.ActiveTexture(GLenum(GL_TEXTURE0 + unit));
    gl.BindTexture(GL_TEXTURE_BUFFER, texture);
    gl.TexBuffer(GL_TEXTURE_BUFFER, format, buffer);
  }
  void destroy(const Gl& gl) {
    if (texture) gl.DeleteTextures(1, &texture);
    if (buffer) gl.DeleteBuffers(1, &buffer);
    texture = buffer = 0;
  }
};

// Which faces the lit pass may cull: a closed mesh whose every directed edge appears once and
// is matched by its reverse (consistently wound) never shows its inner side, so back faces can
// be skipped before rasterisation (about half the triangle setup work). GL_BACK when the
// winding is counter-clockwise outwards (positive signed volume), GL_FRONT when inwards, 0 for
// open or inconsistent meshes (drawn two-sided).
GLenum cull_mode(const Mesh& mesh) {
  std::unordered_map<uint64_t, int> edges;
  edges.reserve(mesh.triangles.size() * 3);
  auto key = [](uint32_t a, uint32_t b) { return (uint64_t(a) << 32) | b; };
  double volume = 0;
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k)
      if (++edges[key(t[size_t(k)], t[size_t((k + 1) % 3)])] > 1) return 0;
    const Vec3 &a = mesh.positions[t[0]], &b = mesh.positions[t[1]], &c = mesh.positions[t[2]];
    volume += double(a.dot(b.cross(c)));
  }
  for (const auto& [e, n] : edges)
    if (edges.find((e << 32) | (e >> 32)) == edges.end()) return 0;
  if (volume == 0) return 0;
  return volume > 0 ? GL_BACK : GL_FRONT;
}

} // namespace

struct Renderer::Impl {
  struct GpuMesh {
    GLuint vao = 0, vbo = 0, ebo = 0;
    GLuint shadow_vao = 0, shadow_ebo = 0; // the coarse shadow triangles (shadow_proxy.h)
    GLenum cull = 0; // GL_BACK / GL_FRONT for closed, consistently wound meshes, 0 = none
    std::vector<uint32_t> indices; // the triangles, for the penetration pass's index lists
    int vertices = 0, triangles = 0, shadow_triangles = 0, joints = 0, influences = 4;
    float height = 1.0f;
    bool alive = false;
  };

  Gl gl;
  Font font;
  Program lit, shadow, ground, screen, solid, line;
  std::vector<GpuMesh> meshes;
  BufferTexture palette, overlay;
  GLuint ground_vao = 0, ground_vbo = 0;
  GLuint screen_vao = 0, screen_vbo = 0, atlas = 0;
  GLuint line_vao = 0, line_vbo = 0;
  GLuint pen_vao = 0, pen_ebo = 0; // the penetrating triangles of the frame (index lists)
  // Per-frame scratch, kept to avoid reallocations.
  std::vector<float> palette_rows;
  std::vector<ScreenVertex> screen_verts;
  std::vector<LineVertex> line_verts;
  std::vector<TextQuad> quads;

  explicit Impl(Font f) : font(std::move(f)) {}

  const GpuMesh& mesh(int id) const {
    if (id < 0 || id >= int(meshes.size()) || !meshes[size_t(id)].alive)
      throw Error("renderer: unknown mesh id " + std::to_string(id));
    return meshes[size_t(id)];
  }

  void init() {
    lit = link(gl, "skinned.vert", "skinned.frag");
    shadow = link(gl, "skinned.vert", "shadow.frag");
    ground = link(gl, "ground.vert", "ground.frag");
    screen = link(gl, "screen.vert", "screen.frag");
    solid = link(gl, "screen.vert", "solid.frag");
    line = link(gl, "line.vert", "line.frag");
    palette.create(gl, GL_RGBA32F);
    overlay.create(gl, GL_RGBA8);
    gl.GetIntegerv(GL_MAX_TEXTURE_BUFFER_SIZE, &max_tbo_texels);

    for (Program* p : {&lit, &shadow}) {
      gl.UseProgram(p->id);
      gl.Uniform1i(p->loc(gl, "u_palette"), kUnitPalette);
      gl.Uniform1i(p->loc(gl, "u_overlay"), kUnitOverlay);
    }
    gl.UseProgram(screen.id);
    gl.Uniform1i(screen.loc(gl, "u_atlas"), kUnitAtlas);
    gl.UseProgram(0);

    static const float corners[] = {-1, -1, 1, -1, 1, 1, -1, -1, 1, 1, -1, 1};
    gl.GenVertexArrays(1, &ground_vao);
    gl.GenBuffers(1, &ground_vbo);
    gl.BindVertexArray(ground_vao);
    gl.BindBuffer(GL_ARRAY_BUFFER, ground_vbo);
    gl.BufferData(GL_ARRAY_BUFFER, sizeof corners, corners, GL_STATIC_DRAW);
    gl.EnableVertexAttribArray(0);
    gl.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 8, nullptr);

    gl.GenVertexArrays(1, &screen_vao);
    gl.GenBuffers(1, &screen_vbo);
    gl.BindVertexArray(screen_vao);
    gl.BindBuffer(GL_ARRAY_BUFFER, screen_vbo);
    gl.EnableVertexAttribArray(0);
    gl.VertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(ScreenVertex), nullptr);
    gl.EnableVertexAttribArray(1);
    gl.VertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, sizeof(ScreenVertex),
                           reinterpret_cast<void*>(offsetof(ScreenVertex, u)));
    gl.EnableVertexAttribArray(2);
    gl.VertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(ScreenVertex),
                           reinterpret_cast<void*>(offsetof(ScreenVertex, color)));

    gl.GenVertexArrays(1, &pen_vao);
    gl.GenBuffers(1, &pen_ebo);
    gl.BindVertexArray(pen_vao);
    gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, pen_ebo);

    gl.GenVertexArrays(1, &line_vao);
    gl.GenBuffers(1, &line_vbo);
    gl.BindVertexArray(line_vao);
    gl.BindBuffer(GL_ARRAY_BUFFER, line_vbo);
    gl.EnableVertexAttribArray(0);
    gl.VertexAttribPointer(0, 4, GL_FLOAT, GL_FALSE, sizeof(LineVertex), nullptr);
    gl.EnableVertexAttribArray(1);
    gl.VertexAttribPointer(1, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(LineVertex),
                           reinterpret_cast<void*>(offsetof(LineVertex, color)));
    gl.BindVertexArray(0);

    gl.GenTextures(1, &atlas);
    gl.ActiveTexture(GL_TEXTURE0 + kUnitAtlas);
    gl.BindTexture(GL_TEXTURE_2D, atlas);
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 1);
    gl.TexImage2D(GL_TEXTURE_2D, 0, GL_R8, font.atlas_width(), font.atlas_height(), 0, GL_RED,
                  GL_UNSIGNED_BYTE, font.atlas().data());
    gl.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    gl.ActiveTexture(GL_TEXTURE0);
    gl.check("renderer set-up");
  }

  void destroy() {
    for (auto& m : meshes)
      if (m.alive) free_mesh(m);
    for (Program* p : {&lit, &shadow, &ground, &screen, &solid, &line})
      if (p->id) gl.DeleteProgram(p->id);
    palette.destroy(gl);
    overlay.destroy(gl);
    for (GLuint* v : {&ground_vao, &screen_vao, &line_vao, &pen_vao})
      if (*v) gl.DeleteVertexArrays(1, v);
    for (GLuint* b : {&ground_vbo, &screen_vbo, &line_vbo, &pen_ebo})
      if (*b) gl.DeleteBuffers(1, b);
    if (atlas) gl.DeleteTextures(1, &atlas);
  }

  void free_mesh(GpuMesh& m) {
    gl.DeleteVertexArrays(1, &m.vao);
    gl.DeleteVertexArrays(1, &m.shadow_vao);
    gl.DeleteBuffers(1, &m.vbo);
    gl.DeleteBuffers(1, &m.ebo);
    gl.DeleteBuffers(1, &m.shadow_ebo);
    m = GpuMesh{};
  }

  // The bound vertex array reads MeshVertex attributes 0-5 from vbo.
  void mesh_attributes(GLuint vbo) {
    gl.BindBuffer(GL_ARRAY_BUFFER, vbo);
    const GLsizei stride = sizeof(MeshVertex);
    auto off = [](size_t o) { return reinterpret_cast<void*>(o); };
    gl.EnableVertexAttribArray(0);
    gl.VertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, off(offsetof(MeshVertex, position)));
    gl.EnableVertexAttribArray(1);
    gl.VertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, off(offsetof(MeshVertex, normal)));
    gl.EnableVertexAttribArray(2);
    gl.VertexAttribIPointer(2, 4, GL_UNSIGNED_SHORT, stride, off(offsetof(MeshVertex, joints)));
    gl.EnableVertexAttribArray(3);
    gl.VertexAttribIPointer(3, 4, GL_UNSIGNED_SHORT, stride,
                            off(offsetof(MeshVertex, joints) + 4 * sizeof(uint16_t)));
    gl.EnableVertexAttribArray(4);
    gl.VertexAttribPointer(4, 4, GL_FLOAT, GL_FALSE, stride, off(offsetof(MeshVertex, weights)));
    gl.EnableVertexAttribArray(5);
    gl.VertexAttribPointer(5, 4, GL_FLOAT, GL_FALSE, stride,
                           off(offsetof(MeshVertex, weights) + 4 * sizeof(float)));
  }

  int upload(const Character& c) {
    const Mesh& mesh = c.mesh;
    const std::string& file = c.source_path.empty() ? c.name : c.source_path;
    const int nv = mesh.vertex_count(), nj = c.skeleton.size();
    if (nv == 0 || mesh.triangles.empty()) throw Error(file, "has no mesh to draw");
    if (nj > 65535) throw Error(file, "has more than 65535 joints");
    const bool skinned_mesh = !c.skin.joints.empty();
    if (skinned_mesh && (int(c.skin.joints.size()) != nv || int(c.skin.weights.size()) != nv))
      throw Error(file, "skin data does not match the mesh's vertex count");
    if (skinned_mesh && int(c.skin.inverse_bind.size()) != nj)
      throw Error(file, "skin has " + std::to_string(c.skin.inverse_bind.size()) +
                            " inverse bind matrices for " + std::to_string(nj) + " joints");
    if (!mesh.normals.empty() && int(mesh.normals.size()) != nv)
      throw Error(file, "normals do not match the mesh's vertex count");
    std::vector<MeshVertex> verts(static_cast<size_t>(nv));
    bool eight = false;
    float ymin = 1e30f, ymax = -1e30f;
    for (int v = 0; v < nv; ++v) {
      MeshVertex& o = verts[size_t(v)];
      std::memcpy(o.position, mesh.positions[size_t(v)].data(), sizeof o.position);
      ymin = std::min(ymin, o.position[1]);
      ymax = std::max(ymax, o.position[1]);
      if (!mesh.normals.empty())
        std::memcpy(o.normal, mesh.normals[size_t(v)].data(), sizeof o.normal);
      else
        o.normal[0] = 0, o.normal[1] = 1, o.normal[2] = 0;
      for (int k = 0; k < 8; ++k) {
        int j = skinned_mesh ? c.skin.joints[size_t(v)][size_t(k)] : 0;
        float w = skinned_mesh ? c.skin.weights[size_t(v)][size_t(k)] : (k == 0 ? 1.0f : 0.0f);
        if (w != 0.0f && (j < 0 || j >= std::max(nj, 1)))
          throw Error(file, "vertex " + std::to_string(v) + " is skinned to joint " +
                                std::to_string(j) + " of " + std::to_string(nj));
        if (w == 0.0f) j = 0;
        o.joints[k] = uint16_t(j);
        o.weights[k] = w;
        if (k >= 4 && w != 0.0f) eight = true;
      }
    }
    for (const auto& t : mesh.triangles)
      for (uint32_t i : t)
        if (i >= uint32_t(nv))
          throw Error(file, "a triangle refers to vertex " + std::to_string(i) + " of " +
                                std::to_string(nv));
    GpuMesh m;
    m.vertices = nv;
    m.triangles = mesh.triangle_count();
    m.joints = std::max(nj, 1);
    m.influences = eight ? 8 : 4;
    m.height = std::max(ymax - ymin, 1e-3f);
    m.cull = cull_mode(mesh);
    m.indices.reserve(mesh.triangles.size() * 3);
    for (const auto& t : mesh.triangles)
      m.indices.insert(m.indices.end(), t.begin(), t.end());
    m.alive = true;
    gl.GenVertexArrays(1, &m.vao);
    gl.GenBuffers(1, &m.vbo);
    gl.GenBuffers(1, &m.ebo);
    gl.BindVertexArray(m.vao);
    gl.BindBuffer(GL_ARRAY_BUFFER, m.vbo);
    gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(verts.size() * sizeof(MeshVertex)), verts.data(),
                  GL_STATIC_DRAW);
    gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.ebo);
    gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(mesh.triangles.size() * 12),
                  mesh.triangles.data(), GL_STATIC_DRAW);
    mesh_attributes(m.vbo);
    const auto shadow_tris = shadow_proxy_triangles(mesh, c.skin);
    m.shadow_triangles = int(shadow_tris.size());
    gl.GenVertexArrays(1, &m.shadow_vao);
    gl.GenBuffers(1, &m.shadow_ebo);
    gl.BindVertexArray(m.shadow_vao);
    gl.BindBuffer(GL_ELEMENT_ARRAY_BUFFER, m.shadow_ebo);
    gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(shadow_tris.size() * 12), shadow_tris.data(),
                  GL_STATIC_DRAW);
    mesh_attributes(m.vbo);
    gl.BindVertexArray(0);
    gl.check("mesh upload");
    for (size_t i = 0; i < meshes.size(); ++i)
      if (!meshes[i].alive) {
        meshes[i] = m;
        return int(i);
      }
    meshes.push_back(m);
    return int(meshes.size()) - 1;
  }

  // --- drawing -----------------------------------------------------------------------------

  void push_quad(float x0, float y0, float x1, float y1, glm::vec2 uv0, glm::vec2 uv1, Rgba top,
                 Rgba bottom) {
    ScreenVertex a{x0, y0, uv0.x, uv0.y, top}, b{x1, y0, uv1.x, uv0.y, top},
        c{x1, y1, uv1.x, uv1.y, bottom}, d{x0, y1, uv0.x, uv1.y, bottom};
    screen_verts.insert(screen_verts.end(), {a, b, c, a, c, d});
  }

  // The pushed quads, textured by the font atlas (p = screen) or plain colours (p = solid), at
  // clip-space depth z.
  void draw_screen(int fb_w, int fb_h, Program& p, float z = 0.0f) {
    if (screen_verts.empty()) return;
    gl.UseProgram(p.id);
    gl.Uniform2f(p.loc(gl, "u_fb_size"), float(fb_w), float(fb_h));
    gl.Uniform1f(p.loc(gl, "u_z"), z);
    gl.ActiveTexture(GL_TEXTURE0 + kUnitAtlas);
    gl.BindTexture(GL_TEXTURE_2D, atlas);
    gl.BindVertexArray(screen_vao);
    gl.BindBuffer(GL_ARRAY_BUFFER, screen_vbo);
    gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(screen_verts.size() * sizeof(ScreenVertex)),
                  screen_verts.data(), GL_STREAM_DRAW);
    gl.DrawArrays(GL_TRIANGLES, 0, GLsizei(screen_verts.size()));
    screen_verts.clear();
  }

  // A view's labels; the anchored ones (over the characters) kept from covering each other
  // (label_layout.h: the labels sharing an anchor are one group).
  void draw_labels(const View& v, const glm::mat4& vp) {
    std::vector<glm::vec2> at(v.labels.size());
    std::vector<bool> shown(v.labels.size(), false);
    std::vector<LabelBox> boxes;
    std::vector<glm::vec3> anchors;
    std::vector<int> group(v.labels.size(), -1);
    for (size_t i = 0; i < v.labels.size(); ++i) {
      const Label& l = v.labels[i];
      glm::vec2 p = l.pixel;
      if (l.anchored) {
        if (!project_to_pixels(vp, l.world, float(v.width), float(v.height), p)) continue;
        p.y -= l.size_px * 1.4f;
        p += l.offset_px;
        auto it = std::find(anchors.begin(), anchors.end(), l.world);
        group[i] = int(it - anchors.begin());
        if (it == anchors.end()) anchors.push_back(l.world);
        const float w = font.text_width(l.text, l.size_px);
        const float x0 = l.align == Align::Center  ? p.x - w * 0.5f
                         : l.align == Align::Right ? p.x - w
                                                   : p.x;
        const float pad = std::max(3.0f, l.size_px * 0.2f);
        boxes.push_back(
            {x0 - pad, p.y - pad * 0.6f, x0 + w + pad, p.y + l.size_px + pad * 0.6f, group[i]});
      }
      at[i] = p;
      shown[i] = true;
    }
    const int groups = int(anchors.size());
    const std::vector<float> dx = keep_label_groups_inside(boxes, groups, float(v.width), 4.0f);
    for (LabelBox& b : boxes) {
      b.x0 += dx[size_t(b.group)];
      b.x1 += dx[size_t(b.group)];
    }
    const std::vector<float> dy = separate_label_groups(boxes, groups, 2.0f);
    for (size_t i = 0; i < v.labels.size(); ++i) {
      if (!shown[i]) continue;
      const glm::vec2 shift =
          group[i] >= 0 ? glm::vec2(dx[size_t(group[i])], dy[size_t(group[i])]) : glm::vec2(0.0f);
      push_text(v.labels[i], float(v.x) + at[i].x + shift.x, float(v.y) + at[i].y + shift.y);
    }
  }

  // Label text (with backdrop) at framebuffer pixel (x, y) = top-left of the text.
  void push_text(const Label& l, float x, float y) {
    float w = font.text_width(l.text, l.size_px);
    if (l.align == Align::Center)
      x -= w * 0.5f;
    else if (l.align == Align::Right)
      x -= w;
    x = std::round(x);
    y = std::round(y);
    glm::vec2 wu = kSolidUv;
    if (l.backdrop) {
      float pad = std::max(3.0f, l.size_px * 0.2f);
      push_quad(x - pad, y - pad * 0.6f, x + w + pad, y + l.size_px + pad * 0.6f, wu, wu,
                Rgba{255, 255, 255, 175}, Rgba{255, 255, 255, 175});
    }
    quads.clear();
    font.layout(l.text, x, y, l.size_px, quads);
    for (const auto& q : quads)
      push_quad(q.p0.x, q.p0.y, q.p1.x, q.p1.y, q.uv0, q.uv1, l.color, l.color);
  }

  void draw_ground(const View& v, const glm::mat4& vp, int fb_h) {
    const Ground& g = v.ground;
    gl.UseProgram(ground.id);
    gl.UniformMatrix4fv(ground.loc(gl, "u_view_proj"), 1, GL_FALSE, glm::value_ptr(vp));
    gl.Uniform2f(ground.loc(gl, "u_center"), g.center_xz.x, g.center_xz.y);
    gl.Uniform1f(ground.loc(gl, "u_extent"), g.fade_radius * 1.05f);
    gl.Uniform1f(ground.loc(gl, "u_height"), g.height);
    gl.Uniform1f(ground.loc(gl, "u_inv_spacing"), 1.0f / std::max(g.grid_spacing, 1e-4f));
    gl.Uniform1f(ground.loc(gl, "u_fade"), g.fade_radius);
    float blobs[4 * 4] = {0};
    for (int i = 0; i < 4; ++i)
      blobs[i * 4 + 2] = 1.0f; // unused: radius 1, strength 0
    int nb = std::min<int>(4, int(g.blobs.size()));
    for (int i = 0; i < nb; ++i) {
      const auto& b = g.blobs[size_t(i)];
      blobs[i * 4 + 0] = b.center_xz.x;
      blobs[i * 4 + 1] = b.center_xz.y;
      blobs[i * 4 + 2] = 1.0f / std::max(b.radius, 1e-4f);
      blobs[i * 4 + 3] = b.strength;
    }
    gl.Uniform4fv(ground.loc(gl, "u_blobs"), 4, blobs);
    glm::vec3 floor = rgb(v.background_bottom) * 1.01f;
    gl.Uniform3f(ground.loc(gl, "u_floor"), floor.x, floor.y, floor.z);
    gl.Uniform3f(ground.loc(gl, "u_minor"), floor.x * 0.9f, floor.y * 0.9f, floor.z * 0.9f);
    gl.Uniform3f(ground.loc(gl, "u_major"), floor.x * 0.76f, floor.y * 0.76f, floor.z * 0.77f);
    const glm::vec3 top = rgb(v.background_top), bottom = rgb(v.background_bottom);
    gl.Uniform3f(ground.loc(gl, "u_bg_top"), top.x, top.y, top.z);
    gl.Uniform3f(ground.loc(gl, "u_bg_bottom"), bottom.x, bottom.y, bottom.z);
    gl.Uniform2f(ground.loc(gl, "u_view_rows"), float(fb_h - (v.y + v.height)),
                 1.0f / float(v.height));
    gl.BindVertexArray(ground_vao);
    gl.DrawArrays(GL_TRIANGLES, 0, 6);
  }

  // Where one instance's data sits in the frame's buffer textures.
  struct Slots {
    int palette = 0, overlay = -1;
    size_t pen_first = 0; // first index of the instance's penetrating triangles in pen_ebo
    int pen_count = 0;    // their index count (3 per triangle)
  };
  std::vector<std::vector<Slots>> slots; // per view, per instance
  std::vector<Rgba> overlay_all;
  std::vector<uint32_t> pen_indices;
  GLint max_tbo_texels = 65536;

  // Checks every instance and uploads the whole frame's joint palettes and overlay colours once
  // (two buffer textures) and the index lists of its penetrating triangles (one element
  // buffer); draws then only set base offsets.
  void upload_frame(const Scene& scene) {
    palette_rows.clear();
    overlay_all.clear();
    pen_indices.clear();
    slots.assign(scene.views.size(), {});
    for (size_t vi = 0; vi < scene.views.size(); ++vi)
      for (const Instance& in : scene.views[vi].instances) {
        const GpuMesh& m = mesh(in.mesh);
        if (int(in.skinning.size()) != m.joints)
          throw Error("renderer: instance of mesh with " + std::to_string(m.joints) +
                      " joints got " + std::to_string(in.skinning.size()) + " skinning matrices");
        if (!in.vertex_colors.empty() && int(in.vertex_colors.size()) != m.vertices)
          throw Error("renderer: " + std::to_string(in.vertex_colors.size()) +
                      " overlay colours for a mesh of " + std::to_string(m.vertices) + " vertices");
        if (!in.triangle_flags.empty() && int(in.triangle_flags.size()) != m.triangles)
          throw Error("renderer: " + std::to_string(in.triangle_flags.size()) +
                      " triangle flags for a mesh of " + std::to_string(m.triangles) +
                      " triangles");
        Slots sl;
        sl.palette = int(palette_rows.size() / 4);
        for (const Mat4& sk : in.skinning)
          for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 4; ++c)
              palette_rows.push_back(sk(r, c));
        if (!in.vertex_colors.empty()) {
          sl.overlay = int(overlay_all.size());
          overlay_all.insert(overlay_all.end(), in.vertex_colors.begin(), in.vertex_colors.end());
        }
        sl.pen_first = pen_indices.size();
        for (size_t t = 0; t < in.triangle_flags.size(); ++t)
          if (in.triangle_flags[t])
            pen_indices.insert(pen_indices.end(), m.indices.begin() + std::ptrdiff_t(3 * t),
                               m.indices.begin() + std::ptrdiff_t(3 * t + 3));
        sl.pen_count = int(pen_indices.size() - sl.pen_first);
        slots[vi].push_back(sl);
      }
    const size_t most = std::max(palette_rows.size() / 4, overlay_all.size());
    if (most > size_t(max_tbo_texels))
      throw Error("renderer: the frame needs " + std::to_string(most) +
                  " buffer texels, this OpenGL allows " + std::to_string(max_tbo_texels) +
                  " (draw fewer or smaller characters per frame)");
    if (!palette_rows.empty())
      palette.upload(gl, kUnitPalette, palette_rows.data(), palette_rows.size() * sizeof(float));
    if (!overlay_all.empty())
      overlay.upload(gl, kUnitOverlay, overlay_all.data(), overlay_all.size() * 4);
    if (!pen_indices.empty()) {
      gl.BindVertexArray(pen_vao);
      gl.BufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(pen_indices.size() * sizeof(uint32_t)),
                    pen_indices.data(), GL_STREAM_DRAW);
      gl.BindVertexArray(0);
    }
  }

  // The lit pass, or the shadow pass (the coarse shadow triangles of shadow_proxy.h flattened,
  // one flat colour, back faces culled: a closed mesh's front faces alone cover its shadow).
  void draw_instances(size_t view_index, const View& v, const glm::mat4& vp, bool shadow_pass) {
    Program& p = shadow_pass ? shadow : lit;
    gl.UseProgram(p.id);
    gl.UniformMatrix4fv(p.loc(gl, "u_view_proj"), 1, GL_FALSE, glm::value_ptr(vp));
    auto dir = [&](const char* name, glm::vec3 d) {
      d = glm::length(d) > 0 ? glm::normalize(d) : glm::vec3(0, 1, 0);
      gl.Uniform3f(p.loc(gl, name), d.x, d.y, d.z);
    };
    dir("u_key_dir", v.light.key_dir);
    gl.Uniform1f(p.loc(gl, "u_ground_y"), v.ground.height);
    gl.Uniform1i(p.loc(gl, "u_shadow"), shadow_pass ? 1 : 0);
    if (shadow_pass) {
      gl.Uniform4f(p.loc(gl, "u_shadow_color"), 0.05f, 0.06f, 0.09f, 0.28f);
      gl.Enable(GL_CULL_FACE);
    } else {
      glm::vec3 eye = v.camera.eye();
      gl.Uniform3f(p.loc(gl, "u_eye"), eye.x, eye.y, eye.z);
      dir("u_fill_dir", v.light.fill_dir);
      dir("u_rim_dir", v.light.rim_dir);
      glm::vec3 pen = linear(kPenetrationColor);
      gl.Uniform3f(p.loc(gl, "u_penetration"), pen.x, pen.y, pen.z);
      gl.Uniform1i(p.loc(gl, "u_penetrating"), 0);
    }
    for (size_t k = 0; k < v.instances.size(); ++k) {
      const Instance& in = v.instances[k];
      if (shadow_pass && !in.cast_shadow) continue;
      const GpuMesh& m = mesh(in.mesh);
      const Slots& sl = slots[view_index][k];
      gl.Uniform1i(p.loc(gl, "u_palette_base"), sl.palette);
      gl.Uniform1i(p.loc(gl, "u_overlay_base"), shadow_pass ? -1 : sl.overlay);
      gl.Uniform1i(p.loc(gl, "u_influences"), m.influences);
      if (!shadow_pass) {
        glm::vec3 body = linear(in.body);
        gl.Uniform3f(p.loc(gl, "u_body"), body.x, body.y, body.z);
        gl.Uniform1f(p.loc(gl, "u_ao_height"), 0.1f * m.height);
      }
      if (!shadow_pass) {
        if (m.cull) {
          gl.Enable(GL_CULL_FACE);
          gl.CullFace(m.cull);
        } else {
          gl.Disable(GL_CULL_FACE);
        }
      }
      if (shadow_pass) {
        gl.BindVertexArray(m.shadow_vao);
        gl.DrawElements(GL_TRIANGLES, m.shadow_triangles * 3, GL_UNSIGNED_INT, nullptr);
        continue;
      }
      gl.BindVertexArray(m.vao);
      gl.DrawElements(GL_TRIANGLES, m.triangles * 3, GL_UNSIGNED_INT, nullptr);
      if (sl.pen_count > 0) {
        // The penetrating triangles again, painted red: the same vertices through the same
        // vertex shader give the same depths, which GL_LEQUAL passes. (Reading a per-triangle
        // flag with gl_PrimitiveID in the fragment shader instead makes llvmpipe assemble
        // every triangle of the mesh on its own, without vertex reuse: ~5 ms per frame.)
        gl.Uniform1i(p.loc(gl, "u_penetrating"), 1);
        gl.DepthFunc(GL_LEQUAL);
        gl.BindVertexArray(pen_vao);
        mesh_attributes(m.vbo);
        gl.DrawElements(GL_TRIANGLES, sl.pen_count, GL_UNSIGNED_INT,
                        reinterpret_cast<void*>(sl.pen_first * sizeof(uint32_t)));
        gl.DepthFunc(GL_LESS);
        gl.Uniform1i(p.loc(gl, "u_penetrating"), 0);
      }
    }
    gl.Disable(GL_CULL_FACE);
    gl.CullFace(GL_BACK);
  }

  void draw_lines(const View& v, const glm::mat4& vp, const LineBatch& batch) {
    line_verts.clear();
    const float hw = std::max(batch.width_px, 0.5f) * 0.5f;
    const glm::vec2 half(float(v.width) * 0.5f, float(v.height) * 0.5f);
    const size_t n = batch.points.size() / 2;
    for (size_t s = 0; s < n; ++s) {
      glm::vec4 a = vp * glm::vec4(batch.points[2 * s], 1.0f);
      glm::vec4 b = vp * glm::vec4(batch.points[2 * s + 1], 1.0f);
      float da = a.z + a.w, db = b.z + b.w; // near plane: z = -w
      if (da < 0 && db < 0) continue;
      if (da < 0) a = glm::mix(a, b, da / (da - db));
      if (db < 0) b = glm::mix(b, a, db / (db - da));
      if (a.w <= 1e-6f || b.w <= 1e-6f) continue;
      glm::vec2 sa = glm::vec2(a) / a.w * half, sb = glm::vec2(b) / b.w * half;
      glm::vec2 d = sb - sa;
      float len = glm::length(d);
      d = len > 1e-4f ? d / len : glm::vec2(1, 0);
      glm::vec2 nrm(-d.y, d.x);
      auto at = [&](const glm::vec4& c, glm::vec2 px) {
        glm::vec2 o = px / half * c.w;
        float z = batch.on_top ? c.z : c.z - 2e-4f * c.w;
        return LineVertex{{c.x + o.x, c.y + o.y, z, c.w}, {}};
      };
      Rgba col = s < batch.colors.size() ? batch.colors[s]
                                         : (batch.colors.empty() ? Rgba{} : batch.colors.back());
      LineVertex q[4] = {at(a, (nrm - d) * hw), at(a, (-nrm - d) * hw), at(b, (nrm + d) * hw),
                         at(b, (-nrm + d) * hw)};
      for (auto& x : q)
        x.color = col;
      line_verts.insert(line_verts.end(), {q[0], q[1], q[2], q[2], q[1], q[3]});
    }
    if (line_verts.empty()) return;
    if (batch.on_top)
      gl.Disable(GL_DEPTH_TEST);
    else
      gl.Enable(GL_DEPTH_TEST);
    gl.UseProgram(line.id);
    gl.BindVertexArray(line_vao);
    gl.BindBuffer(GL_ARRAY_BUFFER, line_vbo);
    gl.BufferData(GL_ARRAY_BUFFER, GLsizeiptr(line_verts.size() * sizeof(LineVertex)),
                  line_verts.data(), GL_STREAM_DRAW);
    gl.DrawArrays(GL_TRIANGLES, 0, GLsizei(line_verts.size()));
  }

  void render(const Scene& scene, int fb_w, int fb_h) {
    if (fb_w <= 0 || fb_h <= 0) return;
    gl.Disable(GL_SCISSOR_TEST);
    gl.Viewport(0, 0, fb_w, fb_h);
    gl.ColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    gl.DepthMask(GL_TRUE);
    gl.StencilMask(0xff);
    gl.ClearColor(scene.clear.r / 255.0f, scene.clear.g / 255.0f, scene.clear.b / 255.0f, 1.0f);
    gl.ClearDepth(1.0);
    gl.ClearStencil(0);
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
    gl.Disable(GL_CULL_FACE);
    gl.BlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);

    upload_frame(scene);
    for (size_t vi = 0; vi < scene.views.size(); ++vi) {
      const View& v = scene.views[vi];
      if (v.width <= 0 || v.height <= 0) continue;
      const int gy = fb_h - (v.y + v.height);
      gl.Viewport(v.x, gy, v.width, v.height);
      gl.Enable(GL_SCISSOR_TEST);
      gl.Scissor(v.x, gy, v.width, v.height);
      // The frame's clear covers a view that no earlier view overlaps (a scissored clear costs
      // a full-view pass on llvmpipe).
      bool overlaps = false;
      for (size_t k = 0; k < vi; ++k) {
        const View& o = scene.views[k];
        overlaps |= o.width > 0 && o.height > 0 && o.x < v.x + v.width && v.x < o.x + o.width &&
                    o.y < v.y + v.height && v.y < o.y + o.height;
      }
      if (overlaps) gl.Clear(GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
      const glm::mat4 vp = v.view_projection();
      gl.Disable(GL_STENCIL_TEST);
      gl.Enable(GL_DEPTH_TEST);
      gl.DepthFunc(GL_LESS);

      // Front to back, so that llvmpipe's early depth test skips hidden pixels: the characters,
      // then the floor (opaque: it fades into the background colour itself), the shadows on it,
      // and last the background where nothing was drawn.
      gl.Disable(GL_BLEND);
      draw_instances(vi, v, vp, false);

      if (v.ground.visible) draw_ground(v, vp, fb_h);

      // Planar shadows: each pixel darkened once (stencil), only on the floor (depth test).
      if (v.ground.visible && v.ground.planar_shadows) {
        gl.Enable(GL_BLEND);
        gl.DepthMask(GL_FALSE);
        gl.DepthFunc(GL_LEQUAL);
        gl.Enable(GL_STENCIL_TEST);
        gl.StencilFunc(GL_EQUAL, 0, 0xff);
        gl.StencilOp(GL_KEEP, GL_KEEP, GL_INCR);
        gl.Enable(GL_POLYGON_OFFSET_FILL);
        gl.PolygonOffset(-1.0f, -2.0f);
        draw_instances(vi, v, vp, true);
        gl.Disable(GL_POLYGON_OFFSET_FILL);
        gl.Disable(GL_STENCIL_TEST);
        gl.DepthMask(GL_TRUE);
        gl.DepthFunc(GL_LESS);
        gl.Disable(GL_BLEND);
      }

      // Background gradient (pixel quad over the view) just short of the far plane, depth
      // tested against the cleared depth, not written.
      gl.DepthMask(GL_FALSE);
      gl.Viewport(0, 0, fb_w, fb_h);
      const glm::vec2 wu = kSolidUv;
      push_quad(float(v.x), float(v.y), float(v.x + v.width), float(v.y + v.height), wu, wu,
                v.background_top, v.background_bottom);
      draw_screen(fb_w, fb_h, solid, 0.99999f);
      gl.DepthMask(GL_TRUE);
      gl.Viewport(v.x, gy, v.width, v.height);

      // Lines, then labels.
      gl.Enable(GL_BLEND);
      gl.DepthMask(GL_FALSE);
      for (const LineBatch& b : v.lines)
        draw_lines(v, vp, b);
      gl.DepthMask(GL_TRUE);
      gl.Disable(GL_DEPTH_TEST);
      draw_labels(v, vp);
      gl.Viewport(0, 0, fb_w, fb_h);
      draw_screen(fb_w, fb_h, screen);
    }
    gl.Disable(GL_SCISSOR_TEST);
    gl.Viewport(0, 0, fb_w, fb_h);
    gl.Disable(GL_DEPTH_TEST);
    gl.Enable(GL_BLEND);
    for (const Label& l : scene.labels)
      push_text(l, l.pixel.x, l.pixel.y);
    draw_screen(fb_w, fb_h, screen);
    gl.Disable(GL_BLEND);
    gl.BindVertexArray(0);
    gl.UseProgram(0);
    gl.check("render");
  }
};

Renderer::Renderer(GetProcFn get_proc, Font font) : impl_(std::make_unique<Impl>(std::move(font))) {
  impl_->gl.load(get_proc);
  try {
    impl_->init();
  } catch (...) {
    impl_->destroy();
    throw;
  }
}

Renderer::~Renderer() {
  if (impl_) impl_->destroy();
}

int Renderer::upload(const Character& c) {
  return impl_->upload(c);
}

void Renderer::release(int mesh) {
  if (mesh >= 0 && mesh < int(impl_->meshes.size()) && impl_->meshes[size_t(mesh)].alive)
    impl_->free_mesh(impl_->meshes[size_t(mesh)]);
}

int Renderer::vertex_count(int mesh) const {
  return impl_->mesh(mesh).vertices;
}
int Renderer::triangle_count(int mesh) const {
  return impl_->mesh(mesh).triangles;
}
int Renderer::joint_count(int mesh) const {
  return impl_->mesh(mesh).joints;
}

void Renderer::render(const Scene& scene, int fb_width, int fb_height) {
  impl_->render(scene, fb_width, fb_height);
}

const Font& Renderer::font() const {
  return impl_->font;
}
std::string Renderer::gl_description() const {
  return impl_->gl.describe();
}
const Gl& Renderer::gl() const {
  return impl_->gl;
}

} // namespace tactile::render
