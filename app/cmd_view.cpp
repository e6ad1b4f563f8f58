// tactile view: the interactive viewer (app/viewer/): source and targets side by side with
// contacts and penetrations coloured, the retarget settings under sliders. With --frames N it
// renders N frames once loaded (optionally writing --screenshot) and exits: tests and scripts.
#include "app/cli.h"
#include "app/settings_flags.h"
#include "app/viewer/viewer_app.h"
#include "engine/core/error.h"
#include "engine/core/files.h"
#include "engine/io/io.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace tactile::cli {
namespace {

namespace fs = std::filesystem;

std::string stem_of(const std::string& path) {
  return fs::path(path).stem().string();
}

std::vector<std::string> glbs_in(const fs::path& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  if (fs::is_directory(dir, ec))
    for (const auto& e : fs::directory_iterator(dir, ec))
      if (e.path().extension() == ".glb") out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

// The bundled defaults: a motion of assets/motions/ (the average character with its clip) onto
// two of assets/characters/; else, as `tactile render`, two characters of the shared data.
void bundled_defaults(viewer::OpenRequest& r) {
  const fs::path assets = fs::path(TACTILE_SOURCE_DIR) / "assets";
  const auto motions = glbs_in(assets / "motions");
  const auto characters = glbs_in(assets / "characters");
  if (!motions.empty() && !characters.empty()) {
    r.source = motions.front();
    for (const char* word : {"clap", "touch", "hand", "head"}) {
      auto it = std::find_if(motions.begin(), motions.end(), [&](const std::string& m) {
        return stem_of(m).find(word) != std::string::npos;
      });
      if (it != motions.end()) {
        r.source = *it;
        break;
      }
    }
    r.motion.clear();
    r.clip.clear();
    if (r.targets.empty()) {
      for (const char* w : {"bulky", "slim", "child"})
        for (const auto& c : characters)
          if (stem_of(c) == w && r.targets.size() < 2) r.targets.push_back(c);
      if (r.targets.empty()) r.targets.push_back(characters.front());
    }
    return;
  }
  const char* env = std::getenv("TACTILE_DATA");
  const fs::path data = env ? fs::path(env) : fs::path(TACTILE_SHARED_DATA);
  const fs::path s = data / "characters/kaykit_adventurers/Rig_Medium_General.glb";
  const fs::path t = data / "characters/kaykit_adventurers/Barbarian.glb";
  std::error_code ec;
  if (fs::exists(s, ec) && fs::exists(t, ec)) {
    r.source = s.string();
    r.clip = "Interact";
    if (r.targets.empty()) r.targets.push_back(t.string());
    return;
  }
  throw Error("no bundled defaults: no " + (assets / "motions/*.glb").string() + " and no " +
              s.string() + " (give --source and --target, or set TACTILE_DATA)");
}

viewer::LoadedInputs load_for_viewer(viewer::OpenRequest r) {
  if (r.source.empty()) bundled_defaults(r);
  if (r.targets.empty())
    throw Error("no target to retarget onto: add one (--target, or drop a file)");
  MapFlags maps{r.source_map, r.target_maps};
  maps.target(0, r.targets.size()); // a wrong count is refused before loading
  LoadedInputs in = load_inputs(r.source, r.motion, r.clip, r.targets.front(), r.bvh_scale);
  in.source.character.map_override = maps.source;
  in.target.character.map_override = maps.target(0, r.targets.size());
  viewer::LoadedInputs out;
  out.resolved = r;
  out.warnings = in.warnings; // source, motion and first target
  out.source = std::make_shared<Character>(std::move(in.source.character));
  out.motion = std::make_shared<Motion>(std::move(in.motion));
  out.source_label = stem_of(r.source) + " (source)";
  out.targets.push_back(std::make_shared<Character>(std::move(in.target.character)));
  out.target_labels.push_back(stem_of(r.targets.front()));
  for (size_t i = 1; i < r.targets.size(); ++i) {
    Asset a = load_asset_noting(r.targets[i], out.warnings, r.bvh_scale);
    a.character.map_override = maps.target(i, r.targets.size());
    out.targets.push_back(std::make_shared<Character>(std::move(a.character)));
    out.target_labels.push_back(stem_of(r.targets[i]));
  }
  return out;
}

// Stored settings (settings_to_json's keys) back into RetargetSettings through apply_setting,
// so prefs and --set share one parser. Unknown or bad entries are skipped with a warning.
// The stored settings with the values the user never changed moved to the current defaults:
// the file keeps the defaults it was written with ("defaults"); a value equal to its old
// default follows a changed default. Files without "defaults" predate this: their weights and
// optimiser values are reset to the current defaults (the method and weights file are kept).
nlohmann::json migrate_stored_settings(const nlohmann::json& stored) {
  const nlohmann::json now = settings_to_json(RetargetSettings{});
  nlohmann::json j = stored;
  j.erase("defaults");
  const auto old = stored.find("defaults");
  const bool versioned = old != stored.end() && old->is_object();
  bool reset = false;
  for (auto& [key, v] : j.items()) {
    if (key == "method" || key == "weights" || !now.contains(key)) continue;
    if (versioned) {
      auto d = old->find(key);
      if (d != old->end() && *d != now[key] && v == *d) v = now[key];
    } else if (v != now[key]) {
      v = now[key];
      reset = true;
    }
  }
  if (reset)
    std::fprintf(stderr, "tactile view: note: stored energy weights are from an older version "
                         "of Tactile; using the current defaults\n");
  return j;
}

nlohmann::json settings_for_prefs(const RetargetSettings& s) {
  nlohmann::json j = settings_to_json(s);
  j["defaults"] = settings_to_json(RetargetSettings{});
  return j;
}

RetargetSettings settings_from_prefs(const nlohmann::json& stored) {
  RetargetSettings s;
  const nlohmann::json j = migrate_stored_settings(stored);
  for (const auto& [key, v] : j.items()) {
    if (key == "weights") {
      if (v.is_string()) s.network_weights = v.get<std::string>();
      continue;
    }
    // Derived values settings_to_json reports (step_used, root_step_used), not settings.
    if (key.size() > 5 && key.compare(key.size() - 5, 5, "_used") == 0) continue;
    const std::string value = v.is_boolean()  ? (v.get<bool>() ? "on" : "off")
                              : v.is_string() ? v.get<std::string>()
                                              : v.dump();
    try {
      apply_setting(s, key + "=" + value);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "tactile view: warning: stored setting skipped: %s\n", e.what());
    }
  }
  try {
    validate(s);
  } catch (const Error& e) {
    std::fprintf(stderr, "tactile view: warning: stored settings reset: %s\n", e.what());
    s = RetargetSettings{};
  }
  return s;
}

int run(int argc, char** argv) {
  viewer::ViewerOptions o;
  std::vector<std::string> sets;
  bool no_prefs = false, no_vsync = false, defaults = false;
  SettingsFlags sf;
  ArgParser p("view",
              "[--source S] [--motion M | --clip C] [--target T ...] [--set key=value ...] "
              "[--frames N --screenshot OUT.png]",
              "Opens the interactive viewer: the source on the left, the targets retargeted\n"
              "beside it, contacts and penetrations coloured, the retarget settings under\n"
              "sliders. With no arguments: the bundled defaults (assets/, else shared data).\n"
              "Needs a display (DISPLAY; under no display use xvfb-run or `tactile render`).\n"
              "Settings start from the last session's (~/.config/tactile/viewer.json, or\n"
              "$TACTILE_VIEWER_CONFIG; --defaults: the shipped ones), then the flags.\n"
              "--frames N renders N frames once loaded and exits (with --screenshot: a PNG of\n"
              "the last one; exit 1 if an error showed).\n"
              "Keys: space play/pause, left/right step (shift: 10), home/end, F frame all,\n"
              "1 front, 2 back, 3 side, 7 top, Tab hide/show the panels; drag orbit,\n"
              "right-drag pan, wheel zoom.");
  p.option("--source", "S", "source character (.glb/.gltf/.bvh)", &o.open.source)
      .option("--motion", "M", "motion file on the source's skeleton (default: a clip of S)",
              &o.open.motion)
      .option("--clip", "C", "clip name or index (in M, or in S)", &o.open.clip)
      .multi("--target", "T", "target character (repeatable)", &o.open.targets, true)
      .multi("--set", "KEY=VALUE",
             std::string("a retarget setting: ") + kSettingKeys + " (repeatable)", &sets)
      .option("--frames", "N", "render N frames once loaded, then exit", &o.frames)
      .option("--start-frame", "F", "first frame shown (default 0)", &o.start_frame)
      .option("--screenshot", "OUT.png", "with --frames: PNG of the last frame (UI included)",
              &o.screenshot)
      .option("--width", "W", "window width (default: the last session's, else 1280)", &o.width)
      .option("--height", "H", "window height (default: the last session's, else 720)", &o.height)
      .option("--samples", "N", "window MSAA samples (default 0: fastest under llvmpipe)",
              &o.samples)
      .flag("--no-vsync", "draw as fast as possible", &no_vsync)
      .flag("--no-prefs", "neither read nor save the stored viewer settings", &no_prefs)
      .flag("--defaults",
            "start from the shipped weights and solver settings, not the stored ones (the "
            "method and weights file stay; the Defaults button does the same)",
            &defaults);
  sf.declare(p, true);
  MapFlags maps;
  maps.declare(p, true);
  if (!p.parse(argc, argv)) return 0;
  o.open.bvh_scale = sf.bvh_scale_checked();
  o.open.source_map = maps.source;
  o.open.target_maps = maps.targets;
  if (o.frames < 0) throw UsageError("--frames must be positive");
  if (!o.screenshot.empty() && o.frames == 0) o.frames = 2; // ImGui needs two frames to lay out
  if (o.width < 0 || o.height < 0) throw UsageError("--width and --height must be positive");
  if (!o.screenshot.empty()) check_writable(o.screenshot);
  o.vsync = !no_vsync && o.frames == 0;

  if (!no_prefs) {
    o.prefs_path = viewer::default_prefs_path();
    std::vector<std::string> warnings;
    o.prefs = viewer::load_prefs(o.prefs_path, &warnings);
    for (const auto& w : warnings)
      std::fprintf(stderr, "tactile view: warning: %s\n", w.c_str());
  }
  RetargetSettings stored = settings_from_prefs(o.prefs.settings);
  if (defaults) stored = with_default_tuning(stored);
  RetargetSettings s = sf.apply(stored);
  for (const auto& kv : sets)
    apply_setting(s, kv);
  try {
    validate(s);
  } catch (const Error& e) {
    throw UsageError(e.what());
  }
  o.settings = s;
  viewer::ViewerHooks hooks;
  hooks.load = load_for_viewer;
  hooks.settings_to_json = settings_for_prefs;
  viewer::ViewerApp app(std::move(o), std::move(hooks));
  return app.run();
}

} // namespace

TACTILE_COMMAND("view",
                "the interactive viewer (needs a display; --frames/--screenshot for scripts)", run);

} // namespace tactile::cli
