// BVH import on the shared CMU clips (three different conversions, 62 files): every file loads
// upright, on the ground, at a human height, with the conventions the data notes describe.
#include "engine/core/kinematics.h"
#include "engine/io/io.h"
#include "tests/support.h"

#include <algorithm>
#include <filesystem>

using namespace tactile;
using tactile::test::data_path;

namespace {

std::vector<std::string> shared_bvh() {
  std::vector<std::string> files;
  for (const char* dir : {"motions/cmu", "motions/cmu-train"}) {
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(data_path(dir), ec))
      if (e.path().extension() == ".bvh") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

bool has_warning(const Asset& a, const std::string& part) {
  for (const auto& w : a.warnings)
    if (w.find(part) != std::string::npos) return true;
  return false;
}

struct Frame {
  float lowest = 0;  ///< lowest non-root joint
  float highest = 0; ///< highest non-root joint
};

Frame frame_extent(const Skeleton& s, const std::vector<Vec3>& p, int frame) {
  Frame r{1e9f, -1e9f};
  for (int j = 0; j < s.size(); ++j) {
    if (s.parents[j] < 0) continue;
    float y = p[size_t(frame) * s.size() + j].y();
    r.lowest = std::min(r.lowest, y);
    r.highest = std::max(r.highest, y);
  }
  return r;
}

Vec3 joint_at(const Asset& a, const std::vector<Vec3>& p, int frame, const std::string& name) {
  int j = a.character.skeleton.find(name);
  REQUIRE(j >= 0);
  return p[size_t(frame) * a.character.skeleton.size() + j];
}

float horizontal_travel(const Asset& a, const std::vector<Vec3>& p, const std::string& joint) {
  Vec3 d = joint_at(a, p, a.clips[0].frames - 1, joint) - joint_at(a, p, 0, joint);
  return std::hypot(d.x(), d.z());
}

} // namespace

TEST_CASE("BVH: every shared clip loads upright, on the floor, at a human height", "[io]") {
  REQUIRE_SHARED_DATA();
  const auto files = shared_bvh();
  REQUIRE(files.size() >= 5);
  for (const auto& f : files) {
    INFO(f);
    Asset a = load_bvh(f);
    const Skeleton& s = a.character.skeleton;
    REQUIRE(a.clips.size() == 1);
    const Motion& m = a.clips[0];
    CHECK_FALSE(a.character.has_mesh());
    CHECK(m.name == std::filesystem::path(f).stem().string());
    CHECK(m.frames > 100);
    CHECK((m.fps == 60.0f || m.fps == 120.0f));
    CHECK(a.character.height() > 1.4f);
    CHECK(a.character.height() < 2.0f);
    CHECK(has_warning(a, "BVH units: "));
    CHECK(has_warning(a, "BVH root position: "));
    // Over the clip the feet touch the floor (y = 0) and nothing goes far below it; the tallest
    // pose is a standing adult (1.4-2.3 m with raised arms).
    auto p = joint_positions_all(s, m);
    float floor = 1e9f, tallest = 0;
    for (int fr = 0; fr < m.frames; ++fr) {
      Frame e = frame_extent(s, p, fr);
      floor = std::min(floor, e.lowest);
      tallest = std::max(tallest, e.highest - e.lowest);
    }
    CHECK(floor > -0.05f);
    CHECK(floor < 0.2f);
    CHECK(tallest > 1.4f);
    CHECK(tallest < 2.3f);
  }
}

TEST_CASE("BVH: the five evaluation clips stand on the ground on frame 0", "[io]") {
  REQUIRE_SHARED_DATA();
  struct Clip {
    const char* file;
    int frames;
    float fps;
    const char* root; // the pelvis joint
    const char* head; // a head joint
    const char* unit; // expected unit message
    bool tpose;       // T-pose first frame
    bool lifted;      // zero root OFFSET: the rest pose is lifted onto the clip's floor
  } clips[] = {
      {"cmu_02_10_wash_self", 1323, 60, "CC_Base_Hip", "CC_Base_Head", "centimetres", false, false},
      {"cmu_02_01_walk", 171, 60, "CC_Base_Hip", "CC_Base_Head", "centimetres", false, false},
      {"cmu_13_14_laugh", 2425, 120, "hip", "head", "centimetres", true, true},
      {"cmu_16_36_run", 190, 120, "hip", "head", "centimetres", true, true},
      {"cmu_131_01_start_walk_stop", 994, 120, "Hips", "Head", "CMU units", false, true},
  };
  for (const Clip& c : clips) {
    INFO(c.file);
    Asset a = load_bvh(data_path(std::string("motions/cmu/") + c.file + ".bvh"));
    const Motion& m = a.clips[0];
    CHECK(m.frames == c.frames);
    CHECK(m.fps == c.fps);
    CHECK(has_warning(a, std::string(c.unit) + " assumed"));
    CHECK(has_warning(a, "frame 0 looks like a T-pose") == c.tpose);
    CHECK(has_warning(a, "BVH rest pose: the root OFFSET is zero") == c.lifted);
    if (c.lifted) {
      // The rest pose stands on the floor as frame 0 does (it was a leg length below it).
      const std::vector<Mat4> rest = a.character.skeleton.rest_world();
      float lowest = 1e9f;
      for (int j = 0; j < a.character.skeleton.size(); ++j)
        if (a.character.skeleton.parents[j] >= 0) lowest = std::min(lowest, rest[size_t(j)](1, 3));
      CHECK(lowest > -0.05f);
      CHECK(lowest < 0.15f);
    }
    auto p = joint_positions_all(a.character.skeleton, m);
    Frame e = frame_extent(a.character.skeleton, p, 0);
    CHECK(e.lowest > -0.05f);
    CHECK(e.lowest < 0.15f);
    CHECK(e.highest - e.lowest > 1.4f);
    CHECK(e.highest - e.lowest < 2.0f);
    // Upright, +Y up: the pelvis at hip height, the head well above it.
    Vec3 hip = joint_at(a, p, 0, c.root), head = joint_at(a, p, 0, c.head);
    CHECK(hip.y() > 0.8f);
    CHECK(hip.y() < 1.2f);
    CHECK(head.y() - hip.y() > 0.35f);
    CHECK(std::hypot(head.x() - hip.x(), head.z() - hip.z()) < 0.25f);
  }
}

TEST_CASE("BVH: CC_Base root conventions (OFFSET + channels, RL_BoneRoot)", "[io]") {
  REQUIRE_SHARED_DATA();
  // wash_self: OFFSET (0, 105.2, 0) cm plus small channels; absolute channels would sink 1 m.
  Asset wash = load_bvh(data_path("motions/cmu/cmu_02_10_wash_self.bvh"));
  CHECK(has_warning(wash, "OFFSET + channels assumed"));
  // Feet planted the whole clip: the lowest joint never leaves 5-15 cm (CC_Base toe joints sit
  // inside the foot).
  auto p = joint_positions_all(wash.character.skeleton, wash.clips[0]);
  for (int fr = 0; fr < wash.clips[0].frames; fr += 10) {
    INFO("frame " << fr);
    Frame e = frame_extent(wash.character.skeleton, p, fr);
    CHECK(e.lowest > 0.05f);
    CHECK(e.lowest < 0.15f);
  }
  // walk: RL_BoneRoot (OFFSET 0) rotates the Z-offset CC_Base_Hip upright.
  Asset walk = load_bvh(data_path("motions/cmu/cmu_02_01_walk.bvh"));
  CHECK(walk.character.skeleton.names[0] == "RL_BoneRoot");
  CHECK(walk.character.skeleton.names[1] == "CC_Base_Hip");
  CHECK(has_warning(walk, "root OFFSET is zero"));
}

TEST_CASE("BVH: the locomotion clips travel as far as the data notes say", "[io]") {
  REQUIRE_SHARED_DATA();
  Asset walk = load_bvh(data_path("motions/cmu/cmu_02_01_walk.bvh"));
  auto pw = joint_positions_all(walk.character.skeleton, walk.clips[0]);
  CHECK(horizontal_travel(walk, pw, "CC_Base_Hip") == Approx(3.8).margin(0.1));
  Asset run = load_bvh(data_path("motions/cmu/cmu_16_36_run.bvh"));
  auto pr = joint_positions_all(run.character.skeleton, run.clips[0]);
  CHECK(horizontal_travel(run, pr, "hip") == Approx(4.1).margin(0.1));
  // The hips stay at hip height while travelling.
  for (int fr = 0; fr < walk.clips[0].frames; fr += 10)
    CHECK(joint_at(walk, pw, fr, "CC_Base_Hip").y() == Approx(1.0).margin(0.15));
}

TEST_CASE("BVH: End Sites of the cgspeed files become _End leaf joints", "[io]") {
  REQUIRE_SHARED_DATA();
  Asset a = load_bvh(data_path("motions/cmu/cmu_16_36_run.bvh"));
  const Skeleton& s = a.character.skeleton;
  CHECK(s.size() == 43 + 14); // 43 joints, 14 End Sites with non-zero offsets
  int head_end = s.find("head_End");
  CHECK(head_end < 0); // head has joint children (eyes), no End Site
  int lfoot_end = s.find("lFoot_End");
  REQUIRE(lfoot_end >= 0);
  CHECK(s.parents[lfoot_end] == s.find("lFoot"));
  CHECK(s.children(lfoot_end).empty());
  // CC_Base End Sites all have zero offsets: dropped, 101 joints stay 101.
  Asset w = load_bvh(data_path("motions/cmu/cmu_02_01_walk.bvh"));
  CHECK(w.character.skeleton.size() == 101);
  // The 3dsMax-friendly file (CRLF line endings): 31 joints + 7 End Sites.
  Asset c = load_bvh(data_path("motions/cmu/cmu_131_01_start_walk_stop.bvh"));
  CHECK(c.character.skeleton.size() == 31 + 7);
  CHECK(c.character.skeleton.find("Head_End") >= 0);
}
