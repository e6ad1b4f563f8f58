// The copy-ik foot fix (foot_ik.h) is the same in time at any frame rate: the generated walk
// at 30 fps and resampled to 120 fps plants its feet over the same share of the clip, and the
// fixed copy onto bulky puts the feet in the same places at the same times.
#include "engine/humanoid/humanoid.h"
#include "engine/io/io.h"
#include "retarget/canon/canon_rig.h"
#include "retarget/canon/foot_ik.h"
#include "tests/support.h"

#include <catch2/catch.hpp>

#include <algorithm>

using namespace tactile;
using namespace tactile::test;

namespace {

struct Fixed {
  std::vector<std::array<bool, 2>> planted;
  std::vector<CanonWorld> world; // target joints after the fix
};

Fixed fix_at(const Character& s, const CanonRig& srig, const CanonRig& trig, const Motion& m) {
  const std::vector<CanonPose> src = canon_poses_from_motion(s.skeleton, srig, m);
  Fixed r;
  r.planted = san_foot_contacts(srig, src, m.fps);
  std::vector<CanonPose> out = copy_canon_poses(srig, trig, src);
  fix_feet(trig, r.planted, out, san_blend_frames(m.fps));
  for (const CanonPose& p : out)
    r.world.push_back(canon_fk(trig, p));
  return r;
}

double planted_share(const Fixed& f, int side) {
  int on = 0;
  for (const auto& p : f.planted)
    on += p[size_t(side)] ? 1 : 0;
  return double(on) / double(f.planted.size());
}

} // namespace

TEST_CASE("copy-ik's foot fix: the same plant and feet at 30 and 120 fps", "[canon]") {
  const Asset walk = load_asset(source_path("assets/motions/walk.glb"));
  const Asset bulky = load_asset(source_path("assets/characters/bulky.glb"));
  REQUIRE(!walk.clips.empty());
  const Character& s = walk.character;
  const Motion& m30 = walk.clips[0];
  REQUIRE(m30.fps == Approx(30));
  const Motion m120 = resample(m30, 120);
  const CanonRig srig = build_source_rig(s, map_humanoid(s.skeleton), m30);
  const CanonRig trig = build_canon_rig(bulky.character, map_humanoid(bulky.character.skeleton));

  CHECK(san_blend_frames(30) == 5);
  CHECK(san_blend_frames(120) == 20);
  CHECK(san_blend_frames(24) == 4);
  CHECK(san_blend_frames(1) == 1);

  const Fixed a = fix_at(s, srig, trig, m30), b = fix_at(s, srig, trig, m120);
  for (int side = 0; side < 2; ++side) {
    INFO("side " << side << ": planted " << planted_share(a, side) << " of the clip at 30 fps, "
                 << planted_share(b, side) << " at 120 fps");
    CHECK(planted_share(a, side) > 0.3);
    CHECK(std::abs(planted_share(a, side) - planted_share(b, side)) < 0.03);
  }
  // Frame f at 30 fps is frame 4 f at 120 fps (resample keeps the duration).
  for (int side = 0; side < 2; ++side) {
    const int foot = ci(side ? Canon::RightFoot : Canon::LeftFoot);
    std::vector<float> gap;
    for (int f = 0; f < int(a.world.size()) && 4 * f < int(b.world.size()); ++f)
      gap.push_back((a.world[size_t(f)].pos[foot] - b.world[size_t(4 * f)].pos[foot]).norm());
    std::sort(gap.begin(), gap.end());
    const float p90 = gap[gap.size() * 9 / 10];
    INFO("side " << side << ": foot 90 % gap " << p90 << " m, largest " << gap.back() << " m");
    CHECK(p90 < 0.01f);
    CHECK(gap.back() < 0.03f);
  }
}

TEST_CASE("copy-ik's foot fix brings a sunken copy's planted feet to the source's height",
          "[canon]") {
  const Asset bulky = load_asset(source_path("assets/characters/bulky.glb"));
  const CanonRig trig = build_canon_rig(bulky.character, map_humanoid(bulky.character.skeleton));
  const float rest_heel = trig.ground + trig.heel_height[0];
  // A standing copy `lift` off its floor for 20 frames (negative: sunk into it; a straight leg
  // cannot reach down), both feet planted; the source stands on its floor (its heels at their
  // rest height). The copies of a crouch on other proportions float or sink so (KayKit PickUp).
  auto fixed_heel = [&](float lift, bool with_heights) {
    CanonPose p;
    p.hips = trig.rest_pos[ci(Canon::Hips)] + Vec3(0, lift, 0);
    std::vector<CanonPose> poses(20, p);
    const std::vector<std::array<bool, 2>> planted(20, {true, true});
    const std::vector<std::array<float, 2>> heights(20,
                                                    {rest_heel, trig.ground + trig.heel_height[1]});
    fix_feet(trig, planted, poses, 5, with_heights ? &heights : nullptr);
    return canon_fk(trig, poses[10]).pos[ci(Canon::LeftFoot)].y();
  };
  const float h = trig.height;
  // 4 % of the height down (7 cm at 1.8 m): back on the floor; without the heights it stays.
  CHECK(std::abs(fixed_heel(-0.04f * h, true) - rest_heel) < 0.002f * h);
  CHECK(fixed_heel(-0.04f * h, false) - rest_heel == Approx(-0.04f * h).margin(0.002f * h));
  // Within the contact tolerance (1 % of the height): the copy's own height is kept.
  CHECK(fixed_heel(-0.01f * h, true) - rest_heel == Approx(-0.01f * h).margin(0.002f * h));
}
