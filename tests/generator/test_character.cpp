// Procedural characters: one closed genus-0 manifold per preset, exact vertex count, feet on the
// ground, proportions, skinning weights that bend joints without collapse, determinism, and
// refusal of bad parameters.
#include "engine/core/error.h"
#include "engine/core/kinematics.h"
#include "engine/generator/character.h"
#include "engine/geometry/collision.h"
#include "engine/humanoid/humanoid.h"
#include "tests/support.h"

#include <map>

using namespace tactile;
using namespace tactile::gen;

namespace {

// Characters are built once per test binary and shared (building is the slow part).
const Character& preset_character(const std::string& preset, int vertices = 3000,
                                  bool fingers = false) {
  static std::map<std::string, Character> cache;
  const std::string key = preset + "/" + std::to_string(vertices) + (fingers ? "/f" : "");
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  CharacterOptions o;
  o.vertices = vertices;
  o.fingers = fingers;
  return cache.emplace(key, make_character(body_preset(preset), o)).first->second;
}

Vec3 joint_rest(const Character& c, Canon j) {
  return c.skeleton.rest_world()[c.skeleton.find(kCanonName[ci(j)])].block<3, 1>(0, 3);
}

float weight_of(const Skin& s, int v, int joint) {
  for (int k = 0; k < Skin::kMaxInfluences; ++k)
    if (s.weights[v][k] > 0 && s.joints[v][k] == joint) return s.weights[v][k];
  return 0.0f;
}

int dominant(const Skin& s, int v) {
  return s.joints[v][0];
}

} // namespace

TEST_CASE("every preset is one closed genus-0 surface with the exact vertex count", "[generator]") {
  for (const auto& name : body_preset_names()) {
    INFO(name);
    const Character& c = preset_character(name);
    TopologyReport t = analyze_topology(c.mesh);
    INFO(t.summary());
    CHECK(t.is_closed_sphere());
    CHECK(t.boundary_edges == 0);
    CHECK(t.nonmanifold_edges == 0);
    CHECK(t.misoriented_edges == 0);
    CHECK(t.euler == 2);
    CHECK(c.mesh.vertex_count() == 3000);
    CHECK(c.mesh.normals.size() == c.mesh.positions.size());
  }
}

TEST_CASE("characters stand on the floor at their preset height, facing +Z", "[generator]") {
  for (const auto& name : body_preset_names()) {
    INFO(name);
    const Character& c = preset_character(name);
    Vec3 mn, mx;
    c.mesh.bounds(mn, mx);
    CHECK(mn.y() == 0.0f);
    CHECK(mx.y() == Approx(body_preset(name).height).epsilon(0.01));
    // The left hand is at +X, the nose and toes point to +Z, the head is above the hips.
    CHECK(joint_rest(c, Canon::LeftHand).x() > 0.4f * mx.y() * 0.8f);
    CHECK(joint_rest(c, Canon::RightHand).x() < 0);
    CHECK(joint_rest(c, Canon::LeftToeBase).z() > joint_rest(c, Canon::LeftFoot).z());
    CHECK(joint_rest(c, Canon::Head).y() > joint_rest(c, Canon::Hips).y());
    // T-pose: the arm chain is horizontal.
    CHECK(std::abs(joint_rest(c, Canon::LeftHand).y() - joint_rest(c, Canon::LeftArm).y()) < 1e-4f);
  }
}

TEST_CASE("skeletons use the 22 canonical names, in canonical order", "[generator]") {
  const Character& c = preset_character("average");
  REQUIRE(c.skeleton.size() == kCanonCount);
  for (int j = 0; j < kCanonCount; ++j) {
    CHECK(c.skeleton.names[j] == kCanonName[j]);
    CHECK(c.skeleton.parents[j] == kCanonParent[j]);
  }
  HumanoidMap m = map_humanoid(c.skeleton);
  for (int j = 0; j < kCanonCount; ++j)
    CHECK(m.joint[j] == j);
}

TEST_CASE("no self-intersection in the T-pose; limbs stay apart", "[generator]") {
  for (const auto& name : body_preset_names()) {
    INFO(name);
    const Character& c = preset_character(name);
    CollisionDetector det(c.mesh);
    det.update(c.mesh.positions);
    auto pairs = det.intersecting();
    CHECK(pairs.empty());
    // Shanks apart, and forearms/hands far from the torso.
    const int ll = ci(Canon::LeftLeg), rl = ci(Canon::RightLeg);
    float legs = 1e9f, arm_torso = 1e9f;
    std::vector<int> left_shank, right_shank, arms, torso;
    for (int v = 0; v < c.mesh.vertex_count(); ++v) {
      int d = dominant(c.skin, v);
      if (d == ll) left_shank.push_back(v);
      if (d == rl) right_shank.push_back(v);
      if (d == ci(Canon::LeftForeArm) || d == ci(Canon::LeftHand) || d == ci(Canon::RightForeArm) ||
          d == ci(Canon::RightHand))
        arms.push_back(v);
      if (d <= ci(Canon::Spine2)) torso.push_back(v);
    }
    for (int a : left_shank)
      for (int b : right_shank)
        legs = std::min(legs, (c.mesh.positions[a] - c.mesh.positions[b]).norm());
    for (int a : arms)
      for (int b : torso)
        arm_torso = std::min(arm_torso, (c.mesh.positions[a] - c.mesh.positions[b]).norm());
    CHECK(legs > 0.02f);
    CHECK(arm_torso > 0.15f);
  }
}

TEST_CASE("skin weights are normalised, at most 4 per vertex, hands and feet own their ends",
          "[generator]") {
  for (const auto& name : body_preset_names()) {
    INFO(name);
    const Character& c = preset_character(name);
    const Skin& s = c.skin;
    REQUIRE(s.weights.size() == c.mesh.positions.size());
    REQUIRE(int(s.inverse_bind.size()) == c.skeleton.size());
    for (int v = 0; v < c.mesh.vertex_count(); ++v) {
      float sum = 0;
      int used = 0;
      for (int k = 0; k < Skin::kMaxInfluences; ++k) {
        CHECK(s.weights[v][k] >= 0.0f);
        if (k > 0) CHECK(s.weights[v][k] <= s.weights[v][k - 1]);
        sum += s.weights[v][k];
        used += s.weights[v][k] > 0;
      }
      CHECK(sum == Approx(1.0f).margin(1e-5));
      CHECK(used >= 1);
      CHECK(used <= 4);
    }
    // The extreme vertices of each limb belong >= 0.5 to its end joint.
    int tip_l = 0, tip_r = 0, toe_l = 0, heel_l = -1, head = 0;
    for (int v = 0; v < c.mesh.vertex_count(); ++v) {
      const Vec3& p = c.mesh.positions[v];
      if (p.x() > c.mesh.positions[tip_l].x()) tip_l = v;
      if (p.x() < c.mesh.positions[tip_r].x()) tip_r = v;
      if (p.x() > 0 && p.z() > c.mesh.positions[toe_l].z()) toe_l = v;
      if (p.x() > 0 && p.y() < 0.05f && (heel_l < 0 || p.z() < c.mesh.positions[heel_l].z()))
        heel_l = v;
      if (p.y() > c.mesh.positions[head].y()) head = v;
    }
    CHECK(weight_of(s, tip_l, ci(Canon::LeftHand)) >= 0.9f);
    CHECK(weight_of(s, tip_r, ci(Canon::RightHand)) >= 0.9f);
    CHECK(weight_of(s, toe_l, ci(Canon::LeftToeBase)) >= 0.5f);
    REQUIRE(heel_l >= 0);
    CHECK(weight_of(s, heel_l, ci(Canon::LeftFoot)) >= 0.5f);
    CHECK(weight_of(s, head, ci(Canon::Head)) >= 0.9f);
    // Contact detection groups vertices by weight >= 0.5: each hand has a real group.
    int hand_group = 0;
    for (int v = 0; v < c.mesh.vertex_count(); ++v)
      hand_group += weight_of(s, v, ci(Canon::LeftHand)) >= 0.5f;
    CHECK(hand_group > 40);
    // Weights blend across joints: some vertices near the elbow are shared about evenly.
    const Vec3 elbow = joint_rest(c, Canon::LeftForeArm);
    float skin_depth = 1e9f;
    for (const auto& p : c.mesh.positions)
      skin_depth = std::min(skin_depth, (p - elbow).norm());
    int blended = 0;
    for (int v = 0; v < c.mesh.vertex_count(); ++v)
      if ((c.mesh.positions[v] - elbow).norm() < 1.5f * skin_depth) {
        float a = weight_of(s, v, ci(Canon::LeftArm)), b = weight_of(s, v, ci(Canon::LeftForeArm));
        blended += a > 0.25f && b > 0.25f;
      }
    CHECK(blended > 5);
  }
}

TEST_CASE("elbows and knees bend 100 degrees without collapsing", "[generator]") {
  const Character& c = preset_character("average");
  struct Bend {
    Canon joint;
    Vec3 axis;
  };
  // Left elbow flexes forward (about -Y in the T-pose), left knee backwards (about +X).
  for (const Bend& b :
       {Bend{Canon::LeftForeArm, Vec3(0, -1, 0)}, Bend{Canon::LeftLeg, Vec3(1, 0, 0)}}) {
    INFO(kCanonName[ci(b.joint)]);
    Motion m = Motion::rest_pose(c.skeleton, 1, 30);
    m.rotation(0, ci(b.joint)) = Quat(Eigen::AngleAxisf(100.0f * float(M_PI) / 180, b.axis));
    std::vector<Vec3> posed;
    pose_mesh(c, m, 0, posed, nullptr);
    const Vec3 joint = joint_rest(c, b.joint);
    float rest_min = 1e9f, posed_min = 1e9f;
    for (int v = 0; v < c.mesh.vertex_count(); ++v) {
      rest_min = std::min(rest_min, (c.mesh.positions[v] - joint).norm());
      posed_min = std::min(posed_min, (posed[v] - joint).norm());
    }
    // The skin near the joint is squeezed on the inside of the bend but never pulled onto
    // the joint centre.
    CHECK(posed_min > 0.5f * rest_min);
  }
}

TEST_CASE("finger joints: 15 per hand, each finger its own surface", "[generator]") {
  const Character& c = preset_character("average", 6000, true);
  CHECK(c.skeleton.size() == kCanonCount + 30);
  TopologyReport t = analyze_topology(c.mesh);
  INFO(t.summary());
  CHECK(t.is_closed_sphere());
  const int index3 = c.skeleton.find("LeftHandIndex3");
  REQUIRE(index3 >= 0);
  CHECK(c.skeleton.find("RightHandPinky1") > kCanonCount);
  // The left fingertip (largest x) is owned by a distal finger joint.
  int tip = 0;
  for (int v = 0; v < c.mesh.vertex_count(); ++v)
    if (c.mesh.positions[v].x() > c.mesh.positions[tip].x()) tip = v;
  const std::string& owner = c.skeleton.names[dominant(c.skin, tip)];
  CHECK(owner.rfind("LeftHand", 0) == 0);
  CHECK(owner.back() == '3');
}

TEST_CASE("the same parameters give bit-identical characters", "[generator]") {
  CharacterOptions o;
  o.vertices = 3000;
  Character a = make_character(body_preset("child"), o);
  Character b = make_character(body_preset("child"), o);
  REQUIRE(a.mesh.vertex_count() == b.mesh.vertex_count());
  CHECK(a.mesh.triangles == b.mesh.triangles);
  bool same = true;
  for (int v = 0; v < a.mesh.vertex_count(); ++v) {
    same &= a.mesh.positions[v] == b.mesh.positions[v];
    same &= a.skin.weights[v] == b.skin.weights[v];
    same &= a.skin.joints[v] == b.skin.joints[v];
  }
  CHECK(same);
}

TEST_CASE("body parameters change the shape as asked", "[generator]") {
  auto width_at = [](const Character& c, float y0, float y1) {
    float w = 0;
    for (const auto& p : c.mesh.positions)
      if (p.y() > y0 && p.y() < y1 && std::abs(p.x()) < 0.3f) w = std::max(w, std::abs(p.z()));
    return w;
  };
  const Character& slim = preset_character("slim");
  const Character& bulky = preset_character("bulky");
  // Belly depth at navel height.
  CHECK(width_at(bulky, 1.0f, 1.15f) > 1.3f * width_at(slim, 0.98f, 1.12f));
  const Character& child = preset_character("child");
  const Character& avg = preset_character("average");
  // Child: head height fraction larger, legs shorter relative to height.
  auto head_frac = [](const Character& c) {
    Vec3 mn, mx;
    c.mesh.bounds(mn, mx);
    return (mx.y() - c.skeleton.rest_world()[ci(Canon::Head)](1, 3)) / mx.y();
  };
  CHECK(head_frac(child) > 1.2f * head_frac(avg));
  const Character& longarms = preset_character("long-arms");
  auto arm_len = [](const Character& c) {
    return (joint_rest(c, Canon::LeftHand) - joint_rest(c, Canon::LeftArm)).norm();
  };
  CHECK(arm_len(longarms) > 1.2f * arm_len(avg));
}

TEST_CASE("bad body parameters are refused with a clear message", "[generator]") {
  CharacterOptions o;
  o.vertices = 3000;
  BodyParams p = body_preset("average");
  p.height = -1.0f;
  CHECK_THROWS_WITH(make_character(p, o), Catch::Contains("height"));
  p = body_preset("average");
  p.chest_girth = std::nanf("");
  CHECK_THROWS_WITH(make_character(p, o), Catch::Contains("chest-girth"));
  p = body_preset("average");
  p.arm_ratio = 0.0f;
  CHECK_THROWS_WITH(make_character(p, o), Catch::Contains("arm-ratio"));
  o.vertices = 0;
  CHECK_THROWS_WITH(make_character(body_preset("average"), o), Catch::Contains("vertex count"));
  o.vertices = 10'000'000;
  CHECK_THROWS_AS(make_character(body_preset("average"), o), Error);
  CHECK_THROWS_WITH(body_preset("giant"),
                    Catch::Contains("unknown body preset 'giant'") && Catch::Contains("bulky"));
}
