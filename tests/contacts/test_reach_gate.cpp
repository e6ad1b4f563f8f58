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

// The generated average character's rig (canonical skinning included).
CanonRig average_rig(int vertices) {
  gen::CharacterOptions o;
  o.vertices = vertices;
  const Character c = gen::make_character(gen::body_preset("average"), o);
  return build_canon_rig(c, map_humanoid(c.skeleton));
}

} // namespace

TEST_CASE("the reach gate drops contacts far apart in the copy pose and keeps near ones",
          "[contacts]") {
  const CanonRig rig = average_rig(2000);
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

  ReachGateSettings no_slide;
  no_slide.slide = false;
  const ReachGateResult r = reachable_target_pairs(a, identity, rig, poses, no_slide);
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
  CHECK(r.slid == 0);
  CHECK(r.measured[0].size() == 2);
  CHECK(r.measured[2] == std::vector<TargetPair>{TargetPair{hand, foot}});
  const auto sentences = describe_reach_gate(r, "t.glb", rig.height);
  REQUIRE(sentences.size() == 1);
  const std::string& sentence = sentences[0];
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
  CHECK(k.slid == 0);
  CHECK(k.pairs[0].size() == 2);
  CHECK(k.pairs[2].size() == 1);
  CHECK(describe_reach_gate(k, "t.glb", rig.height).empty());

  // Sliding (the default): the foot is out of reach of the T-posed hand however it slides, so
  // the contact is slid and still not enforced.
  const ReachGateResult d = reachable_target_pairs(a, identity, rig, poses);
  CHECK(d.slid == 2);
  CHECK(d.dropped == 2);
  CHECK(d.pairs[0] == std::vector<TargetPair>{TargetPair{hand, wrist}});
  CHECK(d.pairs[2].empty());
  CHECK(describe_reach_gate(d, "t.glb", rig.height).size() == 2);

  CHECK_THROWS_AS(reachable_target_pairs(a, identity, rig, std::vector<CanonPose>(2, rest)), Error);
  std::vector<uint32_t> short_corr(identity.begin(), identity.begin() + 10);
  CHECK_THROWS_AS(reachable_target_pairs(a, short_corr, rig, poses), Error);
}

TEST_CASE("a contact out of reach slides to the nearest point of the same part and stays there",
          "[contacts]") {
  const CanonRig rig = average_rig(3000);
  const auto w = canonical_weights(rig);
  const int thigh = ci(Canon::LeftUpLeg);
  // The left arm hanging beside the body (aligned frame: left +X, up +Y), a little further
  // forward in frames 2-3.
  auto arm_down = [&](float forward_deg) {
    CanonPose p;
    p.hips = rig.rest_pos[ci(Canon::Hips)];
    p.local[ci(Canon::LeftArm)] =
        Quat(Eigen::AngleAxisf(forward_deg * 3.14159265f / 180, Vec3::UnitX())) *
        Quat(Eigen::AngleAxisf(-1.45f, Vec3::UnitZ()));
    return p;
  };
  const std::vector<CanonPose> poses = {arm_down(0),  arm_down(0),  arm_down(-6),
                                        arm_down(-6), arm_down(-6), arm_down(0)};
  std::vector<std::vector<Vec3>> pos(poses.size());
  for (size_t f = 0; f < poses.size(); ++f)
    canon_skin(rig, canon_fk(rig, poses[f]), pos[f]);
  // The hand's lowest vertex and, as the transferred other vertex, the thigh's vertex farthest
  // from it (inside, at the back): the kind of point a chibi source's contact transfers to.
  uint32_t hand = 0, knee = 0;
  float hy = 1e30f;
  for (uint32_t v = 0; v < w.size(); ++v)
    if (w[v][ci(Canon::LeftHand)] >= 0.9f && pos[0][v].y() < hy) hy = pos[0][v].y(), hand = v;
  float kd = 0;
  for (uint32_t v = 0; v < w.size(); ++v) {
    const float d = (pos[0][v] - pos[0][hand]).norm();
    if (w[v][thigh] >= 0.9f && d > kd) kd = d, knee = v;
  }
  const float plain_gap = (pos[0][hand] - pos[0][knee]).norm() / rig.height;
  // The generated body's long arms reach its whole thigh: a tighter limit than the default.
  ReachGateSettings gs;
  gs.max_gap_share = 0.1f;
  REQUIRE(plain_gap > gs.max_gap_share);
  // The thigh vertex nearest to the hand, in frames 0 and 2.
  auto nearest_thigh = [&](int f) {
    uint32_t best = 0;
    float bd = 1e30f;
    for (uint32_t v = 0; v < w.size(); ++v) {
      const auto it = std::max_element(w[v].begin(), w[v].end());
      if (it - w[v].begin() != thigh || *it < 0.5f) continue;
      const float dd = (pos[size_t(f)][v] - pos[size_t(f)][hand]).norm();
      if (dd < bd) bd = dd, best = v;
    }
    return best;
  };
  const uint32_t near0 = nearest_thigh(0), near2 = nearest_thigh(2);
  REQUIRE(near0 != near2); // the arm's swing moves the nearest point
  REQUIRE((pos[0][hand] - pos[0][near0]).norm() / rig.height < 0.7f * gs.max_gap_share);

  SelfContact s;
  s.hand = ci(Canon::LeftHand);
  s.other = thigh;
  s.accepted = true;
  s.pairs.push_back({hand, knee, 0.0f});
  ContactAnalysis a;
  a.self.resize(poses.size());
  for (int f : {0, 1, 2, 4, 5}) // two episodes: frames 0-2 and 4-5
    a.self[size_t(f)] = {s};
  std::vector<uint32_t> identity(w.size());
  std::iota(identity.begin(), identity.end(), 0u);

  const ReachGateResult r = reachable_target_pairs(a, identity, rig, poses, gs);
  CHECK(r.slid == 5);
  CHECK(r.dropped == 0);
  CHECK(r.slid_frames == 5);
  CHECK(r.slid_names == std::vector<std::string>{contact_name(s)});
  // Episode 1 keeps frame 0's nearest point, though frame 2's hand is nearer another one;
  // episode 2 starts at frame 4 (arm forward) and takes its own.
  for (int f : {0, 1, 2})
    CHECK(r.pairs[size_t(f)] == std::vector<TargetPair>{TargetPair{hand, near0}});
  for (int f : {4, 5})
    CHECK(r.pairs[size_t(f)] == std::vector<TargetPair>{TargetPair{hand, near2}});
  CHECK(r.measured[0] == r.pairs[0]);
  CHECK(r.was_slid[0][0]);
  CHECK(r.enforced[0][0]);
  CHECK(r.min_slid_from == Approx(plain_gap).epsilon(1e-4));
  CHECK(r.gap_share[0][0] == Approx((pos[0][hand] - pos[0][near0]).norm() / rig.height));
  const auto sentences = describe_reach_gate(r, "t.glb", rig.height);
  REQUIRE(sentences.size() == 1);
  CHECK(sentences[0].find("t.glb: contact " + contact_name(s)) == 0);
  CHECK(sentences[0].find("nearest point of the same part") != std::string::npos);
  CHECK(sentences[0].find("in 5 of 5 contact frames") != std::string::npos);

  // Without sliding the same contact is out of reach and not enforced.
  ReachGateSettings no_slide = gs;
  no_slide.slide = false;
  const ReachGateResult k = reachable_target_pairs(a, identity, rig, poses, no_slide);
  CHECK(k.slid == 0);
  CHECK(k.dropped == 5);
  CHECK(k.pairs[0].empty());
  CHECK(k.measured[0] == std::vector<TargetPair>{TargetPair{hand, knee}});

  // With the source's side: a source whose own pairs are as far apart in its canonical pose (a
  // contact made by translating the hand joint, lost in every canonical pose) has nothing the
  // target's proportions add: nothing slides, every contact is enforced as transferred.
  const ReachGateResult own = reachable_target_pairs(a, identity, rig, poses, gs, {&rig, &poses});
  CHECK(own.slid == 0);
  CHECK(own.dropped == 0);
  CHECK(own.pairs[0] == std::vector<TargetPair>{TargetPair{hand, knee}});
  CHECK(own.gap_share[0][0] == Approx(0.0f).margin(1e-6));

  // A contact 11-14 % of the height apart at the default limits: within reach (enforced), but
  // past the slide limit (10 %), so it slides to the thigh beside the hand instead of pulling
  // the hand 20-25 cm across a bulkier body; with the slide limit at the reach limit (the rule
  // before) it is enforced as transferred.
  uint32_t mid = 0;
  float md = 1e30f;
  for (uint32_t v = 0; v < w.size(); ++v) {
    const float g = (pos[0][v] - pos[0][hand]).norm() / rig.height;
    if (w[v][thigh] >= 0.9f && std::abs(g - 0.125f) < md) md = std::abs(g - 0.125f), mid = v;
  }
  const float mid_gap = (pos[0][mid] - pos[0][hand]).norm() / rig.height;
  REQUIRE(mid_gap > 0.11f);
  REQUIRE(mid_gap < 0.14f);
  ContactAnalysis b = a;
  for (auto& frame : b.self)
    for (SelfContact& c : frame)
      c.pairs = {{hand, mid, 0.0f}};
  const ReachGateSettings defaults;
  REQUIRE(defaults.slide_gap_share < mid_gap);
  REQUIRE(mid_gap < defaults.max_gap_share);
  const ReachGateResult slid = reachable_target_pairs(b, identity, rig, poses);
  CHECK(slid.slid == 5);
  CHECK(slid.dropped == 0);
  CHECK(slid.pairs[0] == std::vector<TargetPair>{TargetPair{hand, near0}});
  ReachGateSettings late = defaults;
  late.slide_gap_share = late.max_gap_share;
  const ReachGateResult kept = reachable_target_pairs(b, identity, rig, poses, late);
  CHECK(kept.slid == 0);
  CHECK(kept.dropped == 0);
  CHECK(kept.pairs[0] == std::vector<TargetPair>{TargetPair{hand, mid}});
}
