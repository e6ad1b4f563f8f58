#include "engine/core/error.h"
#include "engine/core/kinematics.h"
#include "retarget/canon/canon_rig.h"
#include "retarget/canon/settings.h"
#include "tests/support.h"

#include <random>

using namespace tactile;

namespace {

// A canonical 22-joint skeleton (plus a static scene root above the hips and an unmapped
// finger under each hand), arms at `arm_deg` below horizontal, with a few skinned vertices per
// joint so canonical skinning can be compared with LBS.
Character make_body(float arm_deg, float scale = 1.0f) {
  Character c;
  Skeleton& s = c.skeleton;
  auto add = [&](const std::string& n, int parent, Vec3 t) {
    s.names.push_back(n);
    s.parents.push_back(parent);
    Transform tr;
    tr.translation = t * scale;
    s.rest.push_back(tr);
    return s.size() - 1;
  };
  int root = add("SceneRoot", -1, Vec3(0, 0, 0));
  int hips = add("Hips", root, Vec3(0, 1.0f, 0));
  int sp = add("Spine", hips, Vec3(0, 0.1f, 0));
  int sp1 = add("Spine1", sp, Vec3(0, 0.1f, 0));
  int sp2 = add("Spine2", sp1, Vec3(0, 0.1f, 0));
  int neck = add("Neck", sp2, Vec3(0, 0.15f, 0));
  add("Head", neck, Vec3(0, 0.1f, 0));
  for (int side = 0; side < 2; ++side) {
    float x = side == 0 ? 1.0f : -1.0f;
    std::string L = side == 0 ? "Left" : "Right";
    int up = add(L + "UpLeg", hips, Vec3(0.1f * x, -0.05f, 0));
    int leg = add(L + "Leg", up, Vec3(0, -0.45f, 0));
    int foot = add(L + "Foot", leg, Vec3(0, -0.42f, 0));
    add(L + "ToeBase", foot, Vec3(0, -0.06f, 0.12f));
  }
  float a = arm_deg * float(M_PI) / 180;
  for (int side = 0; side < 2; ++side) {
    float x = side == 0 ? 1.0f : -1.0f;
    std::string L = side == 0 ? "Left" : "Right";
    int sh = add(L + "Shoulder", sp2, Vec3(0.05f * x, 0.1f, 0));
    Vec3 dir(std::cos(a) * x, -std::sin(a), 0);
    int arm = add(L + "Arm", sh, Vec3(0.1f * x, 0, 0));
    int fore = add(L + "ForeArm", arm, dir * 0.28f);
    int hand = add(L + "Hand", fore, dir * 0.25f);
    add(L + "Finger", hand, dir * 0.08f);
  }
  // Vertices: two per joint, offset from it, skinned to it and its parent.
  auto w = s.rest_world();
  for (int j = 1; j < s.size(); ++j) {
    for (int k = 0; k < 2; ++k) {
      Vec3 p = w[j].block<3, 1>(0, 3) + Vec3(0.02f, 0.01f * k, 0.03f * (k ? 1 : -1)) * scale;
      c.mesh.positions.push_back(p);
      c.skin.joints.push_back({j, std::max(0, s.parents[j])});
      c.skin.weights.push_back({0.7f, 0.3f});
    }
  }
  for (int v = 0; v + 2 < c.mesh.vertex_count(); v += 3)
    c.mesh.triangles.push_back({uint32_t(v), uint32_t(v + 1), uint32_t(v + 2)});
  c.mesh.compute_normals();
  c.skin.normalize();
  for (auto& m : w)
    c.skin.inverse_bind.push_back(m.inverse());
  return c;
}

HumanoidMap map_by_name(const Skeleton& s) {
  HumanoidMap m;
  for (int k = 0; k < kCanonCount; ++k)
    m.joint[k] = s.find(kCanonName[k]);
  return m;
}

Motion random_motion(const Skeleton& s, int frames, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-0.6f, 0.6f);
  Motion m = Motion::rest_pose(s, frames, 30);
  for (int f = 0; f < frames; ++f) {
    for (int j = 1; j < s.size(); ++j)
      if (s.names[j].find("Finger") == std::string::npos) // unmapped joints keep their rest
        m.rotation(f, j) =
            (Quat(Eigen::AngleAxisf(u(rng), Vec3(u(rng), u(rng), u(rng)).normalized())) *
             s.rest[j].rotation)
                .normalized();
    m.translation(f, 1) = s.rest[1].translation + Vec3(0.1f * f, 0.02f * f, 0);
  }
  return m;
}

} // namespace

TEST_CASE("Canonical skinning and motion round trip reproduce LBS exactly", "[canon]") {
  Character c = make_body(0);
  HumanoidMap map = map_by_name(c.skeleton);
  CanonRig rig = build_canon_rig(c, map);
  Motion m = random_motion(c.skeleton, 4, 1);
  for (int f = 0; f < m.frames; ++f) {
    CanonPose pose = canon_pose_from_motion(c.skeleton, rig, m, f);
    CanonWorld w = canon_fk(rig, pose);
    std::vector<Vec3> canon, lbs;
    canon_skin(rig, w, canon);
    pose_mesh(c, m, f, lbs, nullptr);
    for (size_t v = 0; v < lbs.size(); ++v)
      CHECK((canon[v] - lbs[v]).norm() < 1e-4f);
  }
  // Back to a Motion: the world joint positions are kept.
  auto poses = canon_poses_from_motion(c.skeleton, rig, m);
  Motion back = motion_from_canon(c.skeleton, rig, poses, m.fps, "back");
  auto a = joint_positions_all(c.skeleton, m);
  auto b = joint_positions_all(c.skeleton, back);
  for (size_t i = 0; i < a.size(); ++i)
    CHECK((a[i] - b[i]).norm() < 1e-4f);
}

TEST_CASE("Copy onto the same character changes nothing", "[canon]") {
  Character c = make_body(0);
  CanonRig rig = build_canon_rig(c, map_by_name(c.skeleton));
  Motion m = random_motion(c.skeleton, 3, 2);
  auto poses = copy_canon_poses(rig, rig, canon_poses_from_motion(c.skeleton, rig, m));
  Motion out = motion_from_canon(c.skeleton, rig, poses, m.fps, "copy");
  auto a = joint_positions_all(c.skeleton, m);
  auto b = joint_positions_all(c.skeleton, out);
  for (size_t i = 0; i < a.size(); ++i)
    CHECK((a[i] - b[i]).norm() < 1e-4f);
}

TEST_CASE("An A-pose target copies a T-pose source's horizontal arms", "[canon]") {
  Character src = make_body(0);
  Character dst = make_body(45, 1.2f);
  CanonRig rs = build_canon_rig(src, map_by_name(src.skeleton));
  CanonRig rd = build_canon_rig(dst, map_by_name(dst.skeleton));
  // The aligned rest of the A-pose target has horizontal arms.
  Vec3 arm = rd.rest_pos[ci(Canon::LeftHand)] - rd.rest_pos[ci(Canon::LeftArm)];
  CHECK(std::abs(arm.normalized().y()) < 1e-4f);
  // Copying the source's rest pose (frame of rest) gives the target horizontal arms, and the
  // hips displacement is scaled by the leg ratio.
  Motion m = Motion::rest_pose(src.skeleton, 2, 30);
  m.translation(1, 1) += Vec3(1.0f, 0, 0);
  auto poses = copy_canon_poses(rs, rd, canon_poses_from_motion(src.skeleton, rs, m));
  Motion out = motion_from_canon(dst.skeleton, rd, poses, 30, "copy");
  std::vector<Mat4> w;
  forward_kinematics(dst.skeleton, out, 0, w);
  Vec3 a = w[dst.skeleton.find("LeftHand")].block<3, 1>(0, 3) -
           w[dst.skeleton.find("LeftArm")].block<3, 1>(0, 3);
  CHECK(std::abs(a.normalized().y()) < 1e-3f);
  forward_kinematics(dst.skeleton, out, 1, w);
  Vec3 hips1 = w[dst.skeleton.find("Hips")].block<3, 1>(0, 3);
  CHECK(hips1.x() == Approx(1.2f).margin(1e-4));
  CHECK(leg_ratio(rs, rd) == Approx(1.2f).margin(1e-4));
}

TEST_CASE("A character facing -Z is turned to face +Z", "[canon]") {
  Character c = make_body(0);
  // Turn the whole body 180 degrees about Y at the scene root.
  c.skeleton.rest[0].rotation = Quat(Eigen::AngleAxisf(float(M_PI), Vec3::UnitY()));
  auto w = c.skeleton.rest_world();
  for (size_t j = 0; j < w.size(); ++j)
    c.skin.inverse_bind[j] = w[j].inverse();
  CanonRig rig = build_canon_rig(c, map_by_name(c.skeleton));
  Vec3 left = rig.rest_pos[ci(Canon::LeftUpLeg)] - rig.rest_pos[ci(Canon::RightUpLeg)];
  CHECK(left.normalized().x() == Approx(1.0f).margin(1e-4));
}

TEST_CASE("Settings are validated with clear messages", "[canon]") {
  RetargetSettings s;
  CHECK_NOTHROW(validate(s));
  s.weights.beta = -1;
  CHECK_THROWS_WITH(validate(s), Catch::Contains("beta"));
  s = RetargetSettings{};
  s.method = Method::Optimize;
  s.iterations = 0;
  CHECK_THROWS_WITH(validate(s), Catch::Contains("iterations"));
  CHECK_THROWS_WITH(parse_method("magic"), Catch::Contains("unknown method"));
  CHECK(parse_method("network+eso") == Method::NetworkEso);
}

TEST_CASE("Default tuning restores weights and solver settings, keeps the user's choices",
          "[canon]") {
  RetargetSettings s;
  s.method = Method::NetworkEso;
  s.fps = 24;
  s.network_weights = "mine.pt";
  s.weights.lambda = 3.5;
  s.weights.torso_weight = 3;
  s.weights.root_weight = 500;
  s.weights.geodesic = false;
  s.iterations = 7;
  s.step = 0.5;
  s.redetect = 5;
  const RetargetSettings d = with_default_tuning(s);
  const RetargetSettings shipped;
  CHECK(d.method == Method::NetworkEso);
  CHECK(d.fps == 24);
  CHECK(d.network_weights == "mine.pt");
  CHECK(d.weights.lambda == shipped.weights.lambda);
  CHECK(d.weights.torso_weight == shipped.weights.torso_weight);
  CHECK(d.weights.root_weight == shipped.weights.root_weight);
  CHECK(d.weights.geodesic == shipped.weights.geodesic);
  CHECK(d.iterations == shipped.iterations);
  CHECK(d.step == shipped.step);
  CHECK(d.redetect == shipped.redetect);
}

namespace {

// make_body's skeleton without a mesh and with the cgspeed foot: the toe straight ahead of the
// ankle, so the rest pose (its toes on y = 0, as the BVH importer puts them) stands 8 cm lower
// than the body does when its feet are planted.
Character flat_footed_skeleton() {
  Character c = make_body(0);
  c.mesh = Mesh{};
  c.skin = Skin{};
  Skeleton& s = c.skeleton;
  for (const char* toe : {"LeftToeBase", "RightToeBase"})
    s.rest[size_t(s.find(toe))].translation = Vec3(0, 0, 0.13f);
  s.rest[size_t(s.find("Hips"))].translation = Vec3(0, 0.92f, 0);
  return c;
}

// Standing still: hips at `hips_y`, each foot pitched so its toe is 6 cm under its ankle.
Motion standing(const Skeleton& s, float hips_y, int frames = 40) {
  Motion m = Motion::rest_pose(s, frames, 30);
  const Quat pitch(Eigen::AngleAxisf(std::asin(0.06f / 0.13f), Vec3::UnitX()));
  for (int f = 0; f < frames; ++f) {
    m.translation(f, s.find("Hips")) = Vec3(0, hips_y, 0);
    for (const char* foot : {"LeftFoot", "RightFoot"})
      m.rotation(f, s.find(foot)) = pitch;
  }
  return m;
}

} // namespace

TEST_CASE("A skeleton-only source stands where its clip plants its feet", "[canon]") {
  const Character src = flat_footed_skeleton();
  const HumanoidMap map = map_by_name(src.skeleton);
  const Motion clip = standing(src.skeleton, 1.0f);
  const CanonRig rest = build_canon_rig(src, map);
  REQUIRE(rest.rest_pos[ci(Canon::Hips)].y() == Approx(0.92f).margin(1e-4));

  // Planted: the ground is the clip's floor (the toes, 2 cm up), the ankles and toes rest where
  // the clip holds them, the rest hips are where the clip's hips stand with straight legs.
  const CanonRig rig = build_source_rig(src, map, clip);
  CHECK(rig.ground == Approx(0.02f).margin(1e-4));
  CHECK(rig.heel_height[0] == Approx(0.06f).margin(1e-4));
  CHECK(rig.heel_height[1] == Approx(0.06f).margin(1e-4));
  CHECK(rig.toe_height[0] == Approx(0.0f).margin(1e-4));
  CHECK(rig.rest_pos[ci(Canon::Hips)].y() == Approx(1.0f).margin(1e-4));
  CHECK(rig.leg_length == Approx(0.45f + 0.42f + 0.06f).margin(1e-4));
  CHECK((rig.rest_pos[ci(Canon::Head)] - rig.rest_pos[ci(Canon::Hips)])
            .isApprox(rest.rest_pos[ci(Canon::Head)] - rest.rest_pos[ci(Canon::Hips)], 1e-5f));

  // So the copy onto the body the skeleton came from stands on its floor instead of 8 cm up.
  const Character body = make_body(0);
  const CanonRig target = build_canon_rig(body, map_by_name(body.skeleton));
  const auto poses = canon_poses_from_motion(src.skeleton, rig, clip);
  const auto copy = copy_canon_poses(rig, target, poses);
  CHECK(copy[0].hips.y() == Approx(target.rest_pos[ci(Canon::Hips)].y()).margin(1e-3));
  const auto floating = copy_canon_poses(rest, target, poses);
  CHECK(floating[0].hips.y() > target.rest_pos[ci(Canon::Hips)].y() + 0.07f);

  // A clip held a metre up (no floor near the feet) keeps the rest pose's ground; a character
  // with a mesh keeps its own (the mesh's lowest point).
  const CanonRig up = build_source_rig(src, map, standing(src.skeleton, 2.0f));
  CHECK(up.ground == rest.ground);
  CHECK(up.rest_pos[ci(Canon::Hips)].y() == rest.rest_pos[ci(Canon::Hips)].y());
  const CanonRig meshed =
      build_source_rig(body, map_by_name(body.skeleton), standing(body.skeleton, 1.05f));
  CHECK(meshed.ground == build_canon_rig(body, map_by_name(body.skeleton)).ground);
}

TEST_CASE("A source whose frame 0 stands in for its rest is planted on its clip too", "[canon]") {
  // Lying rest (the CC_Base BVH rest is no pose either): frame 0 becomes the reference.
  Character src = flat_footed_skeleton();
  Skeleton& s = src.skeleton;
  const int hips = s.find("Hips");
  s.rest[size_t(hips)].rotation = Quat(Eigen::AngleAxisf(float(M_PI) / 2, Vec3::UnitX()));
  const HumanoidMap map = map_by_name(s);
  REQUIRE_FALSE(rest_pose_is_usable(s, map));
  // Standing, but for the first 5 frames the left foot is pitched up, its toe 8 cm over the
  // floor (the walk cmu_02_01 starts mid-stride like this).
  Motion clip = standing(s, 1.0f);
  const Quat up(Eigen::AngleAxisf(-std::asin(0.02f / 0.13f), Vec3::UnitX()));
  for (int f = 0; f < clip.frames; ++f) {
    clip.rotation(f, hips) = Quat::Identity();
    if (f < 5) clip.rotation(f, s.find("LeftFoot")) = up;
  }
  const CanonRig planted = build_source_rig(src, map, clip);
  const CanonRig frame0 = build_source_rig(src, map, clip, /*plant=*/false);
  // Frame 0's lifted toe was that toe's resting height; planted, it rests where it stands.
  CHECK(frame0.toe_height[0] - frame0.toe_height[1] == Approx(0.08f).margin(1e-3));
  CHECK(planted.toe_height[0] == Approx(0.0f).margin(1e-3));
  CHECK(planted.toe_height[1] == Approx(0.0f).margin(1e-3));
  CHECK(planted.heel_height[0] == Approx(0.06f).margin(1e-3));
  CHECK(planted.ground == Approx(0.02f).margin(1e-4));
}
