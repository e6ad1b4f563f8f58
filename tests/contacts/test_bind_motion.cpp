// bind_motion: a motion read from another file onto a character by joint names. A BVH written
// from a rig with rest rotations (bvh_export.h bakes the rest into the offsets) comes back on
// that rig with its joints where they were; skeletons that agree keep the motion as it is.
#include "engine/core/error.h"
#include "engine/core/kinematics.h"
#include "engine/generator/skeleton_body.h"
#include "engine/io/bvh_export.h"
#include "engine/io/bvh_import.h"
#include "engine/io/io.h"
#include "retarget/contacts/bind_motion.h"
#include "tests/motion_support.h"
#include "tests/support.h"

#include <catch2/catch.hpp>

#include <random>

using namespace tactile;
using namespace tactile::test;

namespace {

// The same skeleton and motion with every joint's frame turned by its own rotation: the joints
// stay where they were at every frame, the rest and the local rotations all change (as a glTF
// rig's bone-aligned orientations against a BVH's identity rest).
void reoriented(const Skeleton& s, const Motion& m, Skeleton& so, Motion& mo) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<Mat4> turn(s.size(), Mat4::Identity());
  for (int j = 0; j < s.size(); ++j)
    turn[j].block<3, 3>(0, 0) =
        Eigen::AngleAxisf(2.5f * u(rng), Vec3(u(rng), u(rng), u(rng)).normalized())
            .toRotationMatrix();
  auto relocal = [&](const std::vector<Mat4>& world, std::vector<Transform>& local) {
    local.resize(s.size());
    for (int j = 0; j < s.size(); ++j) {
      const int p = s.parents[j];
      const Mat4 wj = world[j] * turn[j];
      const Mat4 wp = p >= 0 ? Mat4(world[p] * turn[p]) : Mat4(Mat4::Identity());
      local[j] = Transform::from_matrix(wp.inverse() * wj);
    }
  };
  so = s;
  relocal(s.rest_world(), so.rest);
  mo = m;
  std::vector<Mat4> world;
  std::vector<Transform> local;
  for (int f = 0; f < m.frames; ++f) {
    forward_kinematics(s, m, f, world);
    relocal(world, local);
    for (int j = 0; j < s.size(); ++j) {
      mo.rotation(f, j) = local[j].rotation.normalized();
      mo.translation(f, j) = local[j].translation;
    }
  }
}

} // namespace

TEST_CASE("a BVH written from a rig with rest rotations binds back onto that rig", "[contacts]") {
  const Asset a = load_asset(source_path("assets/characters/average.glb"));
  const Asset clip = load_asset(source_path("assets/motions/hands-on-hips.glb"));
  REQUIRE(!clip.clips.empty());
  Skeleton s;
  Motion m;
  reoriented(a.character.skeleton, clip.clips[0], s, m);
  const auto expected = joint_positions_all(a.character.skeleton, clip.clips[0]);
  REQUIRE(max_distance(joint_positions_all(s, m), expected) < 1e-4f);

  const Asset bvh = load_bvh_text(bvh_text(s, m), "clip.bvh");
  const Motion bound = bind_motion(s, bvh.character.skeleton, bvh.clips[0], "clip.bvh");
  REQUIRE(bound.joints == s.size());
  CHECK(max_distance(joint_positions_all(s, bound), expected) < 1e-3f);
  // On the original rig (no rest rotations, the same offsets) the BVH's locals are copied.
  const Motion copied =
      bind_motion(a.character.skeleton, bvh.character.skeleton, bvh.clips[0], "clip.bvh");
  CHECK(max_distance(joint_positions_all(a.character.skeleton, copied), expected) < 1e-3f);
  // Copying the BVH's local rotations onto the turned rig put the joints elsewhere.
  Motion naive = bound;
  for (int f = 0; f < m.frames; ++f)
    for (int j = 0; j < s.size(); ++j)
      naive.rotation(f, j) = bvh.clips[0].rotation(f, bvh.character.skeleton.find(s.names[j]));
  CHECK(max_distance(joint_positions_all(s, naive), expected) > 0.05f);
}

TEST_CASE("a body made around a BVH skeleton plays that BVH's clip", "[contacts]") {
  // make-character --skeleton straightens the rest to a T-pose (other rest rotations) and keeps
  // the file's offsets: the BVH's local rotations are the pose there; a rebind by rest-relative
  // world rotations turned every straightened joint twice (the figure upside down).
  const Asset a = load_asset(source_path("assets/motions/arms-crossed.glb"));
  const Asset bvh = load_bvh_text(bvh_text(a.character.skeleton, a.clips.at(0)), "clip.bvh");
  gen::CharacterOptions o;
  o.vertices = 1500;
  const Character body = gen::make_character_for_skeleton(bvh, gen::BodyParams{}, o);
  const Motion bound = bind_motion(body.skeleton, bvh.character.skeleton, bvh.clips[0], "clip.bvh");
  CHECK(max_distance(joint_positions_all(body.skeleton, bound),
                     joint_positions_all(bvh.character.skeleton, bvh.clips[0])) < 1e-4f);
}

TEST_CASE("bind_motion keeps a motion whose skeleton agrees, refuses missing joints",
          "[contacts]") {
  const Asset a = load_asset(source_path("assets/characters/average.glb"));
  const Asset clip = load_asset(source_path("assets/motions/clap.glb"));
  const Skeleton& s = a.character.skeleton;
  const Motion& m = clip.clips.at(0);
  const Motion same = bind_motion(s, clip.character.skeleton, m, "clap.glb");
  CHECK(same.rotations == m.rotations);
  CHECK(same.translations == m.translations);
  // A skeleton with one joint fewer: its rest pose there, or refused on request.
  Skeleton fewer = s;
  fewer.names.back() = "Elsewhere";
  const Motion kept = bind_motion(fewer, s, m, "clap.glb");
  CHECK(kept.rotation(5, s.size() - 1).isApprox(fewer.rest.back().rotation));
  try {
    bind_motion(fewer, s, m, "clap.glb", MissingJoints::Refuse);
    FAIL("a missing joint was accepted");
  } catch (const Error& e) {
    CHECK(std::string(e.what()).find("clap.glb") != std::string::npos);
    CHECK(std::string(e.what()).find("Elsewhere") != std::string::npos);
  }
}
