// A cgspeed CMU BVH (flat rest feet) as a source: its toe contacts are seen, and the copy onto a
// generated character stands on that character's floor (canon_rig.h "Planted rest").
#include "engine/humanoid/humanoid.h"
#include "engine/io/io.h"
#include "retarget/canon/canon_rig.h"
#include "retarget/contacts/foot_contacts.h"
#include "tests/support.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>

using namespace tactile;
using namespace tactile::test;

TEST_CASE("cmu_131_01: the source's toes plant and its copy stands on the floor",
          "[contacts][shared]") {
  const std::string clip = data_path("motions/cmu/cmu_131_01_start_walk_stop.bvh");
  if (!std::filesystem::exists(clip)) TACTILE_SKIP("shared data absent: " + clip);
  const Asset src = load_asset(clip);
  const Asset dst = load_asset(source_path("assets/characters/bulky.glb"));
  const Character& s = src.character;
  const Character& t = dst.character;
  REQUIRE(!src.clips.empty());
  const Motion& m = src.clips[0];
  const CanonRig srig = build_source_rig(s, map_humanoid(s.skeleton), m);
  const CanonRig trig = build_canon_rig(t, map_humanoid(t.skeleton));

  // The source plants its toes in a good share of the clip (the rest pose's flat feet had them
  // measured against a height they never reach: no toe contact at all).
  const FootContacts src_feet = detect_foot_contacts(s.skeleton, srig, m);
  for (FootJoint j : {FootJoint::LeftToe, FootJoint::RightToe}) {
    int on = 0;
    for (int f = 0; f < src_feet.frames(); ++f)
      on += src_feet.contact(f, j) ? 1 : 0;
    INFO(foot_joint_name(int(j)));
    CHECK(on > src_feet.frames() / 4);
  }

  // The copy's ankles, in the frames where they are lowest, are at the target's own planted
  // ankle height (they were 14-16 cm up).
  const auto copy = copy_canon_poses(srig, trig, canon_poses_from_motion(s.skeleton, srig, m));
  for (int side = 0; side < 2; ++side) {
    const Canon foot = side ? Canon::RightFoot : Canon::LeftFoot;
    std::vector<float> y;
    for (const CanonPose& p : copy)
      y.push_back(canon_fk(trig, p).pos[ci(foot)].y() - trig.ground);
    std::nth_element(y.begin(), y.begin() + std::ptrdiff_t(y.size() / 20), y.end());
    INFO("side " << side << ": 5 % quantile " << y[y.size() / 20] << " m, rest "
                 << trig.heel_height[side] << " m");
    CHECK(std::abs(y[y.size() / 20] - trig.heel_height[side]) < 0.02f);
  }
}
