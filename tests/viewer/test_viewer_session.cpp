// The viewer's document logic without a window: the worker Session (live re-solve of the shown
// frame with other weights, Cancel of a running retarget keeping the previous result) and the
// ViewerState actions (dropped files opened in a role, a bad dropped file shown as an error,
// export of a result to .glb/.bvh, an unwritable export path refused without a half file).
#include "app/viewer/session.h"
#include "app/viewer/viewer_state.h"
#include "engine/core/error.h"
#include "engine/core/files.h"
#include "engine/generator/body_params.h"
#include "engine/generator/character.h"
#include "engine/generator/motions.h"
#include "engine/io/io.h"
#include "tests/support.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <thread>

namespace fs = std::filesystem;
using namespace tactile;
using namespace tactile::viewer;

namespace {

// A generated character clapping (source) and a bulky one (target), 3000 vertices each.
struct Pair {
  std::shared_ptr<const Character> source, target;
  std::shared_ptr<const Motion> motion;
};

const Pair& pair() {
  static const Pair p = [] {
    Pair out;
    gen::CharacterOptions co;
    co.vertices = 3000;
    auto source = std::make_shared<Character>(gen::make_character(gen::body_preset("average"), co));
    gen::AuthoredMotion am = gen::make_motion(*source, "clap");
    auto target = std::make_shared<Character>(gen::make_character(gen::body_preset("bulky"), co));
    target->name = "bulky";
    out.source = source;
    out.target = target;
    out.motion = std::make_shared<Motion>(std::move(am.motion));
    return out;
  }();
  return p;
}

LoadedInputs in_memory(const OpenRequest& r) {
  LoadedInputs in;
  in.resolved = r;
  in.source = pair().source;
  in.motion = pair().motion;
  in.source_label = "clap (source)";
  in.targets = {pair().target};
  in.target_labels = {"bulky"};
  return in;
}

// The files of the request through the io library (what `tactile view` does, simplified).
LoadedInputs from_files(const OpenRequest& r) {
  if (r.targets.empty()) throw Error("no target");
  Asset s = load_asset(r.source);
  Asset t = load_asset(r.targets.front());
  LoadedInputs in;
  in.resolved = r;
  in.motion = std::make_shared<Motion>(select_clip(s, r.clip));
  in.source = std::make_shared<Character>(std::move(s.character));
  in.source_label = "source";
  in.targets = {std::make_shared<Character>(std::move(t.character))};
  in.target_labels = {"target"};
  return in;
}

bool has_message(const std::vector<Message>& ms, Message::Kind kind, const std::string& part) {
  return std::any_of(ms.begin(), ms.end(), [&](const Message& m) {
    return m.kind == kind && m.text.find(part) != std::string::npos;
  });
}

double max_rotation_degrees(const Motion& a, const Motion& b) {
  double most = 0;
  for (int j = 0; j < std::min(a.joints, b.joints); ++j)
    most = std::max(most, double(a.rotation(0, j).angularDistance(b.rotation(0, j))));
  return most * 180.0 / 3.14159265358979;
}

RetargetSettings copy_settings() {
  RetargetSettings s;
  s.method = Method::Copy;
  return s;
}

} // namespace

TEST_CASE("viewer session: live re-solve of the shown frame follows the weights", "[viewer]") {
  Session session(in_memory);
  session.open(OpenRequest{"clap.glb", "", "", {"bulky.glb"}}, copy_settings());
  REQUIRE(session.wait_idle(120));
  auto scene = session.take_scene();
  REQUIRE(scene);
  REQUIRE(scene->targets.size() == 1);
  REQUIRE(scene->targets[0].motion);
  // The frame with the most transferred contact pairs on the target (E_j2j acts there).
  const auto& ov = scene->targets[0].overlays;
  int frame = 0;
  for (int f = 0; f < int(ov.size()); ++f)
    if (ov[size_t(f)].contacts.size() > ov[size_t(frame)].contacts.size()) frame = f;
  REQUIRE_FALSE(ov[size_t(frame)].contacts.empty());

  // Contact and penetration terms off, then a strong contact term with loose weak terms: the
  // re-solved pose of that frame must differ (the hands are pulled onto their target pairs).
  RetargetSettings weak;
  weak.method = Method::Optimize;
  weak.weights.lambda = 0;
  weak.weights.beta = 0;
  RetargetSettings strong = weak;
  strong.weights.lambda = 10000;
  strong.weights.rho = 0.01;
  strong.weights.omega = 0;
  strong.iterations = 100;
  strong.step = 0.05;
  session.solve_live(weak, frame);
  REQUIRE(session.wait_idle(120));
  auto a = session.take_live();
  session.solve_live(strong, frame);
  REQUIRE(session.wait_idle(120));
  auto b = session.take_live();
  REQUIRE(a);
  REQUIRE(b);
  CHECK(a->generation == scene->generation);
  CHECK(a->frame == frame);
  REQUIRE(a->poses.size() == 1);
  REQUIRE(b->poses.size() == 1);
  REQUIRE(a->poses[0].frames == 1);
  REQUIRE(a->poses[0].joints == pair().target->skeleton.size());
  REQUIRE(a->penetrating.size() == 1);
  const double moved = max_rotation_degrees(a->poses[0], b->poses[0]);
  // b also moved away from the shown (copy) result's frame, and its red overlay changed.
  Motion shown = b->poses[0];
  for (int j = 0; j < shown.joints; ++j)
    shown.rotation(0, j) = scene->targets[0].motion->rotation(frame, j);
  CHECK(max_rotation_degrees(b->poses[0], shown) > 1.0);
  CHECK(a->penetrating[0] != b->penetrating[0]);
  INFO("largest joint rotation change " << moved << " degrees");
  CHECK(moved > 0.5);
  CHECK_FALSE(has_message(session.take_messages(), Message::Error, ""));

  // Live requests for a frame outside the clip publish empty poses, never a crash.
  session.solve_live(strong, 100000);
  REQUIRE(session.wait_idle(60));
  auto c = session.take_live();
  REQUIRE(c);
  CHECK(c->poses[0].frames == 0);
}

TEST_CASE("viewer session: Cancel stops a running retarget and keeps the previous result",
          "[viewer]") {
  Session session(in_memory);
  session.open(OpenRequest{"clap.glb", "", "", {"bulky.glb"}}, copy_settings());
  REQUIRE(session.wait_idle(120));
  REQUIRE(session.take_scene());
  session.take_messages();

  RetargetSettings slow;
  slow.method = Method::Optimize;
  slow.iterations = 300;
  session.retarget(slow);
  CHECK(session.busy()); // posted, not run on the caller's thread
  // Wait until the optimiser is actually running (its stage names the method), then cancel.
  bool running = false;
  for (int i = 0; i < 600 && !running; ++i) {
    running = session.stage().find("optimize") != std::string::npos;
    if (!running) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  REQUIRE(running);
  session.cancel();
  REQUIRE(session.wait_idle(60));
  CHECK_FALSE(session.busy());
  const auto ms = session.take_messages();
  CHECK(has_message(ms, Message::Info, "cancelled; the previous result is kept"));
  CHECK_FALSE(has_message(ms, Message::Error, ""));
  CHECK_FALSE(session.take_scene()); // the shown result is not replaced

  // The session still works: a copy retarget publishes a new scene.
  session.retarget(copy_settings());
  REQUIRE(session.wait_idle(60));
  auto scene = session.take_scene();
  REQUIRE(scene);
  REQUIRE(scene->targets[0].motion);
  CHECK(scene->targets[0].method == "copy");
}

TEST_CASE("viewer drop: files open in the chosen role", "[viewer]") {
  const OpenRequest cur{"/a/src.glb", "/a/walk.bvh", "2", {"/a/t1.glb"}};
  const std::vector<std::string> files{"/b/x.glb", "/b/y.glb"};
  OpenRequest r = drop_request(cur, files, DropRole::Source);
  CHECK(r.source == "/b/x.glb");
  CHECK(r.motion.empty());
  CHECK(r.clip.empty());
  CHECK(r.targets == cur.targets);
  r = drop_request(cur, files, DropRole::Motion);
  CHECK(r.source == cur.source);
  CHECK(r.motion == "/b/x.glb");
  CHECK(r.clip.empty());
  r = drop_request(cur, files, DropRole::AddTargets);
  CHECK(r.targets == std::vector<std::string>{"/a/t1.glb", "/b/x.glb", "/b/y.glb"});
  r = drop_request(cur, files, DropRole::ReplaceTargets);
  CHECK(r.targets == files);
  r = drop_request(cur, {}, DropRole::Source);
  CHECK(r.source == cur.source);
  // Humanoid map overrides stay with their files: the source's while it is shown, a target's
  // with that target, none for the files dropped.
  OpenRequest mapped = cur;
  mapped.source_map = "/a/src.map.json";
  mapped.target_maps = {"/a/t1.map.json"};
  r = drop_request(mapped, files, DropRole::AddTargets);
  CHECK(r.source_map == mapped.source_map);
  CHECK(r.target_maps == std::vector<std::string>{"/a/t1.map.json", "", ""});
  r = drop_request(mapped, files, DropRole::Source);
  CHECK(r.source_map.empty());
  CHECK(r.target_maps == mapped.target_maps);
  r = drop_request(mapped, files, DropRole::ReplaceTargets);
  CHECK(r.target_maps.empty());
}

TEST_CASE("viewer drop: a bad dropped file shows an error in the window, nothing crashes",
          "[viewer]") {
  test::TempDir d;
  const std::string good = d.file("average.glb");
  save_glb(good, *pair().source, {*pair().motion});
  const std::string junk = d.file("junk.glb"), text = d.file("notes.txt");
  write_file_atomic(junk, std::string("glTF not really"));
  write_file_atomic(text, std::string("hello"));

  ViewerState s;
  s.session = std::make_unique<Session>(from_files);
  s.scene.emplace(); // a scene showing `good` as its target
  s.scene->request.targets = {good};
  for (const std::string& bad : {junk, text, d.file("missing.bvh")}) {
    s.errors.clear();
    s.drop({bad, ""});
    REQUIRE(s.dropped == std::vector<std::string>{bad});
    s.open_dropped(DropRole::Source);
    CHECK(s.dropped.empty());
    REQUIRE(s.session->wait_idle(60));
    s.poll_messages();
    INFO(bad);
    REQUIRE(s.errors.size() == 1);
    CHECK(s.errors[0].find(fs::path(bad).filename().string()) != std::string::npos);
    CHECK_FALSE(s.session->take_scene());
  }
  CHECK(s.had_error);
  CHECK(std::find(s.prefs.recent.begin(), s.prefs.recent.end(), junk) != s.prefs.recent.end());

  // Dropping a good target next to a good source opens them.
  // A good source dropped next to the shown target opens.
  s.errors.clear();
  s.drop({good});
  s.open_dropped(DropRole::Source);
  REQUIRE(s.session->wait_idle(120));
  s.poll_messages();
  auto scene = s.session->take_scene();
  REQUIRE(scene);
  CHECK(scene->request.source == good);
  CHECK(scene->request.targets == std::vector<std::string>{good});
  CHECK(s.errors.empty());
}

TEST_CASE("viewer export: .glb and .bvh written whole and reloadable; bad paths refused",
          "[viewer]") {
  test::TempDir d;
  ViewerState s;
  s.export_path = d.file("none.glb");
  s.export_result(); // nothing open
  REQUIRE(s.errors.size() == 1);
  CHECK(s.errors[0].find("nothing to export") != std::string::npos);

  const Pair& p = pair();
  s.scene.emplace();
  TargetState t;
  t.label = "bulky";
  t.original = p.source; // the motion is on this skeleton
  t.character = p.source;
  t.method = "copy";
  s.scene->targets.push_back(t);
  s.errors.clear();
  s.export_result(); // not retargeted yet
  REQUIRE(s.errors.size() == 1);
  CHECK(s.errors[0].find("no result yet") != std::string::npos);
  CHECK_FALSE(fs::exists(s.export_path));

  s.scene->targets[0].motion = p.motion;
  const int joints = p.source->skeleton.size();
  for (const char* name : {"out.glb", "out.bvh"}) {
    s.errors.clear();
    s.export_path = d.file(name);
    s.export_result();
    INFO(name);
    CHECK(s.errors.empty());
    REQUIRE(fs::exists(s.export_path));
    const Asset a = load_asset(s.export_path);
    CHECK(a.character.skeleton.size() == joints);
    REQUIRE(a.clips.size() == 1);
    CHECK(a.clips[0].frames == p.motion->frames);
    CHECK(a.clips[0].joints == joints);
  }

  // Unwritable: the parent is a regular file. An error in the window, no file, no temporary.
  const std::string plain = d.file("plain.txt");
  write_file_atomic(plain, std::string("x"));
  for (const std::string& bad : {plain + "/out.glb", plain + "/out.bvh"}) {
    s.errors.clear();
    s.export_path = bad;
    s.export_result();
    INFO(bad);
    REQUIRE(s.errors.size() == 1);
    CHECK(s.errors[0].find("export failed") != std::string::npos);
    CHECK_FALSE(fs::exists(bad));
  }
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(d.path))
    left.push_back(e.path().filename().string());
  std::sort(left.begin(), left.end());
  CHECK(left == std::vector<std::string>{"out.bvh", "out.glb", "plain.txt"});
}

TEST_CASE("viewer Open: the BVH scale field goes with the request; a bad one is refused",
          "[viewer]") {
  std::atomic<int> loads{0};
  std::atomic<float> seen{-1.0f};
  ViewerState s;
  s.session = std::make_unique<Session>([&](const OpenRequest& r) -> LoadedInputs {
    ++loads;
    seen = r.bvh_scale;
    throw Error(r.source, "not loaded (test)");
  });
  s.source_path = "walk.bvh";
  s.targets_text = "target.glb";
  s.bvh_scale = 0.025f; // as view --bvh-scale 0.025 sets it, or typed in the Files panel
  s.open_from_fields();
  REQUIRE(s.session->wait_idle(60));
  CHECK(loads == 1);
  CHECK(seen == 0.025f);
  s.bvh_scale = 0.0f; // back to automatic
  s.open_from_fields();
  REQUIRE(s.session->wait_idle(60));
  CHECK(seen == 0.0f);
  // A file dropped before anything is shown opens at the field's scale too.
  s.bvh_scale = 0.01f;
  s.drop({"dropped.bvh"});
  s.open_dropped(DropRole::Source);
  REQUIRE(s.session->wait_idle(60));
  CHECK(seen == 0.01f);
  CHECK(loads == 3);
  s.poll_messages();
  s.errors.clear();
  for (float bad : {-1.0f, NAN}) {
    s.bvh_scale = bad;
    s.open_from_fields();
    REQUIRE(s.session->wait_idle(60));
    CHECK(loads == 3); // not opened
    REQUIRE_FALSE(s.errors.empty());
    CHECK(s.errors.back().find("BVH scale") != std::string::npos);
  }
}
