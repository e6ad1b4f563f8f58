// The reach gate (retarget/contacts/reach_gate.h): a transferred contact whose pairs are far
// apart in the copy pose is not enforced; near ones are kept, and the sentence says what was
// dropped.
#include "engine/generator/body_params.h"
#include "engine/generator/character.h"
#include "engine/humanoid/humanoid.h"
#include "retarget/contacts/reach_gate.h"
#include "retarget/contacts/vertex_groups.h"
#include "tests/support.h"

#include "engine/core/error.h"

#include <catch2/catch.hpp>

#include <numeric>

using namespace tactile;

namespace {

// The vertex most owned by canonical joint c, and among the vertices most owned by joint o the
// one nearest to `near` in the rest pose.
uint32_t owned_by(const std::vector<std::array<float, kCanonCount>>& w, int c) {
  uint32_t best = 0;
  for (uint32_t v = 0; v < w.size(); ++v)
    if (w[v][c] > w[best][c]) best = v;
  return best;
}

uint32_t nearest_owned(const std::vector<std::array<float, kCanonCount>>& w,
                       const std::vector<Vec3>& pos, int o, const Vec3& near) {
  uint32_t best = 0;
  float bd = 1e30f;
  for (uint32_t v = 0; v < w.size(); ++v) {
    if (w[v][o] < 0.9f) continue;
    const float d = (pos[v] - near).norm();
    if (d < bd) {
      bd = d;
      best = v;
    }
  }
  return best;
}

} // namespace

TEST_CASE("the reach gate drops contacts far apart in the copy pose and keeps near ones",
          "[contacts]") {
  gen::CharacterOptions o;
  o.vertices = 2000;
  const Character c = gen::make_character(gen::body_preset("average"), o);
  const CanonRig rig = build_canon_rig(c, map_humanoid(c.skeleton));
  const auto w = canonical_weights(rig);
  CanonPose rest;
  rest.hips = rig.rest_pos[ci(Canon::Hips)];
  std::vector<Vec3> pos;
  canon_skin(rig, canon_fk(rig, rest), pos);

  const uint32_t hand = owned_by(w, ci(Canon::LeftHand));
  const uint32_t wrist = nearest_owned(w, pos, ci(Canon::LeftForeArm), pos[hand]);
  const uint32_t foot = owned_by(w, ci(Canon::LeftFoot));
  REQUIRE((pos[hand] - pos[wrist]).norm() < 0.15f * rig.height);
  REQUIRE((pos[hand] - pos[foot]).norm() > 0.5f * rig.height);

  auto contact = [](Canon h, Canon other, uint32_t a, uint32_t b) {
    SelfContact s;
    s.hand = ci(h);
    s.other = ci(other);
    s.accepted = true;
    s.pairs.push_back({a, b, 0.0f});
    return s;
  };
  ContactAnalysis a;
  a.self.resize(3);
  a.self[0] = {contact(Canon::LeftHand, Canon::LeftForeArm, hand, wrist),
               contact(Canon::LeftHand, Canon::LeftFoot, hand, foot)};
  a.self[2] = {contact(Canon::LeftHand, Canon::LeftFoot, hand, foot)};
  std::vector<uint32_t> identity(pos.size());
  std::iota(identity.begin(), identity.end(), 0u);
  const std::vector<CanonPose> poses(3, rest);

  const ReachGateResult r = reachable_target_pairs(a, identity, rig, poses);
  REQUIRE(r.pairs.size() == 3);
  REQUIRE(r.pairs[0].size() == 1);
  CHECK(r.pairs[0][0] == TargetPair{hand, wrist});
  CHECK(r.pairs[1].empty());
  CHECK(r.pairs[2].empty());
  CHECK(r.contacts == 3);
  CHECK(r.dropped == 2);
  REQUIRE(r.dropped_names.size() == 1);
  CHECK(r.dropped_names[0] == contact_name(a.self[2][0]));
  CHECK(r.max_kept_gap == Approx((pos[hand] - pos[wrist]).norm() / rig.height).epsilon(1e-4));
  CHECK(r.min_dropped_gap == Approx((pos[hand] - pos[foot]).norm() / rig.height).epsilon(1e-4));
  const std::string sentence = describe_dropped_contacts(r, "t.glb", rig.height);
  CHECK(sentence.find("t.glb: contact " + r.dropped_names[0]) == 0);
  CHECK(sentence.find("in 2 of 2 contact frames") != std::string::npos);
  CHECK(r.dropped_frames == 2);
  CHECK(r.contact_frames == 2);
  CHECK(sentence.find(r.dropped_names[0]) != std::string::npos);
  CHECK(sentence.find("not enforced") != std::string::npos);

  ReachGateSettings all;
  all.max_gap_share = 0; // no gate: every transferred pair
  const ReachGateResult k = reachable_target_pairs(a, identity, rig, poses, all);
  CHECK(k.dropped == 0);
  CHECK(k.pairs[0].size() == 2);
  CHECK(k.pairs[2].size() == 1);
  CHECK(describe_dropped_contacts(k, "t.glb", rig.height).empty());

  CHECK_THROWS_AS(reachable_target_pairs(a, identity, rig, std::vector<CanonPose>(2, rest)), Error);
  std::vector<uint32_t> short_corr(identity.begin(), identity.begin() + 10);
  CHECK_THROWS_AS(reachable_target_pairs(a, short_corr, rig, poses), Error);
}
