// Viewer logic without a window: playback (time, frames, stepping, looping) and the stored
// viewer settings (JSON round trip, tolerance of hand-edited or broken files); the status
// line's list of file warnings; the follow toggle's camera.
#include "app/viewer/playback.h"
#include "app/viewer/prefs.h"
#include "app/viewer/viewer_state.h"
#include "engine/core/files.h"
#include "engine/generator/body_params.h"
#include "engine/generator/character.h"
#include "tests/support.h"

#include <cmath>

using tactile::viewer::Playback;
using tactile::viewer::ViewerPrefs;

TEST_CASE("playback maps time to frames, steps, loops and stops", "[viewer]") {
  Playback p;
  p.set_clip(31, 30.0); // one second
  CHECK(p.duration() == Approx(1.0));
  CHECK(p.frame() == 0);
  p.set_frame(10);
  CHECK(p.frame() == 10);
  CHECK(p.time() == Approx(10 / 30.0));
  p.step(-11); // loops back to the end
  CHECK(p.frame() == 30);
  p.loop = false;
  p.step(5); // clamps
  CHECK(p.frame() == 30);
  p.set_frame(0);
  p.set_playing(true);
  p.advance(0.5);
  CHECK(p.frame() == 15);
  p.speed = 2.0f;
  p.advance(0.5); // 1 s more of clip time: past the end, no loop -> stops on the last frame
  CHECK(p.frame() == 30);
  CHECK_FALSE(p.playing());
  p.set_playing(true); // ended without loop: plays from the start
  CHECK(p.frame() == 0);
  p.loop = true;
  p.speed = 1.0f;
  p.advance(1.0 + 1.0 / 30.0 + 0.2); // wraps
  CHECK(p.frame() == 6);
  p.set_time(NAN);
  CHECK(p.frame() == 0);
  p.set_clip(0, -1); // clamped to a one-frame clip at 30 fps
  CHECK(p.frames() == 1);
  CHECK(p.fps() == 30.0);
}

TEST_CASE("viewer prefs round-trip and keep a bounded recent list", "[viewer]") {
  ViewerPrefs p;
  for (int i = 0; i < 14; ++i)
    p.add_recent("/f" + std::to_string(i) + ".glb");
  p.add_recent("/f5.glb");
  REQUIRE(p.recent.size() == ViewerPrefs::kMaxRecent);
  CHECK(p.recent.front() == "/f5.glb");
  CHECK(p.recent[1] == "/f13.glb");
  p.settings = {{"method", "optimize"}, {"lambda", 3.5}};
  p.overlays.skeleton = true;
  p.overlays.feet = false;
  p.speed = 0.5f;
  p.loop = false;
  p.window_width = 1600;
  p.window_height = 900;
  tactile::test::TempDir d;
  const std::string path = d.file("sub/viewer.json");
  tactile::viewer::save_prefs(path, p);
  std::vector<std::string> warnings;
  ViewerPrefs q = tactile::viewer::load_prefs(path, &warnings);
  CHECK(warnings.empty());
  CHECK(q.recent == p.recent);
  CHECK(q.settings == p.settings);
  CHECK(q.overlays.skeleton);
  CHECK_FALSE(q.overlays.feet);
  CHECK(q.speed == 0.5f);
  CHECK_FALSE(q.loop);
  CHECK(q.window_width == 1600);
  CHECK(q.window_height == 900);
}

TEST_CASE("broken viewer prefs give defaults with a warning", "[viewer]") {
  tactile::test::TempDir d;
  std::vector<std::string> warnings;
  ViewerPrefs missing = tactile::viewer::load_prefs(d.file("none.json"), &warnings);
  CHECK(warnings.empty());
  CHECK(missing.recent.empty());

  tactile::write_file_atomic(d.file("bad.json"), std::string("{ not json"));
  ViewerPrefs bad = tactile::viewer::load_prefs(d.file("bad.json"), &warnings);
  REQUIRE(warnings.size() == 1);
  CHECK(warnings[0].find("bad.json") != std::string::npos);
  CHECK(bad.window_width == 1280);

  warnings.clear();
  tactile::write_file_atomic(d.file("odd.json"),
                             std::string(R"({"speed": "fast", "window": [10, 10], "recent": ["/a"],
                                             "overlays": {"labels": 3}})"));
  ViewerPrefs odd = tactile::viewer::load_prefs(d.file("odd.json"), &warnings);
  CHECK(warnings.size() == 2); // speed and overlays.labels
  CHECK(odd.speed == 1.0f);
  CHECK(odd.window_width == 1280); // a 10x10 window is refused
  CHECK(odd.recent == std::vector<std::string>{"/a"});
  CHECK(odd.overlays.labels);
}

TEST_CASE("the viewer keeps each file warning once, whatever messages follow", "[viewer]") {
  tactile::viewer::ViewerState s; // no window: note() only fills the log and the lists
  using tactile::viewer::Message;
  s.note(Message::Warning, "clip 'clap' scales Hips to about 0");
  s.note(Message::Info, "retargeted 1 target with copy in 3.9 s");
  s.note(Message::Warning, "clip 'clap' scales Hips to about 0"); // a re-retarget says it again
  s.note(Message::Warning, "slim: no foot contacts drawn on the target");
  s.note(Message::Info, "retargeted 1 target with optimize in 9.1 s");
  REQUIRE(s.warnings.size() == 2);
  CHECK(s.warnings[0] == "clip 'clap' scales Hips to about 0");
  CHECK(s.warnings[1] == "slim: no foot contacts drawn on the target");
  CHECK(s.log.back().kind == Message::Info); // the status line's message, shown after them
  CHECK(s.errors.empty());
}

TEST_CASE("the viewer's follow toggle moves the drawn camera with the characters", "[viewer]") {
  using namespace tactile;
  gen::CharacterOptions small;
  small.vertices = 1500;
  auto c = std::make_shared<Character>(gen::make_character(gen::body_preset("average"), small));
  auto walk = std::make_shared<Motion>(Motion::rest_pose(c->skeleton, 61, 30));
  for (int f = 0; f < walk->frames; ++f) // 4 m along +Z over 2 s
    walk->translation(f, 0) += Vec3(0, 0, 4.0f * float(f) / 60.0f);
  render::Track t;
  t.character = c;
  t.motion = walk;
  render::ComposeOptions co;
  co.layout = render::Layout::Row;
  viewer::ViewerState s;
  s.view_w = 800;
  s.view_h = 600;
  s.composer = std::make_unique<render::Composer>(std::vector<render::Track>{t, t}, co);
  s.frame_all();
  CHECK(s.view_camera(2.0).target == s.view_camera(0.0).target); // the camera stays
  const float fixed_distance = s.camera.distance;

  s.set_follow(true);
  CHECK(s.prefs.follow);
  REQUIRE(s.composer->options().follow);
  CHECK(s.composer->tracks().size() == 2);
  const render::OrbitCamera a = s.view_camera(0.0), b = s.view_camera(2.0);
  CHECK(b.target.z - a.target.z == Approx(4.0f).margin(0.01f));
  CHECK(b.target.x == Approx(a.target.x).margin(1e-5f));
  CHECK(a.distance < fixed_distance); // framed on one instant, not the whole path
  // The user's orbit is kept while following.
  s.camera.orbit(0.5f, 0.0f);
  CHECK(s.view_camera(2.0).yaw == s.camera.yaw);

  s.set_follow(false);
  CHECK_FALSE(s.prefs.follow);
  CHECK(s.view_camera(2.0).target == s.view_camera(0.0).target);

  // Remembered in the prefs file.
  tactile::test::TempDir d;
  viewer::ViewerPrefs p;
  p.follow = true;
  viewer::save_prefs(d.file("v.json"), p);
  CHECK(viewer::load_prefs(d.file("v.json")).follow);
}
