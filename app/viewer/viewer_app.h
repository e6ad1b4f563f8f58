// `tactile view`: the interactive viewer window (GLFW + Dear ImGui's GL3 backend + the shared
// render::Renderer). Source on the left and the targets beside it on one ground, an orbit
// camera, a timeline, overlay toggles, the retarget settings under sliders (a worker thread
// runs the Retargeter: progress bar, Cancel, "live" re-solve of the shown frame), metrics with
// per-frame plots, open by path / recent list / drag-and-drop, export .glb/.bvh and PNG
// screenshots. Errors show in the window; nothing the user does ends the process but closing it.
//
// Batch use (tests, benchmarks): ViewerOptions::frames > 0 renders that many frames once the
// first open and retarget are done, writes ViewerOptions::screenshot and returns.
#pragma once

#include "app/viewer/prefs.h"
#include "app/viewer/session.h"
#include "retarget/canon/settings.h"

#include <functional>
#include <memory>
#include <string>

namespace tactile::viewer {

struct ViewerOptions {
  OpenRequest open;          ///< what to open first (the LoadFn resolves an empty source)
  RetargetSettings settings; ///< the sliders' start values (prefs and --set already applied)
  ViewerPrefs prefs;         ///< recent files, overlays, speed, window size
  std::string prefs_path;    ///< where prefs are saved on exit ("" = not saved)
  int frames = 0;            ///< > 0: batch mode (see the file comment)
  std::string screenshot;    ///< batch mode: PNG of the last frame (UI included)
  int width = 0, height = 0; ///< window size in pixels (0 = prefs)
  int samples = 0;           ///< window MSAA samples (0 = none: fastest under llvmpipe)
  bool vsync = true;         ///< off for benchmarks
  bool play = true;          ///< start playing once loaded
  int start_frame = 0;       ///< frame shown first (batch mode: the first of the N frames)
};

struct ViewerHooks {
  LoadFn load; ///< loads an OpenRequest (throws tactile::Error)
  /// The settings as the JSON object stored in prefs (the CLI's settings_to_json).
  std::function<nlohmann::json(const RetargetSettings&)> settings_to_json;
};

struct ViewerState; // viewer_state.h

class ViewerApp {
public:
  /// Opens the window (GL 3.3 core) and posts options.open. Throws tactile::Error when there is
  /// no display or no usable OpenGL.
  ViewerApp(ViewerOptions options, ViewerHooks hooks);
  ~ViewerApp();
  ViewerApp(const ViewerApp&) = delete;
  ViewerApp& operator=(const ViewerApp&) = delete;

  /// Runs until the window is closed (or the batch frames are done). Saves prefs on the way
  /// out. Returns 0, or 1 in batch mode when an error was reported (it is also printed).
  int run();

  /// One frame: events, worker results, UI, scene, swap. Returns its wall time in ms.
  double draw_frame();
  /// Draws frames until the worker is idle and a scene is shown (false after `seconds`).
  bool wait_ready(double seconds);
  /// Starts a retarget with `settings` in the background (as the Retarget button does).
  void start_retarget(const RetargetSettings& settings);
  /// The overlay toggles of the View panel.
  void set_overlays(const render::OverlayFlags& flags);
  /// Hides the panels (as the Tab key does): the 3D view takes the whole window.
  void set_panels_hidden(bool hidden);
  bool busy() const;
  /// Vertex counts of the characters shown (source first).
  std::vector<int> vertex_counts() const;
  std::string gl_description() const;

private:
  std::unique_ptr<ViewerState> s_;
};

} // namespace tactile::viewer
