#include "app/viewer/viewer_app.h"

#include "app/viewer/result_overlays.h"
#include "app/viewer/viewer_state.h"
#include "engine/core/error.h"
#include "engine/core/files.h"
#include "engine/humanoid/humanoid.h"
#include "engine/io/io.h"
#include "engine/render/frame_sink.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace tactile::viewer {

namespace {

std::string g_glfw_error; // last GLFW error text (GLFW reports through a global callback)

void on_glfw_error(int code, const char* text) {
  g_glfw_error = std::string(text ? text : "") + " (GLFW error " + std::to_string(code) + ")";
}

void on_drop(GLFWwindow* w, int count, const char** paths) {
  auto* s = static_cast<ViewerState*>(glfwGetWindowUserPointer(w));
  if (!s || count <= 0) return;
  s->drop(std::vector<std::string>(paths, paths + count));
}

std::vector<std::string> split_commas(const std::string& text) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find(',', start);
    if (end == std::string::npos) end = text.size();
    std::string item = text.substr(start, end - start);
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    if (!item.empty()) out.push_back(item);
    start = end + 1;
  }
  return out;
}

std::string join_commas(const std::vector<std::string>& items) {
  std::string out;
  for (const auto& i : items)
    out += (out.empty() ? "" : ",") + i;
  return out;
}

// Pixels of the back buffer, RGBA8, top row first.
std::vector<uint8_t> read_back_buffer(const render::Gl& gl, int w, int h) {
  std::vector<uint8_t> rgba(size_t(w) * size_t(h) * 4), row(size_t(w) * 4);
  gl.ReadBuffer(GL_BACK);
  gl.PixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.ReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  for (int y = 0; y < h / 2; ++y) {
    uint8_t* a = rgba.data() + size_t(y) * w * 4;
    uint8_t* b = rgba.data() + size_t(h - 1 - y) * w * 4;
    std::memcpy(row.data(), a, row.size());
    std::memcpy(a, b, row.size());
    std::memcpy(b, row.data(), row.size());
  }
  for (size_t i = 3; i < rgba.size(); i += 4)
    rgba[i] = 255;
  return rgba;
}

} // namespace

// --- actions ----------------------------------------------------------------------------------

void ViewerState::note(Message::Kind kind, const std::string& text) {
  if (kind != Message::Info) {
    std::fprintf(stderr, "tactile view: %s: %s\n", kind == Message::Error ? "error" : "warning",
                 text.c_str());
  }
  if (kind == Message::Error) {
    errors.push_back(text);
    had_error = true;
  }
  if (kind == Message::Warning &&
      std::find(warnings.begin(), warnings.end(), text) == warnings.end())
    warnings.push_back(text);
  log.push_back({kind, text});
  while (log.size() > 40)
    log.pop_front();
}

void ViewerState::open(const OpenRequest& r) {
  for (const std::string* p : {&r.source, &r.motion})
    if (!p->empty()) prefs.add_recent(*p);
  for (const auto& t : r.targets)
    prefs.add_recent(t);
  warnings.clear();
  source_path = r.source;
  motion_path = r.motion;
  clip = r.clip;
  targets_text = join_commas(r.targets);
  bvh_scale = r.bvh_scale;
  requested = r;
  session->open(r, settings);
}

OpenRequest drop_request(const OpenRequest& current, const std::vector<std::string>& files,
                         DropRole role) {
  OpenRequest r = current;
  if (files.empty()) return r;
  switch (role) {
  case DropRole::Source:
    r.source = files.front();
    r.motion.clear();
    r.clip.clear();
    break;
  case DropRole::Motion:
    r.motion = files.front();
    r.clip.clear();
    break;
  case DropRole::AddTargets:
    r.targets.insert(r.targets.end(), files.begin(), files.end());
    break;
  case DropRole::ReplaceTargets:
    r.targets = files;
    break;
  }
  carry_maps(current, r);
  return r;
}

void carry_maps(const OpenRequest& from, OpenRequest& to) {
  to.source_map = to.source == from.source ? from.source_map : std::string();
  std::vector<std::string> maps;
  bool any = false;
  for (const std::string& t : to.targets) {
    std::string m;
    const auto it = std::find(from.targets.begin(), from.targets.end(), t);
    const size_t i = size_t(it - from.targets.begin());
    if (it != from.targets.end() && !from.target_maps.empty())
      m = from.target_maps.size() == 1  ? from.target_maps.front()
          : i < from.target_maps.size() ? from.target_maps[i]
                                        : std::string();
    any |= !m.empty();
    maps.push_back(std::move(m));
  }
  to.target_maps = any ? std::move(maps) : std::vector<std::string>{};
}

void ViewerState::drop(std::vector<std::string> paths) {
  std::erase_if(paths, [](const std::string& p) { return p.empty(); });
  dropped = std::move(paths);
}

void ViewerState::open_dropped(DropRole role) {
  if (dropped.empty()) return;
  // The open files are the shown scene's (the text fields may hold unsubmitted edits).
  OpenRequest r = drop_request(scene ? scene->request : OpenRequest{}, dropped, role);
  if (!scene) {
    r.bvh_scale = bvh_scale; // nothing shown yet: view --bvh-scale, in the field
    carry_maps(requested, r);
  }
  dropped.clear();
  open(r);
}

void ViewerState::poll_messages() {
  if (!session) return;
  for (Message& m : session->take_messages())
    note(m.kind, m.text);
}

void ViewerState::open_from_fields() {
  OpenRequest r;
  if (!std::isfinite(bvh_scale) || bvh_scale < 0) {
    note(Message::Error, "BVH scale must be 0 (automatic) or a positive number of metres per "
                         "file unit");
    return;
  }
  r.bvh_scale = bvh_scale; // the Files field: view --bvh-scale until changed there
  r.source = source_path;
  r.motion = motion_path;
  r.clip = clip;
  r.targets = split_commas(targets_text);
  carry_maps(requested, r);
  if (scene && r.source_map.empty() && r.target_maps.empty())
    carry_maps(scene->request, r); // a later failed open asked for other files
  open(r);
}

void ViewerState::retarget() {
  session->retarget(settings);
}

void ViewerState::settings_changed() {
  if (live && scene && composer) session->solve_live(settings, playback.frame());
}

void ViewerState::overlays_changed() {
  if (composer) composer->set_overlays(prefs.overlays);
}

void ViewerState::frame_all() {
  if (!composer || composer->cells().empty()) return;
  camera.frame_below(composer->cells()[0].framed, float(view_w), float(view_h),
                     prefs.overlays.labels ? 70.0f : 10.0f);
  camera_framed = true;
}

void ViewerState::set_follow(bool on) {
  prefs.follow = on;
  if (!composer || composer->options().follow == on) return;
  render::ComposeOptions co = composer->options();
  co.follow = on;
  composer = std::make_unique<render::Composer>(composer->tracks(), co); // mesh ids kept
  frame_all();
}

render::OrbitCamera ViewerState::view_camera(double t) const {
  render::OrbitCamera c = camera;
  if (composer && !composer->cells().empty() && composer->options().follow) {
    const glm::vec3 d = composer->camera_at(0, t).target - composer->camera_at(0, 0).target;
    c.target.x += d.x;
    c.target.z += d.z;
  }
  return c;
}

void ViewerState::export_result() {
  try {
    if (!scene || scene->targets.empty()) throw Error("nothing to export: open a retarget first");
    const int i = std::clamp(export_target, 0, int(scene->targets.size()) - 1);
    const TargetState& t = scene->targets[size_t(i)];
    if (!t.motion) throw Error(t.label, "has no result yet: press Retarget first");
    save_asset(export_path, *t.original, {*t.motion});
    note(Message::Info, "exported " + t.label + " / " + t.method + " to " + export_path);
  } catch (const std::exception& e) {
    note(Message::Error, std::string("export failed: ") + e.what());
  }
}

namespace {

void apply_scene(ViewerState& s, SceneState st) {
  if (st.new_characters) {
    s.source_path = st.request.source;
    s.motion_path = st.request.motion;
    s.clip = st.request.clip;
    s.targets_text = join_commas(st.request.targets);
    s.bvh_scale = st.request.bvh_scale;
    for (int id : s.mesh_ids)
      s.renderer->release(id);
    s.mesh_ids.clear();
    s.camera_framed = false;
    s.export_target = 0;
    s.plot_target = 0;
  }
  std::vector<render::Track> tracks;
  render::Track src;
  src.character = st.source;
  src.motion = st.motion;
  src.label = st.source_label;
  src.overlays = st.source_overlays;
  src.foot_vertices = st.source_feet;
  src.color_index = 0;
  tracks.push_back(src);
  for (size_t i = 0; i < st.targets.size(); ++i) {
    const TargetState& t = st.targets[i];
    render::Track tr;
    tr.character = t.character;
    tr.motion = t.motion;
    tr.label = t.label + (t.motion ? " / " + t.method : " (not retargeted)");
    if (t.has_metrics) tr.notes = metric_lines(t.metrics);
    tr.overlays = t.overlays;
    tr.foot_vertices = t.feet;
    tr.color_index = 1 + int(i);
    tracks.push_back(tr);
  }
  if (s.mesh_ids.empty())
    for (const auto& t : tracks)
      s.mesh_ids.push_back(s.renderer->upload(*t.character));
  render::ComposeOptions co;
  co.width = s.view_w;
  co.height = s.view_h;
  co.fps = st.motion->fps > 0 ? st.motion->fps : 30.0f;
  co.layout = render::Layout::Row;
  co.overlays = s.prefs.overlays;
  co.frame_counter = false;
  co.follow = s.prefs.follow;
  co.front_yaw = facing_yaw(st.source->skeleton, map_character_partial(*st.source));
  // The Front/Side/Back presets face the source; a new scene opens on its front.
  if (!s.camera_framed) s.camera.yaw += co.front_yaw - s.camera.front_yaw;
  s.camera.front_yaw = co.front_yaw;
  s.composer = std::make_unique<render::Composer>(std::move(tracks), co);
  s.composer->set_mesh_ids(s.mesh_ids);
  s.playback.set_clip(st.motion->frames, st.motion->fps);
  s.scene = std::move(st);
  if (!s.camera_framed) s.frame_all();
}

void apply_live(ViewerState& s, const LivePatch& p) {
  if (!s.scene || !s.composer || p.generation != s.scene->generation) return;
  const double src_fps = s.scene->motion->fps;
  for (size_t i = 0; i < s.scene->targets.size() && i < p.poses.size(); ++i) {
    TargetState& t = s.scene->targets[i];
    const Motion& pose = p.poses[i];
    if (!t.motion || pose.frames < 1 || pose.joints != t.motion->joints) continue;
    auto m = std::make_shared<Motion>(*t.motion);
    const int f = std::clamp(int(std::lround(p.frame / src_fps * m->fps)), 0, m->frames - 1);
    for (int j = 0; j < m->joints; ++j) {
      m->rotation(f, j) = pose.rotation(0, j);
      m->translation(f, j) = pose.translation(0, j);
      if (!m->scales.empty() && !pose.scales.empty())
        m->scales[size_t(f) * m->joints + j] = pose.scales[size_t(j)];
    }
    if (f < int(t.overlays.size())) t.overlays[size_t(f)].penetrating_triangles = p.penetrating[i];
    t.motion = m;
    s.composer->update_track(int(i) + 1, m, t.overlays);
  }
}

// Mouse and keyboard on the 3D view (when ImGui does not want them).
void handle_input(ViewerState& s) {
  ImGuiIO& io = ImGui::GetIO();
  if (!io.WantCaptureMouse) {
    const ImVec2 d = io.MouseDelta;
    const bool pan = ImGui::IsMouseDragging(ImGuiMouseButton_Right) ||
                     ImGui::IsMouseDragging(ImGuiMouseButton_Middle) ||
                     (ImGui::IsMouseDragging(ImGuiMouseButton_Left) && io.KeyShift);
    if (pan)
      s.camera.pan(d.x, d.y, float(s.view_h));
    else if (ImGui::IsMouseDragging(ImGuiMouseButton_Left))
      s.camera.orbit(-d.x * 0.008f, d.y * 0.008f);
    if (io.MouseWheel != 0.0f) s.camera.zoom(std::pow(0.88f, io.MouseWheel));
  }
  if (io.WantCaptureKeyboard) return;
  // ImGui 1.86 indexes keys by the backend's key codes (GLFW_KEY_*).
  auto pressed = [](int key) { return ImGui::IsKeyPressed(key); };
  const int big = io.KeyShift ? 10 : 1;
  if (pressed(GLFW_KEY_SPACE)) s.playback.toggle();
  if (pressed(GLFW_KEY_RIGHT)) s.playback.step(big);
  if (pressed(GLFW_KEY_LEFT)) s.playback.step(-big);
  if (pressed(GLFW_KEY_HOME)) s.playback.set_frame(0);
  if (pressed(GLFW_KEY_END)) s.playback.set_frame(s.playback.frames() - 1);
  if (pressed(GLFW_KEY_F)) s.frame_all();
  if (pressed(GLFW_KEY_TAB)) s.panels_hidden = !s.panels_hidden;
  const std::pair<int, render::CameraPreset> presets[] = {{GLFW_KEY_1, render::CameraPreset::Front},
                                                          {GLFW_KEY_2, render::CameraPreset::Back},
                                                          {GLFW_KEY_3, render::CameraPreset::Side},
                                                          {GLFW_KEY_7, render::CameraPreset::Top}};
  for (const auto& [key, preset] : presets)
    if (pressed(key)) {
      s.camera.preset(preset);
      s.frame_all();
    }
  if (pressed(GLFW_KEY_ESCAPE)) s.errors.clear();
}

void layout_view(ViewerState& s) {
  glfwGetFramebufferSize(s.window, &s.fb_width, &s.fb_height);
  const int w = std::max(s.fb_width, 1), h = std::max(s.fb_height, 1);
  s.left_px = std::clamp(w * 24 / 100, 240, 360);
  s.right_px = std::clamp(w * 24 / 100, 240, 380);
  if (s.left_px + s.right_px > w * 3 / 4) s.left_px = s.right_px = w * 3 / 8;
  s.bottom_px = std::clamp(h / 7, 92, 120);
  if (s.panels_hidden) s.left_px = s.right_px = s.bottom_px = 0;
  s.view_x = s.left_px;
  s.view_y = 0;
  s.view_w = std::max(1, w - s.left_px - s.right_px);
  s.view_h = std::max(1, h - s.bottom_px);
}

// The panels' colour (ImGui's WindowBg): the docked panels draw no background of their own
// (panels.cpp begin_panel), the frame's clear paints it.
render::Rgba panel_color() {
  const ImVec4 c = ImGui::GetStyle().Colors[ImGuiCol_WindowBg];
  auto byte = [](float v) { return uint8_t(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f); };
  return {byte(c.x), byte(c.y), byte(c.z), 255};
}

void render_scene(ViewerState& s) {
  const render::Gl& gl = s.renderer->gl();
  if (!s.composer) {
    const render::Rgba c = panel_color();
    gl.Viewport(0, 0, s.fb_width, s.fb_height);
    gl.ClearColor(c.r / 255.0f, c.g / 255.0f, c.b / 255.0f, 1.0f);
    gl.Clear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT | GL_STENCIL_BUFFER_BIT);
    gl.Enable(GL_SCISSOR_TEST); // the empty view
    gl.Scissor(s.view_x, s.fb_height - (s.view_y + s.view_h), s.view_w, s.view_h);
    gl.ClearColor(0.47f, 0.49f, 0.52f, 1.0f);
    gl.Clear(GL_COLOR_BUFFER_BIT);
    gl.Disable(GL_SCISSOR_TEST);
    return;
  }
  render::Scene sc = s.composer->at_time(s.playback.time());
  sc.clear = panel_color();
  if (!sc.views.empty()) {
    render::View& v = sc.views[0];
    v.x = s.view_x;
    v.y = s.view_y;
    v.width = s.view_w;
    v.height = s.view_h;
    v.camera = s.view_camera(s.playback.time());
  }
  s.renderer->render(sc, s.fb_width, s.fb_height);
}

} // namespace

// --- the app ------------------------------------------------------------------------------

ViewerApp::ViewerApp(ViewerOptions options, ViewerHooks hooks)
    : s_(std::make_unique<ViewerState>()) {
  ViewerState& s = *s_;
  s.options = std::move(options);
  s.hooks = std::move(hooks);
  s.prefs = s.options.prefs;
  s.settings = s.options.settings;
  s.live = s.prefs.live;
  s.playback.speed = s.prefs.speed;
  s.playback.loop = s.prefs.loop;

  glfwSetErrorCallback(on_glfw_error);
  if (!glfwInit())
    throw Error("view", "cannot open a window: " + g_glfw_error +
                            " (no display? run under xvfb-run, or use `tactile render`)");
  try {
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_DEPTH_BITS, 24);
    glfwWindowHint(GLFW_STENCIL_BITS, 8);
    glfwWindowHint(GLFW_SAMPLES, std::max(0, s.options.samples));
    const int w = s.options.width > 0 ? s.options.width : s.prefs.window_width;
    const int h = s.options.height > 0 ? s.options.height : s.prefs.window_height;
    s.window = glfwCreateWindow(w, h, "Tactile", nullptr, nullptr);
    if (!s.window) throw Error("view", "cannot create an OpenGL 3.3 core window: " + g_glfw_error);
    glfwMakeContextCurrent(s.window);
    glfwSwapInterval(s.options.vsync ? 1 : 0);
    glfwSetWindowUserPointer(s.window, &s);
    glfwSetDropCallback(s.window, on_drop);
    s.renderer = std::make_unique<render::Renderer>(glfwGetProcAddress);

    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGuiIO& io = ImGui::GetIO();
    io.IniFilename = nullptr; // the layout is fixed; prefs live in viewer.json
    ImGui::StyleColorsLight();
    ImGui::GetStyle().WindowRounding = 0.0f;
    // Texture sampling is a large part of the UI's cost under llvmpipe: glyphs rasterised at
    // their pixel size and snapped to whole pixels, and anti-aliased lines drawn as geometry,
    // let the atlas be sampled GL_NEAREST (texel centres land on pixel centres: same text).
    ImGui::GetStyle().AntiAliasedLinesUseTex = false;
    const std::string font = render::Font::find_default_path();
    if (!font.empty()) {
      ImFontConfig cfg;
      cfg.OversampleH = cfg.OversampleV = 1;
      cfg.PixelSnapH = true;
      io.Fonts->AddFontFromFileTTF(font.c_str(), 15.0f, &cfg);
    }
    ImGui_ImplGlfw_InitForOpenGL(s.window, true);
    if (!ImGui_ImplOpenGL3_Init("#version 330 core") || !ImGui_ImplOpenGL3_CreateDeviceObjects())
      throw Error("view", "Dear ImGui's OpenGL 3 backend did not start");
    s.imgui_ready = true;
    {
      const render::Gl& gl = s.renderer->gl();
      gl.BindTexture(GL_TEXTURE_2D, GLuint(reinterpret_cast<intptr_t>(io.Fonts->TexID)));
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
      gl.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
      gl.BindTexture(GL_TEXTURE_2D, 0);
    }
  } catch (...) {
    if (s.imgui_ready) {
      ImGui_ImplOpenGL3_Shutdown();
      ImGui_ImplGlfw_Shutdown();
    }
    if (ImGui::GetCurrentContext()) ImGui::DestroyContext();
    s.renderer.reset();
    if (s.window) glfwDestroyWindow(s.window);
    glfwTerminate();
    throw;
  }
  layout_view(s);
  s.session = std::make_unique<Session>(s.hooks.load);
  s.open(s.options.open);
}

ViewerApp::~ViewerApp() {
  ViewerState& s = *s_;
  s.session.reset(); // joins the worker (cancelling its job)
  s.composer.reset();
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  s.renderer.reset();
  glfwDestroyWindow(s.window);
  glfwTerminate();
}

double ViewerApp::draw_frame() {
  ViewerState& s = *s_;
  const auto t0 = std::chrono::steady_clock::now();
  const double dt = std::chrono::duration<double>(t0 - s.last_frame).count();
  s.last_frame = t0;
  glfwPollEvents();
  layout_view(s);
  const bool batch = s.options.frames > 0;
  const bool idle = !s.session->busy(); // before taking results: see run()
  s.poll_messages();
  try {
    if (auto st = s.session->take_scene()) {
      const bool first = !s.scene;
      apply_scene(s, std::move(*st));
      if (first) {
        s.playback.set_frame(s.options.start_frame);
        if (s.options.play) s.playback.set_playing(true);
      }
    }
    if (auto p = s.session->take_live()) apply_live(s, *p);
  } catch (const std::exception& e) {
    s.note(Message::Error, e.what());
  }
  if (batch) {
    if (idle) ++s.ready_frames;
    if (s.ready_frames > 1) s.playback.advance(1.0 / s.playback.fps() / s.playback.speed);
    if (s.ready_frames == s.options.frames && !s.options.screenshot.empty())
      s.pending_screenshot = s.options.screenshot;
  } else {
    s.playback.advance(dt);
  }

  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
  handle_input(s);
  draw_panels(s);
  ImGui::Render();
  try {
    render_scene(s);
  } catch (const std::exception& e) {
    s.note(Message::Error, std::string("drawing failed: ") + e.what());
    s.composer.reset();
  }
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  if (!s.pending_screenshot.empty()) {
    const std::string path = std::move(s.pending_screenshot);
    s.pending_screenshot.clear();
    try {
      auto rgba = read_back_buffer(s.renderer->gl(), s.fb_width, s.fb_height);
      write_file_atomic(path, render::encode_png(rgba.data(), s.fb_width, s.fb_height));
      s.note(Message::Info, "screenshot " + path);
    } catch (const std::exception& e) {
      s.note(Message::Error, std::string("screenshot failed: ") + e.what());
    }
  }
  glfwSwapBuffers(s.window);
  s.frame_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return s.frame_ms;
}

int ViewerApp::run() {
  ViewerState& s = *s_;
  const bool batch = s.options.frames > 0;
  while (!glfwWindowShouldClose(s.window)) {
    // Idle and paused: wait for input instead of spinning (the worker wakes nothing, so poll
    // again every 50 ms to pick up its results).
    if (!batch && !s.session->busy() && !s.playback.playing()) glfwWaitEventsTimeout(0.05);
    draw_frame();
    if (batch && s.ready_frames >= s.options.frames) break;
  }
  if (!s.options.prefs_path.empty()) {
    s.prefs.speed = s.playback.speed;
    s.prefs.loop = s.playback.loop;
    s.prefs.live = s.live;
    if (s.hooks.settings_to_json) s.prefs.settings = s.hooks.settings_to_json(s.settings);
    if (!batch) glfwGetWindowSize(s.window, &s.prefs.window_width, &s.prefs.window_height);
    try {
      save_prefs(s.options.prefs_path, s.prefs);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "tactile view: warning: settings not saved: %s\n", e.what());
    }
  }
  return batch && s.had_error ? 1 : 0;
}

bool ViewerApp::wait_ready(double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    const bool idle = !s_->session->busy();
    draw_frame();
    if (idle && s_->scene) return true;
  }
  return false;
}

void ViewerApp::start_retarget(const RetargetSettings& settings) {
  s_->settings = settings;
  s_->retarget();
}

void ViewerApp::set_overlays(const render::OverlayFlags& flags) {
  s_->prefs.overlays = flags;
  s_->overlays_changed();
}

void ViewerApp::set_panels_hidden(bool hidden) {
  s_->panels_hidden = hidden;
}

bool ViewerApp::busy() const {
  return s_->session->busy();
}

std::vector<int> ViewerApp::vertex_counts() const {
  std::vector<int> out;
  for (int id : s_->mesh_ids)
    out.push_back(s_->renderer->vertex_count(id));
  return out;
}

std::string ViewerApp::gl_description() const {
  return s_->renderer->gl_description();
}

} // namespace tactile::viewer
