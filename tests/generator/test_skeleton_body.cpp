// Bodies built around given skeletons (make-character --skeleton): the three CMU BVH
// conversions of the shared data (CC_Base, Daz-friendly, 3dsMax-friendly) and a glTF skeleton
// become closed, skinned T-pose characters on the floor that keep the file's skeleton exactly
// and play its clip (and procedural motions); an unmappable skeleton is refused naming the file.
#include "engine/core/error.h"
#include "engine/core/kinematics.h"
#include "engine/generator/motions.h"
#include "engine/generator/skeleton_body.h"
#include "engine/generator/topology.h"
#include "engine/humanoid/humanoid.h"
#include "engine/io/io.h"
#include "tests/support.h"

using namespace tactile;
using namespace tactile::gen;

namespace {

Vec3 joint_at(const std::vector<Mat4>& w, int j) {
  return w[j].block<3, 1>(0, 3);
}

void check_character(const Asset& a, const Character& c) {
  const Skeleton& src = a.character.skeleton;
  // The file's skeleton, unchanged but for the rest rotations (and the root's position).
  REQUIRE(c.skeleton.names == src.names);
  REQUIRE(c.skeleton.parents == src.parents);
  for (int j = 0; j < src.size(); ++j)
    if (src.parents[j] >= 0)
      CHECK((c.skeleton.rest[j].translation - src.rest[j].translation).norm() < 1e-5f);
  CHECK(analyze_topology(c.mesh).is_closed_sphere());
  Vec3 lo, hi;
  c.mesh.bounds(lo, hi);
  CHECK(std::abs(lo.y()) < 1e-4f);
  const float h = hi.y() - lo.y();
  CHECK(h > 1.4f);
  CHECK(h < 2.1f);
  // A T-pose facing +Z: arms level along +-X.
  const HumanoidMap m = map_humanoid(c.skeleton);
  CHECK(classify_bind_pose(c.skeleton, m).kind == BindPoseKind::TPose);
  const auto rw = c.skeleton.rest_world();
  const Vec3 la = joint_at(rw, m[Canon::LeftArm]), lh = joint_at(rw, m[Canon::LeftHand]);
  const Vec3 ra = joint_at(rw, m[Canon::RightArm]), rh = joint_at(rw, m[Canon::RightHand]);
  CHECK((lh - la).normalized().x() > 0.99f);
  CHECK((rh - ra).normalized().x() < -0.99f);
  // Weights: normalised, only on mapped joints.
  const auto inv = m.inverse(c.skeleton.size());
  for (size_t v = 0; v < c.skin.weights.size(); ++v) {
    float sum = 0;
    for (int k = 0; k < Skin::kMaxInfluences; ++k) {
      sum += c.skin.weights[v][k];
      if (c.skin.weights[v][k] > 0) REQUIRE(inv[c.skin.joints[v][k]] >= 0);
    }
    REQUIRE(std::abs(sum - 1.0f) < 1e-4f);
  }
  // The clip plays on it: the hands' vertices follow the hand joints.
  if (a.clips.empty()) return;
  const Motion& clip = a.clips[0];
  for (int f : {clip.frames / 3, 2 * clip.frames / 3}) {
    std::vector<Vec3> pos;
    pose_mesh(c, clip, f, pos, nullptr);
    std::vector<Mat4> w;
    forward_kinematics(c.skeleton, clip, f, w);
    for (Canon hand : {Canon::LeftHand, Canon::RightHand}) {
      Vec3 sum = Vec3::Zero();
      int n = 0;
      for (size_t v = 0; v < pos.size(); ++v)
        if (c.skin.joints[v][0] == m[hand] && c.skin.weights[v][0] > 0.9f) sum += pos[v], ++n;
      REQUIRE(n > 10);
      const float d = (sum / float(n) - joint_at(w, m[hand])).norm();
      INFO("frame " << f << " hand " << kCanonName[ci(hand)]);
      CHECK(d < 0.12f * h);
    }
  }
}

} // namespace

TEST_CASE("bodies around the CMU BVH skeletons (CC_Base, Daz, 3dsMax)", "[generator]") {
  REQUIRE_SHARED_DATA();
  for (const char* f : {"motions/cmu/cmu_02_10_wash_self.bvh", "motions/cmu/cmu_13_14_laugh.bvh",
                        "motions/cmu/cmu_131_01_start_walk_stop.bvh"}) {
    INFO(f);
    const Asset a = load_asset(test::data_path(f));
    CharacterOptions o;
    o.vertices = 3000;
    std::vector<std::string> notes;
    const Character c =
        make_character_for_skeleton(a, body_preset("average"), o, {}, nullptr, &notes);
    REQUIRE(notes.size() == 1);
    CHECK(notes[0].find("frame 0 of clip") != std::string::npos);
    check_character(a, c);
    // Procedural motions run on these skeletons too (contacts on their own surface).
    const AuthoredMotion am = make_motion(c, "hands-on-hips");
    const AnnotationCheck ch = check_annotation(c, am.motion, am.annotation);
    CHECK(ch.problem.empty());
    CHECK(ch.contact_frames > 0);
    CHECK(ch.max_pair_distance <= 0.005f);
    CHECK(ch.max_hand_depth <= 0.005f);
  }
}

TEST_CASE("a body around a glTF skeleton keeps its proportions", "[generator]") {
  CharacterOptions o;
  o.vertices = 3000;
  Asset a;
  a.character = make_character(body_preset("average"), o);
  const Character c = make_character_for_skeleton(a, body_preset("bulky"), o);
  check_character(a, c);
  // Around the average skeleton the height comes out as the average's (1.75 m).
  Vec3 lo, hi;
  c.mesh.bounds(lo, hi);
  CHECK(std::abs(hi.y() - lo.y() - 1.75f) < 0.05f);
}

TEST_CASE("an unmappable skeleton is refused naming the file", "[generator]") {
  Asset a;
  a.character.source_path = "stick.bvh";
  Skeleton& s = a.character.skeleton;
  s.names = {"root", "a", "b"};
  s.parents = {-1, 0, 1};
  s.rest.resize(3);
  s.rest[1].translation = Vec3(0, 0.5f, 0);
  s.rest[2].translation = Vec3(0, 0.5f, 0);
  CharacterOptions o;
  o.vertices = 3000;
  try {
    make_character_for_skeleton(a, body_preset("average"), o);
    FAIL("accepted");
  } catch (const Error& e) {
    CHECK(std::string(e.what()).rfind("stick.bvh: cannot build a body around this skeleton", 0) ==
          0);
  }
}
