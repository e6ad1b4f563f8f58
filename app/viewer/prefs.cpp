#include "app/viewer/prefs.h"

#include "engine/core/error.h"
#include "engine/core/files.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>

namespace tactile::viewer {

namespace fs = std::filesystem;

void ViewerPrefs::add_recent(const std::string& path) {
  if (path.empty()) return;
  recent.erase(std::remove(recent.begin(), recent.end(), path), recent.end());
  recent.insert(recent.begin(), path);
  if (recent.size() > kMaxRecent) recent.resize(kMaxRecent);
}

std::string default_prefs_path() {
  if (const char* p = std::getenv("TACTILE_VIEWER_CONFIG"); p && *p) return p;
  if (const char* x = std::getenv("XDG_CONFIG_HOME"); x && *x)
    return (fs::path(x) / "tactile" / "viewer.json").string();
  if (const char* h = std::getenv("HOME"); h && *h)
    return (fs::path(h) / ".config" / "tactile" / "viewer.json").string();
  return {};
}

nlohmann::json prefs_to_json(const ViewerPrefs& p) {
  const auto& o = p.overlays;
  return {{"recent", p.recent},
          {"settings", p.settings},
          {"overlays",
           {{"contacts", o.contacts},
            {"penetrations", o.penetrations},
            {"feet", o.feet},
            {"labels", o.labels},
            {"skeleton", o.skeleton}}},
          {"speed", p.speed},
          {"loop", p.loop},
          {"live", p.live},
          {"follow", p.follow},
          {"window", {p.window_width, p.window_height}}};
}

namespace {

// Reads j[key] into out when present and of the right type; notes a warning otherwise.
template <class T>
void read(const nlohmann::json& j, const char* key, T& out, std::vector<std::string>* warnings) {
  auto it = j.find(key);
  if (it == j.end()) return;
  try {
    out = it->template get<T>();
  } catch (const nlohmann::json::exception&) {
    if (warnings) warnings->push_back(std::string("ignored '") + key + "': " + it->dump());
  }
}

} // namespace

ViewerPrefs prefs_from_json(const nlohmann::json& j, std::vector<std::string>* warnings) {
  ViewerPrefs p;
  if (!j.is_object()) {
    if (warnings) warnings->push_back("not a JSON object");
    return p;
  }
  std::vector<std::string> recent;
  read(j, "recent", recent, warnings);
  for (auto it = recent.rbegin(); it != recent.rend(); ++it)
    p.add_recent(*it);
  if (auto it = j.find("settings"); it != j.end() && it->is_object()) p.settings = *it;
  if (auto it = j.find("overlays"); it != j.end() && it->is_object()) {
    read(*it, "contacts", p.overlays.contacts, warnings);
    read(*it, "penetrations", p.overlays.penetrations, warnings);
    read(*it, "feet", p.overlays.feet, warnings);
    read(*it, "labels", p.overlays.labels, warnings);
    read(*it, "skeleton", p.overlays.skeleton, warnings);
  }
  read(j, "speed", p.speed, warnings);
  p.speed = std::clamp(p.speed, 0.05f, 8.0f);
  read(j, "loop", p.loop, warnings);
  read(j, "live", p.live, warnings);
  read(j, "follow", p.follow, warnings);
  std::vector<int> win;
  read(j, "window", win, warnings);
  if (win.size() == 2 && win[0] >= 320 && win[1] >= 240 && win[0] <= 16384 && win[1] <= 16384) {
    p.window_width = win[0];
    p.window_height = win[1];
  }
  return p;
}

ViewerPrefs load_prefs(const std::string& path, std::vector<std::string>* warnings) {
  std::error_code ec;
  if (path.empty() || !fs::exists(path, ec)) return {};
  std::vector<std::string> local;
  try {
    const std::string text = read_file_text(path);
    ViewerPrefs p = prefs_from_json(nlohmann::json::parse(text), &local);
    if (warnings)
      for (const auto& w : local)
        warnings->push_back(path + ": " + w);
    return p;
  } catch (const std::exception& e) {
    if (warnings)
      warnings->push_back(path + ": unreadable viewer settings, using defaults (" +
                          std::string(e.what()) + ")");
    return {};
  }
}

void save_prefs(const std::string& path, const ViewerPrefs& p) {
  if (path.empty()) throw Error("viewer settings", "no path (HOME is not set)");
  std::error_code ec;
  fs::path parent = fs::path(path).parent_path();
  if (!parent.empty()) fs::create_directories(parent, ec);
  if (ec) throw Error(parent.string(), "cannot create the folder: " + ec.message());
  write_file_atomic(path, prefs_to_json(p).dump(2) + "\n");
}

} // namespace tactile::viewer
