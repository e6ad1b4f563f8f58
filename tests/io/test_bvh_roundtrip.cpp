// BVH export: export -> import keeps every joint's world position within 1e-4 x height at every
// frame, for BVH-read skeletons and for glTF-like ones (rest rotations, scales, several roots);
// Euler angles stay continuous; bad exports fail cleanly.
#include "engine/core/error.h"
#include "engine/core/files.h"
#include "engine/core/kinematics.h"
#include "engine/io/bvh_export.h"
#include "engine/io/bvh_import.h"
#include "engine/io/bvh_parse.h"
#include "engine/io/io.h"
#include "tests/support.h"

#include <filesystem>
#include <random>

using namespace tactile;
using tactile::test::data_path;
using tactile::test::source_path;
using tactile::test::TempDir;

namespace {

/// Largest distance between the world positions of same-named joints, over all frames.
/// Every joint of `a` must exist in `b`.
float max_position_error(const Skeleton& sa, const Motion& ma, const Skeleton& sb,
                         const Motion& mb) {
  REQUIRE(ma.frames == mb.frames);
  auto pa = joint_positions_all(sa, ma);
  auto pb = joint_positions_all(sb, mb);
  std::vector<int> map(sa.size());
  for (int j = 0; j < sa.size(); ++j) {
    map[j] = sb.find(sa.names[j]);
    INFO(sa.names[j]);
    REQUIRE(map[j] >= 0);
  }
  float worst = 0;
  for (int f = 0; f < ma.frames; ++f)
    for (int j = 0; j < sa.size(); ++j)
      worst = std::max(worst,
                       (pa[size_t(f) * sa.size() + j] - pb[size_t(f) * sb.size() + map[j]]).norm());
  return worst;
}

Quat random_rotation(std::mt19937& rng, float max_angle) {
  std::uniform_real_distribution<float> u(-1, 1);
  Vec3 axis(u(rng), u(rng), u(rng));
  return Quat(Eigen::AngleAxisf(max_angle * u(rng), axis.normalized()));
}

/// A glTF-like skeleton: two roots, non-identity rest rotations, a 0.01 uniform scale and a
/// non-uniform scale, a leaf named "_End", and an animated (translated, scaled) joint.
void gltf_like(Skeleton& s, Motion& m) {
  std::mt19937 rng(7);
  s.names = {"Armature", "Hips", "Spine", "Head", "Head_End", "ArmL", "HandL", "Prop", "Other"};
  s.parents = {-1, 0, 1, 2, 3, 2, 5, 6, -1};
  s.rest.resize(s.names.size());
  s.rest[0].rotation = Quat(Eigen::AngleAxisf(-float(M_PI) / 2, Vec3::UnitX())); // Z-up to Y-up
  s.rest[0].scale = Vec3::Constant(0.01f);                                       // cm to m
  s.rest[1].translation = Vec3(0, 0, 95);
  s.rest[1].rotation = Quat(Eigen::AngleAxisf(float(M_PI) / 2, Vec3::UnitX()));
  s.rest[2].translation = Vec3(0, 30, 0);
  s.rest[2].rotation = random_rotation(rng, 0.5f);
  s.rest[3].translation = Vec3(0, 40, 5);
  s.rest[3].rotation = random_rotation(rng, 0.5f);
  s.rest[4].translation = Vec3(0, 20, 0);
  s.rest[5].translation = Vec3(20, 25, 0);
  s.rest[5].rotation = random_rotation(rng, 2.0f);
  s.rest[5].scale = Vec3(1.0f, 1.3f, 0.8f); // non-uniform
  s.rest[6].translation = Vec3(0, 28, 0);
  s.rest[6].rotation = random_rotation(rng, 1.0f);
  s.rest[7].translation = Vec3(5, 5, 0);
  s.rest[8].translation = Vec3(0.5f, 0, 0.5f);
  m = Motion::rest_pose(s, 40, 30);
  if (m.scales.empty()) m.scales.assign(size_t(m.frames) * m.joints, Vec3::Ones());
  for (int f = 0; f < m.frames; ++f) {
    float t = f / 39.0f;
    for (int j = 1; j < 8; ++j)
      m.rotation(f, j) = s.rest[j].rotation * random_rotation(rng, 1.2f);
    m.translation(f, 1) = s.rest[1].translation + Vec3(100 * t, 5 * std::sin(6 * t), 0);
    m.translation(f, 7) = s.rest[7].translation + Vec3(0, 10 * t, 0);     // animated translation
    m.scales[size_t(f) * m.joints + 6] = Vec3::Constant(1.0f + 0.5f * t); // animated scale
    m.translation(f, 8) = s.rest[8].translation + Vec3(0, 0, t);
  }
}

} // namespace

TEST_CASE("BVH round trip of the shared clips keeps joint positions", "[io]") {
  REQUIRE_SHARED_DATA();
  TempDir d;
  for (const char* name : {"cmu_02_10_wash_self", "cmu_02_01_walk", "cmu_13_14_laugh",
                           "cmu_16_36_run", "cmu_131_01_start_walk_stop"}) {
    INFO(name);
    Asset a = load_bvh(data_path(std::string("motions/cmu/") + name + ".bvh"));
    std::string out = d.file(std::string(name) + ".bvh");
    save_bvh(out, a.character.skeleton, a.clips[0]);
    Asset b = load_bvh(out);
    const Skeleton& sa = a.character.skeleton;
    const Skeleton& sb = b.character.skeleton;
    CHECK(sb.size() == sa.size()); // End Sites come back as End Sites
    CHECK(b.clips[0].fps == a.clips[0].fps);
    float h = a.character.height();
    CHECK(max_position_error(sa, a.clips[0], sb, b.clips[0]) < 1e-4f * h);
    // A BVH-read skeleton keeps its offsets (rest rotations are identity).
    for (int j = 1; j < sa.size(); ++j) {
      int k = sb.find(sa.names[j]);
      CHECK((sb.rest[k].translation - sa.rest[j].translation).norm() < 1e-6f);
    }
    CHECK(std::filesystem::path(out).filename() == std::string(name) + ".bvh");
  }
}

TEST_CASE("BVH round trip of a glTF-like skeleton (rest rotations, scales, two roots)", "[io]") {
  Skeleton s;
  Motion m;
  gltf_like(s, m);
  TempDir d;
  std::string out = d.file("gltf_like.bvh");
  save_bvh(out, s, m);
  LoadOptions o;
  o.bvh_scale = 0.01f; // the figure is small: do not let the unit heuristic guess
  Asset b = load_bvh(out, o);
  const Skeleton& sb = b.character.skeleton;
  CHECK(sb.names[0] == "Root"); // the synthetic root joining the two roots
  CHECK(sb.size() == s.size() + 1);
  Character c;
  c.skeleton = s;
  float h = std::max(c.height(), 0.1f);
  CHECK(max_position_error(s, m, sb, b.clips[0]) < 1e-4f * h);
  // The BVH rest pose is the skeleton's rest pose (world positions, relative to the root).
  auto ra = s.rest_world();
  auto rb = sb.rest_world();
  Vec3 ha = ra[1].block<3, 1>(0, 3), hb = rb[sb.find("Hips")].block<3, 1>(0, 3);
  for (int j = 1; j < s.size() - 1; ++j) {
    INFO(s.names[j]);
    Vec3 pa = ra[j].block<3, 1>(0, 3) - ha;
    Vec3 pb = rb[sb.find(s.names[j])].block<3, 1>(0, 3) - hb;
    CHECK((pa - pb).norm() < 1e-5f);
  }
  // Head_End (fixed offset, only child) is an End Site; Prop (animated) has position channels.
  std::string text = tactile::read_file_text(out);
  CHECK(text.find("JOINT Head_End") == std::string::npos);
  size_t prop = text.find("JOINT Prop");
  REQUIRE(prop != std::string::npos);
  CHECK(text.compare(text.find("CHANNELS ", prop), 11, "CHANNELS 6 ") == 0);
  size_t spine = text.find("JOINT Spine");
  REQUIRE(spine != std::string::npos);
  CHECK(text.compare(text.find("CHANNELS ", spine), 11, "CHANNELS 3 ") == 0);
  CHECK(b.clips[0].fps == 30.0f);
}

TEST_CASE("BVH export keeps Euler angles continuous and survives gimbal lock", "[io]") {
  Skeleton s;
  s.names = {"Hips", "Arm", "Arm_End"};
  s.parents = {-1, 0, 1};
  s.rest.resize(3);
  s.rest[0].translation = Vec3(0, 1, 0);
  s.rest[1].translation = Vec3(0.2f, 0.3f, 0);
  s.rest[2].translation = Vec3(0.5f, 0, 0);
  const int frames = 181;
  Motion m = Motion::rest_pose(s, frames, 60);
  for (int f = 0; f < frames; ++f) {
    float a = float(f) * 4.0f * float(M_PI) / 180.0f; // two full turns
    m.rotation(f, 0) = Quat(Eigen::AngleAxisf(a, Vec3::UnitY()));
    // The arm passes through X = 90 degrees (ZXY gimbal lock) at frame 90.
    m.rotation(f, 1) = Quat(Eigen::AngleAxisf(a * 0.25f, Vec3::UnitZ())) *
                       Quat(Eigen::AngleAxisf(float(f) * float(M_PI) / 180.0f, Vec3::UnitX())) *
                       Quat(Eigen::AngleAxisf(0.3f, Vec3::UnitY()));
  }
  std::string text = bvh_text(s, m, "mem.bvh");
  bvh::File f = bvh::parse(text, "mem.bvh");
  REQUIRE(f.frames == frames);
  REQUIRE(f.channel_count == 9);
  double worst = 0;
  for (int fr = 1; fr < frames; ++fr)
    for (int c = 3; c < 9; ++c)
      worst = std::max(worst, std::abs(f.value(fr, c) - f.value(fr - 1, c)));
  CHECK(worst < 10.0);                           // degrees per frame; a wrap would jump by ~360
  CHECK(std::abs(f.value(frames - 1, 5)) > 700); // the Y turn accumulates to 720 degrees
  TempDir d;
  std::string out = d.file("gimbal.bvh");
  save_bvh(out, s, m);
  LoadOptions o;
  o.bvh_scale = 0.01f;
  Asset b = load_bvh(out, o);
  CHECK(max_position_error(s, m, b.character.skeleton, b.clips[0]) < 1e-5f);
}

TEST_CASE("BVH export refuses bad input and leaves no file behind", "[io]") {
  Skeleton s;
  s.names = {"Hips"};
  s.parents = {-1};
  s.rest.resize(1);
  TempDir d;
  {
    Motion m = Motion::rest_pose(s, 3, 30);
    m.joints = 2; // does not fit the skeleton
    std::string out = d.file("mismatch.bvh");
    CHECK_THROWS_WITH(save_bvh(out, s, m), Catch::Contains(out + ": cannot write BVH"));
    CHECK_FALSE(std::filesystem::exists(out));
  }
  {
    Motion m = Motion::rest_pose(s, 3, 30);
    m.translation(1, 0).x() = std::nanf("");
    std::string out = d.file("nan.bvh");
    CHECK_THROWS_WITH(save_bvh(out, s, m), Catch::Contains("non-finite"));
    CHECK_FALSE(std::filesystem::exists(out));
  }
  {
    Motion m = Motion::rest_pose(s, 0, 30);
    std::string out = d.file("empty.bvh");
    CHECK_THROWS_WITH(save_bvh(out, s, m), Catch::Contains("no frames"));
  }
  {
    Motion m = Motion::rest_pose(s, 3, 30);
    std::string out = d.file("no/such/folder/x.bvh");
    CHECK_THROWS_WITH(save_bvh(out, s, m), Catch::Contains("does not exist"));
    CHECK_FALSE(std::filesystem::exists(out));
  }
  {
    // An existing file stays intact when the export fails.
    std::string out = d.file("keep.bvh");
    Motion good = Motion::rest_pose(s, 3, 30);
    save_bvh(out, s, good);
    std::string before = tactile::read_file_text(out);
    Motion bad = good;
    bad.rotation(2, 0) = Quat(2, 0, 0, 0); // not a unit quaternion
    CHECK_THROWS_AS(save_bvh(out, s, bad), Error);
    CHECK(tactile::read_file_text(out) == before);
  }
}

namespace {

// The bundled hands-on-hips on its own skeleton, every joint turned about X by `angle` about the
// origin (a root rotation above the hips): +90 degrees stands the figure along +Z, facing -Y,
// as Blender's Z-up world; -90 along -Z.
void turned_clip(float angle, Skeleton& s, Motion& m, Skeleton& upright, Motion& original) {
  const Asset a = load_asset(source_path("assets/motions/hands-on-hips.glb"));
  REQUIRE(!a.clips.empty());
  upright = a.character.skeleton;
  original = a.clips[0];
  s.names.assign(1, "ZupRoot");
  s.parents.assign(1, -1);
  s.rest.assign(1, Transform{});
  s.rest[0].rotation = Quat(Eigen::AngleAxisf(angle, Vec3::UnitX()));
  for (int j = 0; j < upright.size(); ++j) {
    s.names.push_back(upright.names[j]);
    s.parents.push_back(upright.parents[j] + 1);
    s.rest.push_back(upright.rest[j]);
  }
  m = Motion::rest_pose(s, original.frames, original.fps);
  for (int f = 0; f < m.frames; ++f)
    for (int j = 0; j < upright.size(); ++j) {
      m.rotation(f, j + 1) = original.rotation(f, j);
      m.translation(f, j + 1) = original.translation(f, j);
    }
}

bool has_warning(const Asset& a, const std::string& part) {
  for (const std::string& w : a.warnings)
    if (w.find(part) != std::string::npos) return true;
  return false;
}

} // namespace

TEST_CASE("BVH: a Z-up file is turned upright, +Z or -Z up", "[io]") {
  for (float angle : {float(M_PI) / 2, -float(M_PI) / 2}) {
    INFO(angle);
    Skeleton s, upright;
    Motion m, original;
    turned_clip(angle, s, m, upright, original);
    // In the file the figure stands along Z (its world positions, as bvh_export.h writes).
    const Asset b = load_bvh_text(bvh_text(s, m), "zup.bvh");
    CHECK(has_warning(b, angle > 0 ? "stands along +Z" : "stands along -Z"));
    CHECK(has_warning(b, "centimetres assumed"));
    const Skeleton& sb = b.character.skeleton;
    // Turned upright: every joint where the Y-up clip has it (the synthetic root aside).
    Skeleton named = upright;
    CHECK(max_position_error(named, original, sb, b.clips[0]) < 1e-4f);
  }
  // The same clip written Y-up is not turned, nor with a camera joint 3 m out along Z (the
  // figure's extent along Z was once what decided).
  const Asset a = load_asset(source_path("assets/motions/hands-on-hips.glb"));
  const Asset y = load_bvh_text(bvh_text(a.character.skeleton, a.clips[0]), "yup.bvh");
  CHECK_FALSE(has_warning(y, "up axis"));
  Skeleton with_camera = a.character.skeleton;
  with_camera.names.push_back("camera");
  with_camera.parents.push_back(0);
  with_camera.rest.push_back(Transform{Vec3(0, 0, 3), Quat::Identity(), Vec3::Ones()});
  Motion m = Motion::rest_pose(with_camera, a.clips[0].frames, a.clips[0].fps);
  for (int f = 0; f < m.frames; ++f)
    for (int j = 0; j < a.character.skeleton.size(); ++j) {
      m.rotation(f, j) = a.clips[0].rotation(f, j);
      m.translation(f, j) = a.clips[0].translation(f, j);
    }
  const Asset cam = load_bvh_text(bvh_text(with_camera, m), "camera.bvh");
  CHECK_FALSE(has_warning(cam, "up axis"));
  CHECK(max_position_error(with_camera, m, cam.character.skeleton, cam.clips[0]) < 1e-4f);
  // A Y-up rest whose motion lies along Z (laid down by its root) is kept, with a warning.
  Skeleton s, upright;
  Motion lying, original;
  turned_clip(float(M_PI) / 2, s, lying, upright, original);
  Skeleton rest_up = s;
  rest_up.rest[0].rotation = Quat::Identity();
  Motion laid = lying;
  for (int f = 0; f < laid.frames; ++f)
    laid.rotation(f, 0) = s.rest[0].rotation;
  const Asset l = load_bvh_text(bvh_text(rest_up, laid), "lying.bvh");
  CHECK(has_warning(l, "kept as it is (a figure lying down)"));
  CHECK(max_position_error(rest_up, laid, l.character.skeleton, l.clips[0]) < 1e-4f);
  // A Z-up file (rest along +Z) whose clip lies along +X: turned by its rest, so the clip lies
  // on a floor (along +X, Y up) instead of standing on a wall.
  const Quat lay = Quat(Eigen::AngleAxisf(-float(M_PI) / 2, Vec3::UnitZ()));
  Motion on_floor = lying;
  for (int f = 0; f < on_floor.frames; ++f)
    on_floor.rotation(f, 0) = s.rest[0].rotation * lay;
  const Asset z = load_bvh_text(bvh_text(s, on_floor), "zup_lying.bvh");
  CHECK(has_warning(z, "stands along +Z (the head over the feet along +X"));
  Motion expected = on_floor;
  for (int f = 0; f < expected.frames; ++f)
    expected.rotation(f, 0) = lay;
  CHECK(max_position_error(rest_up, expected, z.character.skeleton, z.clips[0]) < 1e-4f);
}

TEST_CASE("BVH: position channels on every joint do not make the figure taller", "[io]") {
  // bvh_export.h gives every joint position channels (absolute values) when offsets change in
  // the motion; the units were once guessed from a figure with each OFFSET counted twice.
  const Asset a = load_asset(source_path("assets/motions/hands-on-hips.glb"));
  const Skeleton& s = a.character.skeleton;
  Motion m = a.clips[0];
  for (int f = 0; f < m.frames; ++f)
    for (int j = 1; j < s.size(); ++j)
      m.translation(f, j) = s.rest[j].translation * (1.0f + 1e-3f * float(f % 2));
  const std::string text = bvh_text(s, m);
  const size_t spine = text.find("JOINT Spine");
  REQUIRE(spine != std::string::npos);
  REQUIRE(text.compare(text.find("CHANNELS ", spine), 11, "CHANNELS 6 ") == 0);
  const Asset b = load_bvh_text(text, "allpos.bvh");
  CHECK(has_warning(b, "centimetres assumed"));
  CHECK(has_warning(b, " units = 1.5")); // the figure's 1.56 m extent, not 3.1 m
  CHECK(max_position_error(s, m, b.character.skeleton, b.clips[0]) < 1e-4f);
}

TEST_CASE("BVH export keeps a Mixamo-style end joint's name", "[io]") {
  // "HeadTop_End" under "Head" was written as Head's End Site and came back as "Head_End": the
  // file no longer matched the character it came from (retarget --motion refused it).
  Skeleton s;
  s.names = {"Hips", "Head", "HeadTop_End", "Hand", "Hand_End"};
  s.parents = {-1, 0, 1, 0, 3};
  s.rest.resize(5);
  s.rest[1].translation = Vec3(0, 0.6f, 0);
  s.rest[2].translation = Vec3(0, 0.2f, 0);
  s.rest[3].translation = Vec3(0.5f, 0.4f, 0);
  s.rest[4].translation = Vec3(0.1f, 0, 0);
  const Motion m = Motion::rest_pose(s, 3, 30);
  const std::string text = bvh_text(s, m);
  CHECK(text.find("JOINT HeadTop_End") != std::string::npos);
  CHECK(text.find("JOINT Hand_End") == std::string::npos); // the importer's name: an End Site
  LoadOptions o;
  o.bvh_scale = 0.01f;
  const Asset b = load_bvh_text(text, "ends.bvh", o);
  for (const std::string& name : s.names)
    CHECK(b.character.skeleton.find(name) >= 0);
}
