// tactile make-character / make-motion / make-assets on the command line: bad parameters are
// refused with a clear message and exit code (2 for usage, 1 for files) and leave no file;
// good runs write a closed, skinned character on the floor and a motion with its annotation.
#include "engine/core/files.h"
#include "engine/core/kinematics.h"
#include "engine/generator/annotation.h"
#include "engine/generator/topology.h"
#include "engine/humanoid/humanoid.h"
#include "engine/io/io.h"
#include "tests/support.h"

#include <filesystem>

using namespace tactile;
namespace fs = std::filesystem;

namespace {

struct Run {
  int code;
  std::string out;
};

Run tactile_cmd(const std::string& args) {
  Run r;
  r.code = test::run_command(test::tactile_binary() + " " + args, &r.out);
  return r;
}

bool has(const std::string& s, const std::string& what) {
  return s.find(what) != std::string::npos;
}

bool folder_empty(const fs::path& d) {
  return fs::is_empty(d);
}

} // namespace

TEST_CASE("make-character refuses bad parameters and writes nothing", "[generator][cli]") {
  REQUIRE(fs::exists(test::tactile_binary()));
  test::TempDir tmp;
  const std::string out = " --quiet --out " + tmp.file("c.glb");
  struct Case {
    std::string args, message;
    int code;
  };
  const Case cases[] = {
      {"--height -1.7", "body parameter height = -1.7", 2},
      {"--height nan", "--height", 2},
      {"--vertices 0", "vertex count 0 is out of range", 2},
      {"--preset giant", "unknown body preset 'giant' (presets: slim, average, bulky", 2},
      {"--chest-girth 9", "chest", 2},
      {"--fingers --skeleton x.bvh", "--fingers cannot be used with --skeleton", 2},
      {"--skeleton " + tmp.file("missing.bvh"), "missing.bvh", 1},
  };
  for (const auto& c : cases) {
    INFO(c.args);
    const Run r = tactile_cmd("make-character " + c.args + out);
    INFO(r.out);
    CHECK(r.code == c.code);
    CHECK(has(r.out, c.message));
    CHECK(has(r.out, "tactile make-character"));
    CHECK(folder_empty(tmp.path));
  }
  // Output problems.
  Run r = tactile_cmd("make-character --vertices 3000 --quiet --out " + tmp.file("c.obj"));
  CHECK(r.code == 2);
  CHECK(has(r.out, "--out must be a .glb file"));
  r = tactile_cmd("make-character --vertices 3000 --quiet --out " + tmp.file("no/such/c.glb"));
  CHECK(r.code == 1);
  CHECK(has(r.out, "no/such/c.glb"));
  r = tactile_cmd("make-character --vertices 3000 --quiet");
  CHECK(r.code == 2);
  CHECK(has(r.out, "--out is required"));
  CHECK(folder_empty(tmp.path));
}

TEST_CASE("make-character writes a closed skinned character on the floor", "[generator][cli]") {
  REQUIRE(fs::exists(test::tactile_binary()));
  test::TempDir tmp;
  const std::string path = tmp.file("tall.glb");
  const Run r = tactile_cmd("make-character --preset slim --height 1.9 --belly-girth 1.2 "
                            "--vertices 3000 --quiet --out " +
                            path);
  INFO(r.out);
  REQUIRE(r.code == 0);
  CHECK(has(r.out, "3000 vertices"));
  CHECK(has(r.out, "boundary=0 nonmanifold_edges=0"));
  const Asset a = load_asset(path);
  const Character& c = a.character;
  CHECK(c.skeleton.size() == 22);
  CHECK(c.mesh.vertex_count() == 3000);
  CHECK(a.clips.empty());
  const gen::TopologyReport t = gen::analyze_topology(c.mesh);
  CHECK(t.is_closed_sphere());
  Vec3 lo, hi;
  c.mesh.bounds(lo, hi);
  CHECK(std::abs(lo.y()) < 1e-4f);
  CHECK(std::abs(hi.y() - 1.9f) < 0.01f);
  for (size_t v = 0; v < c.skin.weights.size(); ++v) {
    float sum = 0;
    for (float w : c.skin.weights[v])
      sum += w;
    REQUIRE(std::abs(sum - 1.0f) < 1e-4f);
  }
}

TEST_CASE("make-motion refuses bad input and writes a motion with its annotation",
          "[generator][cli]") {
  REQUIRE(fs::exists(test::tactile_binary()));
  test::TempDir tmp;
  const std::string ch = tmp.file("avg.glb");
  REQUIRE(tactile_cmd("make-character --vertices 3000 --quiet --out " + ch).code == 0);
  fs::create_directories(tmp.path / "out");
  const fs::path out = tmp.path / "out";
  struct Case {
    std::string args, message;
    int code;
  };
  const Case cases[] = {
      {"--character " + ch + " --motion dance --out " + (out / "m.glb").string(),
       "unknown motion 'dance' (motions: clap, hands-on-hips", 2},
      {"--character " + ch + " --motion clap --out " + (out / "m.fbx").string(),
       "--out must end in .glb or .bvh", 2},
      {"--character " + ch + " --motion clap --facing left --out " + (out / "m.glb").string(),
       "--facing takes own or standard, got 'left'", 2},
      {"--character " + tmp.file("none.glb") + " --motion clap --out " + (out / "m.glb").string(),
       "none.glb", 1},
      {"--character " + ch + " --motion clap --out " + (out / "x/m.glb").string(), "x/m.glb", 1},
      {"--character " + ch + " --motion clap --out " + (out / "m.glb").string() + " --annotation " +
           (out / "x/m.json").string(),
       "x/m.json", 1},
  };
  for (const auto& c : cases) {
    INFO(c.args);
    const Run r = tactile_cmd("make-motion --quiet " + c.args);
    INFO(r.out);
    CHECK(r.code == c.code);
    CHECK(has(r.out, c.message));
    CHECK(folder_empty(out));
  }
  if (test::have_shared_data()) {
    // A BVH has no mesh to place contacts on.
    const Run r = tactile_cmd("make-motion --quiet --character " +
                              test::data_path("motions/cmu/cmu_16_36_run.bvh") +
                              " --motion clap --out " + (out / "m.glb").string());
    CHECK(r.code == 1);
    CHECK(has(r.out, "no mesh"));
    CHECK(folder_empty(out));
  }

  const Run r = tactile_cmd("make-motion --quiet --character " + ch +
                            " --motion hands-on-hips --out " + (out / "hips.glb").string());
  INFO(r.out);
  REQUIRE(r.code == 0);
  const Asset a = load_asset((out / "hips.glb").string());
  REQUIRE(a.clips.size() == 1);
  CHECK(a.clips[0].name == "hands-on-hips");
  CHECK(a.clips[0].fps == 30.0f);
  const auto ann = gen::MotionAnnotation::from_json(
      nlohmann::json::parse(read_file_text((out / "hips.contacts.json").string())));
  CHECK(ann.motion == "hands-on-hips");
  REQUIRE(int(ann.frames.size()) == a.clips[0].frames);
  const auto check = gen::check_annotation(a.character, a.clips[0], ann);
  CHECK(check.problem.empty());
  CHECK(check.contact_frames > 0);
  CHECK(check.max_pair_distance <= 0.005f);
  CHECK(check.max_hand_depth <= 0.005f);

  const Run b = tactile_cmd("make-motion --quiet --no-annotation --character " + ch +
                            " --motion walk --out " + (out / "walk.bvh").string());
  REQUIRE(b.code == 0);
  const Asset w = load_asset((out / "walk.bvh").string());
  REQUIRE(w.clips.size() == 1);
  CHECK(w.clips[0].frames > 60);
  CHECK(!fs::exists(out / "walk.contacts.json"));
}

TEST_CASE("make-motion --facing: the male base mesh walks its own forward (+X) or +Z",
          "[generator][cli]") {
  REQUIRE(fs::exists(test::tactile_binary()));
  REQUIRE_SHARED_DATA();
  test::TempDir tmp;
  const std::string male = test::data_path("characters/male_base_mesh/male_base_mesh.glb");
  for (const char* facing : {"own", "standard"}) {
    INFO(facing);
    const std::string out = tmp.file(std::string(facing) + ".glb");
    const Run r =
        tactile_cmd("make-motion --quiet --no-annotation --facing " + std::string(facing) +
                    " --character " + male + " --motion walk --out " + out);
    INFO(r.out);
    REQUIRE(r.code == 0);
    const Asset a = load_asset(out);
    REQUIRE(a.clips.size() == 1);
    const int hips = map_humanoid(a.character.skeleton)[Canon::Hips];
    const auto p = joint_positions_all(a.character.skeleton, a.clips[0]);
    const int n = a.character.skeleton.size(), last = a.clips[0].frames - 1;
    const Vec3 d = p[size_t(last) * n + hips] - p[size_t(hips)];
    if (std::string(facing) == "own") {
      CHECK(d.x() > 1.5f);
      CHECK(std::abs(d.z()) < 0.1f);
    } else {
      CHECK(d.z() > 1.5f);
      CHECK(std::abs(d.x()) < 0.1f);
    }
  }
}

TEST_CASE("make-assets refuses unknown units and unwritable folders", "[generator][cli]") {
  REQUIRE(fs::exists(test::tactile_binary()));
  test::TempDir tmp;
  Run r = tactile_cmd("make-assets --quiet --out " + tmp.file("a") + " --only motions/dance");
  CHECK(r.code == 2);
  CHECK(has(r.out, "unknown asset unit 'motions/dance'"));
  CHECK(folder_empty(tmp.path));
  write_file_atomic(tmp.file("file"), std::string("x"));
  r = tactile_cmd("make-assets --quiet --out " + tmp.file("file") + " --only README");
  CHECK(r.code == 1);
  CHECK(has(r.out, "file"));
  r = tactile_cmd("make-assets --list");
  CHECK(r.code == 0);
  CHECK(has(r.out, "motions/clap: motions/clap.glb motions/clap.bvh motions/clap.contacts.json"));
  r = tactile_cmd("make-assets --quiet --out " + tmp.file("a") + " --only README");
  CHECK(r.code == 0);
  CHECK(read_file_bytes(tmp.file("a/README.md")) ==
        read_file_bytes(test::source_path("assets/README.md")));
}
