// What the viewer remembers between runs: recent files, the last retarget settings (as the JSON
// object of settings_to_json, so the viewer and the CLI share one spelling), overlay toggles,
// playback speed/loop and the window size. Stored as JSON in ~/.config/tactile/viewer.json
// ($XDG_CONFIG_HOME honoured; $TACTILE_VIEWER_CONFIG overrides the whole path). Pure CPU code.
#pragma once

#include "engine/render/colors.h"

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace tactile::viewer {

struct ViewerPrefs {
  static constexpr size_t kMaxRecent = 10;
  std::vector<std::string> recent;                    ///< most recent first, no duplicates
  nlohmann::json settings = nlohmann::json::object(); ///< settings_to_json() of the last run
  render::OverlayFlags overlays;
  float speed = 1.0f;
  bool loop = true;
  bool live = false;
  bool follow = false; ///< the camera follows the characters (ComposeOptions::follow)
  int window_width = 1280, window_height = 720;

  /// Moves `path` to the front of the recent list (adding it; the list keeps kMaxRecent).
  void add_recent(const std::string& path);
};

/// $TACTILE_VIEWER_CONFIG, else $XDG_CONFIG_HOME/tactile/viewer.json, else
/// $HOME/.config/tactile/viewer.json ("" when none of them is set).
std::string default_prefs_path();

nlohmann::json prefs_to_json(const ViewerPrefs& p);
/// Missing keys keep their defaults; values of the wrong type are ignored and named in
/// `warnings` (a hand-edited file never stops the viewer).
ViewerPrefs prefs_from_json(const nlohmann::json& j, std::vector<std::string>* warnings = nullptr);

/// Reads the file; a missing file gives the defaults silently, an unreadable or malformed one
/// the defaults plus a warning naming the file and the problem.
ViewerPrefs load_prefs(const std::string& path, std::vector<std::string>* warnings = nullptr);
/// Writes atomically (creating the folder). Throws tactile::Error naming the file on failure.
void save_prefs(const std::string& path, const ViewerPrefs& p);

} // namespace tactile::viewer
