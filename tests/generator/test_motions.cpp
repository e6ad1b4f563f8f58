// Procedural motions: contacts placed on the authored character's own surface (pairs within
// 5 mm, no hand deeper than 5 mm into the body at any frame, checked by LBS), foot plants that
// do not slide, a jump that leaves the ground, determinism, unknown names refused.
#include "engine/core/error.h"
#include "engine/core/kinematics.h"
#include "engine/generator/character.h"
#include "engine/generator/motions.h"
#include "engine/generator/rig.h"
#include "engine/humanoid/humanoid.h"
#include "engine/io/io.h"
#include "tests/motion_support.h"
#include "tests/support.h"

#include <map>
#include <set>

using namespace tactile;
using namespace tactile::gen;
using tactile::test::max_distance;

namespace {

const Character& source(const std::string& preset = "average") {
  static std::map<std::string, Character> cache;
  auto it = cache.find(preset);
  if (it != cache.end()) return it->second;
  CharacterOptions o;
  o.vertices = 4000;
  return cache.emplace(preset, make_character(body_preset(preset), o)).first->second;
}

const AuthoredMotion& authored(const std::string& name, const std::string& preset = "average") {
  static std::map<std::string, AuthoredMotion> cache;
  const std::string key = preset + "/" + name;
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  return cache.emplace(key, make_motion(source(preset), name)).first->second;
}

bool is_contact_motion(const std::string& n) {
  return n != "walk" && n != "jump";
}

} // namespace

TEST_CASE("contact motions touch on the authored character, hands never sink in", "[generator]") {
  for (const auto& name : motion_names()) {
    INFO(name);
    const AuthoredMotion& am = authored(name);
    const Character& c = source();
    am.motion.validate(c.skeleton);
    CHECK(am.motion.fps == 30.0f);
    CHECK(am.motion.duration() > 2.5f);
    REQUIRE(int(am.annotation.frames.size()) == am.motion.frames);
    AnnotationCheck ch = check_annotation(c, am.motion, am.annotation);
    INFO(ch.problem);
    CHECK(ch.problem.empty());
    CHECK(ch.max_hand_depth <= 0.005f);
    if (is_contact_motion(name)) {
      CHECK(ch.contact_frames >= 4);
      CHECK(ch.pairs >= ch.contact_frames);
      CHECK(ch.max_pair_distance <= 0.005f);
      // Annotated distances are the real ones on this character.
      for (const auto& fr : am.annotation.frames)
        for (const auto& e : fr.contacts) {
          CHECK((e.hand == "LeftHand" || e.hand == "RightHand"));
          for (const auto& p : e.pairs)
            CHECK(p.distance <= 0.005f);
        }
    } else {
      CHECK(ch.contact_frames == 0);
    }
  }
}

TEST_CASE("each contact motion touches the body parts its name says", "[generator]") {
  auto parts = [](const std::string& name) {
    std::set<std::string> s;
    for (const auto& fr : authored(name).annotation.frames)
      for (const auto& e : fr.contacts)
        s.insert(e.hand + "-" + e.other);
    return s;
  };
  CHECK(parts("clap").count("LeftHand-RightHand"));
  auto hips = parts("hands-on-hips");
  bool left = false, right = false;
  for (const auto& p : hips) {
    left |= p.rfind("LeftHand-", 0) == 0 &&
            (p.find("Hips") != std::string::npos || p.find("Spine") != std::string::npos);
    right |= p.rfind("RightHand-", 0) == 0 &&
             (p.find("Hips") != std::string::npos || p.find("Spine") != std::string::npos);
  }
  CHECK(left);
  CHECK(right);
  CHECK(parts("hand-on-head").count("RightHand-Head"));
  auto knees = parts("hands-on-knees");
  CHECK((knees.count("LeftHand-LeftUpLeg") + knees.count("LeftHand-LeftLeg")) > 0);
  CHECK((knees.count("RightHand-RightUpLeg") + knees.count("RightHand-RightLeg")) > 0);
  auto crossed = parts("arms-crossed");
  CHECK(crossed.count("LeftHand-RightArm"));
  CHECK(crossed.count("RightHand-LeftArm"));
  auto chest = parts("hand-on-chest");
  CHECK((chest.count("RightHand-Spine2") + chest.count("RightHand-Spine1")) > 0);
  // The long clip chains several different contacts.
  CHECK(parts("long").size() >= 4);
}

TEST_CASE("walk travels with planted feet that do not slide", "[generator]") {
  const Character& c = source();
  const AuthoredMotion& am = authored("walk");
  auto world = forward_kinematics_all(c.skeleton, am.motion);
  const int nj = c.skeleton.size();
  auto pos = [&](int f, Canon j) { return Vec3(world[size_t(f) * nj + ci(j)].block<3, 1>(0, 3)); };
  const Vec3 start = pos(0, Canon::Hips), end = pos(am.motion.frames - 1, Canon::Hips);
  CHECK(end.z() - start.z() > 1.5f);
  CHECK(std::abs(end.x() - start.x()) < 0.05f);
  // Toe flag: the toe joint stays put; heel flag: the heel vertex stays put, on the ground.
  int heel[2] = {-1, -1};
  for (int v = 0; v < c.mesh.vertex_count(); ++v) {
    const Vec3& p = c.mesh.positions[v];
    int s = p.x() > 0 ? 0 : 1;
    if (c.skin.joints[v][0] != ci(s == 0 ? Canon::LeftFoot : Canon::RightFoot) || p.y() > 0.004f)
      continue;
    if (heel[s] < 0 || p.z() < c.mesh.positions[heel[s]].z()) heel[s] = v;
  }
  REQUIRE(heel[0] >= 0);
  REQUIRE(heel[1] >= 0);
  std::vector<Vec3> prev, cur;
  float slide = 0, height = 0;
  int toe_frames = 0, heel_frames = 0, swing_frames = 0;
  for (int f = 0; f < am.motion.frames; ++f) {
    pose_mesh(c, am.motion, f, cur, nullptr);
    const auto& ft = am.annotation.frames[f].feet;
    const bool toe[2] = {ft.left_toe, ft.right_toe}, hl[2] = {ft.left_heel, ft.right_heel};
    for (int s = 0; s < 2; ++s) {
      swing_frames += !toe[s] && !hl[s];
      const Canon tj = s == 0 ? Canon::LeftToeBase : Canon::RightToeBase;
      if (f > 0) {
        const auto& pf = am.annotation.frames[f - 1].feet;
        const bool ptoe = s == 0 ? pf.left_toe : pf.right_toe;
        const bool pheel = s == 0 ? pf.left_heel : pf.right_heel;
        if (toe[s] && ptoe) {
          slide = std::max(slide, (pos(f, tj) - pos(f - 1, tj)).norm());
          ++toe_frames;
        }
        if (hl[s] && pheel) {
          slide = std::max(slide, (cur[heel[s]] - prev[heel[s]]).norm());
          height = std::max(height, std::abs(cur[heel[s]].y()));
          ++heel_frames;
        }
      }
    }
    prev = cur;
  }
  CHECK(toe_frames > 40);
  CHECK(heel_frames > 40);
  CHECK(swing_frames > 30);
  CHECK(slide <= 0.002f);
  CHECK(height <= 0.01f);
}

TEST_CASE("standing contact motions keep both feet where they stand", "[generator]") {
  // The keys plant the ankles; the frames between them interpolate the joint rotations and the
  // hips offset, which sank the feet of the hands-on-knees bend 3 cm into the floor before
  // every frame was re-solved onto the planted ankle.
  for (const char* preset : {"average", "bulky"})
    for (const std::string& name : motion_names()) {
      if (!is_contact_motion(name)) continue;
      const Character& c = source(preset);
      const AuthoredMotion& am = authored(name, preset);
      auto world = forward_kinematics_all(c.skeleton, am.motion);
      const int nj = c.skeleton.size();
      float worst = 0;
      for (Canon j : {Canon::LeftFoot, Canon::RightFoot, Canon::LeftToeBase, Canon::RightToeBase}) {
        const Vec3 at0 = world[size_t(ci(j))].block<3, 1>(0, 3);
        for (int f = 1; f < am.motion.frames; ++f)
          worst =
              std::max(worst, (Vec3(world[size_t(f) * nj + ci(j)].block<3, 1>(0, 3)) - at0).norm());
      }
      INFO(preset << " " << name << ": a foot joint moved up to " << worst << " m");
      CHECK(worst < 5e-4f);
    }
}

TEST_CASE("jump leaves the ground and lands", "[generator]") {
  const Character& c = source();
  const AuthoredMotion& am = authored("jump");
  float highest_low = 0;
  int airborne = 0;
  std::vector<Vec3> p;
  for (int f = 0; f < am.motion.frames; ++f) {
    pose_mesh(c, am.motion, f, p, nullptr);
    float low = 1e9f;
    for (const auto& x : p)
      low = std::min(low, x.y());
    highest_low = std::max(highest_low, low);
    const auto& ft = am.annotation.frames[f].feet;
    airborne += !ft.left_toe && !ft.left_heel && !ft.right_toe && !ft.right_heel;
    if (f == 0 || f == am.motion.frames - 1) CHECK(std::abs(low) < 0.01f);
  }
  CHECK(highest_low > 0.08f); // the lowest vertex is well above the floor at the apex
  CHECK(airborne >= 6);
}

TEST_CASE("motions work on other body shapes too", "[generator]") {
  for (const char* preset : {"bulky", "child"})
    for (const char* name : {"clap", "hands-on-hips", "arms-crossed"}) {
      INFO(preset << " " << name);
      const AuthoredMotion& am = authored(name, preset);
      AnnotationCheck ch = check_annotation(source(preset), am.motion, am.annotation);
      CHECK(ch.problem.empty());
      CHECK(ch.contact_frames > 0);
      CHECK(ch.max_pair_distance <= 0.005f);
      CHECK(ch.max_hand_depth <= 0.005f);
    }
}

TEST_CASE("motions are deterministic", "[generator]") {
  AuthoredMotion a = make_motion(source(), "hands-on-hips");
  const AuthoredMotion& b = authored("hands-on-hips");
  REQUIRE(a.motion.frames == b.motion.frames);
  bool same = true;
  for (size_t i = 0; i < a.motion.rotations.size(); ++i) {
    same &= a.motion.rotations[i].coeffs() == b.motion.rotations[i].coeffs();
    same &= a.motion.translations[i] == b.motion.translations[i];
  }
  CHECK(same);
  CHECK(a.annotation.to_json().dump() == b.annotation.to_json().dump());
}

TEST_CASE("annotation JSON round-trips and rejects garbage", "[generator]") {
  const AuthoredMotion& am = authored("clap");
  auto j = am.annotation.to_json();
  MotionAnnotation back = MotionAnnotation::from_json(j, "clap.json");
  CHECK(back.to_json().dump() == j.dump());
  CHECK(back.contact_frames() == am.annotation.contact_frames());
  nlohmann::json bad = j;
  bad["frames"] = 3;
  CHECK_THROWS_WITH(MotionAnnotation::from_json(bad, "x.json"), Catch::Contains("x.json"));
  CHECK_THROWS_AS(MotionAnnotation::from_json(nlohmann::json::object(), "y.json"), Error);
  // A mismatched character is reported by the checker, not crashed on.
  MotionAnnotation wrong = am.annotation;
  wrong.vertices += 1;
  CHECK_FALSE(check_annotation(source(), am.motion, wrong).problem.empty());
}

TEST_CASE("unknown motions are refused with the list of motions", "[generator]") {
  CHECK_THROWS_WITH(make_motion(source(), "moonwalk"),
                    Catch::Contains("unknown motion 'moonwalk'") && Catch::Contains("clap"));
}

TEST_CASE("hands-on-hips from slim copied onto bulky sinks into the hips", "[generator]") {
  // The premise: the contact motion of a slim body penetrates a bulky one when its
  // joint rotations are copied unchanged (bulky keeps its own bone offsets; the root height
  // scales with the hips).
  const Character& slim = source("slim");
  const Character& bulky = source("bulky");
  const AuthoredMotion& am = authored("hands-on-hips", "slim");
  Motion copy = am.motion;
  const float k = bulky.skeleton.rest[0].translation.y() / slim.skeleton.rest[0].translation.y();
  for (int f = 0; f < copy.frames; ++f)
    for (int j = 0; j < copy.joints; ++j)
      copy.translation(f, j) =
          j == 0 ? Vec3(copy.translation(f, 0) * k) : bulky.skeleton.rest[j].translation;
  MotionAnnotation none;
  none.vertices = bulky.mesh.vertex_count();
  none.frames.resize(copy.frames);
  const AnnotationCheck on_slim = check_annotation(slim, am.motion, am.annotation);
  const AnnotationCheck on_bulky = check_annotation(bulky, copy, none, 0.08f);
  CHECK(on_slim.max_hand_depth <= 0.005f);
  CHECK(on_bulky.max_hand_depth > 0.01f);
}

// ---------------------------------------------------------------- rigs unlike the generator's

namespace {

// World rotation of a matrix whose columns may carry scale.
Quat world_rotation(const Mat4& m) {
  Mat3 r = m.block<3, 3>(0, 0);
  for (int i = 0; i < 3; ++i)
    r.col(i).normalize();
  return Quat(r).normalized();
}

// The character re-bound in another pose: `pose` edits world rotations of joints (parents
// first), the skinned mesh becomes the bind mesh, the inverse binds follow.
Character rebound(const Character& c, const std::vector<std::pair<Canon, Quat>>& turns) {
  Character r = c;
  Skeleton& s = r.skeleton;
  std::vector<Transform> local = s.rest;
  std::vector<Mat4> world;
  forward_kinematics(s, local, world);
  for (const auto& [joint, q] : turns) {
    const int j = ci(joint), p = s.parents[j];
    const Quat pr = p >= 0 ? world_rotation(world[p]) : Quat::Identity();
    local[j].rotation = (pr.conjugate() * q * world_rotation(world[j])).normalized();
    forward_kinematics(s, local, world);
  }
  for (int v = 0; v < r.mesh.vertex_count(); ++v)
    r.mesh.positions[v] = skin_vertex(c, v, world);
  s.rest = local;
  for (int j = 0; j < s.size(); ++j)
    r.skin.inverse_bind[j] = world[j].inverse();
  r.mesh.compute_normals();
  return r;
}

// World positions of every joint of a motion, turned by `turn` about the point `about`.
std::vector<Vec3> joints_turned(const Skeleton& s, const Motion& m, const Quat& turn,
                                const Vec3& about) {
  auto p = joint_positions_all(s, m);
  for (Vec3& x : p)
    x = turn * (x - about) + about;
  return p;
}

Quat quarter_turn() {
  return Quat(Eigen::AngleAxisf(float(M_PI) / 2, Vec3::UnitY()));
}

// Upper arms 40 degrees down (an A-pose), then the whole figure turned to face +X.
Character a_posed_facing_x(const Character& t) {
  return rebound(t, {{Canon::LeftArm, Quat(Eigen::AngleAxisf(-0.7f, Vec3::UnitZ()))},
                     {Canon::RightArm, Quat(Eigen::AngleAxisf(0.7f, Vec3::UnitZ()))},
                     {Canon::Hips, quarter_turn()}});
}

} // namespace

TEST_CASE("an A-pose character facing +X is authored as the T-pose one, facing its forward",
          "[generator]") {
  const Character& t = source();
  const Quat turn = quarter_turn();
  const Character a = a_posed_facing_x(t);
  REQUIRE(classify_bind_pose(a.skeleton, map_humanoid(a.skeleton)).kind == BindPoseKind::APose);
  const Vec3 hips = a.skeleton.rest_world()[ci(Canon::Hips)].block<3, 1>(0, 3);
  for (const char* name : {"hands-on-hips", "clap", "walk"}) {
    INFO(name);
    const AuthoredMotion& ref = authored(name);
    const AuthoredMotion am = make_motion(a, name);
    REQUIRE(am.motion.frames == ref.motion.frames);
    // The same motion in the world, turned with the character (to float rounding).
    CHECK(max_distance(joint_positions_all(a.skeleton, am.motion),
                       joints_turned(t.skeleton, ref.motion, turn, hips)) < 1e-3f);
    const AnnotationCheck ch = check_annotation(a, am.motion, am.annotation);
    CHECK(ch.problem.empty());
    CHECK(ch.contact_frames == check_annotation(t, ref.motion, ref.annotation).contact_frames);
    CHECK(ch.max_pair_distance <= 0.005f);
    CHECK(ch.max_hand_depth <= 0.005f);
    // Facing::Standard keeps the aligned frame: the T-pose character's motion, facing +Z.
    const AuthoredMotion st = make_motion(a, name, {}, Facing::Standard);
    CHECK(max_distance(joint_positions_all(a.skeleton, st.motion),
                       joint_positions_all(t.skeleton, ref.motion)) < 1e-3f);
  }
  // The walk goes the way the character faces: +X.
  const AuthoredMotion walk = make_motion(a, "walk");
  auto w = joint_positions_all(a.skeleton, walk.motion);
  const int nj = a.skeleton.size();
  const Vec3 d = w[size_t(walk.motion.frames - 1) * nj + ci(Canon::Hips)] - w[ci(Canon::Hips)];
  CHECK(d.x() > 1.5f);
  CHECK(std::abs(d.z()) < 0.05f);
}

TEST_CASE("a character standing off the origin is authored as at the origin, moved with it",
          "[generator]") {
  // Sideways too: the hips' and the clap's targets were once looked for on the plane x = 0.
  const Character& t = source();
  const Vec3 offset(1.5f, 0.0f, -2.0f);
  Character c = t;
  for (int j = 0; j < c.skeleton.size(); ++j)
    if (c.skeleton.parents[j] < 0) c.skeleton.rest[j].translation += offset;
  for (Vec3& p : c.mesh.positions)
    p += offset;
  const Mat4 back = Transform{-offset, Quat::Identity(), Vec3::Ones()}.matrix();
  for (Mat4& m : c.skin.inverse_bind)
    m = m * back;
  for (const std::string& name : motion_names()) {
    INFO(name);
    const AuthoredMotion& ref = authored(name);
    const AuthoredMotion am = make_motion(c, name);
    REQUIRE(am.motion.frames == ref.motion.frames);
    auto moved = joint_positions_all(t.skeleton, ref.motion);
    for (Vec3& x : moved)
      x += offset;
    CHECK(max_distance(joint_positions_all(c.skeleton, am.motion), moved) < 1e-3f);
    const AnnotationCheck ch = check_annotation(c, am.motion, am.annotation);
    CHECK(ch.problem.empty());
    CHECK(ch.contact_frames == check_annotation(t, ref.motion, ref.annotation).contact_frames);
  }
}

TEST_CASE("fists weighted to finger bones and feet under the root (an IK rig) are authored",
          "[generator]") {
  const Character& t = source();
  Character c = t;
  Skeleton& s = c.skeleton;
  // A fist joint under each hand owns all of the hand's skin (as a mitten or fist mesh does).
  for (Canon hand : {Canon::LeftHand, Canon::RightHand}) {
    const int h = ci(hand);
    s.names.push_back(std::string(kCanonName[h]) + "Fist");
    s.parents.push_back(h);
    Transform tr;
    tr.translation = Vec3(hand == Canon::LeftHand ? 0.03f : -0.03f, 0, 0);
    s.rest.push_back(tr);
    c.skin.inverse_bind.push_back(Mat4::Identity());
    const int fist = s.size() - 1;
    for (auto& js : c.skin.joints)
      for (auto& j : js)
        if (j == h) j = fist;
  }
  // The feet hang from the hips instead of the shins, where an IK rig's controls sit.
  auto rw = s.rest_world();
  for (Canon foot : {Canon::LeftFoot, Canon::RightFoot}) {
    const int f = ci(foot);
    s.parents[f] = ci(Canon::Hips);
    s.rest[f] = Transform::from_matrix(rw[ci(Canon::Hips)].inverse() * rw[f]);
  }
  rw = s.rest_world();
  for (int j = 0; j < s.size(); ++j)
    c.skin.inverse_bind[j] = rw[j].inverse();
  REQUIRE_NOTHROW(s.validate());
  for (const char* name : {"clap", "hands-on-hips", "walk", "hands-on-knees"}) {
    INFO(name);
    const AuthoredMotion& ref = authored(name);
    const AuthoredMotion am = make_motion(c, name);
    REQUIRE(am.motion.frames == ref.motion.frames);
    // The canonical joints move exactly as on the plain rig: the feet follow the shins.
    auto a = joint_positions_all(s, am.motion), b = joint_positions_all(t.skeleton, ref.motion);
    float d = 0;
    for (int f = 0; f < am.motion.frames; ++f)
      for (int k = 0; k < kCanonCount; ++k)
        d = std::max(d,
                     (a[size_t(f) * s.size() + k] - b[size_t(f) * t.skeleton.size() + k]).norm());
    CHECK(d < 1e-3f);
    const AnnotationCheck ch = check_annotation(c, am.motion, am.annotation);
    CHECK(ch.problem.empty());
    CHECK(ch.max_hand_depth <= 0.005f);
    if (is_contact_motion(name)) {
      CHECK(ch.contact_frames >= 4);
      CHECK(ch.max_pair_distance <= 0.005f);
    }
  }
}

TEST_CASE("an exporter's root (Z-up, centimetres) over an IK rig in an A-pose facing +X",
          "[generator]") {
  // The A-pose turned rebind of `average` under a root node as Blender's exporter writes one: it
  // turns Z-up centimetres into Y-up metres (rotation -90 degrees about X, scale 0.01), so the
  // joints' local transforms below it are Z-up centimetres; the feet hang from that root
  // instead of the shins. The world pose and mesh are the rebind's. Every trait at once: the
  // hips' offset and the facing undo go through a rotated, scaled parent, the detached feet too.
  const Character& t = source();
  const Quat turn = quarter_turn();
  const Character a = a_posed_facing_x(t);
  Character c = a;
  Skeleton& s = c.skeleton;
  const Skeleton& o = a.skeleton;
  Transform root;
  root.rotation = Quat(Eigen::AngleAxisf(-float(M_PI) / 2, Vec3::UnitX()));
  root.scale = Vec3::Constant(0.01f);
  const Mat4 rw = root.matrix();
  const auto ow = o.rest_world();
  s.names.insert(s.names.begin(), "Armature");
  s.parents.assign(1, -1);
  for (int j = 0; j < o.size(); ++j)
    s.parents.push_back(o.parents[j] + 1); // -1 (the hips) becomes the root
  for (Canon foot : {Canon::LeftFoot, Canon::RightFoot})
    s.parents[ci(foot) + 1] = 0;
  s.rest.assign(1, root);
  for (int j = 0; j < o.size(); ++j) {
    const int p = s.parents[j + 1];
    const Mat4 parent = p == 0 ? rw : ow[p - 1];
    s.rest.push_back(Transform::from_matrix(parent.inverse() * ow[j]));
  }
  for (auto& js : c.skin.joints)
    for (auto& j : js)
      ++j;
  c.skin.inverse_bind.insert(c.skin.inverse_bind.begin(), rw.inverse());
  REQUIRE_NOTHROW(s.validate());
  REQUIRE(max_distance(
              [&] {
                auto w = s.rest_world();
                std::vector<Vec3> p;
                for (int j = 1; j < s.size(); ++j)
                  p.push_back(w[j].block<3, 1>(0, 3));
                return p;
              }(),
              [&] {
                std::vector<Vec3> p;
                for (const auto& m : ow)
                  p.push_back(m.block<3, 1>(0, 3));
                return p;
              }()) < 1e-5f);
  const Vec3 hips = ow[ci(Canon::Hips)].block<3, 1>(0, 3);
  for (const char* name : {"hands-on-hips", "walk", "hands-on-knees"}) {
    INFO(name);
    const AuthoredMotion& ref = authored(name);
    const AuthoredMotion am = make_motion(c, name);
    REQUIRE(am.motion.frames == ref.motion.frames);
    const auto got = joint_positions_all(s, am.motion);
    const auto want = joints_turned(t.skeleton, ref.motion, turn, hips);
    float d = 0;
    for (int f = 0; f < am.motion.frames; ++f)
      for (int k = 0; k < kCanonCount; ++k)
        d = std::max(
            d,
            (got[size_t(f) * s.size() + k + 1] - want[size_t(f) * t.skeleton.size() + k]).norm());
    CHECK(d < 1e-3f);
    const AnnotationCheck ch = check_annotation(c, am.motion, am.annotation);
    CHECK(ch.problem.empty());
    CHECK(ch.max_hand_depth <= 0.005f);
  }
}

TEST_CASE("motions on the shared characters: A-pose, IK feet, fists, wrist bones", "[generator]") {
  REQUIRE_SHARED_DATA();
  struct Case {
    const char* file;
    const char* motion;
  };
  // Each exercises one rig trait: the male base mesh is an A-pose facing +X; the Barbarian has
  // a wrist bone between forearm and hand; the Monk's fists are weighted to finger bones and its
  // feet hang from the root; the mannequin's arms are short for a clap 27 cm out and for its
  // knees at a 75 degree bend; its hand-on-head swept the hand 30 mm (as deep as the check
  // looks) into the body on the way to the head, between two clear poses.
  const Case cases[] = {
      {"characters/male_base_mesh/male_base_mesh.glb", "hands-on-hips"},
      {"characters/male_base_mesh/male_base_mesh.glb", "walk"},
      {"characters/kaykit_adventurers/Barbarian.glb", "hands-on-hips"},
      {"characters/quaternius_rpg_monk/Monk.gltf", "hand-on-chest"},
      {"characters/quaternius_rpg_monk/Monk.gltf", "walk"},
      {"characters/gdquest_mannequiny/mannequiny-0.3.0.glb", "clap"},
      {"characters/gdquest_mannequiny/mannequiny-0.3.0.glb", "hands-on-knees"},
      {"characters/gdquest_mannequiny/mannequiny-0.3.0.glb", "hand-on-head"},
      {"characters/cesium_man/CesiumMan.glb", "hand-on-head"},
  };
  for (const Case& k : cases) {
    INFO(k.file << " " << k.motion);
    const Asset asset = load_asset(test::data_path(k.file));
    const Character& c = asset.character;
    const float scale = c.height() / 1.75f;
    const AuthoredMotion am = make_motion(c, k.motion);
    const AnnotationCheck ch = check_annotation(c, am.motion, am.annotation);
    INFO(ch.problem);
    CHECK(ch.problem.empty());
    if (is_contact_motion(k.motion)) {
      CHECK(ch.contact_frames >= 4);
      CHECK(ch.max_pair_distance <= 0.005f * scale);
      CHECK(ch.max_hand_depth <= 0.005f * scale);
      continue;
    }
    // A walk travels the way the character faces (left x up), its feet leaving the ground.
    const HumanoidMap map = map_humanoid(c.skeleton);
    const auto rest = c.skeleton.rest_world();
    Vec3 left = rest[map[Canon::LeftUpLeg]].block<3, 1>(0, 3) -
                rest[map[Canon::RightUpLeg]].block<3, 1>(0, 3);
    left.y() = 0;
    const Vec3 forward = left.normalized().cross(Vec3::UnitY());
    auto w = joint_positions_all(c.skeleton, am.motion);
    const int nj = c.skeleton.size(), last = am.motion.frames - 1;
    Vec3 travel = w[size_t(last) * nj + map[Canon::Hips]] - w[map[Canon::Hips]];
    travel.y() = 0;
    CHECK(travel.norm() > 1.5f * scale);
    CHECK(travel.normalized().dot(forward) > 0.98f);
    float lo = 1e9f, hi = -1e9f;
    for (int f = 0; f <= last; ++f) {
      const float y = w[size_t(f) * nj + map[Canon::LeftFoot]].y();
      lo = std::min(lo, y);
      hi = std::max(hi, y);
    }
    CHECK(hi - lo > 0.05f * scale);
  }
  // What a character cannot do is refused, saying why.
  const Asset barbarian =
      load_asset(test::data_path("characters/kaykit_adventurers/Barbarian.glb"));
  CHECK_THROWS_WITH(make_motion(barbarian.character, "hand-on-head"),
                    Catch::Contains("Barbarian.glb") && Catch::Contains("out of the arm's reach"));
}
