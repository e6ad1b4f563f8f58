#include "engine/core/error.h"
#include "engine/humanoid/humanoid.h"
#include "tests/humanoid/synth.h"
#include "tests/support.h"

#include <fstream>

using namespace tactile;
using namespace tactile::test;

namespace {

/// Names every joint "bone_<n>" in creation order: nothing but structure to go by.
Namer numbered() {
  auto counter = std::make_shared<int>(0);
  return [counter](const std::string&) { return "bone_" + std::to_string((*counter)++); };
}

/// The canonical joint -> role key of make_body for the checks below.
const char* key_of(Canon c) {
  switch (c) {
  case Canon::Hips:
    return "Hips";
  case Canon::Spine:
    return "Spine0";
  case Canon::Spine1:
    return "Spine1";
  case Canon::Spine2:
    return "Spine2";
  default:
    return kCanonName[ci(c)];
  }
}

/// Every canonical joint of a full make_body skeleton maps to the joint built for it.
void check_full_map(const Skeleton& s, const HumanoidMap& m, const Namer& names_again) {
  for (int c = 0; c < kCanonCount; ++c) {
    INFO(kCanonName[c]);
    CHECK(mapped(s, m, Canon(c)) == names_again(key_of(Canon(c))));
  }
}

std::string write_json(const TempDir& dir, const std::string& text) {
  const std::string path = dir.file("override.json");
  std::ofstream(path) << text;
  return path;
}

} // namespace

TEST_CASE("Mixamo names map every canonical joint", "[humanoid]") {
  const Skeleton s = make_body(mixamo_name);
  const HumanoidMap m = map_humanoid(s);
  check_full_map(s, m, mixamo_name);
  CHECK(m.missing_required().empty());
  CHECK(m.notes.size() >= size_t(kCanonCount));
  // Fingers, the head top and the toe ends stay outside the map.
  const auto inv = m.inverse(s.size());
  CHECK(inv[s.find("mixamorig:LeftHandIndex1")] == -1);
  CHECK(inv[s.find("mixamorig:HeadTop_End")] == -1);
  CHECK(inv[s.find("mixamorig:LeftHand")] == ci(Canon::LeftHand));
}

TEST_CASE("names that mean nothing are mapped by structure, sides from rest positions",
          "[humanoid]") {
  for (bool right_first : {false, true}) {
    BodyOptions o;
    o.right_first = right_first;
    const Skeleton s = make_body(numbered(), o);
    // Same body named by role to know which bone_N is which.
    std::map<std::string, std::string> key_to_name;
    auto counter = std::make_shared<int>(0);
    make_body(
        [&](const std::string& key) {
          const std::string n = "bone_" + std::to_string((*counter)++);
          key_to_name[key] = n;
          return n;
        },
        o);
    const HumanoidMap m = map_humanoid(s);
    INFO("right limbs first: " << right_first);
    check_full_map(s, m, [&](const std::string& k) { return key_to_name[k]; });
  }
}

TEST_CASE("a rig facing -Z gets its sides from the feet", "[humanoid]") {
  // Rotate the unnamed body by 180 degrees about Y: the left limbs are now at -X.
  Skeleton s = make_body(numbered());
  s.rest[0].rotation = Quat(Eigen::AngleAxisf(float(M_PI), Vec3::UnitY()));
  std::map<std::string, std::string> key_to_name;
  auto counter = std::make_shared<int>(0);
  make_body([&](const std::string& key) {
    const std::string n = "bone_" + std::to_string((*counter)++);
    key_to_name[key] = n;
    return n;
  });
  const HumanoidMap m = map_humanoid(s);
  CHECK(mapped(s, m, Canon::LeftHand) == key_to_name["LeftHand"]);
  CHECK(mapped(s, m, Canon::RightFoot) == key_to_name["RightFoot"]);
}

TEST_CASE("facing_yaw: 0 facing +Z, a quarter turn facing +X, half a turn facing -Z",
          "[humanoid]") {
  for (float deg : {0.0f, 90.0f, 180.0f, -90.0f, 30.0f}) {
    INFO(deg);
    Skeleton s = make_body(numbered());
    s.rest[0].rotation = Quat(Eigen::AngleAxisf(deg * float(M_PI) / 180, Vec3::UnitY()));
    const float yaw = facing_yaw(s, map_humanoid(s));
    // The same direction (yaw is defined modulo a full turn).
    CHECK(std::cos(yaw) == Approx(std::cos(deg * float(M_PI) / 180)).margin(1e-4));
    CHECK(std::sin(yaw) == Approx(std::sin(deg * float(M_PI) / 180)).margin(1e-4));
  }
  CHECK(facing_yaw(Skeleton{}, HumanoidMap{}) == 0.0f);
}

TEST_CASE("partial skeletons map with documented gaps", "[humanoid]") {
  SECTION("no neck, no clavicles, no toes, two spine joints (KayKit-like)") {
    BodyOptions o;
    o.neck = o.clavicles = o.toes = false;
    o.spine_joints = 2;
    const Skeleton s = make_body(mixamo_name, o);
    const HumanoidMap m = map_humanoid(s);
    CHECK(m[Canon::Neck] == -1);
    CHECK(m[Canon::LeftShoulder] == -1);
    CHECK(m[Canon::RightShoulder] == -1);
    CHECK(m[Canon::LeftToeBase] == -1);
    CHECK(m[Canon::Spine1] == -1);
    CHECK(mapped(s, m, Canon::Spine) == "mixamorig:Spine");
    CHECK(mapped(s, m, Canon::Spine2) == "mixamorig:Spine1"); // the chest
    CHECK(mapped(s, m, Canon::Head) == "mixamorig:Head");
    CHECK(mapped(s, m, Canon::LeftArm) == "mixamorig:LeftArm");
    CHECK(nearest_mapped_ancestor(m, Canon::LeftArm) == ci(Canon::Spine2));
    CHECK(nearest_mapped_ancestor(m, Canon::Head) == ci(Canon::Spine2));
    CHECK(nearest_mapped_ancestor(m, Canon::Hips) == -1);
  }
  SECTION("one spine joint: it is the chest (Spine2), Spine and Spine1 are missing") {
    BodyOptions o;
    o.spine_joints = 1;
    const Skeleton s = make_body(mixamo_name, o);
    const HumanoidMap m = map_humanoid(s);
    CHECK(mapped(s, m, Canon::Spine2) == "mixamorig:Spine");
    CHECK(m[Canon::Spine] == -1);
    CHECK(m[Canon::Spine1] == -1);
    CHECK(m.missing_required().empty());
    CHECK(nearest_mapped_ancestor(m, Canon::Spine2) == ci(Canon::Hips));
  }
  SECTION("five spine joints: the middle one is Spine1") {
    BodyOptions o;
    o.spine_joints = 5;
    const Skeleton s = make_body(mixamo_name, o);
    const HumanoidMap m = map_humanoid(s);
    CHECK(mapped(s, m, Canon::Spine) == "mixamorig:Spine");
    CHECK(mapped(s, m, Canon::Spine1) == "mixamorig:Spine2");
    CHECK(mapped(s, m, Canon::Spine2) == "mixamorig:Spine4");
  }
  SECTION("the notes say why a joint is missing") {
    BodyOptions o;
    o.neck = false;
    const Skeleton s = make_body(mixamo_name, o);
    const HumanoidMap m = map_humanoid(s);
    bool said = false;
    for (const auto& n : m.notes)
      said |= n.rfind("Neck: none (no joint between the chest", 0) == 0;
    CHECK(said);
  }
}

TEST_CASE("zero-length helpers are skipped where a real bone exists", "[humanoid]") {
  // cgspeed 3ds Max layout: Hips > LHipJoint (at the hips) > LeftHip > LeftKnee > LeftAnkle,
  // Hips > lowerback (at the hips) > Chest > Chest2 > lowerneck (at Chest2) > Neck > Head,
  // Chest2 > LeftCollar (at Chest2) > LeftShoulder (upper arm) > LeftElbow > LeftWrist > lhand.
  SkeletonBuilder b;
  b.add("Hips", -1, Vec3(0, 1, 0));
  for (int k = 0; k < 2; ++k) {
    const float sx = k ? -1.0f : 1.0f;
    const std::string L = k ? "R" : "L", Left = k ? "Right" : "Left";
    b.add(L + "HipJoint", "Hips", Vec3(0, 1, 0));
    b.add(Left + "Hip", L + "HipJoint", Vec3(sx * 0.1f, 0.92f, 0.04f));
    b.add(Left + "Knee", Left + "Hip", Vec3(sx * 0.12f, 0.5f, 0.04f));
    b.add(Left + "Ankle", Left + "Knee", Vec3(sx * 0.13f, 0.1f, 0.04f));
    b.add(Left + "Toe", Left + "Ankle", Vec3(sx * 0.13f, 0.02f, 0.16f));
    b.add(Left + "Toe_End", Left + "Toe", Vec3(sx * 0.13f, 0.02f, 0.22f));
  }
  b.add("lowerback", "Hips", Vec3(0, 1, 0));
  b.add("Chest", "lowerback", Vec3(0, 1.11f, 0));
  b.add("Chest2", "Chest", Vec3(0, 1.22f, 0));
  b.add("lowerneck", "Chest2", Vec3(0, 1.22f, 0));
  b.add("Neck", "lowerneck", Vec3(0, 1.31f, 0.005f));
  b.add("Head", "Neck", Vec3(0, 1.4f, 0.006f));
  for (int k = 0; k < 2; ++k) {
    const float sx = k ? -1.0f : 1.0f;
    const std::string l = k ? "r" : "l", L = k ? "R" : "L", Left = k ? "Right" : "Left";
    b.add(Left + "Collar", "Chest2", Vec3(0, 1.22f, 0));
    b.add(Left + "Shoulder", Left + "Collar", Vec3(sx * 0.17f, 1.3f, 0));
    b.add(Left + "Elbow", Left + "Shoulder", Vec3(sx * 0.17f, 1.06f, 0));
    b.add(Left + "Wrist", Left + "Elbow", Vec3(sx * 0.17f, 0.88f, 0));
    b.add(l + "hand", Left + "Wrist", Vec3(sx * 0.17f, 0.88f, 0));
    b.add(L + "Fingers", l + "hand", Vec3(sx * 0.17f, 0.84f, 0));
    b.add(L + "Thumb", Left + "Wrist", Vec3(sx * 0.17f, 0.86f, 0.02f));
  }
  const Skeleton& s = b.s;
  const HumanoidMap m = map_humanoid(s);
  CHECK(mapped(s, m, Canon::Hips) == "Hips");
  CHECK(mapped(s, m, Canon::LeftUpLeg) == "LeftHip");
  CHECK(mapped(s, m, Canon::RightUpLeg) == "RightHip");
  CHECK(mapped(s, m, Canon::LeftFoot) == "LeftAnkle");
  CHECK(mapped(s, m, Canon::LeftToeBase) == "LeftToe");
  CHECK(mapped(s, m, Canon::Spine) == "Chest");
  CHECK(mapped(s, m, Canon::Spine1) == "-");
  CHECK(mapped(s, m, Canon::Spine2) == "Chest2");
  CHECK(mapped(s, m, Canon::Neck) == "Neck");
  CHECK(mapped(s, m, Canon::LeftShoulder) == "LeftCollar");
  CHECK(mapped(s, m, Canon::LeftArm) == "LeftShoulder");
  CHECK(mapped(s, m, Canon::LeftForeArm) == "LeftElbow");
  CHECK(mapped(s, m, Canon::LeftHand) == "LeftWrist");
  CHECK(mapped(s, m, Canon::RightHand) == "RightWrist");
  BindPose bp = classify_bind_pose(s, m);
  CHECK(bp.kind == BindPoseKind::Other);
  CHECK(bp.describe() == "arms down");
  CHECK(bp.left_deg == Approx(-90).margin(0.5));
}

TEST_CASE("two hand joints: the one named hand wins over the wrist (KayKit)", "[humanoid]") {
  SkeletonBuilder b;
  b.add("root", -1, Vec3(0, 0, 0));
  b.add("hips", "root", Vec3(0, 0.4f, 0));
  b.add("spine", "hips", Vec3(0, 0.6f, 0));
  b.add("chest", "spine", Vec3(0, 0.97f, 0));
  b.add("head", "chest", Vec3(0, 1.24f, 0));
  for (int k = 0; k < 2; ++k) {
    const float sx = k ? -1.0f : 1.0f;
    const std::string s = k ? ".r" : ".l";
    b.add("upperarm" + s, "chest", Vec3(sx * 0.21f, 1.1f, 0));
    b.add("lowerarm" + s, "upperarm" + s, Vec3(sx * 0.45f, 1.1f, 0));
    b.add("wrist" + s, "lowerarm" + s, Vec3(sx * 0.71f, 1.1f, 0));
    b.add("hand" + s, "wrist" + s, Vec3(sx * 0.79f, 1.1f, 0));
    b.add("handslot" + s, "hand" + s, Vec3(sx * 0.88f, 1.05f, 0));
    b.add("upperleg" + s, "hips", Vec3(sx * 0.17f, 0.52f, 0));
    b.add("lowerleg" + s, "upperleg" + s, Vec3(sx * 0.17f, 0.29f, 0));
    b.add("foot" + s, "lowerleg" + s, Vec3(sx * 0.17f, 0.15f, 0));
    b.add("toes" + s, "foot" + s, Vec3(sx * 0.17f, 0.03f, 0.1f));
  }
  const HumanoidMap m = map_humanoid(b.s);
  CHECK(mapped(b.s, m, Canon::LeftHand) == "hand.l");
  CHECK(mapped(b.s, m, Canon::LeftForeArm) == "lowerarm.l");
  CHECK(mapped(b.s, m, Canon::RightHand) == "hand.r");
  CHECK(mapped(b.s, m, Canon::Hips) == "hips");
  CHECK(mapped(b.s, m, Canon::Neck) == "-");
  CHECK(mapped(b.s, m, Canon::LeftShoulder) == "-");
  CHECK(classify_bind_pose(b.s, m).kind == BindPoseKind::TPose);
}

TEST_CASE("IK-style feet parented to the root are found by name (Quaternius)", "[humanoid]") {
  SkeletonBuilder b;
  b.add("Root", -1, Vec3(0, 0, 0));
  b.add("Body", "Root", Vec3(0, 1.14f, 0.05f));
  b.add("Hips", "Body", Vec3(0, 1.03f, -0.06f));
  b.add("Abdomen", "Hips", Vec3(0, 1.24f, -0.11f));
  b.add("Torso", "Abdomen", Vec3(0, 1.56f, -0.03f));
  b.add("Neck", "Torso", Vec3(0, 2.0f, 0));
  b.add("Head", "Neck", Vec3(0, 2.13f, 0));
  for (int k = 0; k < 2; ++k) {
    const float sx = k ? -1.0f : 1.0f;
    const std::string s = k ? ".R" : ".L";
    b.add("Shoulder" + s, "Torso", Vec3(sx * 0.13f, 1.7f, 0));
    b.add("UpperArm" + s, "Shoulder" + s, Vec3(sx * 0.32f, 1.87f, 0));
    b.add("LowerArm" + s, "UpperArm" + s, Vec3(sx * 0.71f, 1.87f, 0));
    b.add("Fist" + s, "LowerArm" + s, Vec3(sx * 1.16f, 1.86f, 0));
    b.add("Fist1" + s, "Fist" + s, Vec3(sx * 1.29f, 1.86f, 0));
    b.add("Thumb1" + s, "LowerArm" + s, Vec3(sx * 1.16f, 1.86f, 0));
    b.add("UpperLeg" + s, "Body", Vec3(sx * 0.2f, 1.16f, 0));
    b.add("LowerLeg" + s, "UpperLeg" + s, Vec3(sx * 0.2f, 0.61f, 0));
    b.add("Foot" + s, "Root", Vec3(sx * 0.21f, 0.02f, 0));
    b.add("PoleTarget" + s, "Root", Vec3(sx * 0.2f, 0.72f, 0.96f));
  }
  const HumanoidMap m = map_humanoid(b.s);
  CHECK(mapped(b.s, m, Canon::Hips) == "Body");
  CHECK(mapped(b.s, m, Canon::Spine) == "Hips");
  CHECK(mapped(b.s, m, Canon::Spine1) == "Abdomen");
  CHECK(mapped(b.s, m, Canon::Spine2) == "Torso");
  CHECK(mapped(b.s, m, Canon::LeftFoot) == "Foot.L");
  CHECK(mapped(b.s, m, Canon::RightFoot) == "Foot.R");
  CHECK(mapped(b.s, m, Canon::LeftToeBase) == "-");
  CHECK(mapped(b.s, m, Canon::LeftHand) == "Fist.L");
  CHECK(mapped(b.s, m, Canon::LeftShoulder) == "Shoulder.L");
  CHECK(mapped(b.s, m, Canon::LeftArm) == "UpperArm.L");
}

TEST_CASE("unusable skeletons throw an error listing what is missing", "[humanoid]") {
  SECTION("a tail (one chain of joints)") {
    SkeletonBuilder b;
    int p = b.add("tail_0", -1, Vec3(0, 1, 0));
    for (int i = 1; i < 12; ++i)
      p = b.add("tail_" + std::to_string(i), p, Vec3(0, 1, -0.1f * i));
    CHECK_THROWS_WITH(map_humanoid(b.s), Catch::Contains("missing Hips") &&
                                             Catch::Contains("LeftHand") &&
                                             Catch::Contains("limb end"));
    const HumanoidMap m = map_humanoid_partial(b.s);
    CHECK_FALSE(m.missing_required().empty());
  }
  SECTION("a 3-joint chain") {
    SkeletonBuilder b;
    b.add("a", -1, Vec3(0, 0, 0));
    b.add("b", "a", Vec3(0, 1, 0));
    b.add("c", "b", Vec3(0, 2, 0));
    CHECK_THROWS_AS(map_humanoid(b.s), Error);
  }
  SECTION("a quadruped (horizontal spine, four legs)") {
    SkeletonBuilder b;
    b.add("bone_pelvis", -1, Vec3(0, 0.6f, -0.5f));
    int sp = b.add("bone_s1", 0, Vec3(0, 0.62f, -0.2f));
    sp = b.add("bone_s2", sp, Vec3(0, 0.64f, 0.2f));
    const int chest = sp;
    int n = b.add("bone_n", chest, Vec3(0, 0.8f, 0.5f));
    b.add("bone_h", n, Vec3(0, 0.9f, 0.7f));
    for (int k = 0; k < 2; ++k) {
      const float sx = k ? -1.0f : 1.0f;
      int p = b.add("bone_b" + std::to_string(k), 0, Vec3(sx * 0.12f, 0.55f, -0.5f));
      p = b.add("bone_bk" + std::to_string(k), p, Vec3(sx * 0.12f, 0.3f, -0.45f));
      b.add("bone_bf" + std::to_string(k), p, Vec3(sx * 0.12f, 0.0f, -0.5f));
      p = b.add("bone_f" + std::to_string(k), chest, Vec3(sx * 0.12f, 0.55f, 0.25f));
      p = b.add("bone_fk" + std::to_string(k), p, Vec3(sx * 0.12f, 0.3f, 0.25f));
      b.add("bone_ff" + std::to_string(k), p, Vec3(sx * 0.12f, 0.0f, 0.25f));
    }
    try {
      map_humanoid(b.s);
      FAIL("a quadruped was accepted");
    } catch (const Error& e) {
      const std::string msg = e.what();
      INFO(msg);
      CHECK(msg.find("missing") != std::string::npos);
      CHECK(msg.find("upright") != std::string::npos);
    }
  }
  SECTION("an empty skeleton") {
    Skeleton s;
    CHECK_THROWS_AS(map_humanoid(s), Error);
  }
}

TEST_CASE("a JSON override replaces the automatic choice", "[humanoid]") {
  const Skeleton s = make_body(mixamo_name);
  TempDir dir;
  SECTION("named joints are replaced, the rest stays automatic") {
    const auto path = write_json(dir, R"({"LeftHand": "mixamorig:LeftHandIndex1",
                                          "Neck": null})");
    const HumanoidMap m = map_humanoid(s, path);
    CHECK(mapped(s, m, Canon::LeftHand) == "mixamorig:LeftHandIndex1");
    CHECK(m[Canon::Neck] == -1);
    CHECK(mapped(s, m, Canon::RightHand) == "mixamorig:RightHand");
    bool noted = false;
    for (const auto& n : m.notes)
      noted |= n.find("override: LeftHand") != std::string::npos;
    CHECK(noted);
  }
  SECTION("taking a joint from another canonical joint unmaps that one") {
    const auto path = write_json(dir, R"({"Spine1": "mixamorig:Spine2"})");
    const HumanoidMap m = map_humanoid(s, path);
    CHECK(mapped(s, m, Canon::Spine1) == "mixamorig:Spine2");
    CHECK(m[Canon::Spine2] == -1);
  }
  SECTION("errors name the JSON file") {
    auto expect = [&](const std::string& text, const std::string& what) {
      const auto path = write_json(dir, text);
      try {
        map_humanoid(s, path);
        FAIL("no error for " << text);
      } catch (const Error& e) {
        const std::string msg = e.what();
        INFO(msg);
        CHECK(msg.find(path) != std::string::npos);
        CHECK(msg.find(what) != std::string::npos);
      }
    };
    expect(R"({"LeftPaw": "mixamorig:LeftHand"})", "unknown canonical joint 'LeftPaw'");
    expect(R"({"LeftHand": "hand_l"})", "no joint named 'hand_l'");
    expect(R"({"LeftHand": 3})", "expected a joint name");
    expect(R"(["Hips"])", "expected a JSON object");
    expect(R"({"Hips": )", "not valid JSON");
    expect(R"({"LeftHand": "mixamorig:LeftHand", "RightHand": "mixamorig:LeftHand"})",
           "both name joint");
    expect(R"({"Head": "mixamorig:HeadTop_End"})", "End Site");
    expect(R"({"Hips": "mixamorig:LeftHand", "LeftHand": "mixamorig:Hips"})",
           "the map puts Hips ('mixamorig:LeftHand') below Spine");
    expect(R"({"LeftHand": "mixamorig:LeftHand", "LeftHand": "mixamorig:LeftHandIndex1"})",
           "'LeftHand' is given twice");
    // Hips and Head swapped: the hips below the head (make-motion ran out of memory on one).
    expect(R"({"Hips": "mixamorig:Head", "Head": "mixamorig:Hips"})",
           "the map puts Hips ('mixamorig:Head') below");
  }
  SECTION("a missing override file is an error naming it") {
    CHECK_THROWS_WITH(map_humanoid(s, dir.file("nope.json")), Catch::Contains("nope.json"));
  }
  SECTION("an override that removes a required joint fails the usability check") {
    const auto path = write_json(dir, R"({"LeftFoot": null})");
    CHECK_THROWS_WITH(map_humanoid(s, path),
                      Catch::Contains("missing LeftFoot") && Catch::Contains(path));
  }
}

TEST_CASE("bind pose kind follows the upper-arm elevation", "[humanoid]") {
  struct C {
    float deg;
    BindPoseKind kind;
  };
  for (C c :
       {C{0, BindPoseKind::TPose}, C{-12, BindPoseKind::TPose}, C{-27, BindPoseKind::APose},
        C{-57, BindPoseKind::APose}, C{-85, BindPoseKind::Other}, C{45, BindPoseKind::Other}}) {
    BodyOptions o;
    o.arm_elevation = c.deg;
    const Skeleton s = make_body(mixamo_name, o);
    const HumanoidMap m = map_humanoid(s);
    const BindPose bp = classify_bind_pose(s, m);
    INFO("elevation " << c.deg);
    CHECK(bp.kind == c.kind);
    CHECK(bp.left_deg == Approx(c.deg).margin(0.5));
    CHECK(bp.right_deg == Approx(c.deg).margin(0.5));
  }
  CHECK(classify_bind_pose(Skeleton{}, HumanoidMap{}).kind == BindPoseKind::Unknown);
}

TEST_CASE("random trees never crash the mapper", "[humanoid]") {
  // Any skeleton gives either a usable map or a tactile::Error; never a crash or a joint used
  // twice. Names are drawn from real ones so the name rules meet odd combinations.
  const char* names[] = {"hips",       "spine",     "chest",   "neck",       "head",  "thigh.l",
                         "calf.r",     "foot.l",    "toe.r",   "upperarm.l", "hand",  "wrist.r",
                         "LeftHip",    "lShldr",    "Twist01", "bone",       "Fist1", "End",
                         "clavicle.l", "forearm.r", "pelvis",  "shoulder.R"};
  std::srand(7);
  auto rnd = [] { return float(std::rand()) / float(RAND_MAX); };
  int usable = 0;
  for (int trial = 0; trial < 400; ++trial) {
    SkeletonBuilder b;
    const int n = 1 + std::rand() % 40;
    for (int i = 0; i < n; ++i) {
      const int parent = i == 0 ? -1 : std::rand() % i;
      const std::string nm =
          std::string(names[std::rand() % std::size(names)]) + "_" + std::to_string(i);
      const Vec3 p = parent < 0
                         ? Vec3(0, 1, 0)
                         : Vec3(b.world[parent] + Vec3(rnd() - 0.5f, rnd() - 0.6f, rnd() - 0.5f) *
                                                      (std::rand() % 5 == 0 ? 0.0f : 0.4f));
      b.add(nm, parent, p);
    }
    const HumanoidMap partial = map_humanoid_partial(b.s);
    const auto inv = partial.inverse(b.s.size());
    for (int c = 0; c < kCanonCount; ++c) {
      const int j = partial.joint[c];
      REQUIRE(j >= -1);
      REQUIRE(j < b.s.size());
      if (j >= 0) CHECK(inv[j] == c); // one canonical joint per skeleton joint
    }
    try {
      map_humanoid(b.s);
      ++usable;
      CHECK(partial.missing_required().empty());
    } catch (const Error& e) {
      CHECK(std::string(e.what()).find("missing") != std::string::npos);
    }
  }
  INFO("usable random trees: " << usable);
  CHECK(usable < 400);
}

TEST_CASE("perturbed humanoids map or fail cleanly", "[humanoid]") {
  // A full body with some names replaced by noise and joints jittered: the map either is
  // usable with every joint used once, or fails with an Error; most stay usable.
  std::srand(11);
  auto rnd = [] { return float(std::rand()) / float(RAND_MAX) - 0.5f; };
  int usable = 0;
  const int trials = 200;
  for (int trial = 0; trial < trials; ++trial) {
    Skeleton s = make_body(mixamo_name);
    for (int j = 0; j < s.size(); ++j) {
      if (std::rand() % 4 == 0) s.names[j] = std::string(1, 'x').append(std::to_string(j));
      if (j > 0) s.rest[j].translation += Vec3(rnd(), rnd(), rnd()) * 0.02f;
    }
    try {
      const HumanoidMap m = map_humanoid(s);
      const auto inv = m.inverse(s.size());
      for (int c = 0; c < kCanonCount; ++c)
        if (m.joint[c] >= 0) CHECK(inv[m.joint[c]] == c);
      ++usable;
    } catch (const Error& e) {
      CHECK(std::string(e.what()).find("missing") != std::string::npos);
    }
  }
  INFO("usable: " << usable << " of " << trials);
  CHECK(usable > trials * 3 / 4);
}

TEST_CASE("Unreal and 3ds Max Biped names map every canonical joint", "[humanoid]") {
  auto side_suffix = [](const std::string& key, const std::string& rest, const char* l,
                        const char* r) {
    const bool left = key.rfind("Left", 0) == 0;
    return rest + (left ? l : r);
  };
  const Namer unreal = [&](const std::string& key) -> std::string {
    static const std::map<std::string, std::string> plain = {
        {"Hips", "pelvis"},     {"Spine0", "spine_01"}, {"Spine1", "spine_02"},
        {"Spine2", "spine_03"}, {"Neck", "neck_01"},    {"Head", "head"}};
    if (auto it = plain.find(key); it != plain.end()) return it->second;
    const std::string part = key.substr(key.rfind("Left", 0) == 0 ? 4 : 5);
    static const std::map<std::string, std::string> limb = {
        {"Shoulder", "clavicle"}, {"Arm", "upperarm"},     {"ForeArm", "lowerarm"},
        {"Hand", "hand"},         {"Finger1", "index_01"}, {"Finger2", "middle_01"},
        {"Thumb", "thumb_01"},    {"UpLeg", "thigh"},      {"Leg", "calf"},
        {"Foot", "foot"},         {"ToeBase", "ball"},     {"ToeEnd", "ball_end"}};
    return side_suffix(key, limb.at(part), "_l", "_r");
  };
  const Namer biped = [&](const std::string& key) -> std::string {
    static const std::map<std::string, std::string> plain = {
        {"Hips", "Bip01 Pelvis"},    {"Spine0", "Bip01 Spine"}, {"Spine1", "Bip01 Spine1"},
        {"Spine2", "Bip01 Spine2"},  {"Neck", "Bip01 Neck"},    {"Head", "Bip01 Head"},
        {"HeadTop", "Bip01 HeadNub"}};
    if (auto it = plain.find(key); it != plain.end()) return it->second;
    const bool left = key.rfind("Left", 0) == 0;
    const std::string part = key.substr(left ? 4 : 5);
    static const std::map<std::string, std::string> limb = {
        {"Shoulder", "Clavicle"}, {"Arm", "UpperArm"},    {"ForeArm", "Forearm"},
        {"Hand", "Hand"},         {"Finger1", "Finger1"}, {"Finger2", "Finger2"},
        {"Thumb", "Finger0"},     {"UpLeg", "Thigh"},     {"Leg", "Calf"},
        {"Foot", "Foot"},         {"ToeBase", "Toe0"},    {"ToeEnd", "Toe0Nub"}};
    return std::string(left ? "Bip01 L " : "Bip01 R ") + limb.at(part);
  };
  BodyOptions ue;
  ue.head_top = false;
  for (const auto& [namer, opt] : {std::pair{unreal, ue}, std::pair{biped, BodyOptions{}}}) {
    const Skeleton s = make_body(namer, opt);
    INFO(s.names[0]);
    check_full_map(s, map_humanoid(s), namer);
  }
}
