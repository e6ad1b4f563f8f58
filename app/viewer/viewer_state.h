// Internal to the viewer (viewer_app.cpp and panels.cpp): the state of one viewer window and
// the actions the panels call. Not a public interface.
#pragma once

#include "app/viewer/playback.h"
#include "app/viewer/viewer_app.h"
#include "engine/render/compose.h"
#include "engine/render/renderer.h"

#include <chrono>
#include <deque>
#include <optional>
#include <string>
#include <vector>

struct GLFWwindow;

namespace tactile::viewer {

/// What dropped files are: the source (with its clip), a motion for it, targets to add, or the
/// targets replacing the shown ones.
enum class DropRole { Source, Motion, AddTargets, ReplaceTargets };

/// The request that opens `files` in `role` with the rest of `current` kept (maps as
/// carry_maps). Pure.
OpenRequest drop_request(const OpenRequest& current, const std::vector<std::string>& files,
                         DropRole role);

/// `to`'s humanoid map overrides (view --map, --target-map) from `from`: the source's when the
/// source is the same file, each target's by its path (none for a file `from` did not have).
/// Pure.
void carry_maps(const OpenRequest& from, OpenRequest& to);

struct ViewerState {
  ViewerOptions options;
  ViewerHooks hooks;
  ViewerPrefs prefs;
  GLFWwindow* window = nullptr;
  bool imgui_ready = false;
  std::unique_ptr<render::Renderer> renderer;
  std::unique_ptr<Session> session;

  RetargetSettings settings; ///< what the sliders edit
  bool live = false;
  std::optional<SceneState> scene; ///< what is shown
  std::unique_ptr<render::Composer> composer;
  std::vector<int> mesh_ids;
  render::OrbitCamera camera;
  bool camera_framed = false;
  Playback playback;

  // Layout of the frame (pixels): panels on the left, right and bottom, the 3D view between.
  int fb_width = 0, fb_height = 0;
  int left_px = 0, right_px = 0, bottom_px = 0;
  int view_x = 0, view_y = 0, view_w = 1, view_h = 1;
  bool panels_hidden = false; ///< Tab: the 3D view takes the whole window (errors still show)

  // Text fields.
  std::string source_path, motion_path, clip, targets_text;
  float bvh_scale = 0; ///< metres per BVH file unit for Open (0: automatic; view --bvh-scale)
  /// The last request opened, shown or not (Open and drops carry its map overrides, carry_maps,
  /// even when it failed to load).
  OpenRequest requested;
  std::string export_path = "retargeted.glb", screenshot_path = "tactile-view.png";
  int export_target = 0;
  int plot_target = 0;
  std::vector<std::string> dropped; ///< dropped or recent files waiting for "use as ..."

  std::deque<Message> log; ///< newest last, a few dozen kept
  /// The warnings about the shown files (a clip hiding a bone, a target's missing feet, ...),
  /// each once, since the last open: the status line lists them on hover, so a later message
  /// does not hide them.
  std::vector<std::string> warnings;
  std::vector<std::string> errors; ///< shown in the error window until dismissed
  bool had_error = false;
  std::string pending_screenshot; ///< written after the next frame is drawn
  std::chrono::steady_clock::time_point last_frame = std::chrono::steady_clock::now();
  double frame_ms = 0;
  int ready_frames = 0; ///< frames drawn since the worker went idle with a scene (batch mode)

  // Actions (viewer_app.cpp).
  void open(const OpenRequest& r);
  /// Files dropped on the window (the GLFW drop callback): kept until the user says what they
  /// are (open_dropped) or dismisses them.
  void drop(std::vector<std::string> paths);
  /// Opens the dropped files in `role` next to the shown scene's files, and forgets them.
  void open_dropped(DropRole role);
  /// Moves the worker's messages into the log (errors into the error window).
  void poll_messages();
  void open_from_fields();
  void retarget();
  void settings_changed();
  void overlays_changed();
  void frame_all();
  /// The camera follows the characters (ComposeOptions::follow; remembered in the prefs):
  /// rebuilds the composer with the shown tracks and frames them.
  void set_follow(bool on);
  /// The camera a frame at time t is drawn with: `camera`, moved along the followed path.
  render::OrbitCamera view_camera(double t) const;
  void export_result();
  void note(Message::Kind kind, const std::string& text);
};

/// Draws every ImGui panel of the viewer (panels.cpp).
void draw_panels(ViewerState& s);

} // namespace tactile::viewer
